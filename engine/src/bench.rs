//! Built-in benchmarks (`sparta bench`): medians on this computer. The criterion bench in
//! `engine/benches/tick.rs` measures the same workloads.

use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

use bonsai_bt::{Action, BT, Behavior, Event, UpdateArgs};

use crate::runtime::Mission;
use crate::tree;

/// Leaves in the benchmark tree.
pub const BENCH_LEAVES: usize = 1000;

/// The benchmark tree: a reactive sequence of `n - 1` conditions that hold and a last action
/// that runs, so the tree never finishes and every tick re-checks every condition.
pub fn reactive_sequence_yaml(n: usize) -> String {
    let mut s = String::from("trees:\n  main:\n    reactive_sequence:\n");
    for _ in 0..n.saturating_sub(1) {
        s.push_str("      - condition: always\n");
    }
    s.push_str("      - action: running\n");
    s
}

/// The benchmark tree as a mission.
pub fn engine_mission(n: usize) -> Mission {
    let yaml = reactive_sequence_yaml(n);
    let program = tree::program_from_str(Path::new("bench.yaml"), &yaml, &crate::default_registry())
        .unwrap_or_else(|_| unreachable!("the benchmark tree is valid"));
    Mission::new(Arc::new(program)).unwrap_or_else(|_| unreachable!("core leaves build"))
}

/// The same never-finishing tree on raw bonsai-bt: the last leaf answers running.
pub fn bonsai_running_tree(n: usize) -> (BT<u32, ()>, u32) {
    let bt = BT::new(Behavior::Sequence((0..n as u32).map(Action).collect()).memory(false), ());
    (bt, n as u32 - 1)
}

/// One raw bonsai tick of [`bonsai_running_tree`].
#[inline]
pub fn bonsai_running_tick(bt: &mut BT<u32, ()>, last: u32) {
    let e: Event = UpdateArgs { dt: 0.1 }.into();
    bt.tick(&e, &mut |args, _| {
        if *args.action == last { bonsai_bt::RUNNING } else { (bonsai_bt::Status::Success, args.dt) }
    });
}

/// Median nanoseconds per call of `f`, over `samples` batches of `batch` calls.
pub fn median_ns(samples: usize, batch: usize, mut f: impl FnMut()) -> f64 {
    for _ in 0..batch {
        f();
    }
    let mut v: Vec<f64> = (0..samples)
        .map(|_| {
            let t = Instant::now();
            for _ in 0..batch {
                f();
            }
            t.elapsed().as_nanos() as f64 / batch as f64
        })
        .collect();
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Results of `sparta bench`.
#[derive(Debug, Clone, serde::Serialize)]
pub struct BenchReport {
    pub tick_ns_per_node: f64,
    pub bonsai_tick_ns_per_node: f64,
    pub nodes: usize,
    pub samples: usize,
}

/// Run the tick benchmarks: the engine and raw bonsai on the same 1000-leaf reactive sequence
/// (its last leaf runs, so neither tree finishes), interleaved so both see the same machine.
pub fn run(samples: usize) -> BenchReport {
    let n = BENCH_LEAVES;
    let mut mission = engine_mission(n);
    let (mut bt, last) = bonsai_running_tree(n);
    let batch = 200;
    let mut engine = vec![];
    let mut raw = vec![];
    for _ in 0..samples {
        engine.push(median_ns(1, batch, || {
            mission.tick(0.1);
        }));
        raw.push(median_ns(1, batch, || bonsai_running_tick(&mut bt, last)));
    }
    let med = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    BenchReport {
        tick_ns_per_node: med(&mut engine) / n as f64,
        bonsai_tick_ns_per_node: med(&mut raw) / n as f64,
        nodes: n,
        samples,
    }
}
