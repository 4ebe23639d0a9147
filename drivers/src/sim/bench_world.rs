//! The benchmark world shared by `sparta bench` (`sim_realtime_factor`) and the sensor benches:
//! a 24 m square room with 16 pillars on a ring of radius 9 m around its centre, 4 boxes in the
//! corners and 2 people walking across — 22 obstacles for every ray. The robot starts beside the
//! ring facing north; a 5 m-radius circle around the centre stays clear of everything.

use std::f64::consts::{FRAC_PI_2, TAU};

use nalgebra::{Isometry2, Vector2};

use crate::geometry::{Circle, P2, Polygon, Shape};
use crate::world::{MovingObstacle, RobotPlacement, World};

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
    };
    World {
        name: "bench_ring".into(),
        min: P2::new(0.0, 0.0),
        max: P2::new(24.0, 24.0),
        obstacles: pillars.chain(boxes).collect(),
        unknown_obstacles: vec![],
        moving_obstacles: vec![walker(4.5), walker(19.5)],
        landmarks: vec![],
        points_of_interest: vec![],
        robot: RobotPlacement {
            profile: "sparta".into(),
            // Beside the ring, facing north: pillars within sonar range on one side.
            start: Isometry2::new(Vector2::new(17.0, 12.0), FRAC_PI_2),
            odometry_error: None,
        },
        mission: None,
    }
}
