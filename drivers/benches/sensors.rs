//! Criterion benchmarks of simulated sensing: one full sonar scan (8 transducers) and one full
//! infrared scan (8 detectors) of the built-in profile (`cargo bench -p sparta-drivers --bench
//! sensors`). The room is the shape of `sparta bench`'s `bench_world`: a 24 m square with 16
//! pillars on a ring of radius 9 m, 4 boxes in the corners and 2 people walking across — 22
//! obstacles that every ray is tested against.

use criterion::{Criterion, criterion_group, criterion_main};
use sparta_drivers::sim::Sim;
use sparta_drivers::{InfraredArray, Profile, SonarRing};

fn bench(c: &mut Criterion) {
    // The cycle's sensor count grows with every fire; a u32 holds far more fires than a bench
    // makes, so the cycle is never ended (that would move the walkers between samples).
    let mut sim = Sim::new(sparta_drivers::sim::bench_world::ring_world(), Profile::sparta(), 1);
    let mut group = c.benchmark_group("sensors_22_obstacles");
    group.bench_function("sonar_scan_8", |b| b.iter(|| SonarRing::fire(&mut sim, 0xFF)));
    group.bench_function("ir_scan_8", |b| b.iter(|| InfraredArray::fire(&mut sim, 0xFF)));
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
