//! Map quality on every shipped world (issue acceptance): from 4 spread views each, every
//! method's match index lies in [0, 1], and the table of indices is printed
//! (`cargo test -p sparta-tests --test map_quality -- --nocapture`).

use std::path::PathBuf;

use sparta_behaviors::fusion::Method;
use sparta_engine::map_eval::{EvalOptions, evaluate, spread_views};

fn worlds() -> Vec<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../worlds");
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("worlds/")
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "yaml"))
        .collect();
    v.sort();
    v
}

const METHODS: [Method; 5] = [Method::Sonar, Method::UtIr, Method::Elfes, Method::Bayes, Method::Himm];

#[test]
fn every_method_scores_in_range_on_every_world_and_ut_ir_is_compared_with_sonar() {
    let mut table = vec![];
    for path in worlds() {
        let loaded = sparta_engine::world_file::load_world(&path)
            .unwrap_or_else(|_| panic!("{} loads", path.display()));
        let views = spread_views(&loaded.world, &loaded.profile, 4);
        assert_eq!(views.len(), 4, "{}: 4 free views", path.display());
        let shown: Vec<String> =
            views.iter().map(|v| format!("{:.1},{:.1},{:.0}", v.0, v.1, v.2.to_degrees())).collect();
        let opts = EvalOptions { methods: METHODS.to_vec(), views, pan_steps: 8, seed: 0, resolution: 0.05 };
        let eval = evaluate(&loaded.world, &loaded.profile, &opts);
        for r in &eval.results {
            assert!(
                (0.0..=1.0).contains(&r.match_index),
                "{} {}: I = {}",
                path.display(),
                r.method,
                r.match_index
            );
            for p in &r.curve {
                assert!((0.0..=1.0).contains(&p[1]), "{} {}: curve point {p:?}", path.display(), r.method);
            }
        }
        let get =
            |m: &str| eval.results.iter().find(|r| r.method == m).map(|r| r.match_index).unwrap_or(f64::NAN);
        let row: Vec<String> = eval
            .results
            .iter()
            .map(|r| format!("{}={:.4}@{:.2}", r.method, r.match_index, r.best_threshold))
            .collect();
        println!(
            "{:<16} {}  (ut-ir − sonar = {:+.6})",
            loaded.world.name,
            row.join("  "),
            get("ut-ir") - get("sonar")
        );
        let per_view = |m: &str| {
            eval.results.iter().find(|r| r.method == m).map(|r| r.per_view.clone()).unwrap_or_default()
        };
        println!(
            "{:<16} views --at {}; per view ut-ir {:.4?} sonar {:.4?}",
            "",
            shown.join(" --at "),
            per_view("ut-ir"),
            per_view("sonar")
        );
        table.push((loaded.world.name.clone(), get("ut-ir"), get("sonar")));
    }
    assert!(table.len() >= 3);
}
