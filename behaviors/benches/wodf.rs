//! Criterion benchmark of the obstacle density functions (`cargo bench -p sparta-behaviors --bench
//! wodf`): R_s = 1.5 m on a 10 × 8 m grid of 0.05 m cells (≈ 2800 cells in the disc), the robot
//! in the middle. The acceptance figure is `wodf/kernel`, the per-cycle WODF (eq. 4.11) through a
//! prebuilt [`WodfKernel`]: median ≤ 50 µs. The printed formula with trigonometry per cell, the
//! plain ODF and building the kernel are there for comparison.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use sparta_behaviors::ans::{WodfKernel, odf, wodf};
use sparta_behaviors::fusion::grid::Grid;
use sparta_drivers::geometry::P2;

const R_S: f64 = 1.5;
const RES: f64 = 0.05;

/// A 10 × 8 m map with a deterministic, uneven occupancy pattern.
fn bench_grid() -> Grid {
    let mut g = Grid::covering(P2::new(0.0, 0.0), P2::new(10.0, 8.0), RES, 0.5);
    let mut state = 0x2545_f491_4f6c_dd1du64;
    for c in &mut g.cells {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        *c = (state >> 11) as f64 / (1u64 << 53) as f64;
    }
    g
}

fn bench(c: &mut Criterion) {
    let grid = bench_grid();
    let (m, heading) = (P2::new(5.02, 3.97), 1.0);
    let kernel = WodfKernel::new(R_S, RES);
    let mut group = c.benchmark_group("wodf_1.5m_5cm");
    group.bench_function("wodf/kernel", |b| {
        b.iter(|| kernel.wodf(black_box(&grid), black_box(m), black_box(heading)))
    });
    group.bench_function("wodf/naive", |b| {
        b.iter(|| wodf(black_box(&grid), black_box(m), black_box(heading), R_S))
    });
    group.bench_function("odf/kernel", |b| b.iter(|| kernel.odf(black_box(&grid), black_box(m))));
    group.bench_function("odf/naive", |b| b.iter(|| odf(black_box(&grid), black_box(m), R_S)));
    group.bench_function("kernel/build", |b| b.iter(|| WodfKernel::new(black_box(R_S), RES)));
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
