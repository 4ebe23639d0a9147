//! Built-in benchmarks (`sparta bench`): medians on this computer. The criterion bench in
//! `engine/benches/tick.rs` measures the same workloads.

use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

use bonsai_bt::{Action, BT, Behavior, Event, UpdateArgs};

use sparta_behaviors::{Leaf, LeafKind, LeafSpec, Registry, Status, TickCtx};
use sparta_drivers::sim::vision_scenes::camera_model;

use crate::runtime::Mission;
use crate::tree;

/// Leaves in the benchmark tree.
pub const BENCH_LEAVES: usize = 1000;

/// The benchmark tree: a reactive sequence of `n - 1` conditions `condition` that hold and a
/// last action that runs, so the tree never finishes and every tick re-checks every condition.
pub fn reactive_sequence_yaml(n: usize, condition: &str) -> String {
    let mut s = String::from("trees:\n  main:\n    reactive_sequence:\n");
    for _ in 0..n.saturating_sub(1) {
        s.push_str(&format!("      - condition: {condition}\n"));
    }
    s.push_str("      - action: running\n");
    s
}

/// A condition that holds, dispatched like any user leaf (a virtual call per tick), unlike the
/// core `always`, which declares itself constant and is answered without a call.
struct Holds;

impl Leaf for Holds {
    fn tick(&mut self, _ctx: &mut TickCtx<'_>) -> Status {
        Status::Success
    }
}

fn bench_registry() -> Registry {
    let mut r = crate::default_registry();
    r.register(LeafSpec {
        name: "bench_holds",
        kind: LeafKind::Condition,
        doc: "Benchmark only: holds, through a virtual call.",
        params: &[],
        reads: &[],
        writes: &[],
        factory: |_| Ok(Box::new(Holds)),
    });
    r
}

/// The benchmark tree as a mission, with `condition` as its conditions (`always` or
/// `bench_holds`).
pub fn engine_mission(n: usize, condition: &str) -> Mission {
    let yaml = reactive_sequence_yaml(n, condition);
    let program = tree::program_from_str(Path::new("bench.yaml"), &yaml, &bench_registry())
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
    /// The same tree with conditions that are called through `dyn Leaf` (as user leaves are).
    pub dyn_leaf_tick_ns_per_node: f64,
    pub nodes: usize,
    pub samples: usize,
}

/// Run the tick benchmarks: the engine and raw bonsai on the same 1000-leaf reactive sequence
/// (its last leaf runs, so neither tree finishes), interleaved so all see the same machine.
pub fn run(samples: usize) -> BenchReport {
    let n = BENCH_LEAVES;
    let mut mission = engine_mission(n, "always");
    let mut dyn_mission = engine_mission(n, "bench_holds");
    let (mut bt, last) = bonsai_running_tree(n);
    let batch = 200;
    let (mut engine, mut dynamic, mut raw) = (vec![], vec![], vec![]);
    for _ in 0..samples {
        engine.push(median_ns(1, batch, || {
            mission.tick(0.1);
        }));
        raw.push(median_ns(1, batch, || bonsai_running_tick(&mut bt, last)));
        dynamic.push(median_ns(1, batch, || {
            dyn_mission.tick(0.1);
        }));
    }
    let med = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    BenchReport {
        tick_ns_per_node: med(&mut engine) / n as f64,
        bonsai_tick_ns_per_node: med(&mut raw) / n as f64,
        dyn_leaf_tick_ns_per_node: med(&mut dynamic) / n as f64,
        nodes: n,
        samples,
    }
}

/// The simulator benchmark's world ([`sparta_drivers::sim::bench_world::ring_world`]).
pub fn bench_world() -> sparta_drivers::World {
    sparta_drivers::sim::bench_world::ring_world()
}

/// Simulated seconds per wall second while the simulated robot drives `distance_m` around a
/// 5 m circle in [`bench_world`] at 0.5 m/s, firing all 8 sonars and 8 IR detectors every SID
/// cycle (camera excluded). Returns (factor, simulated seconds, SID cycles, contacts).
pub fn sim_realtime_factor(distance_m: f64) -> (f64, f64, u64, u32) {
    use sparta_drivers::{DriveBase, InfraredArray, SonarRing};
    let mut sim = sparta_drivers::sim::Sim::new(bench_world(), sparta_drivers::Profile::sparta(), 1);
    let wall = Instant::now();
    while sim.stats().distance_m < distance_m && sim.time() < 3600.0 {
        let _ = SonarRing::fire(&mut sim, 0xFF);
        let _ = InfraredArray::fire(&mut sim, 0xFF);
        let _ = sim.command(0.5, 0.1);
        sim.end_cycle();
    }
    let wall_s = wall.elapsed().as_secs_f64();
    (sim.time() / wall_s.max(1e-9), sim.time(), sim.stats().cycles, sim.stats().collisions)
}

/// Median microseconds to fuse one scan (8 sonars + 8 IR) into a 10 × 8 m, 0.05 m grid with
/// `method`, on the workload of `cargo bench -p sparta-behaviors --bench fusion`.
pub fn fusion_us_per_scan(method: sparta_behaviors::fusion::Method, samples: usize) -> f64 {
    let (grid, scan, models) = sparta_behaviors::fusion::bench_scan();
    let mut builder = sparta_behaviors::fusion::MapBuilder::new(method, grid, models);
    median_ns(samples.max(3), 20, || builder.integrate(&scan)) / 1000.0
}

/// Median microseconds of one WODF (eq. 4.11) with R_s = 1.5 m over the fusion benchmark's
/// 10 × 8 m, 5 cm map after one fused scan, through the precomputed kernel.
pub fn wodf_us(samples: usize) -> f64 {
    use sparta_behaviors::ans::WodfKernel;
    let (grid, scan, models) = sparta_behaviors::fusion::bench_scan();
    let mut builder =
        sparta_behaviors::fusion::MapBuilder::new(sparta_behaviors::fusion::Method::UtIr, grid, models);
    builder.integrate(&scan);
    let map = builder.map();
    let kernel = WodfKernel::new(1.5, map.resolution);
    let m = sparta_drivers::geometry::P2::new(3.6, 3.2);
    let mut sink = 0.0;
    let us = median_ns(samples.max(3), 200, || sink += kernel.wodf(&map, m, 0.5)) / 1000.0;
    std::hint::black_box(sink);
    us
}

/// Median milliseconds of one `navigate` decision's planning on the 24 × 24 m benchmark ring
/// world (`drivers::sim::bench_world`): its prior map on 5 cm cells with 3 m of margin,
/// coarsened to 10 cm, inflated by the SPARTA radius plus 0.15 m, A* from the south-west corner
/// to the north-east one around the pillars — what the leaf does every SID cycle.
pub fn plan_ms(samples: usize) -> f64 {
    use sparta_behaviors::fusion::Grid;
    use sparta_behaviors::nav::{CostMap, PriorMap, plan};
    use sparta_drivers::geometry::{P2, V2};
    let world = sparta_drivers::sim::bench_world::ring_world();
    let prior = PriorMap::from_world(&world);
    let m = V2::new(3.0, 3.0);
    let fine = prior.rasterize(&Grid::covering(world.min - m, world.max + m, 0.05, 0.0));
    let inflation = sparta_drivers::Profile::sparta().drive.robot_radius_m + 0.15;
    let (a, b) = (P2::new(4.0, 4.0), P2::new(20.0, 20.0));
    let mut sink = 0usize;
    let ms = median_ns(samples.max(3), 1, || {
        let coarse = fine.coarsened_max(2);
        let cost = CostMap::new(&coarse, None, inflation);
        sink += plan(&cost, a, b).map_or(0, |p| p.len());
    }) / 1e6;
    std::hint::black_box(sink);
    ms
}

/// Median milliseconds of a whole `--method approx` placement on the 300-corner rack warehouse
/// ([`sparta_drivers::sim::bench_world::rack_world`]): candidate sites, the visibility graph
/// (the O(n² m) construction) and the method. Returns (ms, sites, landmarks).
pub fn place_approx_ms(samples: usize) -> (f64, usize, usize) {
    use sparta_behaviors::placement::{Instance, Method, Sighting};
    let world = sparta_drivers::sim::bench_world::rack_world();
    let profile = sparta_drivers::Profile::sparta();
    let sighting = Sighting { range: profile.landmark_range_m, max_aspect: 60f64.to_radians() };
    let (mut sites, mut placed) = (0, 0);
    let ms = median_ns(samples.max(3), 1, || {
        let inst = Instance::new(&world, sighting);
        sites = inst.sites.len();
        placed = inst.place(Method::Approx).map_or(0, |l| l.len());
    }) / 1e6;
    (ms, sites, placed)
}

/// A noisy 640 × 480 frame grabbed by the simulator (seed 1, the vision suite's camera, [`camera_model`]) in a 10 × 8 m
/// room, of the default landmark 0.1 m in front of a wall, from `distance_m` at aspect `aspect`
/// (radians, SPEC §4 sign) with the camera looking at the disk centre.
pub fn landmark_frame(distance_m: f64, aspect: f64) -> image::GrayImage {
    use sparta_drivers::Camera;
    use sparta_drivers::geometry::P2;
    use sparta_drivers::world::{Landmark, LandmarkGeometry};
    let landmark = Landmark {
        id: "L".into(),
        position: P2::new(9.9, 4.0),
        normal: std::f64::consts::PI,
        geometry: LandmarkGeometry::default(),
    };
    let a = landmark.normal + aspect;
    let at = landmark.position + nalgebra::Vector2::new(a.cos(), a.sin()) * distance_m;
    let start = nalgebra::Isometry2::new(at.coords, a + std::f64::consts::PI);
    let mut world = sparta_drivers::World::room("bench_vision", 10.0, 8.0, start);
    world.landmarks.push(landmark);
    let mut profile = sparta_drivers::Profile::sparta();
    profile.camera = camera_model();
    let mut sim = sparta_drivers::sim::Sim::new(world, profile, 1);
    sim.grab().unwrap_or_else(|_| unreachable!("the simulated camera always grabs"))
}

/// The MEHT benchmark's frame: the landmark at 2.5 m, aspect 30°.
pub fn meht_frame() -> image::GrayImage {
    landmark_frame(2.5, 30f64.to_radians())
}

/// The tracking benchmark's frame and start: the landmark frontal at 1.5 m, the start 3 px right,
/// 2 px up and 5 % larger than its projection (f·R/D = 133.3 px at the principal point).
pub fn track_workload() -> (image::GrayImage, sparta_behaviors::vision::track::Circle) {
    let c = camera_model();
    let r = c.fx * sparta_drivers::world::LandmarkGeometry::default().primary_radius / 1.5;
    (
        landmark_frame(1.5, 0.0),
        sparta_behaviors::vision::track::Circle { x: c.cx + 3.0, y: c.cy - 2.0, r: 1.05 * r },
    )
}

/// Run `f` on a one-thread rayon pool (the current thread if none can be made), so a benchmark
/// is single-threaded whether or not the code under it uses rayon.
fn single_threaded<T: Send>(f: impl FnOnce() -> T + Send) -> T {
    match rayon::ThreadPoolBuilder::new().num_threads(1).build() {
        Ok(pool) => pool.install(f),
        Err(_) => f(),
    }
}

/// Median milliseconds of one `vision::locate` (edges, LSSD, MEHT, verification, pose) on the
/// full 640 × 480 [`meht_frame`], single-threaded, and whether it found the landmark.
pub fn meht_ms(samples: usize) -> (f64, bool) {
    use sparta_behaviors::vision::{LocateOptions, locate};
    let (image, camera) = (meht_frame(), camera_model());
    let geometry = sparta_drivers::world::LandmarkGeometry::default();
    let options = LocateOptions::default();
    single_threaded(|| {
        let mut found = false;
        let ms = median_ns(samples.max(3), 1, || {
            found = std::hint::black_box(locate(&image, &camera, &geometry, &options)).is_some();
        }) / 1e6;
        (ms, found)
    })
}

/// Median milliseconds of one `vision::track::track_circle` on [`track_workload`] (its window
/// about 350 × 350 pixels), single-threaded, and whether it found the circle.
pub fn track_ms(samples: usize) -> (f64, bool) {
    use sparta_behaviors::vision::track::{TrackOptions, track_circle};
    let (image, start) = track_workload();
    let options = TrackOptions::default();
    single_threaded(|| {
        let mut found = false;
        let ms = median_ns(samples.max(3), 5, || {
            found = std::hint::black_box(track_circle(&image, &start, &options)).is_some();
        }) / 1e6;
        (ms, found)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tracking_workload_is_tracked_to_its_true_circle() {
        let (image, start) = track_workload();
        let c = camera_model();
        let got = sparta_behaviors::vision::track::track_circle(&image, &start, &Default::default())
            .expect("the frontal landmark");
        assert!((got.x - c.cx).hypot(got.y - c.cy) < 0.5, "{got:?}");
        assert!((got.r - 800.0 * 0.25 / 1.5).abs() < 1.0, "{got:?}");
    }

    #[test]
    fn the_meht_frame_shows_the_landmark() {
        // The disk on the horizon row: 139 px wide (eq. 5.18), less the strip and the secondary
        // disk (16 and 34 px, partly overlapping).
        let image = meht_frame();
        assert_eq!(image.dimensions(), (640, 480));
        let row = camera_model().cy.round() as u32;
        let dark = (0..640).filter(|&x| image.get_pixel(x, row).0[0] < 60).count();
        assert!((80..140).contains(&dark), "{dark} dark pixels on the horizon");
    }
}
