//! Criterion benchmarks of the workloads `sparta bench` measures (`cargo bench -p sparta-engine`):
//! the tick loop, the engine against raw bonsai-bt on the 1000-leaf reactive sequence; and the
//! vision, `locate` on a full frame (`meht_ms`) and the servo's circle tracker (`track_ms`).

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use sparta_drivers::sim::vision_scenes::camera_model;
use sparta_engine::bench::{
    BENCH_LEAVES, bonsai_running_tick, bonsai_running_tree, engine_mission, meht_frame, track_workload,
};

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

fn vision(c: &mut Criterion) {
    use sparta_behaviors::vision::track::{TrackOptions, track_circle};
    use sparta_behaviors::vision::{LocateOptions, locate};
    let mut group = c.benchmark_group("vision");
    group.sample_size(20);
    let (image, camera) = (meht_frame(), camera_model());
    let (geometry, options) = (sparta_drivers::world::LandmarkGeometry::default(), LocateOptions::default());
    group.bench_function("meht_locate_640x480", |b| b.iter(|| locate(&image, &camera, &geometry, &options)));
    let (image, start) = track_workload();
    let options = TrackOptions::default();
    group.bench_function("track_circle_window", |b| b.iter(|| track_circle(&image, &start, &options)));
    group.finish();
}

criterion_group!(benches, tick, vision);
criterion_main!(benches);
