//! The prior map: what the robot knows of its workspace before it moves — the world file's
//! bounds and known obstacles (never its unknown or moving ones) and the mission's docking pose.
//! On hardware the world file is exactly this (FORMATS.md `sparta robot`).

use nalgebra::Isometry2;
use sparta_drivers::World;
use sparta_drivers::geometry::{P2, Polygon, Shape};
use sparta_drivers::sim::Scene;

use crate::fusion::Grid;

/// The robot's prior knowledge of the workspace, in world coordinates.
#[derive(Debug, Clone, PartialEq)]
pub struct PriorMap {
    /// The walls: the rectangle `min`–`max`.
    pub min: P2,
    pub max: P2,
    /// Known static obstacles.
    pub obstacles: Vec<Shape>,
    /// The landmarks, where they are and which way they face (what self-calibration needs).
    pub landmarks: Vec<sparta_drivers::world::Landmark>,
    /// The mission's goal landmark and docking distance, when the world has a mission.
    pub mission: Option<sparta_drivers::world::MissionSpec>,
    /// The mission's legs in order: one to each `via` landmark, then one to the goal landmark
    /// (empty without a mission).
    pub legs: Vec<Leg>,
}

/// One leg of a mission (SPEC §5): the landmark it ends at, and the pose on that landmark's
/// axis at the docking distance, facing it, that the leg drives to.
#[derive(Debug, Clone, PartialEq)]
pub struct Leg {
    pub landmark: String,
    pub pose: Isometry2<f64>,
}

impl PriorMap {
    /// The prior map of `world`: its bounds, its known obstacles, its landmarks and its mission's
    /// legs.
    pub fn from_world(world: &World) -> Self {
        let legs = world
            .mission
            .iter()
            .flat_map(|m| m.via.iter().chain(std::iter::once(&m.goal_landmark)).map(move |id| (id, m)))
            .filter_map(|(id, m)| {
                let l = world.landmark(id)?;
                Some(Leg { landmark: id.clone(), pose: l.docking_pose(m.dock_distance) })
            })
            .collect();
        Self {
            min: world.min,
            max: world.max,
            obstacles: world.obstacles.clone(),
            landmarks: world.landmarks.clone(),
            mission: world.mission.clone(),
            legs,
        }
    }

    /// The mission's docking pose (on the goal landmark's axis at the docking distance, facing
    /// it): the last leg's, when the world has a mission.
    pub fn goal(&self) -> Option<Isometry2<f64>> {
        let (last, mission) = (self.legs.last()?, self.mission.as_ref()?);
        (last.landmark == mission.goal_landmark).then_some(last.pose)
    }

    /// The landmark called `id`.
    pub fn landmark(&self, id: &str) -> Option<&sparta_drivers::world::Landmark> {
        self.landmarks.iter().find(|l| l.id == id)
    }

    /// The prior map as a scene for the sensor models: walls and known obstacles only.
    pub fn scene(&self) -> Scene {
        Scene::from_parts(
            Polygon {
                vertices: vec![
                    self.min,
                    P2::new(self.max.x, self.min.y),
                    self.max,
                    P2::new(self.min.x, self.max.y),
                ],
            },
            self.obstacles.clone(),
        )
    }

    /// Per cell of `grid`'s geometry, 1 where a known obstacle or the outside of the walls
    /// reaches the cell (its centre lies within half a cell diagonal of it), else 0.
    pub fn rasterize(&self, grid: &Grid) -> Grid {
        let mut out = grid.like(0.0);
        let reach = grid.resolution * std::f64::consts::FRAC_1_SQRT_2;
        let (lo, hi) = (self.min + sparta_drivers::geometry::V2::new(reach, reach), self.max);
        for j in 0..grid.height {
            for i in 0..grid.width {
                let c = grid.center(i, j);
                let outside = c.x < lo.x || c.y < lo.y || c.x > hi.x - reach || c.y > hi.y - reach;
                if outside {
                    out.set(i, j, 1.0);
                }
            }
        }
        for shape in &self.obstacles {
            // Visit only the cells of the shape's bounding box.
            let poly = shape.to_polygon(32);
            let (mut a, mut b) = (P2::new(f64::MAX, f64::MAX), P2::new(f64::MIN, f64::MIN));
            for v in &poly.vertices {
                a = P2::new(a.x.min(v.x), a.y.min(v.y));
                b = P2::new(b.x.max(v.x), b.y.max(v.y));
            }
            let centre = P2::from((a.coords + b.coords) / 2.0);
            let radius = (b - a).norm() / 2.0 + reach;
            let (is, js) = grid.window(centre, radius);
            for j in js {
                for i in is.clone() {
                    if shape.distance(grid.center(i, j)) <= reach {
                        out.set(i, j, 1.0);
                    }
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sparta_drivers::geometry::Circle;

    fn prior() -> PriorMap {
        PriorMap {
            min: P2::new(0.0, 0.0),
            max: P2::new(2.0, 1.0),
            obstacles: vec![Shape::Circle(Circle { center: P2::new(1.0, 0.5), radius: 0.2 })],
            landmarks: vec![],
            mission: None,
            legs: vec![],
        }
    }

    #[test]
    fn walls_and_known_obstacles_are_marked() {
        // 0.1 m cells over [-0.5, 2.5] × [-0.5, 1.5].
        let g = Grid::new(P2::new(-0.5, -0.5), 0.1, 30, 20, 0.5);
        let r = prior().rasterize(&g);
        let at = |x: f64, y: f64| {
            let (i, j) = g.cell_of(P2::new(x, y)).unwrap();
            r.get(i, j)
        };
        assert_eq!(at(-0.25, 0.5), 1.0, "outside the walls");
        assert_eq!(at(2.25, 0.5), 1.0, "outside the walls");
        assert_eq!(at(0.45, 0.45), 0.0, "open floor");
        assert_eq!(at(1.05, 0.55), 1.0, "inside the circle");
        assert_eq!(at(1.25, 0.55), 1.0, "0.05 m from the circle: within half a diagonal");
        assert_eq!(at(1.45, 0.55), 0.0, "0.25 m from the circle");
        assert_eq!(at(0.05, 0.45), 1.0, "the cell along the wall, centre 0.05 m from it");
        assert_eq!(at(0.15, 0.45), 0.0, "the next cell in");
    }
}
