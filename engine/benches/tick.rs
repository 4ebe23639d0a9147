//! Criterion benchmarks of the tick loop: the engine against raw bonsai-bt on the 1000-leaf
//! reactive sequence that `sparta bench` measures (`cargo bench -p sparta-engine`).

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use sparta_engine::bench::{BENCH_LEAVES, bonsai_running_tick, bonsai_running_tree, engine_mission};

fn tick(c: &mut Criterion) {
    let mut group = c.benchmark_group("tick_1000_leaf_reactive_sequence");
    group.throughput(Throughput::Elements(BENCH_LEAVES as u64));
    let mut mission = engine_mission(BENCH_LEAVES, "always");
    group.bench_function("engine", |b| b.iter(|| mission.tick(0.1)));
    let mut dyn_mission = engine_mission(BENCH_LEAVES, "bench_holds");
    group.bench_function("engine_dyn_leaves", |b| b.iter(|| dyn_mission.tick(0.1)));
    let (mut bt, last) = bonsai_running_tree(BENCH_LEAVES);
    group.bench_function("raw_bonsai", |b| b.iter(|| bonsai_running_tick(&mut bt, last)));
    group.finish();
}

criterion_group!(benches, tick);
criterion_main!(benches);
