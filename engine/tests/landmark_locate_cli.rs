//! `sparta landmark locate` as a user runs it: the built binary on PNG files rendered by the
//! synthetic suite's generator and a camera file written as YAML (FORMATS.md), its JSON and exit
//! code checked against the renderer's truth — a landmark found with its pose, RGB read as
//! luminance, the plots written, clutter alone not found (exit 1), a centre a few rows off the
//! horizon (small tilt) still found, and bad input refused with exit 2 and a `path: message`
//! line per problem, never a panic.

use std::path::{Path, PathBuf};
use std::process::Command;

use image::{GrayImage, RgbImage};
use serde_json::Value;
use sparta_drivers::sim::vision_scenes::{Case, Kind, Side, Truth, render_case};

mod support;
use support::TempDir;

/// The camera file of FORMATS.md, matching the suite's camera (640 × 480, f = 800 px).
const CAMERA: &str = "width: 640\nheight: 480\nfx: 800.0\nfy: 800.0\ncx: 319.5\ncy: 239.5\n";

/// The image row of the horizon in [`CAMERA`] (where an untilted landmark's centre projects).
const HORIZON_ROW: f64 = 239.5;

/// Exit code, stdout and stderr of `sparta args…`. `RUST_BACKTRACE` is set so that a panic
/// would show itself unmistakably.
fn sparta(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_sparta"))
        .args(args)
        .env("RUST_BACKTRACE", "1")
        .output()
        .expect("run sparta");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

/// `sparta landmark locate IMAGE --camera CAMERA --json extra…`.
fn locate(image: &Path, camera: &Path, extra: &[&str]) -> (i32, String, String) {
    let (image, camera) = (image.to_str().expect("utf-8 path"), camera.to_str().expect("utf-8 path"));
    let mut args = vec!["landmark", "locate", image, "--camera", camera, "--json"];
    args.extend_from_slice(extra);
    sparta(&args)
}

/// Stdout parsed as exactly one JSON object on one line.
fn one_object(stdout: &str) -> serde_json::Map<String, Value> {
    assert_eq!(stdout.trim_end().lines().count(), 1, "one line of JSON on stdout:\n{stdout}");
    match serde_json::from_str::<Value>(stdout) {
        Ok(Value::Object(o)) => o,
        other => panic!("stdout is not one JSON object ({other:?}):\n{stdout}"),
    }
}

fn num(o: &serde_json::Map<String, Value>, key: &str) -> f64 {
    o.get(key).and_then(Value::as_f64).unwrap_or_else(|| panic!("`{key}` is a number in {o:?}"))
}

/// The scene every landmark test starts from: D 2.5 m, θ −35°, 4° off axis, unoccluded.
fn landmark_case() -> Case {
    Case::new(Kind::Landmark, 2.5, -35.0, 4.0, 0.0, Side::None, 11)
}

/// A temp dir holding the camera file; returns it with the camera file's path.
fn with_camera(tag: &str) -> (TempDir, PathBuf) {
    let dir = TempDir::new(tag);
    let camera = dir.write("camera.yaml", CAMERA);
    (dir, camera)
}

fn save_grey(dir: &TempDir, name: &str, image: &GrayImage) -> PathBuf {
    let path = dir.0.join(name);
    image.save(&path).expect("write PNG");
    path
}

/// The detection's pose against the truth: distance within 1 %, aspect within
/// `aspect_tol_deg` and of the right sign, bearing within 0.2° (positive to the left).
fn assert_pose(o: &serde_json::Map<String, Value>, truth: &Truth, aspect_tol_deg: f64) {
    assert_eq!(o.get("found"), Some(&Value::Bool(true)), "{o:?}");
    let d = num(o, "distance_m");
    assert!(
        (d - truth.distance_m).abs() <= 0.01 * truth.distance_m,
        "distance {d} m, truth {}",
        truth.distance_m
    );
    let (aspect, truth_aspect) = (num(o, "aspect_deg"), truth.aspect.to_degrees());
    assert!((aspect - truth_aspect).abs() <= aspect_tol_deg, "aspect {aspect}°, truth {truth_aspect}°");
    assert_eq!(aspect.signum(), truth_aspect.signum(), "aspect sign: {aspect}° against {truth_aspect}°");
    let (bearing, truth_bearing) = (num(o, "bearing_deg"), truth.bearing.to_degrees());
    assert!((bearing - truth_bearing).abs() <= 0.2, "bearing {bearing}°, truth {truth_bearing}°");
    assert!(truth_bearing > 0.0 && bearing > 0.0, "the landmark stands left of the axis: {bearing}°");
    assert!(num(o, "ms") >= 0.0);
}

/// The ellipse {x0, y0, a, b} of a detection, each a number.
fn ellipse(o: &serde_json::Map<String, Value>) -> [f64; 4] {
    let e = o.get("ellipse").and_then(Value::as_object).unwrap_or_else(|| panic!("`ellipse` in {o:?}"));
    ["x0", "y0", "a", "b"].map(|k| num(e, k))
}

/// The image moved `rows` down (negative: up), the rows uncovered filled by repeating the edge
/// row — what a small camera tilt does to the landmark's centre row.
fn shifted(image: &GrayImage, rows: i32) -> GrayImage {
    let h = image.height() as i32;
    GrayImage::from_fn(image.width(), image.height(), |x, y| {
        *image.get_pixel(x, (y as i32 - rows).clamp(0, h - 1) as u32)
    })
}

#[test]
fn a_landmark_is_found_with_its_pose_in_grey_and_in_rgb() {
    let (dir, camera) = with_camera("locate-found");
    let (image, truth) = render_case(&landmark_case());
    let (code, stdout, stderr) = locate(&save_grey(&dir, "grey.png", &image), &camera, &[]);
    assert_eq!(code, 0, "stderr:\n{stderr}");
    let grey = one_object(&stdout);
    assert_pose(&grey, &truth, 1.5);
    let [x0, y0, a, b] = ellipse(&grey);
    let disk = truth.disk_extent.expect("the disk is in view");
    let (mid_x, mid_y) = ((disk.x0 + disk.x1) / 2.0, (disk.y0 + disk.y1) / 2.0);
    let (half_w, half_h) = ((disk.x1 - disk.x0) / 2.0, (disk.y1 - disk.y0) / 2.0);
    assert!(
        (x0 - mid_x).abs() < 0.5 && (y0 - mid_y).abs() < 0.5,
        "centre ({x0}, {y0}) px, disk ({mid_x}, {mid_y})"
    );
    assert!(
        (a - half_w).abs() < 0.5 && (b - half_h).abs() < 0.5,
        "a {a}, b {b} px; disk {half_w} × {half_h}"
    );
    assert!(b > a, "θ = −35° foreshortens the disk horizontally: a {a}, b {b}");
    assert!((y0 - HORIZON_ROW).abs() < 0.5, "y0 {y0} px on the horizon");
    let strip_x = num(&grey, "strip_x");
    assert!(
        (strip_x - truth.centre_x).abs() < 1.0,
        "strip at {strip_x} px, disk centre at {} px",
        truth.centre_x
    );

    let rgb = RgbImage::from_fn(image.width(), image.height(), |x, y| {
        let g = image.get_pixel(x, y).0[0];
        image::Rgb([g, g, g])
    });
    let path = dir.0.join("rgb.png");
    rgb.save(&path).expect("write PNG");
    assert_eq!(image::open(&path).expect("decode").color(), image::ColorType::Rgb8, "an RGB file");
    let (code, stdout, stderr) = locate(&path, &camera, &[]);
    assert_eq!(code, 0, "stderr:\n{stderr}");
    let mut from_rgb = one_object(&stdout);
    let mut grey = grey;
    for o in [&mut grey, &mut from_rgb] {
        o.remove("ms");
    }
    assert_eq!(from_rgb, grey, "grey levels replicated into RGB have themselves as luminance");
}

#[test]
fn plot_writes_the_edge_image_and_the_hough_slice() {
    let (dir, camera) = with_camera("locate-plot");
    let (image, _) = render_case(&landmark_case());
    let plots = dir.0.join("plots");
    let plots_arg = plots.to_str().expect("utf-8 path");
    let (code, _, stderr) = locate(&save_grey(&dir, "grey.png", &image), &camera, &["--plot", plots_arg]);
    assert_eq!(code, 0, "stderr:\n{stderr}");

    let edges = image::open(plots.join("edges.png")).expect("edges.png decodes").to_rgb8();
    assert_eq!(edges.dimensions(), image.dimensions(), "edges.png is the image's size");
    let count = |colour: [u8; 3]| edges.pixels().filter(|p| p.0 == colour).count();
    let (white, red) = (count([255, 255, 255]), count([255, 40, 40]));
    let pixels = (edges.width() * edges.height()) as usize;
    assert!(white > 200 && white < pixels / 4, "edge pixels: {white} of {pixels}");
    assert!(red > 100, "the landmark's ellipse and strip drawn: {red} pixels");

    let hough = image::open(plots.join("hough.png")).expect("hough.png decodes").to_rgb8();
    assert!(hough.width() >= 200 && hough.height() >= 100, "hough.png is {:?}", hough.dimensions());
    let mut colours: Vec<[u8; 3]> = hough.pixels().map(|p| p.0).collect();
    colours.sort_unstable();
    colours.dedup();
    assert!(colours.len() > 20, "a coloured vote map, not a blank chart: {} colours", colours.len());
}

#[test]
fn clutter_alone_is_not_a_landmark() {
    let (dir, camera) = with_camera("locate-clutter");
    let (image, _) = render_case(&Case::new(Kind::ClutterOnly, 2.5, -35.0, 4.0, 0.0, Side::None, 11));
    let (code, stdout, stderr) = locate(&save_grey(&dir, "clutter.png", &image), &camera, &[]);
    assert_eq!(code, 1, "exit 1 when the landmark is not found; stderr:\n{stderr}");
    let o = one_object(&stdout);
    assert_eq!(o.get("found"), Some(&Value::Bool(false)), "{o:?}");
    assert!(num(&o, "ms") >= 0.0);
}

#[test]
fn a_centre_a_few_rows_off_the_horizon_is_still_found() {
    let (dir, camera) = with_camera("locate-tilt");
    let (image, truth) = render_case(&landmark_case());
    for rows in [-3, -2, 2, 3] {
        let path = save_grey(&dir, &format!("shift{rows:+}.png"), &shifted(&image, rows));
        let (code, stdout, stderr) = locate(&path, &camera, &[]);
        assert_eq!(code, 0, "shifted {rows:+} rows: stderr:\n{stderr}");
        let o = one_object(&stdout);
        assert_pose(&o, &truth, 2.0);
        let y0 = ellipse(&o)[1];
        let expected = HORIZON_ROW + rows as f64;
        assert!((y0 - expected).abs() <= 0.5, "shifted {rows:+} rows: y0 {y0} px, expected {expected} px");
    }
}

/// Exit 2, no panic, nothing on stdout; the lines on stderr.
fn refused<'a>(case: &str, (code, stdout, stderr): &'a (i32, String, String)) -> Vec<&'a str> {
    assert_eq!(*code, 2, "{case}: exit 2 for bad input; stderr:\n{stderr}");
    assert!(!stderr.contains("panicked") && !stderr.contains("backtrace"), "{case}: a panic:\n{stderr}");
    assert!(stdout.trim().is_empty(), "{case}: nothing on stdout:\n{stdout}");
    stderr.trim_end().lines().collect()
}

#[test]
fn bad_images_and_flags_are_refused_with_one_line_naming_the_problem() {
    let (dir, camera) = with_camera("locate-bad");
    let (image, _) = render_case(&landmark_case());
    let good = save_grey(&dir, "grey.png", &image);
    let png = std::fs::read(&good).expect("read PNG");
    let truncated = dir.write("truncated.png", &png[..png.len() / 2]);
    let cropped =
        save_grey(&dir, "cropped.png", &image::imageops::crop_imm(&image, 0, 0, 639, 480).to_image());
    let missing = dir.0.join("no-such-image.png");
    let show = |p: &Path| p.display().to_string();

    // (case, image, extra flags, text the message must contain)
    let cases: [(&str, &Path, &[&str], Vec<String>); 5] = [
        ("missing image", &missing, &[], vec![show(&missing)]),
        ("not an image", &camera, &[], vec![show(&camera)]),
        ("truncated PNG", &truncated, &[], vec![show(&truncated)]),
        ("size mismatch", &cropped, &[], vec![show(&cropped), "639".into(), show(&camera)]),
        (
            "min > max",
            &good,
            &["--min-distance", "3", "--max-distance", "2"],
            vec!["--min-distance".into(), "--max-distance".into()],
        ),
    ];
    for (case, image, extra, needles) in cases {
        let out = locate(image, &camera, extra);
        let lines = refused(case, &out);
        assert_eq!(lines.len(), 1, "{case}: one line on stderr:\n{}", out.2);
        for n in &needles {
            assert!(lines[0].contains(n.as_str()), "{case}: the message names {n}:\n{}", out.2);
        }
    }
}

#[test]
fn a_bad_camera_value_is_refused_at_its_line() {
    let (dir, _) = with_camera("locate-bad-camera");
    let (image, _) = render_case(&landmark_case());
    let good = save_grey(&dir, "grey.png", &image);
    for (name, value, says) in
        [("negative-fx.yaml", "-3", "> 0"), ("word-fx.yaml", "abc", "must be a number")]
    {
        let camera = dir.write(name, CAMERA.replace("fx: 800.0", &format!("fx: {value}")));
        let out = locate(&good, &camera, &[]);
        let lines = refused(name, &out);
        // `path:line:column: message`, at the line of `fx` (the third), once.
        let at = format!("{}:3:", camera.display());
        assert!(
            lines.len() == 1 && lines.iter().all(|l| l.starts_with(&at) && l.contains("`camera.fx`")),
            "fx: {value}:\n{}",
            out.2
        );
        assert!(lines.iter().any(|l| l.contains(says)), "fx: {value}: says {says}:\n{}", out.2);
    }
}

#[test]
fn the_profile_sets_the_landmark_geometry() {
    // A landmark twice the size in every dimension, twice as far, looks the same: with a profile
    // saying so, the same image reads twice the distance and the same aspect.
    let (dir, camera) = with_camera("locate-profile");
    let (image, _) = render_case(&landmark_case());
    let image = save_grey(&dir, "grey.png", &image);
    let base = one_object(&locate(&image, &camera, &[]).1);
    let profile = dir.write(
        "big.yaml",
        "name: big-landmark\nlandmark: { primary_radius_m: 0.5, strip_width_m: 0.1, secondary_radius_m: 0.1, secondary_offset_m: 0.24 }\n",
    );
    let profile = profile.to_str().expect("utf-8 path");
    let (code, out, err) = locate(&image, &camera, &["--profile", profile, "--max-distance", "10"]);
    assert_eq!(code, 0, "{err}");
    let big = one_object(&out);
    let d = |o: &serde_json::Map<String, Value>, k: &str| o[k].as_f64().expect(k);
    assert!((d(&big, "distance_m") / d(&base, "distance_m") - 2.0).abs() < 1e-3, "{big:?} vs {base:?}");
    assert!((d(&big, "aspect_deg") - d(&base, "aspect_deg")).abs() < 0.05, "{big:?} vs {base:?}");
    // An unknown profile is bad input.
    let (code, _, err) = locate(&image, &camera, &["--profile", "no-such-profile"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("no-such-profile"), "{err}");
}

#[test]
fn a_profile_with_a_zero_landmark_radius_is_refused_at_its_line() {
    let (dir, camera) = with_camera("locate-zero-radius");
    let (image, _) = render_case(&landmark_case());
    let image = save_grey(&dir, "grey.png", &image);
    let profile = dir.write("zero.yaml", "name: zero\nlandmark: { primary_radius_m: 0 }\n");
    let (code, _, err) = locate(&image, &camera, &["--profile", profile.to_str().expect("utf-8 path")]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("zero.yaml:2:") && err.contains("`landmark.primary_radius_m` must be > 0"), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
}
