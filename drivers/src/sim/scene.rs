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
        let wall = self
            .walls
            .edges()
            .map(|(a, b)| crate::geometry::distance_to_segment(p, a, b))
            .fold(f64::INFINITY, f64::min);
        self.shapes.iter().map(|s| s.distance(p)).fold(wall, f64::min)
    }
}
