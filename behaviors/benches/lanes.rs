//! Criterion benchmark of looking both ways before a remembered lane (`cargo bench -p
//! sparta-behaviors --bench lanes`), in the clinic's situation: an 18 × 8 m navigation map of
//! 0.05 m cells (what `fuse` builds by default) with the ward's bed bays and the drip stand, the
//! nurse's lane remembered along y = 4 from x = 1.5 to 16.5 (points 0.5 m apart), the robot at
//! (10.6, 2.8) just south of it on its way to the east wall. `crossing_ahead` finds the stretch of
//! path in the lane and the points to watch; `unheard` gathers the obstacles within the sonar's
//! range once and tests every watched point's beam against them — the cost `navigate` pays per
//! cycle while a crossing is ahead and no one is coming.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use sparta_behaviors::fusion::grid::Grid;
use sparta_behaviors::nav::lanes::{LanePoint, Lanes, crossing_ahead};
use sparta_drivers::geometry::{P2, V2};

const RES: f64 = 0.05;

/// The clinic's floor: bed bays at x 7–9 and 11–13 (y ≤ 2.2), the drip stand at (12, 3.4).
fn clinic_map() -> Grid {
    let mut g = Grid::covering(P2::new(0.0, 0.0), P2::new(18.0, 8.0), RES, 0.0);
    for j in 0..g.height {
        for i in 0..g.width {
            let c = g.center(i, j);
            let bay = c.y <= 2.2 && ((7.0..=9.0).contains(&c.x) || (11.0..=13.0).contains(&c.x));
            if bay || (c - P2::new(12.0, 3.4)).norm() <= 0.15 {
                g.set(i, j, 1.0);
            }
        }
    }
    g
}

fn bench(c: &mut Criterion) {
    let map = clinic_map();
    let lanes = Lanes {
        points: (0..31)
            .map(|k| LanePoint { at: P2::new(1.5 + 0.5 * k as f64, 4.0), axis: V2::new(1.0, 0.0) })
            .collect(),
    };
    let path = [P2::new(10.6, 2.8), P2::new(11.0, 3.0), P2::new(13.5, 4.6), P2::new(17.0, 3.1)];
    let (band, look) = (0.78, 1.2);
    // navigate's reach: a walker at V_obs = 0.5 m/s over the robot's time through the lane at
    // 0.7 m/s, plus a second of slack and the 0.53 m it keeps.
    let reach = |inside: f64| 0.5 * ((look + inside) / 0.7 + 1.0) + 0.53;
    let crossing = crossing_ahead(&lanes, &path, band, look, reach).expect("the path enters the lane");
    let (range, half_angle, margin) = (3.4, 12.5f64.to_radians(), 0.5);
    let mut group = c.benchmark_group("lanes_clinic");
    group.bench_function("crossing_ahead", |b| {
        b.iter(|| crossing_ahead(black_box(&lanes), black_box(&path), band, look, reach))
    });
    // Some watched point is beyond the sonar's range: unheard without looking at the map.
    assert!(crossing.watch.iter().any(|q| (q - path[0]).norm() > range));
    group.bench_function("unheard/one_beyond_range", |b| {
        b.iter(|| crossing.unheard(black_box(&map), black_box(path[0]), range, half_angle, margin))
    });
    // Only the watched points within range: the obstacles within range are gathered, and the
    // drip stand shadows one of the points.
    let mut near = crossing.clone();
    near.watch.retain(|q| (q - path[0]).norm() <= range);
    assert!(near.unheard(&map, path[0], range, half_angle, margin), "the drip stand hides one");
    group.bench_function(format!("unheard/{}_in_range_one_shadowed", near.watch.len()), |b| {
        b.iter(|| near.unheard(black_box(&map), black_box(path[0]), range, half_angle, margin))
    });
    // The same points on open floor: every one heard, each tested against every obstacle.
    let open = Grid::covering(P2::new(0.0, 0.0), P2::new(18.0, 8.0), RES, 0.0);
    assert!(!near.unheard(&open, path[0], range, half_angle, margin));
    group.bench_function(format!("unheard/{}_in_range_all_heard", near.watch.len()), |b| {
        b.iter(|| near.unheard(black_box(&open), black_box(path[0]), range, half_angle, margin))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
