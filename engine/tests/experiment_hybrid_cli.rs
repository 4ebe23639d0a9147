//! `sparta experiment hybrid` through the binary: the JSON summary and per-run rows, fig. 6.1,
//! and bad input.

mod support;
use support::{TempDir, sparta_in_repo as sparta};

#[test]
fn one_seed_on_the_l_corridor_docks_via_l1_and_draws_fig_6_1() {
    let dir = TempDir::new("experiment_hybrid");
    let plot = dir.0.join("plots");
    let (code, out, err) = sparta(&[
        "experiment",
        "hybrid",
        "--world",
        "worlds/l_corridor.yaml",
        "--seeds",
        "1",
        "--first-seed",
        "1",
        "--odometry-error",
        "0.15",
        "--plot",
        plot.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).expect("one JSON object");
    assert_eq!(v["world"], "l_corridor");
    assert_eq!(v["odometry_error"], 0.15);
    let s = &v["summary"];
    assert_eq!(
        (s["runs"].as_u64(), s["successes"].as_u64(), s["contacts"].as_u64()),
        (Some(1), Some(1), Some(0))
    );
    // 1 of 1: Wilson's 95 % interval for the true success rate is 20.7–100 %.
    let ci: Vec<f64> = s["success_ci95"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    assert!((ci[0] - 0.2065).abs() < 5e-4 && ci[1] == 1.0, "{s}");
    // No walker touched the robot: every class of how it had seen one, at 0.
    let classes: Vec<(&str, u64)> = s["walker_contacts"]
        .as_object()
        .unwrap()
        .iter()
        .map(|(k, n)| (k.as_str(), n.as_u64().unwrap()))
        .collect();
    assert_eq!(
        classes,
        [("heading_wrong", 0), ("not_tracked", 0), ("seen_late", 0), ("seen_well", 0)],
        "{s}"
    );
    assert!(!err.contains("first contacts with walkers"), "{err}");
    let run = &v["runs"][0];
    assert_eq!(run["seed"], 1);
    assert!(run["calibrations"].as_u64().unwrap() >= 4, "L1, then L2 near its axis and at the dock: {run}");
    assert!(run["final_position_error_m"].as_f64().unwrap() < 0.05, "{run}");
    assert!(run["final_heading_error_deg"].as_f64().unwrap().abs() < 1.0, "{run}");
    // The table and the planned legs for people, on stderr.
    assert!(err.contains("med err cm") && err.lines().any(|l| l.starts_with("l_corridor ")), "{err}");
    assert!(err.contains("21–100 %"), "the interval in the table: {err}");
    assert!(err.contains("  1  L1") && err.contains("  2  L2"), "the legs go via L1: {err}");
    let png = std::fs::read(plot.join("hybrid_plan.png")).expect("fig. 6.1 drawn");
    assert!(png.len() > 1000 && png.starts_with(b"\x89PNG"));
}

#[test]
fn bad_flags_and_a_world_without_a_mission_are_bad_input() {
    let cases: [(&[&str], &str); 6] = [
        (&["--world", "worlds/workspace_1.yaml", "--seeds", "0"], "--seeds must be at least 1"),
        (
            &["--world", "worlds/workspace_1.yaml", "--seeds", "1", "--odometry-error", "1.5"],
            "--odometry-error",
        ),
        (&["--world", "worlds/workspace_1.yaml", "--seeds", "1", "--set", "no_such_key=1"], "no_such_key"),
        (&["--world", "worlds/no_such_world.yaml", "--seeds", "1"], "no_such_world.yaml"),
        (&["--world", "worlds/floor_plans/office.yaml", "--seeds", "1"], "no `mission`"),
        (&["--world", "worlds/workspace_1.yaml", "--seeds", "1", "--walker-phase", "late"], "--walker-phase"),
    ];
    for (args, says) in cases {
        let mut all = vec!["experiment", "hybrid"];
        all.extend_from_slice(args);
        let (code, out, err) = sparta(&all);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(out.is_empty(), "{args:?}: nothing on stdout");
        assert!(err.contains(says), "{args:?} should say {says:?}: {err}");
    }
}

#[test]
fn walkers_placed_at_random_need_a_world() {
    let (code, out, err) = sparta(&["run", "trees/adaptive_nav.yaml", "--walker-phase", "random"]);
    assert_eq!(code, 2, "{err}");
    assert!(out.is_empty());
    assert!(err.contains("--walker-phase places a world's walkers: give --world"), "{err}");
}
