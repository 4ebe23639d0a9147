//! `sparta landmark suite`: [`locate`] scored against the acceptance targets on the synthetic
//! images of [`sparta_drivers::sim::vision_scenes`], per occlusion level and decoy kind; with
//! `--baseline`, the practitioner's pipeline [`locate_baseline`] scored the same way.
//!
//! How each figure is measured:
//! - *aspect error*: ||θ̂| − |θ|| in degrees, over the landmarks found; the sign is scored on its
//!   own, so a near-frontal view (|θ| ≤ 5°) where the sign is not defined by the image does not
//!   count as a 10° error.
//! - *sign*: over every case whose secondary disk is visible (more than half of its pixels show)
//!   and |θ| > 5°; a miss, or a detection that does not know the sign ([`SignFrom::Unknown`]: its
//!   `aspect` is |θ|, right by chance when θ > 0), counts as a wrong sign. Targeted up to 25 %
//!   occlusion.
//! - *distance error*: |D̂ − D| / D in percent; *bearing error*: |φ̂ − φ| in degrees.
//! - *false detection*: any detection in an image of a decoy disk, a dark box or clutter alone.
//!
//! A level with cases but nothing found fails its aspect target (there is nothing to measure).

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use rayon::prelude::*;
use serde::Serialize;
use sparta_behaviors::vision::baseline::locate_baseline;
use sparta_behaviors::vision::{Detection, LocateOptions, SignFrom, locate};
use sparta_drivers::profile::CameraModel;
use sparta_drivers::sim::vision_scenes::{
    Case, Kind, Truth, camera_model, full_suite, reduced_suite, render_case,
};
use sparta_drivers::world::LandmarkGeometry;

use crate::experiment::median;

/// Largest aspect error allowed per occlusion level (percent, degrees).
pub const MAX_ASPECT_ERR_DEG: [(u32, f64); 4] = [(0, 1.8), (25, 2.1), (50, 3.4), (75, 7.2)];
/// Every landmark must be found up to this occlusion, percent.
pub const FIND_ALL_UP_TO_PCT: u32 = 50;
/// The sign must be right up to this occlusion, percent, whenever the secondary disk shows...
pub const SIGN_UP_TO_PCT: u32 = 25;
/// ... and |θ| exceeds this, degrees.
pub const SIGN_MIN_ASPECT_DEG: f64 = 5.0;
/// Largest median distance error unoccluded, percent.
pub const MAX_MEDIAN_DISTANCE_ERR_PCT: f64 = 1.0;

/// `sparta landmark suite`: render the synthetic suite, run `locate` on every image and print the
/// score per occlusion level against the targets. Exit 0 when every target is met, 1 otherwise.
#[derive(clap::Args, Debug)]
pub struct SuiteArgs {
    /// The full suite (2400 images: the whole D × θ × off-axis × occlusion grid and 90 decoys)
    /// instead of the reduced one (69 images, the grid's extremes; the one `cargo test` runs).
    #[arg(long)]
    pub full: bool,
    /// Print one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
    /// Write the images of failures here as PNGs (misses up to 50 % occlusion, false
    /// detections, wrong signs, the worst aspect error per level); created if needed.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// At most this many images of each kind of failure in --out.
    #[arg(long, default_value_t = 40, value_name = "N")]
    pub max_images: usize,
    /// Worker threads (default: one per core).
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
    /// Take each Hough peak as it is, without the least-squares refinement (to measure what the
    /// refinement is worth).
    #[arg(long)]
    pub no_refine: bool,
    /// Score the practitioner's baseline (Otsu threshold, dark blobs, a free least-squares
    /// ellipse, the pose from its axes; no horizon or axis constraint, no sign) instead of the
    /// MEHT pipeline.
    #[arg(long, conflicts_with = "no_refine")]
    pub baseline: bool,
}

/// The detector the suite scores.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// [`locate`]: the dissertation's pipeline (edges, LSSD, MEHT, the strip and the secondary
    /// disk).
    Meht,
    /// [`locate_baseline`]: Otsu threshold, dark blobs, Fitzgibbon's ellipse fit, D = fR/b and
    /// |θ| = acos(minor/major); the sign is never known.
    Baseline,
}

impl Method {
    /// The function scored, for the table.
    pub fn function(self) -> &'static str {
        match self {
            Method::Meht => "locate",
            Method::Baseline => "locate_baseline",
        }
    }

    /// Run it on one image; `options` apply to [`Method::Meht`] only.
    pub fn detect(
        self,
        image: &image::GrayImage,
        camera: &CameraModel,
        geometry: &LandmarkGeometry,
        options: &LocateOptions,
    ) -> Option<Detection> {
        match self {
            Method::Meht => locate(image, camera, geometry, options),
            Method::Baseline => locate_baseline(image, camera, geometry),
        }
    }
}

/// What the detector made of one case.
#[derive(Debug, Clone)]
pub struct Outcome {
    pub detection: Option<Detection>,
    /// Time spent in the detector, milliseconds.
    pub ms: f64,
}

/// The score of one occlusion level's landmark images.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LevelScore {
    pub occlusion_pct: u32,
    pub cases: usize,
    pub found: usize,
    pub found_pct: f64,
    /// Cases whose strip the occluder hides wholly (nothing tells them from a decoy disk), and
    /// how many of them were missed.
    pub strip_hidden: usize,
    pub strip_hidden_missed: usize,
    /// Mean share of the primary disk the occluder hides, as measured on the labels, percent.
    pub measured_occlusion_pct: f64,
    pub max_aspect_err_deg: Option<f64>,
    pub median_aspect_err_deg: Option<f64>,
    /// The case with the largest aspect error.
    pub worst_aspect_case: Option<String>,
    pub sign_right: usize,
    /// Cases with the secondary disk visible and |θ| > 5°.
    pub sign_cases: usize,
    pub median_distance_err_pct: Option<f64>,
    pub max_distance_err_pct: Option<f64>,
    pub median_bearing_err_deg: Option<f64>,
    /// The targets that apply at this level.
    pub target_max_aspect_err_deg: Option<f64>,
    pub target_find_all: bool,
    pub target_sign: bool,
    pub target_median_distance_err_pct: Option<f64>,
}

/// False detections on one kind of decoy image.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DecoyScore {
    pub kind: &'static str,
    pub cases: usize,
    pub false_detections: usize,
}

/// One case that failed a target.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Failure {
    pub id: String,
    /// "miss", "false detection", "wrong sign" or "worst aspect".
    pub what: &'static str,
    /// Index into the scored cases.
    #[serde(skip)]
    pub case: usize,
}

/// The suite's score: per occlusion level, per decoy kind, and the cases to look at (those that
/// failed a target, and the worst aspect error of each level).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SuiteScore {
    /// The detector scored.
    pub method: Method,
    pub cases: usize,
    pub levels: Vec<LevelScore>,
    pub decoys: Vec<DecoyScore>,
    pub failures: Vec<Failure>,
    pub locate_median_ms: Option<f64>,
    pub locate_max_ms: Option<f64>,
}

fn max(v: &[f64]) -> Option<f64> {
    v.iter().copied().reduce(f64::max)
}

/// Render every case, run `locate` on it (in parallel, with the default options) and score the
/// results.
pub fn score(cases: &[Case]) -> SuiteScore {
    score_with_progress(cases, Method::Meht, &LocateOptions::default(), &|| {})
}

/// [`score`] of `method` (with `options` for `locate`), calling `tick` after each case.
pub fn score_with_progress(
    cases: &[Case],
    method: Method,
    options: &LocateOptions,
    tick: &(dyn Fn() + Sync),
) -> SuiteScore {
    let camera = camera_model();
    let geometry = LandmarkGeometry::default();
    let (truths, outcomes): (Vec<Truth>, Vec<Outcome>) = cases
        .par_iter()
        .map(|case| {
            let (image, truth) = render_case(case);
            let t0 = Instant::now();
            let detection = method.detect(&image, &camera, &geometry, options);
            let ms = t0.elapsed().as_secs_f64() * 1e3;
            tick();
            (truth, Outcome { detection, ms })
        })
        .unzip();
    tally(method, cases, &truths, &outcomes)
}

/// Score `method`'s outcomes against the cases' truth (the part of [`score`] after the
/// detector).
pub fn tally(method: Method, cases: &[Case], truths: &[Truth], outcomes: &[Outcome]) -> SuiteScore {
    let mut failures = vec![];
    let landmark = |i: &usize| cases[*i].kind == Kind::Landmark;
    let mut pcts: Vec<u32> = (0..cases.len()).filter(landmark).map(|i| cases[i].occlusion_pct()).collect();
    pcts.sort_unstable();
    pcts.dedup();
    let levels = pcts
        .into_iter()
        .map(|pct| {
            let idx: Vec<usize> =
                (0..cases.len()).filter(|i| landmark(i) && cases[*i].occlusion_pct() == pct).collect();
            let target_find_all = pct <= FIND_ALL_UP_TO_PCT;
            let target_sign = pct <= SIGN_UP_TO_PCT;
            let (mut aspect, mut distance, mut bearing) = (vec![], vec![], vec![]);
            let (mut worst, mut sign_right, mut sign_cases) = (None::<(f64, usize)>, 0, 0);
            let (mut strip_hidden, mut strip_hidden_missed) = (0, 0);
            for &i in &idx {
                let truth = &truths[i];
                let det = outcomes[i].detection.as_ref();
                let sign_case =
                    truth.secondary_visible && truth.aspect.abs().to_degrees() > SIGN_MIN_ASPECT_DEG;
                if sign_case {
                    sign_cases += 1;
                }
                if truth.strip_pixels == 0 {
                    strip_hidden += 1;
                    strip_hidden_missed += det.is_none() as usize;
                }
                let Some(det) = det else {
                    if target_find_all {
                        failures.push(Failure { id: cases[i].id.clone(), what: "miss", case: i });
                    }
                    continue;
                };
                let err = (det.aspect.abs() - truth.aspect.abs()).abs().to_degrees();
                aspect.push(err);
                if worst.is_none_or(|(e, _)| err > e) {
                    worst = Some((err, i));
                }
                distance.push((det.distance_m - truth.distance_m).abs() / truth.distance_m * 100.0);
                bearing.push((det.bearing - truth.bearing).abs().to_degrees());
                if sign_case {
                    let stated = det.sign_from != SignFrom::Unknown;
                    if stated && det.aspect.signum() == truth.aspect.signum() && det.aspect != 0.0 {
                        sign_right += 1;
                    } else if target_sign {
                        failures.push(Failure { id: cases[i].id.clone(), what: "wrong sign", case: i });
                    }
                }
            }
            if let Some((_, i)) = worst {
                failures.push(Failure { id: cases[i].id.clone(), what: "worst aspect", case: i });
            }
            let n = idx.len();
            LevelScore {
                occlusion_pct: pct,
                cases: n,
                found: aspect.len(),
                found_pct: if n == 0 { 0.0 } else { aspect.len() as f64 / n as f64 * 100.0 },
                strip_hidden,
                strip_hidden_missed,
                measured_occlusion_pct: idx.iter().map(|&i| truths[i].occluded_fraction).sum::<f64>()
                    / n.max(1) as f64
                    * 100.0,
                max_aspect_err_deg: max(&aspect),
                median_aspect_err_deg: median(aspect),
                worst_aspect_case: worst.map(|(_, i)| cases[i].id.clone()),
                sign_right,
                sign_cases,
                median_distance_err_pct: median(distance.clone()),
                max_distance_err_pct: max(&distance),
                median_bearing_err_deg: median(bearing),
                target_max_aspect_err_deg: MAX_ASPECT_ERR_DEG.iter().find(|t| t.0 == pct).map(|t| t.1),
                target_find_all,
                target_sign,
                target_median_distance_err_pct: (pct == 0).then_some(MAX_MEDIAN_DISTANCE_ERR_PCT),
            }
        })
        .collect();
    let decoys = Kind::ALL[1..]
        .iter()
        .filter_map(|&kind| {
            let idx: Vec<usize> = (0..cases.len()).filter(|&i| cases[i].kind == kind).collect();
            let false_at: Vec<usize> =
                idx.iter().copied().filter(|&i| outcomes[i].detection.is_some()).collect();
            for &i in &false_at {
                failures.push(Failure { id: cases[i].id.clone(), what: "false detection", case: i });
            }
            (!idx.is_empty()).then_some(DecoyScore {
                kind: kind.name(),
                cases: idx.len(),
                false_detections: false_at.len(),
            })
        })
        .collect();
    failures.sort_by_key(|f| f.case);
    let ms: Vec<f64> = outcomes.iter().map(|o| o.ms).collect();
    SuiteScore {
        method,
        cases: cases.len(),
        levels,
        decoys,
        failures,
        locate_max_ms: max(&ms),
        locate_median_ms: median(ms),
    }
}

impl SuiteScore {
    /// The targets not met, one line each; empty when the suite passes.
    pub fn meets_targets(&self) -> Vec<String> {
        let mut unmet = vec![];
        for l in &self.levels {
            let p = l.occlusion_pct;
            if l.target_find_all && l.found < l.cases {
                unmet.push(format!(
                    "{p} % occlusion: found {} of {}; every landmark must be found",
                    l.found, l.cases
                ));
            }
            if let Some(t) = l.target_max_aspect_err_deg {
                match l.max_aspect_err_deg {
                    None if l.cases > 0 => unmet.push(format!(
                        "{p} % occlusion: nothing found to measure the aspect error on (target ≤ {t}°)"
                    )),
                    Some(e) if e > t => {
                        unmet.push(format!("{p} % occlusion: largest aspect error {e:.2}° > {t}°"))
                    }
                    _ => {}
                }
            }
            if l.target_sign && l.sign_right < l.sign_cases {
                unmet.push(format!(
                    "{p} % occlusion: aspect sign right in {} of {} cases with the secondary disk visible and \
                     |θ| > {SIGN_MIN_ASPECT_DEG}°",
                    l.sign_right, l.sign_cases
                ));
            }
            if let Some(t) = l.target_median_distance_err_pct {
                match l.median_distance_err_pct {
                    None if l.cases > 0 => unmet.push(format!(
                        "{p} % occlusion: nothing found to measure the distance error on (target median ≤ {t} %)"
                    )),
                    Some(e) if e > t => {
                        unmet.push(format!("{p} % occlusion: median distance error {e:.2} % > {t} %"))
                    }
                    _ => {}
                }
            }
        }
        for d in &self.decoys {
            if d.false_detections > 0 {
                unmet.push(format!(
                    "{}: false detections in {} of {} images",
                    d.kind, d.false_detections, d.cases
                ));
            }
        }
        unmet
    }

    /// The score as a table, one row per occlusion level and one line for the decoys.
    pub fn table(&self) -> String {
        let opt = |v: Option<f64>, prec: usize| v.map_or("–".to_string(), |v| format!("{v:.prec$}"));
        let mark = |ok: bool| if ok { "ok" } else { "FAIL" };
        let mut s = String::new();
        s += "occl.  cases  found       |aspect err| max / med (target)      sign (≤ 25 %)   \
              dist err med / max (target)   bearing err med\n";
        for l in &self.levels {
            let found = format!("{}/{} {:.0} %", l.found, l.cases, l.found_pct);
            let found_ok = !l.target_find_all || l.found == l.cases;
            let aspect_ok =
                l.target_max_aspect_err_deg.is_none_or(|t| l.max_aspect_err_deg.is_some_and(|e| e <= t));
            let aspect = format!(
                "{}° / {}° (≤ {}) {}",
                opt(l.max_aspect_err_deg, 2),
                opt(l.median_aspect_err_deg, 2),
                l.target_max_aspect_err_deg.map_or("–".into(), |t| format!("{t}°")),
                mark(aspect_ok)
            );
            let sign = format!(
                "{}/{}{}",
                l.sign_right,
                l.sign_cases,
                if l.target_sign {
                    format!(" {}", mark(l.sign_right == l.sign_cases))
                } else {
                    String::new()
                }
            );
            let dist = format!(
                "{} % / {} %{}",
                opt(l.median_distance_err_pct, 2),
                opt(l.max_distance_err_pct, 2),
                l.target_median_distance_err_pct.map_or(String::new(), |t| format!(
                    " (≤ {t}) {}",
                    mark(l.median_distance_err_pct.is_some_and(|e| e <= t))
                ))
            );
            let found_col = if l.target_find_all { format!("{found} {}", mark(found_ok)) } else { found };
            s += &format!(
                "{:>3} %  {:>5}  {:<18}  {:<31}  {:<14}  {:<28}  {}°\n",
                l.occlusion_pct,
                l.cases,
                found_col,
                aspect,
                sign,
                dist,
                opt(l.median_bearing_err_deg, 2)
            );
        }
        for l in self.levels.iter().filter(|l| l.strip_hidden > 0) {
            s += &format!(
                "{:>3} %: the occluder hides the whole strip in {} of {} cases; {} of those missed\n",
                l.occlusion_pct, l.strip_hidden, l.cases, l.strip_hidden_missed
            );
        }
        let decoys: Vec<String> =
            self.decoys.iter().map(|d| format!("{} {}/{}", d.kind, d.false_detections, d.cases)).collect();
        let clean = self.decoys.iter().all(|d| d.false_detections == 0);
        s += &format!("false detections (target 0): {} {}\n", decoys.join(", "), mark(clean));
        s += &format!(
            "{}: median {} ms, max {} ms\n",
            self.method.function(),
            opt(self.locate_median_ms, 1),
            opt(self.locate_max_ms, 1)
        );
        s
    }
}

/// A progress bar on stderr for `len` images (drawn only when stderr is a terminal).
fn progress(len: u64) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(len);
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} images, {elapsed}")
    {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_message("landmark suite");
    bar
}

/// Write the failures' images into `dir`, at most `limit` of each kind; returns how many.
fn write_failures(
    dir: &std::path::Path,
    cases: &[Case],
    score: &SuiteScore,
    limit: usize,
) -> Result<usize, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let mut chosen = vec![];
    for what in ["miss", "false detection", "wrong sign", "worst aspect"] {
        let of_kind: Vec<&Failure> = score.failures.iter().filter(|f| f.what == what).collect();
        if of_kind.len() > limit {
            use std::io::Write as _;
            let _ = writeln!(
                std::io::stderr(),
                "{}: {} cases of \"{what}\", writing the first {limit} (--max-images)",
                dir.display(),
                of_kind.len()
            );
        }
        chosen.extend(of_kind.into_iter().take(limit));
    }
    chosen
        .par_iter()
        .map(|f| {
            let (image, _) = render_case(&cases[f.case]);
            let path = dir.join(format!("{}_{}.png", f.what.replace(' ', "-"), f.id));
            image.save(&path).map_err(|e| format!("{}: {e}", path.display()))
        })
        .collect::<Result<Vec<()>, String>>()?;
    Ok(chosen.len())
}

/// Run the command.
pub fn run(args: &SuiteArgs) -> ExitCode {
    use std::io::Write as _;
    let err = |s: &str| {
        let _ = writeln!(std::io::stderr(), "{s}");
    };
    let threads = match args.threads {
        Some(0) => {
            err("--threads: at least 1");
            return ExitCode::from(2);
        }
        Some(n) => n,
        None => 0,
    };
    let pool = match rayon::ThreadPoolBuilder::new().num_threads(threads).build() {
        Ok(p) => p,
        Err(e) => {
            err(&format!("--threads: {e}"));
            return ExitCode::from(2);
        }
    };
    let (name, cases) = if args.full { ("full", full_suite()) } else { ("reduced", reduced_suite()) };
    let start = Instant::now();
    let bar = progress(cases.len() as u64);
    let options = LocateOptions { refine: !args.no_refine, ..LocateOptions::default() };
    let method = if args.baseline { Method::Baseline } else { Method::Meht };
    let score = pool.install(|| score_with_progress(&cases, method, &options, &|| bar.inc(1)));
    bar.finish_and_clear();
    let wall_s = start.elapsed().as_secs_f64();
    let unmet = score.meets_targets();
    let mut written = None;
    if let Some(dir) = &args.out {
        match pool.install(|| write_failures(dir, &cases, &score, args.max_images)) {
            Ok(n) => written = Some(n),
            Err(e) => {
                err(&e);
                return ExitCode::from(2);
            }
        }
    }
    if args.json {
        let mut v = serde_json::to_value(&score).unwrap_or_default();
        if let Some(o) = v.as_object_mut() {
            o.insert("suite".into(), name.into());
            // The refinement is the MEHT's; the baseline has none to switch.
            let refine = (method == Method::Meht).then_some(options.refine);
            o.insert("refine".into(), refine.into());
            o.insert("pass".into(), unmet.is_empty().into());
            o.insert("unmet".into(), unmet.clone().into());
            o.insert("wall_s".into(), wall_s.into());
            o.insert("images_written".into(), written.into());
        }
        let _ = writeln!(std::io::stdout(), "{v}");
    } else {
        let variant = match method {
            Method::Meht if options.refine => "",
            Method::Meht => ", no least-squares refinement",
            Method::Baseline => {
                ", BASELINE: Otsu threshold, dark blobs, direct ellipse fit, no horizon or axis constraint, \
                 no sign"
            }
        };
        let mut s = format!("landmark suite ({name}{variant}): {} images in {wall_s:.1} s\n", cases.len());
        s += &score.table();
        if unmet.is_empty() {
            s += "every target met\n";
        } else {
            s += &format!("{} targets not met:\n", unmet.len());
            for u in &unmet {
                s += &format!("  - {u}\n");
            }
        }
        let _ = write!(std::io::stdout(), "{s}");
        if let (Some(dir), Some(n)) = (&args.out, written) {
            err(&format!("wrote {n} images to {}", dir.display()));
        }
    }
    if unmet.is_empty() { ExitCode::SUCCESS } else { ExitCode::from(1) }
}

#[cfg(test)]
mod tests {
    use sparta_behaviors::vision::Ellipse;
    use sparta_drivers::sim::vision_scenes::Side;

    use super::*;

    /// A detection reporting the truth, its aspect off by `aspect_err` radians in magnitude.
    fn perfect(truth: &Truth, aspect_err: f64) -> Detection {
        Detection {
            ellipse: Ellipse { x0: truth.centre_x, y0: 239.5, a: 50.0, b: 50.0 },
            strip_x: truth.centre_x,
            distance_m: truth.distance_m,
            aspect: truth.aspect + truth.aspect.signum() * aspect_err,
            bearing: truth.bearing,
            sign_from: SignFrom::SecondaryDisk,
            secondary_seen: true,
            strip_seen: true,
        }
    }

    fn cases() -> Vec<Case> {
        let mut v = vec![];
        for (o, s) in [(0.0, Side::None), (0.25, Side::Left), (0.5, Side::Bottom), (0.75, Side::Right)] {
            for t in [-30.0, 0.0, 45.0] {
                v.push(Case::new(Kind::Landmark, 2.0, t, 0.0, o, s, v.len() as u64));
            }
        }
        for kind in [Kind::DecoyDisk, Kind::DarkBox, Kind::ClutterOnly] {
            v.push(Case::new(kind, 2.0, 10.0, 0.0, 0.0, Side::None, v.len() as u64));
        }
        v
    }

    fn truths(cases: &[Case]) -> Vec<Truth> {
        cases.iter().map(|c| render_case(c).1).collect()
    }

    fn outcomes(
        cases: &[Case],
        truths: &[Truth],
        f: impl Fn(usize, &Case, &Truth) -> Option<Detection>,
    ) -> Vec<Outcome> {
        cases
            .iter()
            .zip(truths)
            .enumerate()
            .map(|(i, (c, t))| Outcome { detection: f(i, c, t), ms: 1.0 })
            .collect()
    }

    #[test]
    fn perfect_detections_meet_every_target() {
        let (cases, truths) = {
            let c = cases();
            let t = truths(&c);
            (c, t)
        };
        let o = outcomes(&cases, &truths, |_, c, t| (c.kind == Kind::Landmark).then(|| perfect(t, 0.0)));
        let s = tally(Method::Meht, &cases, &truths, &o);
        assert_eq!(s.meets_targets(), Vec::<String>::new(), "{}", s.table());
        assert_eq!(s.levels.iter().map(|l| l.occlusion_pct).collect::<Vec<_>>(), [0, 25, 50, 75]);
        assert!(s.levels.iter().all(|l| l.found == 3 && l.max_aspect_err_deg == Some(0.0)));
        assert_eq!(s.levels[0].sign_cases, 2);
        assert_eq!(s.decoys.iter().map(|d| d.cases).sum::<usize>(), 3);
        // Only the worst aspect per level is listed.
        assert!(s.failures.iter().all(|f| f.what == "worst aspect"));
    }

    #[test]
    fn misses_errors_wrong_signs_and_false_detections_are_each_reported() {
        let (cases, truths) = {
            let c = cases();
            let t = truths(&c);
            (c, t)
        };
        let o = outcomes(&cases, &truths, |i, c, t| match (i, c.kind) {
            // A miss at 25 % and a missed 75 % case (allowed).
            (3, _) | (9, _) => None,
            // A wrong sign unoccluded at θ = −30°.
            (0, _) => Some(Detection { aspect: -t.aspect, ..perfect(t, 0.0) }),
            // 2° too much at 0 % (target 1.8°) and 1.5 % too far.
            (2, _) => Some(Detection { distance_m: t.distance_m * 1.015, ..perfect(t, 2f64.to_radians()) }),
            (_, Kind::Landmark) => Some(perfect(t, 0.0)),
            (_, Kind::DarkBox) => Some(perfect(t, 0.0)),
            _ => None,
        });
        let s = tally(Method::Meht, &cases, &truths, &o);
        let unmet = s.meets_targets();
        let has = |text: &str| unmet.iter().any(|u| u.contains(text));
        assert!(has("25 % occlusion: found 2 of 3"), "{unmet:?}");
        assert!(!has("75 % occlusion: found"), "{unmet:?}");
        assert!(has("0 % occlusion: aspect sign right in 1 of 2"), "{unmet:?}");
        assert!(has("0 % occlusion: largest aspect error 2.00°"), "{unmet:?}");
        assert!(!has("median distance"), "one of three is off: the median is not: {unmet:?}");
        assert!(has("dark-box: false detections in 1 of 1 images"), "{unmet:?}");
        // The 25 % miss shows its secondary disk (θ = −30°, panel from the left): a wrong sign too.
        assert!(has("25 % occlusion: aspect sign right in 0 of 1"), "{unmet:?}");
        assert_eq!(unmet.len(), 5, "{unmet:?}");
        let l0 = &s.levels[0];
        assert!((l0.max_distance_err_pct.unwrap() - 1.5).abs() < 1e-9);
        let what = |w: &str| s.failures.iter().filter(|f| f.what == w).map(|f| f.case).collect::<Vec<_>>();
        assert_eq!(what("miss"), [3]);
        assert_eq!(what("wrong sign"), [0]);
        assert_eq!(what("false detection"), [cases.len() - 2]);
    }

    #[test]
    fn nothing_found_fails_every_measured_target() {
        let (cases, truths) = {
            let c = cases();
            let t = truths(&c);
            (c, t)
        };
        let s = tally(Method::Meht, &cases, &truths, &outcomes(&cases, &truths, |_, _, _| None));
        let unmet = s.meets_targets();
        assert!(
            unmet.iter().any(|u| u.contains("75 % occlusion: nothing found to measure the aspect error"))
        );
        assert!(unmet.iter().any(|u| u.contains("0 % occlusion: nothing found to measure the distance")));
        assert!(unmet.iter().any(|u| u.contains("found 0 of 3")));
        assert!(s.decoys.iter().all(|d| d.false_detections == 0));
    }

    #[test]
    fn the_baseline_is_scored_the_same_way_and_never_has_the_sign() {
        let s = score_with_progress(&cases(), Method::Baseline, &LocateOptions::default(), &|| {});
        assert_eq!(s.method, Method::Baseline);
        assert_eq!(serde_json::to_value(&s).unwrap()["method"], "baseline");
        assert!(s.table().contains("locate_baseline: median"), "{}", s.table());
        // Unoccluded it finds the landmark, but |θ| alone never counts as a right sign.
        assert_eq!(s.levels[0].found, 3, "{}", s.table());
        assert!(s.levels[0].sign_cases > 0 && s.levels.iter().all(|l| l.sign_right == 0), "{}", s.table());
        assert_eq!(serde_json::to_value(score(&[])).unwrap()["method"], "meht");
    }
}
