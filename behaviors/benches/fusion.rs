//! Criterion benchmark of sensor fusion (`cargo bench -p sparta-behaviors --bench fusion`): one
//! scan of 8 sonars and 8 infrared detectors ([`bench_scan`], a robot in a 10 × 8 m room) fused
//! into a 10 × 8 m grid of 0.05 m cells. The acceptance figure is `ut-ir/integrate`, the whole
//! per-scan work of the `ut-ir` method (Table 3.1, the 3×3 mask and the Bayes accumulation):
//! median ≤ 100 µs. The other methods and the per-scan map alone are there for comparison.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use sparta_behaviors::fusion::integrate::UtIr;
use sparta_behaviors::fusion::{MapBuilder, Method, bench_scan};

fn bench(c: &mut Criterion) {
    let (grid, scan, models) = bench_scan();
    let mut group = c.benchmark_group("fusion_10x8m_5cm");
    for method in Method::ALL {
        let mut builder = MapBuilder::new(method, grid.clone(), models);
        group.bench_function(format!("{method}/integrate"), |b| {
            b.iter(|| builder.integrate(black_box(&scan)))
        });
    }
    let mut ut_ir = UtIr::new(&grid);
    group.bench_function("ut-ir/per-scan-map", |b| {
        b.iter(|| {
            black_box(ut_ir.integrate(black_box(&scan), &models));
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
