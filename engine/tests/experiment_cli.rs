//! `sparta experiment ans` through the binary: the JSON summary of the three strategies, the two
//! plots, and bad input.

use std::path::Path;

mod support;
use support::{TempDir, sparta_in_repo as sparta};

fn non_empty_png(path: &Path) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(bytes.len() > 1000 && bytes.starts_with(b"\x89PNG"), "{} is not a drawn PNG", path.display());
}

/// `sparta experiment ans` on workspace_1 for one seed, with `extra` flags.
fn one_seed(extra: &[&str]) -> (i32, String, String) {
    let mut args = vec!["experiment", "ans", "--world", "worlds/workspace_1.yaml", "--seeds", "1"];
    args.extend_from_slice(extra);
    sparta(&args)
}

#[test]
fn three_strategies_on_two_seeds_with_plots() {
    let dir = TempDir::new("experiment");
    let plots = dir.0.join("plots");
    let (code, out, err) = sparta(&[
        "experiment",
        "ans",
        "--world",
        "worlds/workspace_1.yaml",
        "--seeds",
        "2",
        "--json",
        "--plot",
        plots.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).expect("one JSON object on stdout");
    assert_eq!(v["world"], "workspace_1");
    assert_eq!(v["seeds"], 2);
    let top = v["top_speed_mps"].as_f64().unwrap();
    let strategies = v["strategies"].as_array().unwrap();
    let names: Vec<&str> = strategies.iter().map(|s| s["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["ans", "fixed-minimal", "fixed-richest"]);
    for s in strategies {
        let count = |k: &str| s[k].as_u64().unwrap_or_else(|| panic!("{k} in {s}"));
        let num = |k: &str| s[k].as_f64().unwrap_or_else(|| panic!("{k} in {s}"));
        assert_eq!(count("runs"), 2, "{s}");
        assert!(count("successes") <= 2 && count("goal_blocked") <= 2 && count("contact_runs") <= 2, "{s}");
        assert!(count("contacts") >= count("contact_runs"), "{s}");
        assert_eq!(s["failures"].as_array().unwrap().len() as u64, 2 - count("successes"), "{s}");
        let ci: Vec<f64> =
            s["success_ci95"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
        let rate = count("successes") as f64 / 2.0;
        assert!(0.0 <= ci[0] && ci[0] <= rate && rate <= ci[1] && ci[1] <= 1.0, "{s}");
        let (min, med) = (num("min_clearance_m"), num("median_min_clearance_m"));
        assert!(0.0 <= min && min <= med && med < 10.0, "{s}");
        assert!((0.0..=1.0).contains(&num("median_speed_ratio")), "{s}");
        assert!((num("median_speed_ratio") * top - num("median_mean_speed_mps")).abs() < 1e-9, "{s}");
        assert!(num("median_time_s") > 0.0 && num("median_time_s") <= 300.0, "{s}");
        assert!((0.0..15.0).contains(&num("median_final_position_error_m")), "{s}");
        let (med, max) = (num("median_max_pose_error_m"), num("max_pose_error_m"));
        assert!(0.0 < med && med <= max && max < 15.0, "{s}");
    }
    assert!(err.contains("fixed-richest"), "the table goes to stderr: {err}");
    non_empty_png(&plots.join("trajectory.png"));
    non_empty_png(&plots.join("speed_wodf.png"));
}

#[test]
fn zero_seeds_is_bad_input() {
    let (code, out, err) =
        sparta(&["experiment", "ans", "--world", "worlds/workspace_1.yaml", "--seeds", "0"]);
    assert_eq!(code, 2, "{err}");
    assert!(out.is_empty() && err.contains("--seeds"), "{err}");
}

#[test]
fn a_missing_world_is_bad_input_naming_the_path() {
    let (code, _, err) =
        sparta(&["experiment", "ans", "--world", "worlds/no_such_world.yaml", "--seeds", "1"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("worlds/no_such_world.yaml"), "{err}");
}

#[test]
fn a_tree_without_fixed_level_is_bad_input() {
    let (code, _, err) = sparta(&[
        "experiment",
        "ans",
        "--world",
        "worlds/workspace_1.yaml",
        "--seeds",
        "1",
        "--tree",
        "trees/square.yaml",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("trees/square.yaml") && err.contains("fixed_level"), "{err}");
}

#[test]
fn a_bad_set_is_bad_input_before_anything_runs() {
    let run = |set: &str| one_seed(&["--set", set]);
    for (set, says) in [
        ("switching_rul=delta", "no blackboard key `switching_rul`"),
        ("clear_speed_mps=fast", "`clear_speed_mps` is float"),
        ("fixed_level=2", "strategies"),
        ("switching_rule", "KEY=VALUE"),
    ] {
        let (code, out, err) = run(set);
        assert_eq!(code, 2, "--set {set}: {err}");
        assert!(out.is_empty() && err.contains(says), "--set {set}: {err}");
        assert!(!err.contains("runs per strategy"), "--set {set} ran: {err}");
    }
}

#[test]
fn set_overrides_appear_in_the_json() {
    let (code, out, err) = one_seed(&[
        "--max-time",
        "5",
        "--json",
        "--set",
        "switching_rule=delta",
        "--set",
        "clear_speed_mps=1",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).expect("one JSON object on stdout");
    assert_eq!(v["overrides"], serde_json::json!({ "switching_rule": "delta", "clear_speed_mps": 1.0 }));
}

#[test]
fn strategy_narrows_the_runs_to_the_ones_named() {
    let (code, out, err) =
        one_seed(&["--max-time", "5", "--json", "--strategy", "fixed-richest", "--strategy", "ans"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).expect("one JSON object on stdout");
    let names: Vec<&str> =
        v["strategies"].as_array().unwrap().iter().map(|s| s["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["ans", "fixed-richest"], "in the report's order");
    assert!(err.contains("2 runs in"), "one seed each: {err}");
    for (bad, says) in [("ANS", "expected `ans`"), ("ans", "more than once")] {
        let (code, out, err) = one_seed(&["--strategy", "ans", "--strategy", bad]);
        assert_eq!(code, 2, "--strategy {bad}: {err}");
        assert!(out.is_empty() && err.contains(says), "--strategy {bad}: {err}");
    }
}
