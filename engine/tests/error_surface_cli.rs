//! `sparta landmark error-surface` end to end: the two figures are real PNGs with content, the
//! JSON is one object with the error analysis's numbers, and bad flags exit 2 with one line.

use std::path::Path;
use std::process::{Command, Output};

use serde_json::Value;

mod support;
use support::TempDir;

fn sparta(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sparta"))
        .args(["landmark", "error-surface"])
        .args(args)
        .output()
        .expect("run sparta")
}

/// The image at `path`: its size, and how many distinct colours it has.
fn decoded(path: &Path) -> ((u32, u32), usize) {
    let img = image::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())).to_rgb8();
    let mut colours: Vec<[u8; 3]> = img.pixels().map(|p| p.0).collect();
    colours.sort_unstable();
    colours.dedup();
    (img.dimensions(), colours.len())
}

#[test]
fn draws_both_figures_and_reports_the_numbers() {
    let tmp = TempDir::new("error-surface");
    let dir = tmp.0.join("figures/new"); // created by the command
    let out = sparta(&["--plot", dir.to_str().unwrap(), "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let j: Value = serde_json::from_slice(&out.stdout).expect("one JSON object on stdout");
    for key in [
        "distance_m",
        "aspect_deg",
        "focal_px",
        "max_abs_error_deg",
        "corners",
        "approx_error_deg",
        "distance_error",
        "centre_offset",
        "files",
    ] {
        assert!(j.get(key).is_some(), "no `{key}` in {j}");
    }
    assert_eq!(j["distance_m"], 2.0);
    assert_eq!(j["aspect_deg"], 45.0);
    // D = 2 m, θ = 45°: the worst corner is the width over-read, the height under-read.
    let max = j["max_abs_error_deg"].as_f64().unwrap();
    assert!((max - 15.27).abs() < 0.01, "{max}");
    let corners = j["corners"].as_array().unwrap();
    assert_eq!(corners.len(), 4);
    for c in corners {
        let (w, h, e) = (
            c["w_error_pct"].as_f64().unwrap(),
            c["h_error_pct"].as_f64().unwrap(),
            c["error_deg"].as_f64().unwrap(),
        );
        assert_eq!((w.abs(), h.abs()), (10.0, 10.0));
        if w == h {
            assert!(e.abs() < 0.2, "equal errors nearly cancel: {c}");
        } else {
            assert!(e.signum() == h.signum() && e.abs() > 5.0, "{c}");
        }
    }
    let files: Vec<&str> = j["files"].as_array().unwrap().iter().map(|f| f.as_str().unwrap()).collect();
    assert_eq!(files.len(), 2);
    for name in ["aspect_error_surface.png", "centre_offset.png"] {
        let path = dir.join(name);
        assert!(files.iter().any(|f| Path::new(f) == path), "{name} not in {files:?}");
        let ((w, h), colours) = decoded(&path);
        assert!(w >= 1000 && h >= 500, "{name}: {w} × {h}");
        // Text, lines and the colour map: far more than a blank or two-colour image.
        assert!(colours > 200, "{name}: {colours} colours");
    }
}

#[test]
fn without_json_the_summary_goes_to_stderr() {
    let out = sparta(&["--distance", "1.5", "--aspect", "-30"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(out.stdout.is_empty());
    let text = String::from_utf8_lossy(&out.stderr);
    assert!(text.contains("D = 1.5 m") && text.contains("θ = -30°"), "{text}");
}

#[test]
fn bad_flags_exit_2_with_one_line() {
    let tmp = TempDir::new("error-surface-bad");
    let file = tmp.write("not-a-dir", "x");
    let file_dir = file.join("sub");
    for args in [
        vec!["--distance", "0"],
        vec!["--distance", "-2"],
        vec!["--aspect", "90"],
        vec!["--aspect", "-95"],
        vec!["--focal", "0"],
        vec!["--focal", "-800"],
        vec!["--grid", "40"],
        vec!["--plot", file.to_str().unwrap()],
        vec!["--plot", file_dir.to_str().unwrap()],
    ] {
        let out = sparta(&args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert_eq!(stderr.trim_end().lines().count(), 1, "{args:?}: {stderr}");
        assert!(stderr.starts_with("error: --"), "{args:?}: {stderr}");
        assert!(out.stdout.is_empty(), "{args:?}");
    }
}
