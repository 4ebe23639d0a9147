//! The benchmark world shared by `sparta bench` (`sim_realtime_factor`) and the sensor benches:
//! a 24 m square room with 16 pillars on a ring of radius 9 m around its centre, 4 boxes in the
//! corners and 2 people walking across — 22 obstacles for every ray. The robot starts beside the
//! ring facing north; a 5 m-radius circle around the centre stays clear of everything.

use std::f64::consts::{FRAC_PI_2, TAU};

use nalgebra::{Isometry2, Vector2};

use crate::geometry::{Circle, P2, Polygon, Shape};
use crate::world::{MovingObstacle, World};

/// The benchmark world.
pub fn ring_world() -> World {
    let c = P2::new(12.0, 12.0);
    let pillars = (0..16).map(|i| {
        let a = i as f64 * TAU / 16.0;
        Shape::Circle(Circle { center: c + Vector2::new(9.0 * a.cos(), 9.0 * a.sin()), radius: 0.3 })
    });
    let boxes = [(1.0, 1.0), (21.0, 1.0), (1.0, 21.0), (21.0, 21.0)].map(|(x, y)| {
        Shape::Polygon(Polygon {
            vertices: vec![
                P2::new(x, y),
                P2::new(x + 2.0, y),
                P2::new(x + 2.0, y + 2.0),
                P2::new(x, y + 2.0),
            ],
        })
    });
    let walker = |y: f64| MovingObstacle {
        shape: Shape::Circle(Circle { center: P2::new(4.0, y), radius: 0.25 }),
        waypoints: vec![P2::new(4.0, y), P2::new(20.0, y)],
        speed: 0.5,
        phase_s: 0.0,
    };
    // Beside the ring, facing north: pillars within sonar range on one side.
    let start = Isometry2::new(Vector2::new(17.0, 12.0), FRAC_PI_2);
    World {
        obstacles: pillars.chain(boxes).collect(),
        moving_obstacles: vec![walker(4.5), walker(19.5)],
        ..World::room("bench_ring", 24.0, 24.0, start)
    }
}

/// The landmark-placement benchmark's floor plan: a 60 × 32 m warehouse with 75 racks (1 × 4 m,
/// 15 columns × 5 rows, 2 m aisles: 300 corners) and 12 points of interest in its aisles.
pub fn rack_world() -> World {
    let rack = |x: f64, y: f64| {
        Shape::Polygon(Polygon {
            vertices: vec![
                P2::new(x, y),
                P2::new(x + 1.0, y),
                P2::new(x + 1.0, y + 4.0),
                P2::new(x, y + 4.0),
            ],
        })
    };
    let racks = (0..15).flat_map(|i| (0..5).map(move |j| rack(3.0 + 3.6 * i as f64, 2.0 + 6.0 * j as f64)));
    let points_of_interest = (0..12)
        .map(|k| crate::world::PointOfInterest {
            id: format!("poi{k}"),
            // Aisle k mod 14 (between rack columns), in rack row k mod 5, or in the cross aisles.
            position: P2::new(
                5.3 + 3.6 * ((k * 5) % 14) as f64,
                4.0 + 6.0 * ((k * 3) % 5) as f64 - 3.0 * (k % 2) as f64,
            ),
        })
        .collect();
    World {
        obstacles: racks.collect(),
        points_of_interest,
        ..World::room("bench_racks", 60.0, 32.0, Isometry2::new(Vector2::new(1.0, 1.0), 0.0))
    }
}
