//! Robot profiles from YAML: a built-in profile by name, a profile file, a world's `robot:`
//! overrides, and the camera file of FORMATS.md (`--camera CAMERA.yaml`).
//!
//! A profile file is a mapping with an optional `name:`, an optional `base:` (a built-in profile
//! to start from; `sparta` when absent) and the fields of [`FIELDS`] written nested by their
//! dotted path (`drive: { wheel_base_m: 0.55 }`) or dotted (`drive.wheel_base_m: 0.55`):
//!
//! ```yaml
//! name: sparta-wide
//! base: sparta
//! drive: { wheel_base_m: 0.55 }
//! sonar: { beam_half_angle_deg: 15 }
//! camera: { width: 1280, height: 960, fx: 1200 }   # cx, cy, fy follow unless given
//! v_obs_mps: 0.4
//! ```
//!
//! Keys ending in `_deg` are degrees. A camera section that sets `width` (`height`) but not `cx`
//! (`cy`) puts the principal point at the image centre, and one that sets `fx` but not `fy`
//! makes the pixels square, so a camera file's keys pasted under `camera:` mean what they mean in
//! the camera file. Every value must be a number; unknown keys are an error that names the key
//! and its line, with the nearest field name. After the values are applied,
//! [`Profile::problems`] runs and each problem is reported at the key that set the field.

use std::path::Path;

use sparta_drivers::Profile;
use sparta_drivers::profile::{CameraModel, FIELDS, FieldInfo, FieldKind};

use crate::diag::{Diagnostic, Pos, Source, did_you_mean};
use crate::yaml::{self, Node, Yaml};

/// Keys of a profile file besides the fields.
pub const PROFILE_FILE_KEYS: &[&str] = &["name", "base"];

/// Keys of the camera file (FORMATS.md).
pub const CAMERA_FILE_KEYS: &[&str] = &["width", "height", "fx", "fy", "cx", "cy"];

/// A field value that a file set, and where.
#[derive(Debug, Clone)]
pub struct Setting {
    /// The field's dotted path (one of [`FIELDS`]).
    pub path: &'static str,
    /// The file that set it.
    pub source: Source,
    /// The key that set it (for a derived value, the key it was derived from).
    pub pos: Pos,
    /// Set from another field (the principal point from the image size, `fy` from `fx`)
    /// rather than written.
    pub derived_from: Option<&'static str>,
}

impl Setting {
    /// Where the value came from, for listings: `file:line`, or `derived from … (file:line)`.
    pub fn describe(&self) -> String {
        match self.derived_from {
            None => format!("{}:{}", self.source.path, self.pos.line),
            Some(from) => format!("derived from {from} ({}:{})", self.source.path, self.pos.line),
        }
    }

    /// A diagnostic at this setting's key.
    pub fn diag(&self, message: impl Into<String>) -> Diagnostic {
        Diagnostic::at(&self.source, self.pos, message)
    }
}

/// A profile and the values that files set in it.
#[derive(Debug, Clone)]
pub struct LoadedProfile {
    pub profile: Profile,
    /// What the built-in base was (`sparta`).
    pub base: String,
    /// The profile file it came from, if any.
    pub file: Option<String>,
    /// Values set by files, in the order applied (a later setting of a path wins).
    pub settings: Vec<Setting>,
}

impl LoadedProfile {
    /// A built-in profile as it is.
    pub fn builtin(name: &str) -> Option<Self> {
        Profile::builtin(name).map(|profile| Self {
            profile,
            base: name.to_owned(),
            file: None,
            settings: vec![],
        })
    }

    /// The setting that decided `path`'s value, if a file set it.
    pub fn setting(&self, path: &str) -> Option<&Setting> {
        self.settings.iter().rev().find(|s| s.path == path)
    }

    /// Where `path`'s value came from: the file position that set it, else the documented
    /// source of the built-in value.
    pub fn source_of(&self, path: &str) -> String {
        match self.setting(path) {
            Some(s) => s.describe(),
            None => field(path).map_or_else(String::new, |f| f.source.to_owned()),
        }
    }
}

/// Load a profile by built-in name, else as a path to a profile file.
pub fn load_profile(name_or_path: &str) -> Result<LoadedProfile, Vec<Diagnostic>> {
    if let Some(p) = LoadedProfile::builtin(name_or_path) {
        return Ok(p);
    }
    let path = Path::new(name_or_path);
    if !path.exists() {
        return Err(vec![Diagnostic::file(name_or_path, not_a_profile_message(name_or_path))]);
    }
    load_profile_file(path)
}

/// What to say when `spec` is neither a built-in profile nor a file.
pub fn not_a_profile_message(spec: &str) -> String {
    let names = Profile::builtin_names();
    let mut m = format!("`{spec}` is neither a built-in profile ({}) nor a profile file", names.join(", "));
    if let Some(h) = did_you_mean(spec, names.iter().copied()) {
        m.push_str("; ");
        m.push_str(&h);
    }
    m
}

/// Read a profile file.
pub fn load_profile_file(path: &Path) -> Result<LoadedProfile, Vec<Diagnostic>> {
    let (source, root) = yaml::load_file(path).map_err(|d| vec![d])?;
    read_profile(&source, &root)
}

/// A profile file's text, read as if from `path`.
pub fn profile_from_str(path: &str, text: &str) -> Result<LoadedProfile, Vec<Diagnostic>> {
    let (source, root) = yaml::parse(path, text.as_bytes()).map_err(|d| vec![d])?;
    read_profile(&source, &root)
}

/// A parsed profile file.
pub fn read_profile(source: &Source, root: &Node) -> Result<LoadedProfile, Vec<Diagnostic>> {
    let Some(entries) = root.as_map() else {
        return Err(vec![Diagnostic::at(
            source,
            root.pos,
            format!(
                "a profile file is a mapping of fields (`drive: {{ wheel_base_m: 0.5 }}`), not {}",
                root.describe()
            ),
        )]);
    };
    let mut errors = vec![];
    let mut base = "sparta".to_owned();
    let mut name = None;
    for (k, v) in entries {
        match k.as_str() {
            Some("base") => match v.as_str() {
                Some(b) if Profile::builtin(b).is_some() => base = b.to_owned(),
                Some(b) => {
                    let d = Diagnostic::at(
                        source,
                        v.pos,
                        format!(
                            "`base` must be a built-in profile ({}), not `{b}`",
                            Profile::builtin_names().join(", ")
                        ),
                    );
                    errors.push(match did_you_mean(b, Profile::builtin_names().iter().copied()) {
                        Some(h) => d.with_help(h),
                        None => d,
                    });
                }
                None => errors.push(Diagnostic::at(
                    source,
                    v.pos,
                    format!("`base` must be the name of a built-in profile, not {}", v.describe()),
                )),
            },
            Some("name") => match v.as_str() {
                Some(n) => name = Some(n.to_owned()),
                None => errors.push(Diagnostic::at(
                    source,
                    v.pos,
                    format!("`name` must be a string, not {}", v.describe()),
                )),
            },
            _ => {}
        }
    }
    let mut profile = Profile::builtin(&base).unwrap_or_else(Profile::sparta);
    profile.name = name.unwrap_or_else(|| {
        Path::new(&source.path).file_stem().map_or_else(|| base.clone(), |s| s.to_string_lossy().into_owned())
    });
    let settings = match apply_overrides(&mut profile, source, root, PROFILE_FILE_KEYS) {
        Ok(s) => s,
        Err(mut es) => {
            errors.append(&mut es);
            vec![]
        }
    };
    if !errors.is_empty() {
        return Err(errors);
    }
    let problems = profile_problems(&profile, &settings, |m| Diagnostic::file(&source.path, m));
    if !problems.is_empty() {
        return Err(problems);
    }
    Ok(LoadedProfile { profile, base, file: Some(source.path.clone()), settings })
}

/// Apply the fields written in mapping `node` to `profile` (nested or dotted paths, as in a
/// profile file), skipping the top-level keys in `reserved` (the caller reads them; a world's
/// `robot:` section passes `profile`, `start`, `odometry_error`). Returns what was set, or every
/// mistake: unknown keys (with the nearest name), non-numbers, values a field refuses.
/// [`profile_problems`] is not run here.
pub fn apply_overrides(
    profile: &mut Profile,
    source: &Source,
    node: &Node,
    reserved: &[&str],
) -> Result<Vec<Setting>, Vec<Diagnostic>> {
    let Some(entries) = node.as_map() else {
        return Err(vec![Diagnostic::at(
            source,
            node.pos,
            format!("expected a mapping of profile fields, not {}", node.describe()),
        )]);
    };
    let mut w = Walk { profile, source, settings: vec![], errors: vec![], global_help: true };
    w.map(entries, "", reserved);
    complete_camera(w.profile, &mut w.settings);
    if w.errors.is_empty() { Ok(w.settings) } else { Err(w.errors) }
}

/// [`Profile::problems`] as diagnostics: at the key that set the field when a file set it,
/// else made by `fallback` from the message.
pub fn profile_problems(
    profile: &Profile,
    settings: &[Setting],
    fallback: impl Fn(String) -> Diagnostic,
) -> Vec<Diagnostic> {
    profile
        .problems()
        .into_iter()
        .map(|(path, message)| problem_diag(path, message, settings, &fallback))
        .collect()
}

fn problem_diag(
    path: &str,
    message: String,
    settings: &[Setting],
    fallback: impl Fn(String) -> Diagnostic,
) -> Diagnostic {
    match settings.iter().rev().find(|s| s.path == path) {
        Some(s) => s.diag(message),
        None => fallback(message),
    }
}

/// Read a camera file (FORMATS.md: `width`, `height`, `fx`, `fy`, `cx`, `cy`; also the other
/// `camera.*` fields of a profile, such as `noise_sd`). What the file leaves out comes from the
/// sparta profile, except that `cx`/`cy` default to the centre of the given image size and `fy`
/// to the given `fx`.
pub fn load_camera(path: &Path) -> Result<CameraModel, Vec<Diagnostic>> {
    let (source, root) = yaml::load_file(path).map_err(|d| vec![d])?;
    read_camera(&source, &root)
}

/// A camera file's text, read as if from `path`.
pub fn camera_from_str(path: &str, text: &str) -> Result<CameraModel, Vec<Diagnostic>> {
    let (source, root) = yaml::parse(path, text.as_bytes()).map_err(|d| vec![d])?;
    read_camera(&source, &root)
}

/// A parsed camera file.
pub fn read_camera(source: &Source, root: &Node) -> Result<CameraModel, Vec<Diagnostic>> {
    let Some(entries) = root.as_map() else {
        return Err(vec![Diagnostic::at(
            source,
            root.pos,
            format!("a camera file is a mapping (`width: 640`, `fx: 600.0`, …), not {}", root.describe()),
        )]);
    };
    let mut profile = Profile::sparta();
    let mut w = Walk { profile: &mut profile, source, settings: vec![], errors: vec![], global_help: false };
    w.map(entries, "camera", &[]);
    complete_camera(w.profile, &mut w.settings);
    if !w.errors.is_empty() {
        return Err(w.errors);
    }
    let settings = w.settings;
    let problems: Vec<Diagnostic> = profile
        .problems()
        .into_iter()
        .filter(|(path, _)| path.starts_with("camera."))
        .map(|(path, m)| problem_diag(path, m, &settings, |m| Diagnostic::file(&source.path, m)))
        .collect();
    if !problems.is_empty() {
        return Err(problems);
    }
    Ok(profile.camera)
}

/// "did you mean `x`?": [`did_you_mean`], or else the one candidate a single edit away (short
/// names such as `fz` or `L2` are too short for the similarity score).
pub(crate) fn suggest<'a>(
    word: &str,
    candidates: impl IntoIterator<Item = &'a str> + Clone,
) -> Option<String> {
    did_you_mean(word, candidates.clone()).or_else(|| {
        let near: Vec<&str> = candidates.into_iter().filter(|c| strsim::levenshtein(word, c) == 1).collect();
        match near[..] {
            [one] => Some(format!("did you mean `{one}`?")),
            _ => None,
        }
    })
}

/// The documented field at `path`.
pub fn field(path: &str) -> Option<&'static FieldInfo> {
    FIELDS.iter().find(|f| f.path == path)
}

/// Whether `prefix` names a section (some field path continues it with a dot).
fn is_section(prefix: &str) -> bool {
    FIELDS.iter().any(|f| {
        f.path.len() > prefix.len() && f.path.starts_with(prefix) && f.path.as_bytes()[prefix.len()] == b'.'
    })
}

/// The keys that may appear under `prefix` ("" = the top): the next component of every field
/// path there, each once, in listing order.
pub fn keys_under(prefix: &str) -> Vec<&'static str> {
    let mut out: Vec<&'static str> = vec![];
    for f in FIELDS {
        let rest = if prefix.is_empty() {
            f.path
        } else {
            match f.path.strip_prefix(prefix).and_then(|r| r.strip_prefix('.')) {
                Some(r) => r,
                None => continue,
            }
        };
        let next = rest.split('.').next().unwrap_or(rest);
        if !out.contains(&next) {
            out.push(next);
        }
    }
    out
}

/// The unit of a field for messages: `(m)`, `(°)`, or nothing.
fn unit_note(f: &FieldInfo) -> String {
    match (f.kind, f.unit) {
        (FieldKind::Count, "") => " (a whole number)".into(),
        (FieldKind::Count, u) => format!(" (a whole number of {u})"),
        (_, "") => String::new(),
        (_, u) => format!(" ({u})"),
    }
}

/// Reads nested field mappings into a profile, collecting every mistake.
struct Walk<'a> {
    profile: &'a mut Profile,
    source: &'a Source,
    settings: Vec<Setting>,
    errors: Vec<Diagnostic>,
    /// Whether to suggest field paths from other sections (not in a camera file).
    global_help: bool,
}

impl Walk<'_> {
    fn err(&mut self, pos: Pos, message: String, help: Option<String>) {
        let d = Diagnostic::at(self.source, pos, message);
        self.errors.push(match help {
            Some(h) => d.with_help(h),
            None => d,
        });
    }

    fn map(&mut self, entries: &[(Node, Node)], prefix: &str, reserved: &[&str]) {
        for (k, v) in entries {
            let Some(key) = k.as_str() else {
                self.err(k.pos, format!("a key here is a field name, not `{}`", k.key_text()), None);
                continue;
            };
            if prefix.is_empty() && reserved.contains(&key) {
                continue;
            }
            let full = if prefix.is_empty() { key.to_owned() } else { format!("{prefix}.{key}") };
            if let Some(f) = field(&full) {
                self.value(f, k, v);
            } else if is_section(&full) {
                match v.as_map() {
                    Some(m) => self.map(m, &full, &[]),
                    None => self.err(
                        v.pos,
                        format!(
                            "`{full}` is a section of fields ({}), not {}",
                            keys_under(&full).join(", "),
                            v.describe()
                        ),
                        None,
                    ),
                }
            } else {
                self.unknown(k, key, prefix, reserved);
            }
        }
    }

    fn value(&mut self, f: &'static FieldInfo, k: &Node, v: &Node) {
        let x = match v.value {
            Yaml::Int(i) => i as f64,
            Yaml::Float(x) if x.is_finite() => x,
            Yaml::Float(_) => {
                return self.err(v.pos, format!("`{}` must be a finite number", f.path), None);
            }
            _ => {
                return self.err(
                    v.pos,
                    format!("`{}` must be a number{}, not {}", f.path, unit_note(f), v.describe()),
                    None,
                );
            }
        };
        match self.profile.set(f.path, x) {
            Ok(()) => {
                self.settings.retain(|s| s.path != f.path);
                self.settings.push(Setting {
                    path: f.path,
                    source: self.source.clone(),
                    pos: k.pos,
                    derived_from: None,
                })
            }
            Err(e) => self.err(v.pos, e, None),
        }
    }

    fn unknown(&mut self, k: &Node, key: &str, prefix: &str, reserved: &[&str]) {
        let mut allowed: Vec<&str> = keys_under(prefix);
        if prefix.is_empty() {
            allowed.splice(0..0, reserved.iter().copied());
        }
        let where_ = if prefix.is_empty() { "here".to_owned() } else { format!("under `{prefix}`") };
        let full = if prefix.is_empty() { key.to_owned() } else { format!("{prefix}.{key}") };
        // A near name at this level; else the same or a near name anywhere (a field put in the
        // wrong section, or a dotted path with a typo).
        let help = suggest(key, allowed.iter().copied())
            .or_else(|| {
                if !self.global_help {
                    return None;
                }
                FIELDS
                    .iter()
                    .find(|f| f.path.rsplit('.').next() == Some(key))
                    .map(|f| format!("did you mean `{}`?", f.path))
            })
            .or_else(|| {
                self.global_help.then(|| did_you_mean(&full, FIELDS.iter().map(|f| f.path))).flatten()
            });
        self.err(
            k.pos,
            format!("unknown key `{key}` {where_} (expected one of: {})", allowed.join(", ")),
            help,
        );
    }
}

/// The camera file's implied values: the principal point at the image centre when only the
/// size was given, square pixels when only `fx` was.
fn complete_camera(profile: &mut Profile, settings: &mut Vec<Setting>) {
    let derive = [("camera.width", "camera.cx"), ("camera.height", "camera.cy"), ("camera.fx", "camera.fy")];
    for (from, to) in derive {
        let Some(s) = settings.iter().find(|s| s.path == from && s.derived_from.is_none()) else {
            continue;
        };
        if settings.iter().any(|s| s.path == to) {
            continue;
        }
        let value = match to {
            "camera.cx" => (profile.camera.width as f64 - 1.0) / 2.0,
            "camera.cy" => (profile.camera.height as f64 - 1.0) / 2.0,
            _ => profile.camera.fx,
        };
        let derived = Setting { path: to, source: s.source.clone(), pos: s.pos, derived_from: Some(from) };
        if profile.set(to, value).is_ok() {
            settings.push(derived);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ok(text: &str) -> LoadedProfile {
        profile_from_str("p.yaml", text).unwrap_or_else(|ds| panic!("{}", ds[0].headline()))
    }

    fn err(text: &str) -> Vec<Diagnostic> {
        profile_from_str("p.yaml", text).expect_err("should be refused")
    }

    #[test]
    fn nested_and_dotted_fields_are_set_with_their_positions() {
        let p =
            ok("name: wide\ndrive: { wheel_base_m: 0.55 }\nsonar.beam_half_angle_deg: 15\nv_obs_mps: 0.4\n");
        assert_eq!(p.profile.name, "wide");
        assert_eq!(p.profile.drive.wheel_base_m, 0.55);
        assert!((p.profile.sonar.beam_half_angle - 15f64.to_radians()).abs() < 1e-12);
        assert_eq!(p.profile.v_obs_mps, 0.4);
        assert_eq!(p.setting("drive.wheel_base_m").unwrap().pos.line, 2);
        assert_eq!(p.source_of("v_obs_mps"), "p.yaml:4");
        assert_eq!(p.source_of("sonar.count"), field("sonar.count").unwrap().source);
    }

    #[test]
    fn unknown_keys_name_the_key_line_and_nearest_field() {
        let ds = err("drive:\n  wheel_bse_m: 0.5\n");
        assert_eq!(ds[0].pos.line, 2);
        assert!(ds[0].message.contains("`wheel_bse_m`"), "{}", ds[0].headline());
        assert_eq!(ds[0].help.as_deref(), Some("did you mean `wheel_base_m`?"));
        let ds = err("wheel_base_m: 0.5\n");
        assert_eq!(ds[0].help.as_deref(), Some("did you mean `drive.wheel_base_m`?"));
        let ds = err("snoar: { count: 8 }\n");
        assert_eq!(ds[0].help.as_deref(), Some("did you mean `sonar`?"));
    }

    #[test]
    fn values_must_be_numbers_and_problems_point_at_the_key() {
        let ds = err("drive:\n  wheel_base_m: wide\n");
        assert!(ds[0].message.contains("must be a number (m), not a string"), "{}", ds[0].headline());
        assert_eq!(ds[0].pos, Pos::new(2, 17));
        let ds = err("sonar:\n  count: 2.5\n");
        assert!(ds[0].message.contains("whole number"));
        let ds = err("\ndrive: { top_speed_mps: -1 }\n");
        assert_eq!(ds[0].pos.line, 2, "{}", ds[0].headline());
        assert!(ds[0].message.contains("drive.top_speed_mps"));
        assert!(err("base: spartan\n")[0].help.as_deref() == Some("did you mean `sparta`?"));
    }

    #[test]
    fn camera_sections_follow_the_camera_file() {
        let p = ok("camera: { width: 1280, height: 960, fx: 1200 }\n");
        assert_eq!((p.profile.camera.cx, p.profile.camera.cy, p.profile.camera.fy), (639.5, 479.5, 1200.0));
        assert!(p.source_of("camera.cx").starts_with("derived from camera.width"));
        let c = camera_from_str(
            "c.yaml",
            "width: 640\nheight: 480\nfx: 800.0\nfy: 800.0\ncx: 319.5\ncy: 239.5\n",
        )
        .unwrap();
        assert_eq!((c.width, c.height, c.fx, c.fy, c.cx, c.cy), (640, 480, 800.0, 800.0, 319.5, 239.5));
        assert_eq!(c.noise_sd, Profile::sparta().camera.noise_sd);
        let ds = camera_from_str("c.yaml", "width: 640\nhieght: 3\n").unwrap_err();
        assert_eq!(ds[0].pos.line, 2);
        assert_eq!(ds[0].help.as_deref(), Some("did you mean `height`?"));
        let ds = camera_from_str("c.yaml", "fz: 3\n").unwrap_err();
        assert!(
            ds[0].message.contains("expected one of: width, height, fx, fy, cx, cy"),
            "{}",
            ds[0].headline()
        );
        let ds = camera_from_str("c.yaml", "width: 0\n").unwrap_err();
        assert_eq!(ds[0].pos.line, 1, "{}", ds[0].headline());
    }

    #[test]
    fn builtin_names_and_missing_files() {
        assert_eq!(load_profile("sparta").unwrap().profile, Profile::sparta());
        let ds = load_profile("spartaa").unwrap_err();
        assert!(ds[0].message.contains("did you mean `sparta`"), "{}", ds[0].headline());
    }
}
