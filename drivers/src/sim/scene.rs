//! A snapshot of everything a ray can hit at one instant: the walls, the static obstacles and the
//! moving obstacles where they are now.

use crate::geometry::{Hit, P2, Polygon, Shape, V2};
use crate::world::World;

/// What the sensors and the camera see at one time.
#[derive(Debug, Clone)]
pub struct Scene {
    /// The bounds; rays hit them from inside.
    pub walls: Polygon,
    /// Every obstacle (known, unknown, moving at the snapshot time).
    pub shapes: Vec<Shape>,
}

/// What a ray hit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Surface {
    Wall,
    /// Index into [`Scene::shapes`].
    Obstacle(usize),
}

impl Scene {
    /// The world at time `t`.
    pub fn at(world: &World, t: f64) -> Self {
        let mut shapes: Vec<Shape> = world.static_obstacles().cloned().collect();
        shapes.extend(world.moving_obstacles.iter().map(|m| m.shape_at(t)));
        Self { walls: world.walls(), shapes }
    }

    /// A scene of `walls` and fixed `shapes` (a prior map: nothing moves).
    pub fn from_parts(walls: Polygon, shapes: Vec<Shape>) -> Self {
        Self { walls, shapes }
    }

    /// Move the moving obstacles (the last shapes of a scene made by [`Scene::at`]) to time `t`,
    /// leaving the static ones as they are.
    pub fn move_to(&mut self, world: &World, t: f64) {
        let first_moving = self.shapes.len() - world.moving_obstacles.len().min(self.shapes.len());
        for (slot, m) in self.shapes[first_moving..].iter_mut().zip(&world.moving_obstacles) {
            *slot = m.shape_at(t);
        }
    }

    /// The nearest surface along the ray from `origin` in unit direction `dir`.
    pub fn ray(&self, origin: P2, dir: V2) -> Option<(Hit, Surface)> {
        let mut best = Shape::Polygon(self.walls.clone()).ray(origin, dir).map(|mut h| {
            // Seen from inside, the wall's surface faces the robot.
            if h.normal.dot(&dir) > 0.0 {
                h.normal = -h.normal;
            }
            (h, Surface::Wall)
        });
        for (i, s) in self.shapes.iter().enumerate() {
            if let Some(h) = s.ray(origin, dir)
                && best.is_none_or(|(b, _)| h.distance < b.distance)
            {
                best = Some((h, Surface::Obstacle(i)));
            }
        }
        best
    }

    /// Distance from `p` to the nearest surface (walls included).
    pub fn clearance(&self, p: P2) -> f64 {
        self.nearest(p).0
    }

    /// The nearest surface to `p` (walls included) and its distance; on a tie the wall, then
    /// the first shape.
    pub fn nearest(&self, p: P2) -> (f64, Surface) {
        let wall = self
            .walls
            .edges()
            .map(|(a, b)| crate::geometry::distance_to_segment(p, a, b))
            .fold(f64::INFINITY, f64::min);
        self.shapes.iter().enumerate().fold((wall, Surface::Wall), |best, (i, s)| {
            let d = s.distance(p);
            if d < best.0 { (d, Surface::Obstacle(i)) } else { best }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Circle, Shape};
    use crate::world::{MovingObstacle, RobotPlacement};

    fn world() -> World {
        World {
            name: "t".into(),
            min: P2::new(0.0, 0.0),
            max: P2::new(10.0, 10.0),
            obstacles: vec![Shape::Circle(Circle { center: P2::new(8.0, 8.0), radius: 0.5 })],
            unknown_obstacles: vec![],
            moving_obstacles: vec![MovingObstacle {
                shape: Shape::Circle(Circle { center: P2::new(2.0, 5.0), radius: 0.25 }),
                waypoints: vec![P2::new(2.0, 5.0), P2::new(8.0, 5.0)],
                speed: 0.5,
                phase_s: 0.0,
            }],
            landmarks: vec![],
            points_of_interest: vec![],
            robot: RobotPlacement {
                profile: "sparta".into(),
                start: nalgebra::Isometry2::identity(),
                odometry_error: None,
            },
            mission: None,
        }
    }

    #[test]
    fn moving_a_scene_matches_building_it_anew() {
        let w = world();
        let mut s = Scene::at(&w, 0.0);
        s.move_to(&w, 3.0);
        assert_eq!(s.shapes, Scene::at(&w, 3.0).shapes);
    }

    #[test]
    fn rays_hit_the_nearest_surface_and_walls_face_inwards() {
        let s = Scene::at(&world(), 0.0);
        // From (0.5, 5) east: the moving disc at x = 2 ± 0.25 comes first.
        let (h, what) = s.ray(P2::new(0.5, 5.0), V2::new(1.0, 0.0)).unwrap();
        assert_eq!(what, Surface::Obstacle(1));
        assert!((h.distance - 1.25).abs() < 1e-12);
        // North from (5, 1): the wall at y = 10, its normal facing back at the robot.
        let (h, what) = s.ray(P2::new(5.0, 1.0), V2::new(0.0, 1.0)).unwrap();
        assert_eq!(what, Surface::Wall);
        assert!((h.distance - 9.0).abs() < 1e-12);
        assert!((h.normal - V2::new(0.0, -1.0)).norm() < 1e-12);
        assert!((s.clearance(P2::new(5.0, 1.0)) - 1.0).abs() < 1e-12);
    }
}
