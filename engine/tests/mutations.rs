//! Every single-line mutation of every shipped tree file (`trees/**/*.yaml`, not `trees/tests/`)
//! must be accepted or refused with diagnostics — never a panic.
//!
//! Mutations, one at a time: delete a line; duplicate it; re-indent it (+2 spaces, −2 spaces, a
//! tab in front); replace one word (a run of `[A-Za-z_]`) with `xqzzy`; replace one number with
//! `text`. Each mutant is compiled through the library (`program_from_str`, with the original
//! path so includes resolve). Mutants of files that are only ever included (they do not load on
//! their own) are also put in place of the original in a copy of `trees/` and loaded through
//! every entry file, so they are read the way they are really used. A fixed sample of mutants is
//! also run through the real `sparta check` binary.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use sparta_engine::tree::{check_str, load_program, program_from_str};

mod support;
use support::{TempDir, check_guarded};

/// How many mutants go through the binary.
const BINARY_SAMPLE: usize = 30;

/// `trees/` at the workspace root.
fn trees_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join("trees")
}

/// A shipped tree file: its path and its path relative to `trees/`.
struct Shipped {
    path: PathBuf,
    rel: PathBuf,
    text: String,
}

fn shipped_files() -> Vec<Shipped> {
    let root = trees_dir();
    let pattern = format!("{}/**/*.yaml", root.display());
    let mut out = vec![];
    for entry in glob::glob(&pattern).expect("glob pattern") {
        let path = entry.expect("glob entry");
        let rel = path.strip_prefix(&root).expect("under trees/").to_path_buf();
        if rel.starts_with("tests") {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("read {}: {e}", path.display()));
        out.push(Shipped { path, rel, text });
    }
    out.sort_by(|a, b| a.rel.cmp(&b.rel));
    assert!(!out.is_empty(), "no shipped tree files under {}", root.display());
    out
}

/// One mutant of one file.
struct Mutant {
    /// Index into the shipped files.
    file: usize,
    /// 1-based line that was mutated.
    line: usize,
    what: String,
    text: String,
}

/// Runs of `[A-Za-z_]+` in `s`: (byte start, byte end).
fn words(s: &str) -> Vec<(usize, usize)> {
    runs(s, |b| b.is_ascii_alphabetic() || b == b'_')
}

/// Numbers in `s` (`-`? digits (`.` digits)?): (byte start, byte end).
fn numbers(s: &str) -> Vec<(usize, usize)> {
    let b = s.as_bytes();
    let mut out = vec![];
    let mut i = 0;
    while i < b.len() {
        if b[i].is_ascii_digit() {
            let start = if i > 0 && b[i - 1] == b'-' { i - 1 } else { i };
            while i < b.len() && b[i].is_ascii_digit() {
                i += 1;
            }
            if i + 1 < b.len() && b[i] == b'.' && b[i + 1].is_ascii_digit() {
                i += 1;
                while i < b.len() && b[i].is_ascii_digit() {
                    i += 1;
                }
            }
            out.push((start, i));
        } else {
            i += 1;
        }
    }
    out
}

fn runs(s: &str, inside: impl Fn(u8) -> bool) -> Vec<(usize, usize)> {
    let b = s.as_bytes();
    let mut out = vec![];
    let mut i = 0;
    while i < b.len() {
        if inside(b[i]) {
            let start = i;
            while i < b.len() && inside(b[i]) {
                i += 1;
            }
            out.push((start, i));
        } else {
            i += 1;
        }
    }
    out
}

/// Every single-line mutant of `text` that differs from it.
fn mutate(file: usize, text: &str) -> Vec<Mutant> {
    let lines: Vec<&str> = text.split_inclusive('\n').collect();
    let mut out = vec![];
    let mut push = |line: usize, what: String, replacement: &[String]| {
        let mut t = String::with_capacity(text.len() + 16);
        for (j, l) in lines.iter().enumerate() {
            if j == line {
                for r in replacement {
                    t.push_str(r);
                }
            } else {
                t.push_str(l);
            }
        }
        if t != text {
            out.push(Mutant { file, line: line + 1, what, text: t });
        }
    };
    for (i, &full) in lines.iter().enumerate() {
        let (body, eol) = match full.strip_suffix('\n') {
            Some(b) => (b, "\n"),
            None => (full, ""),
        };
        push(i, "delete the line".into(), &[]);
        push(i, "duplicate the line".into(), &[format!("{body}\n"), full.to_owned()]);
        push(i, "indent by 2 spaces".into(), &[format!("  {full}")]);
        let dedented = body.strip_prefix("  ").or_else(|| body.strip_prefix(' '));
        if let Some(d) = dedented {
            push(i, "dedent by 2 spaces".into(), &[format!("{d}{eol}")]);
        }
        push(i, "prefix a tab".into(), &[format!("\t{full}")]);
        for (s, e) in words(body) {
            let w = &body[s..e];
            let what = format!("replace word `{w}` (column {}) with `xqzzy`", s + 1);
            push(i, what, &[format!("{}xqzzy{}{eol}", &body[..s], &body[e..])]);
        }
        for (s, e) in numbers(body) {
            let n = &body[s..e];
            let what = format!("replace number `{n}` (column {}) with `text`", s + 1);
            push(i, what, &[format!("{}text{}{eol}", &body[..s], &body[e..])]);
        }
    }
    out
}

fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_owned()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "<non-string panic payload>".to_owned()
    }
}

/// `Ok(accepted)`, or `Err(panic message)` if `f` panicked.
fn verdict(f: impl FnOnce() -> bool) -> Result<bool, String> {
    catch_unwind(AssertUnwindSafe(f)).map_err(|p| panic_text(p.as_ref()))
}

/// Copy the directory `from` into `to`, recursively.
fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).expect("create dir");
    for entry in std::fs::read_dir(from).expect("read dir") {
        let entry = entry.expect("dir entry");
        let target = to.join(entry.file_name());
        if entry.file_type().expect("file type").is_dir() {
            copy_dir(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), &target).expect("copy file");
        }
    }
}

#[derive(Default)]
struct Tally {
    accepted: usize,
    refused: usize,
}

/// Every mutant through `program_from_str` (the original path, so includes resolve).
#[test]
fn no_single_line_mutant_panics_the_library() {
    let files = shipped_files();
    let registry = sparta_engine::default_registry();
    let start = Instant::now();
    let mut panics = vec![];
    let mut unclear = vec![];
    let mut total = Tally::default();
    for (fi, f) in files.iter().enumerate() {
        let original = program_from_str(&f.path, &f.text, &registry).is_ok();
        let mut tally = Tally::default();
        for m in mutate(fi, &f.text) {
            let label = format!("{}:{}: {}", f.rel.display(), m.line, m.what);
            let mut diags = vec![];
            match verdict(|| match program_from_str(&f.path, &m.text, &registry) {
                Ok(_) => true,
                Err(ds) => {
                    diags = ds;
                    false
                }
            }) {
                Ok(true) => tally.accepted += 1,
                Ok(false) => {
                    tally.refused += 1;
                    if let Some(problem) = diagnostics_problem(&f.path, &m.text, &diags) {
                        unclear.push(format!("{label}: {problem}"));
                    }
                }
                Err(p) => panics.push(format!("{label}: panicked: {p}")),
            }
        }
        eprintln!(
            "mutants of {:<20} (original {}): {:>4} accepted, {:>4} refused",
            f.rel.display(),
            if original { "accepted" } else { "refused on its own" },
            tally.accepted,
            tally.refused
        );
        total.accepted += tally.accepted;
        total.refused += tally.refused;
    }
    eprintln!(
        "library: {} mutants, {} accepted, {} refused, {} panicked, in {:.2} s",
        total.accepted + total.refused + panics.len(),
        total.accepted,
        total.refused,
        panics.len(),
        start.elapsed().as_secs_f64()
    );
    assert!(total.accepted + total.refused > 0, "no mutants generated");
    assert!(panics.is_empty(), "{} mutants panicked:\n{}", panics.len(), panics.join("\n"));
    assert!(
        unclear.is_empty(),
        "{} refusals without a usable diagnostic:\n{}",
        unclear.len(),
        unclear.join("\n")
    );
}

/// Why the diagnostics of a refused mutant are not usable, if they are not: there must be at
/// least one, each with a message, and a position must lie inside the file it names.
fn diagnostics_problem(
    path: &Path,
    mutant: &str,
    diags: &[sparta_engine::diag::Diagnostic],
) -> Option<String> {
    if diags.is_empty() {
        return Some("refused without any diagnostic".into());
    }
    for d in diags {
        if d.message.trim().is_empty() {
            return Some(format!("empty message: {}", d.headline()));
        }
        if d.pos.line == 0 {
            continue;
        }
        let text = if d.path == path.display().to_string() {
            mutant.to_owned()
        } else {
            match std::fs::read_to_string(&d.path) {
                Ok(t) => t,
                Err(_) => {
                    return Some(format!("names a file that cannot be read: {}", d.headline()));
                }
            }
        };
        let lines = text.split_inclusive('\n').count().max(1);
        if d.pos.line as usize > lines + 1 || d.pos.col == 0 {
            return Some(format!("position outside the file ({lines} lines): {}", d.headline()));
        }
    }
    None
}

/// Mutants of files that do not load on their own (included libraries such as `lib/common.yaml`)
/// put in place of the original in a copy of `trees/`, then every entry file (a shipped file that
/// loads on its own) is loaded from that copy.
#[test]
fn no_mutant_of_an_included_file_panics_its_includers() {
    let files = shipped_files();
    let registry = sparta_engine::default_registry();
    let entries: Vec<usize> = (0..files.len())
        .filter(|&i| program_from_str(&files[i].path, &files[i].text, &registry).is_ok())
        .collect();
    let included: Vec<usize> = (0..files.len()).filter(|i| !entries.contains(i)).collect();
    assert!(!entries.is_empty(), "no shipped tree file loads on its own");
    let dir = TempDir::new("included");
    copy_dir(&trees_dir(), &dir.0);
    let start = Instant::now();
    let mut panics = vec![];
    let mut tally = Tally::default();
    for &fi in &included {
        let f = &files[fi];
        let target = dir.0.join(&f.rel);
        for m in mutate(fi, &f.text) {
            std::fs::write(&target, &m.text).expect("write mutant");
            for &ei in &entries {
                let entry = dir.0.join(&files[ei].rel);
                match verdict(|| load_program(&entry, &registry).is_ok()) {
                    Ok(true) => tally.accepted += 1,
                    Ok(false) => tally.refused += 1,
                    Err(p) => panics.push(format!(
                        "{}:{}: {}: loading {} panicked: {p}",
                        f.rel.display(),
                        m.line,
                        m.what,
                        files[ei].rel.display()
                    )),
                }
            }
        }
        std::fs::write(&target, &f.text).expect("restore original");
    }
    eprintln!(
        "included files {:?} through entries {:?}: {} loads, {} accepted, {} refused, {} panicked, in {:.2} s",
        included.iter().map(|&i| files[i].rel.display().to_string()).collect::<Vec<_>>(),
        entries.iter().map(|&i| files[i].rel.display().to_string()).collect::<Vec<_>>(),
        tally.accepted + tally.refused + panics.len(),
        tally.accepted,
        tally.refused,
        panics.len(),
        start.elapsed().as_secs_f64()
    );
    assert!(panics.is_empty(), "{} loads panicked:\n{}", panics.len(), panics.join("\n"));
}

/// A fixed-seed sample of mutants through the real binary: each is written to a fresh temp dir
/// holding a copy of `trees/`, at its original place in it, so includes (of `lib/` and of
/// sibling trees) resolve.
/// Exit code 0 or 2, no panic, and the same verdict as the library.
#[test]
fn sampled_mutants_through_the_binary() {
    let files = shipped_files();
    let registry = sparta_engine::default_registry();
    let all: Vec<Mutant> = files.iter().enumerate().flat_map(|(i, f)| mutate(i, &f.text)).collect();
    let mut state: u64 = 0x2545_F491_4F6C_DD1D;
    let mut picked: Vec<usize> = vec![];
    while picked.len() < BINARY_SAMPLE.min(all.len()) {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        let i = (state % all.len() as u64) as usize;
        if !picked.contains(&i) {
            picked.push(i);
        }
    }
    picked.sort_unstable();
    let (mut ok, mut bad, mut slowest) = (0, 0, Duration::ZERO);
    for &i in &picked {
        let m = &all[i];
        let f = &files[m.file];
        let label = format!("{}:{}: {}", f.rel.display(), m.line, m.what);
        // `sparta check` checks a library file (no entry tree) tree by tree, as `check_str` does.
        let library = verdict(|| check_str(&f.path, &m.text, &registry).is_ok())
            .unwrap_or_else(|p| panic!("{label}: library panicked: {p}"));
        let dir = TempDir::new("sample");
        copy_dir(&trees_dir(), &dir.0);
        let target = dir.0.join(&f.rel);
        std::fs::write(&target, &m.text).expect("write mutant");
        let (code, stderr, elapsed) = check_guarded(&target, &dir.0.join("stderr.txt"));
        slowest = slowest.max(elapsed);
        assert!(!stderr.contains("panicked"), "{label}: binary panicked:\n{stderr}");
        match code {
            Some(0) => ok += 1,
            Some(2) => {
                bad += 1;
                assert!(
                    !stderr.lines().next().unwrap_or("").trim().is_empty(),
                    "{label}: exit 2 with an empty first stderr line"
                );
            }
            other => panic!("{label}: exit code {other:?} (expected 0 or 2):\n{stderr}"),
        }
        assert_eq!(code == Some(0), library, "{label}: binary and library disagree:\n{stderr}");
    }
    eprintln!(
        "binary sample: {} of {} mutants, {ok} accepted (exit 0), {bad} refused (exit 2), slowest {:.1} ms",
        picked.len(),
        all.len(),
        slowest.as_secs_f64() * 1e3
    );
}

#[test]
fn mutation_helpers() {
    assert_eq!(words("  - wait: \"{seconds}\""), vec![(4, 8), (12, 19)]);
    assert_eq!(numbers("with: { key: energy, by: -1 } 0.5 3"), vec![(25, 27), (30, 33), (34, 35)]);
    let ms = mutate(0, "a: 1\nb: 2\n");
    let texts: Vec<&str> = ms.iter().map(|m| m.text.as_str()).collect();
    assert!(texts.contains(&"b: 2\n"), "{texts:?}");
    assert!(texts.contains(&"a: 1\na: 1\nb: 2\n"), "{texts:?}");
    assert!(texts.contains(&"a: 1\n  b: 2\n"), "{texts:?}");
    assert!(texts.contains(&"\ta: 1\nb: 2\n"), "{texts:?}");
    assert!(texts.contains(&"xqzzy: 1\nb: 2\n"), "{texts:?}");
    assert!(texts.contains(&"a: text\nb: 2\n"), "{texts:?}");
    assert!(!texts.contains(&"a: 1\nb: 2\n"), "an unchanged mutant: {texts:?}");
}
