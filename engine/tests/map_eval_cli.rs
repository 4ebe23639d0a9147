//! `sparta map-eval` through the binary: FORMATS.md's JSON keys, the plot, and bad input.

mod support;
use support::sparta_in_repo as sparta;

#[test]
fn json_has_the_formats_keys_and_a_valid_curve() {
    let (code, out, err) = sparta(&[
        "map-eval",
        "--world",
        "worlds/workspace_1.yaml",
        "--at",
        "1,1,0",
        "--at",
        "6.5,1.5,90",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).expect("one JSON object");
    assert_eq!(v["method"], "ut-ir");
    let best = v["best_threshold"].as_f64().unwrap();
    let index = v["match_index"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&best) && (0.0..=1.0).contains(&index));
    let curve = v["curve"].as_array().unwrap();
    assert_eq!(curve.len(), 19);
    // The reported index is the curve's value at the reported threshold, and its maximum.
    let at_best =
        curve.iter().find(|p| (p[0].as_f64().unwrap() - best).abs() < 1e-12).unwrap()[1].as_f64().unwrap();
    assert_eq!(at_best, index);
    assert!(curve.iter().all(|p| p[1].as_f64().unwrap() <= index + 1e-12));
}

#[test]
fn all_methods_and_a_plot() {
    let png = std::env::temp_dir().join(format!("sparta-map-eval-{}.png", std::process::id()));
    let (code, out, err) = sparta(&[
        "map-eval",
        "--world",
        "worlds/workspace_1.yaml",
        "--at",
        "1,1,0",
        "--method",
        "all",
        "--json",
        "--plot",
        png.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    let names: Vec<&str> =
        v["methods"].as_array().unwrap().iter().map(|m| m["method"].as_str().unwrap()).collect();
    assert_eq!(names, ["sonar", "ut-ir", "elfes", "bayes", "himm"]);
    let img = image::open(&png).expect("a PNG was written");
    assert!(img.width() >= 800);
    let _ = std::fs::remove_file(png);
}

#[test]
fn bad_input_exits_2_with_a_reason() {
    for (args, says) in [
        (vec!["--at", "1,1"], "three numbers"),
        (vec!["--at", "1,1,0", "--method", "sonarr"], "unknown method"),
        (vec!["--at", "2.5,2.0,0"], "inside or touching"),
    ] {
        let mut all = vec!["map-eval", "--world", "worlds/workspace_1.yaml"];
        all.extend(args);
        let (code, _, err) = sparta(&all);
        assert_eq!(code, 2, "{all:?}: {err}");
        assert!(err.contains(says), "{all:?}: {err}");
        assert!(!err.contains("panicked"));
    }
}
