//! Criterion benchmark of the simulated camera: full 640×480 frames of the built-in profile's
//! camera (`cargo bench -p sparta-drivers --bench render`). The landmark at 1 m fills most of the
//! frame (its board is 450 px across), the worst case for the per-pixel landmark tracing.

use std::f64::consts::PI;

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{Isometry2, Vector2};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use sparta_drivers::Profile;
use sparta_drivers::geometry::{Circle, P2, Polygon, Shape};
use sparta_drivers::sim::Scene;
use sparta_drivers::sim::camera::render;
use sparta_drivers::world::{Landmark, LandmarkGeometry};

fn scene() -> Scene {
    let v = P2::new;
    Scene {
        walls: Polygon { vertices: vec![v(0.0, 0.0), v(10.0, 0.0), v(10.0, 8.0), v(0.0, 8.0)] },
        shapes: vec![
            Shape::Polygon(Polygon { vertices: vec![v(2.0, 2.0), v(3.0, 2.0), v(3.0, 3.0), v(2.0, 3.0)] }),
            Shape::Circle(Circle { center: v(5.0, 5.0), radius: 0.3 }),
            Shape::Polygon(Polygon { vertices: vec![v(6.0, 3.0), v(6.5, 3.0), v(6.5, 3.5)] }),
            Shape::Circle(Circle { center: v(8.0, 3.4), radius: 0.25 }),
        ],
    }
}

fn landmarks() -> Vec<Landmark> {
    let g = LandmarkGeometry::default();
    vec![
        Landmark { id: "L1".into(), position: P2::new(9.9, 4.0), normal: PI, geometry: g },
        Landmark { id: "L2".into(), position: P2::new(5.0, 7.9), normal: -PI / 2.0, geometry: g },
    ]
}

/// The camera at distance `d` from L1 at aspect `theta`, looking at its centre.
fn pose(d: f64, theta: f64) -> Isometry2<f64> {
    let a = PI + theta;
    Isometry2::new(Vector2::new(9.9 + d * a.cos(), 4.0 + d * a.sin()), a + PI)
}

fn bench(c: &mut Criterion) {
    let (scene, landmarks, model) = (scene(), landmarks(), Profile::sparta().camera);
    let mut group = c.benchmark_group("render_640x480");
    for (name, d, theta) in [("landmark_1m", 1.0, 0.0), ("landmark_3m_30deg", 3.0, 30f64.to_radians())] {
        let p = pose(d, theta);
        group.bench_function(name, |b| {
            b.iter(|| render(&scene, &landmarks, p, &model, None::<&mut ChaCha8Rng>))
        });
    }
    let p = pose(1.0, 0.0);
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    group.bench_function("landmark_1m_noise", |b| {
        b.iter(|| render(&scene, &landmarks, p, &model, Some(&mut rng)))
    });
    let away = Isometry2::new(Vector2::new(5.0, 4.0), PI);
    group.bench_function("no_landmark_in_view", |b| {
        b.iter(|| render(&scene, &landmarks, away, &model, None::<&mut ChaCha8Rng>))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
