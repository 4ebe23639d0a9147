//! The acceptance targets of landmark finding (SPEC §4) on the reduced synthetic suite: the
//! extremes of distance, aspect, off-axis bearing and occlusion, and decoys. The full table is
//! `sparta landmark suite --full` (README).
//!
//! Each target is checked here from the score's figures, not only through
//! `SuiteScore::meets_targets`, so a slip in that summary cannot hide a failure.

use sparta_drivers::sim::vision_scenes::reduced_suite;
use sparta_engine::vision_suite::{
    FIND_ALL_UP_TO_PCT, MAX_ASPECT_ERR_DEG, MAX_MEDIAN_DISTANCE_ERR_PCT, SIGN_UP_TO_PCT, score,
};

#[test]
fn the_reduced_suite_meets_the_acceptance_targets() {
    let s = score(&reduced_suite());
    let mut failed = vec![];
    for (pct, target) in MAX_ASPECT_ERR_DEG {
        let Some(l) = s.levels.iter().find(|l| l.occlusion_pct == pct) else {
            failed.push(format!("{pct} %: no cases"));
            continue;
        };
        match l.max_aspect_err_deg {
            Some(e) if e <= target => {}
            e => failed.push(format!("{pct} %: largest aspect error {e:?}° against ≤ {target}°")),
        }
        if pct <= FIND_ALL_UP_TO_PCT && l.found != l.cases {
            failed.push(format!("{pct} %: found {} of {}", l.found, l.cases));
        }
        if pct <= SIGN_UP_TO_PCT && l.sign_right != l.sign_cases {
            failed.push(format!("{pct} %: sign right in {} of {}", l.sign_right, l.sign_cases));
        }
        if pct == 0 {
            match l.median_distance_err_pct {
                Some(e) if e <= MAX_MEDIAN_DISTANCE_ERR_PCT => {}
                e => failed.push(format!("0 %: median distance error {e:?} % against ≤ 1 %")),
            }
        }
    }
    for d in &s.decoys {
        if d.false_detections > 0 {
            failed.push(format!("{}: {} false detections", d.kind, d.false_detections));
        }
    }
    assert!(s.decoys.iter().map(|d| d.cases).sum::<usize>() >= 12, "the suite has decoys");
    assert_eq!(failed.is_empty(), s.meets_targets().is_empty(), "{failed:?} / {:?}", s.meets_targets());
    let cases: Vec<&str> =
        s.failures.iter().filter(|f| f.what != "worst aspect").map(|f| f.id.as_str()).collect();
    assert!(failed.is_empty(), "{}\n{}\nfailing cases: {cases:?}", s.table(), failed.join("\n"));
}
