//! A workspace: bounds, known and unknown obstacles, moving obstacles, landmarks, points of
//! interest, the robot's start and the mission (FORMATS.md "World file"). Plain data; the engine
//! reads it from YAML.

use nalgebra::Isometry2;

use crate::geometry::{Circle, P2, Polygon, Shape, V2};

/// Landmark dimensions (SPEC §4, FORMATS.md), metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LandmarkGeometry {
    /// Radius of the black primary disk.
    pub primary_radius: f64,
    /// Width of the white vertical strip through the centre.
    pub strip_width: f64,
    /// Radius of the white secondary disk.
    pub secondary_radius: f64,
    /// How far the secondary disk stands in front of the primary plane, along the normal.
    pub secondary_offset: f64,
}

impl Default for LandmarkGeometry {
    fn default() -> Self {
        Self { primary_radius: 0.25, strip_width: 0.05, secondary_radius: 0.05, secondary_offset: 0.12 }
    }
}

/// A landmark: its disk centre (at camera height) and the direction its face looks.
#[derive(Debug, Clone, PartialEq)]
pub struct Landmark {
    pub id: String,
    pub position: P2,
    /// Heading of the face normal, radians, world frame.
    pub normal: f64,
    pub geometry: LandmarkGeometry,
}

impl Landmark {
    /// Unit normal of the face.
    pub fn normal_vector(&self) -> V2 {
        V2::new(self.normal.cos(), self.normal.sin())
    }

    /// The docking pose at `distance` in front of the face, looking at the landmark.
    pub fn docking_pose(&self, distance: f64) -> Isometry2<f64> {
        let p = self.position + self.normal_vector() * distance;
        Isometry2::new(p.coords, self.normal + std::f64::consts::PI)
    }
}

/// A named place a landmark should serve.
#[derive(Debug, Clone, PartialEq)]
pub struct PointOfInterest {
    pub id: String,
    pub position: P2,
}

/// An obstacle that moves back and forth along its waypoints.
#[derive(Debug, Clone, PartialEq)]
pub struct MovingObstacle {
    /// The outline at its first waypoint.
    pub shape: Shape,
    pub waypoints: Vec<P2>,
    /// Metres per second.
    pub speed: f64,
    /// How far into its round it is at mission time 0, seconds of walking (0: at its first
    /// waypoint, setting out).
    pub phase_s: f64,
}

/// A moving obstacle given a random start ([`World::with_random_walker_phases`]) is kept at
/// least this far from the robot's start at mission time 0, metres: a robot cannot dodge what
/// walks into it before its first scan.
pub const RANDOM_START_CLEAR_M: f64 = 2.0;

impl MovingObstacle {
    /// How long one round takes, out along the waypoints and back, seconds; 0 when it stands.
    pub fn round_s(&self) -> f64 {
        let total: f64 = self.waypoints.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
        if self.speed > 0.0 { 2.0 * total / self.speed } else { 0.0 }
    }

    /// Where the shape's anchor is at time `t` (ping-pong along the waypoints, [`Self::phase_s`]
    /// into its round at time 0).
    pub fn position_at(&self, t: f64) -> P2 {
        let pts = &self.waypoints;
        if pts.len() < 2 || self.speed <= 0.0 {
            return pts.first().copied().unwrap_or_else(|| self.shape.anchor());
        }
        let legs: Vec<f64> = pts.windows(2).map(|w| (w[1] - w[0]).norm()).collect();
        let total: f64 = legs.iter().sum();
        if total <= 0.0 {
            return pts[0];
        }
        let mut s = (self.speed * (t + self.phase_s)).rem_euclid(2.0 * total);
        if s > total {
            s = 2.0 * total - s;
        }
        for (i, len) in legs.iter().enumerate() {
            if s <= *len || i == legs.len() - 1 {
                let f = if *len > 0.0 { (s / len).min(1.0) } else { 0.0 };
                return pts[i] + (pts[i + 1] - pts[i]) * f;
            }
            s -= len;
        }
        pts[pts.len() - 1]
    }

    /// The outline at time `t`.
    pub fn shape_at(&self, t: f64) -> Shape {
        let start = self.waypoints.first().copied().unwrap_or_else(|| self.shape.anchor());
        self.shape.translated(self.position_at(t) - start)
    }
}

/// Where the robot starts and what it is.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotPlacement {
    /// A built-in profile name or a path to a profile file.
    pub profile: String,
    pub start: Isometry2<f64>,
    /// Dead-reckoning error as a fraction of distance travelled (1 σ), overriding the profile.
    pub odometry_error: Option<f64>,
}

/// What the mission asks (read by trees through the blackboard).
#[derive(Debug, Clone, PartialEq)]
pub struct MissionSpec {
    pub goal_landmark: String,
    pub via: Vec<String>,
    /// D_T, metres from the landmark face.
    pub dock_distance: f64,
}

/// A simulated workspace, or a real robot's prior map.
#[derive(Debug, Clone, PartialEq)]
pub struct World {
    pub name: String,
    pub min: P2,
    pub max: P2,
    /// Static and known to the robot in advance.
    pub obstacles: Vec<Shape>,
    /// Static, not in the prior map.
    pub unknown_obstacles: Vec<Shape>,
    pub moving_obstacles: Vec<MovingObstacle>,
    pub landmarks: Vec<Landmark>,
    pub points_of_interest: Vec<PointOfInterest>,
    pub robot: RobotPlacement,
    pub mission: Option<MissionSpec>,
}

/// Which item of a world a problem is about (the engine turns it into a file position).
#[derive(Debug, Clone, PartialEq)]
pub enum Item {
    Bounds,
    Obstacle(usize),
    UnknownObstacle(usize),
    MovingObstacle(usize),
    Landmark(usize),
    PointOfInterest(usize),
    RobotStart,
    GoalLandmark,
    Via(usize),
}

/// A semantic problem in a world.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    pub item: Item,
    pub message: String,
}

impl World {
    /// This world with each moving obstacle started at a point of its round drawn from `seed`
    /// (uniformly over [`MovingObstacle::round_s`]), at least [`RANDOM_START_CLEAR_M`] from the
    /// robot's start where any such point is found. With the phases as written, every seed meets
    /// the walkers on the same schedule, and a change that shifts when the robot gets somewhere
    /// shifts every seed's meetings at once.
    pub fn with_random_walker_phases(mut self, seed: u64) -> World {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed ^ 0x7761_6c6b_6572_7321);
        let start = P2::from(self.robot.start.translation.vector);
        for m in &mut self.moving_obstacles {
            let round = m.round_s();
            if round <= 0.0 {
                continue;
            }
            for _ in 0..32 {
                m.phase_s = rng.random_range(0.0..round);
                if m.shape_at(0.0).distance(start) >= RANDOM_START_CLEAR_M {
                    break;
                }
            }
        }
        self
    }

    /// An empty `w` × `h` room with its south-west corner at the origin, nothing in it, and the
    /// robot (the built-in `sparta` profile) at `start`: the base for worlds built in code.
    pub fn room(name: &str, w: f64, h: f64, start: Isometry2<f64>) -> World {
        World {
            name: name.into(),
            min: P2::new(0.0, 0.0),
            max: P2::new(w, h),
            obstacles: vec![],
            unknown_obstacles: vec![],
            moving_obstacles: vec![],
            landmarks: vec![],
            points_of_interest: vec![],
            robot: RobotPlacement { profile: "sparta".into(), start, odometry_error: None },
            mission: None,
        }
    }

    /// The four walls as a polygon (the bounds rectangle).
    pub fn walls(&self) -> Polygon {
        Polygon::rectangle(self.min, self.max)
    }

    /// The landmark called `id`.
    pub fn landmark(&self, id: &str) -> Option<&Landmark> {
        self.landmarks.iter().find(|l| l.id == id)
    }

    /// Every static obstacle, known and unknown.
    pub fn static_obstacles(&self) -> impl Iterator<Item = &Shape> {
        self.obstacles.iter().chain(&self.unknown_obstacles)
    }

    /// Everything wrong with this world that its data alone shows: bad bounds, self-intersecting
    /// or degenerate polygons, bad circles, moving obstacles faster than `v_obs` or without a
    /// path, duplicate ids, a start outside the bounds or within `robot_radius` of an obstacle,
    /// unknown goal or via landmarks, a non-positive docking distance.
    pub fn problems(&self, robot_radius: f64, v_obs: f64) -> Vec<Problem> {
        let mut out = vec![];
        let mut say = |item: Item, message: String| out.push(Problem { item, message });
        if !(self.min.x < self.max.x && self.min.y < self.max.y) {
            say(Item::Bounds, "`bounds.min` must be below and left of `bounds.max`".into());
        }
        let check_shape = |s: &Shape| -> Option<String> {
            match s {
                Shape::Polygon(p) if p.vertices.len() < 3 => {
                    Some("a polygon needs at least 3 vertices".into())
                }
                Shape::Polygon(p) if !p.is_simple() => {
                    Some("the polygon intersects itself (or has repeated or collinear vertices only)".into())
                }
                Shape::Circle(Circle { radius, .. }) if !(*radius > 0.0) => {
                    Some("a circle needs a radius > 0".into())
                }
                _ => None,
            }
        };
        for (i, s) in self.obstacles.iter().enumerate() {
            if let Some(m) = check_shape(s) {
                say(Item::Obstacle(i), m);
            }
        }
        for (i, s) in self.unknown_obstacles.iter().enumerate() {
            if let Some(m) = check_shape(s) {
                say(Item::UnknownObstacle(i), m);
            }
        }
        for (i, m) in self.moving_obstacles.iter().enumerate() {
            if let Some(msg) = check_shape(&m.shape) {
                say(Item::MovingObstacle(i), msg);
            }
            if m.waypoints.is_empty() {
                say(Item::MovingObstacle(i), "a moving obstacle needs waypoints".into());
            }
            if !(m.speed >= 0.0) {
                say(Item::MovingObstacle(i), "speed must be ≥ 0".into());
            } else if m.speed > v_obs {
                say(
                    Item::MovingObstacle(i),
                    format!("speed {} m/s exceeds the profile's v_obs of {v_obs} m/s", m.speed),
                );
            }
        }
        for (i, l) in self.landmarks.iter().enumerate() {
            if self.landmarks[..i].iter().any(|o| o.id == l.id) {
                say(Item::Landmark(i), format!("landmark id `{}` is used twice", l.id));
            }
        }
        for (i, p) in self.points_of_interest.iter().enumerate() {
            if self.points_of_interest[..i].iter().any(|o| o.id == p.id) {
                say(Item::PointOfInterest(i), format!("point of interest id `{}` is used twice", p.id));
            }
        }
        let start = P2::from(self.robot.start.translation.vector);
        let inside = start.x - robot_radius >= self.min.x
            && start.x + robot_radius <= self.max.x
            && start.y - robot_radius >= self.min.y
            && start.y + robot_radius <= self.max.y;
        if !inside {
            say(
                Item::RobotStart,
                format!("the robot (radius {robot_radius} m) does not fit inside the bounds here"),
            );
        }
        for (i, s) in self.static_obstacles().enumerate() {
            if s.distance(start) < robot_radius {
                let which = if i < self.obstacles.len() {
                    format!("obstacle {}", i + 1)
                } else {
                    format!("unknown obstacle {}", i - self.obstacles.len() + 1)
                };
                say(
                    Item::RobotStart,
                    format!("the robot (radius {robot_radius} m) starts inside or touching {which}"),
                );
            }
        }
        if let Some(m) = &self.mission {
            if self.landmark(&m.goal_landmark).is_none() {
                say(Item::GoalLandmark, format!("goal landmark `{}` is not defined", m.goal_landmark));
            }
            for (i, v) in m.via.iter().enumerate() {
                if self.landmark(v).is_none() {
                    say(Item::Via(i), format!("via landmark `{v}` is not defined"));
                }
            }
            if !(m.dock_distance > 0.0) {
                say(Item::GoalLandmark, "`dock_distance` must be > 0".into());
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn world() -> World {
        World {
            name: "t".into(),
            min: P2::new(0.0, 0.0),
            max: P2::new(10.0, 8.0),
            obstacles: vec![Shape::Circle(Circle { center: P2::new(5.0, 5.0), radius: 0.3 })],
            unknown_obstacles: vec![],
            moving_obstacles: vec![MovingObstacle {
                shape: Shape::Circle(Circle { center: P2::new(4.0, 1.0), radius: 0.25 }),
                waypoints: vec![P2::new(4.0, 1.0), P2::new(4.0, 6.0)],
                speed: 0.5,
                phase_s: 0.0,
            }],
            landmarks: vec![Landmark {
                id: "L1".into(),
                position: P2::new(9.9, 4.0),
                normal: std::f64::consts::PI,
                geometry: LandmarkGeometry::default(),
            }],
            points_of_interest: vec![],
            robot: RobotPlacement {
                profile: "sparta".into(),
                start: Isometry2::new(V2::new(1.0, 1.0), 0.0),
                odometry_error: None,
            },
            mission: Some(MissionSpec { goal_landmark: "L1".into(), via: vec![], dock_distance: 1.0 }),
        }
    }

    #[test]
    fn a_good_world_has_no_problems() {
        assert_eq!(world().problems(0.38, 0.5), vec![]);
    }

    #[test]
    fn moving_obstacles_ping_pong_along_their_waypoints() {
        let m = &world().moving_obstacles[0];
        assert!((m.position_at(2.0) - P2::new(4.0, 2.0)).norm() < 1e-12);
        assert!((m.position_at(10.0) - P2::new(4.0, 6.0)).norm() < 1e-12);
        assert!((m.position_at(12.0) - P2::new(4.0, 5.0)).norm() < 1e-12);
        assert!((m.position_at(20.0) - P2::new(4.0, 1.0)).norm() < 1e-12);
    }

    #[test]
    fn a_phase_starts_a_walker_that_far_into_its_round() {
        let plain = world().moving_obstacles[0].clone();
        // 5 m out and 5 m back at 0.5 m/s.
        assert_eq!(plain.round_s(), 20.0);
        let late = MovingObstacle { phase_s: 12.0, ..plain.clone() };
        assert!((late.position_at(0.0) - P2::new(4.0, 5.0)).norm() < 1e-12);
        for t in [0.0, 3.3, 17.0] {
            assert!((late.position_at(t) - plain.position_at(t + 12.0)).norm() < 1e-12);
        }
        let shape = late.shape_at(0.0);
        assert!((shape.distance(P2::new(4.0, 5.0))).abs() < 1e-12, "the outline moved with it");
    }

    #[test]
    fn random_phases_come_from_the_seed_and_keep_clear_of_the_start() {
        let mut w = world();
        // A walker along the robot's own row, through its start at (1, 1).
        w.moving_obstacles[0].waypoints = vec![P2::new(0.5, 1.0), P2::new(9.5, 1.0)];
        w.moving_obstacles[0].shape = Shape::Circle(Circle { center: P2::new(0.5, 1.0), radius: 0.25 });
        let round = w.moving_obstacles[0].round_s();
        let phases: Vec<f64> = (0..40)
            .map(|seed| w.clone().with_random_walker_phases(seed).moving_obstacles[0].phase_s)
            .collect();
        assert_eq!(phases[7], w.clone().with_random_walker_phases(7).moving_obstacles[0].phase_s);
        assert!(phases.iter().all(|p| (0.0..round).contains(p)), "{phases:?}");
        let start = P2::new(1.0, 1.0);
        for seed in 0..40 {
            let m = &w.clone().with_random_walker_phases(seed).moving_obstacles[0];
            assert!(m.shape_at(0.0).distance(start) >= RANDOM_START_CLEAR_M, "seed {seed}: {}", m.phase_s);
        }
        // Spread over the round, not bunched: both halves of it are drawn.
        assert!(phases.iter().any(|p| *p < 0.5 * round) && phases.iter().any(|p| *p > 0.5 * round));
        // One that stands keeps its place.
        w.moving_obstacles[0].speed = 0.0;
        assert_eq!(w.with_random_walker_phases(3).moving_obstacles[0].phase_s, 0.0);
    }

    #[test]
    fn problems_name_their_items() {
        let mut w = world();
        w.robot.start = Isometry2::new(V2::new(5.0, 5.2), 0.0);
        w.moving_obstacles[0].speed = 0.9;
        w.landmarks.push(w.landmarks[0].clone());
        w.mission.as_mut().unwrap().via = vec!["L9".into()];
        let items: Vec<Item> = w.problems(0.38, 0.5).into_iter().map(|p| p.item).collect();
        assert!(items.contains(&Item::RobotStart));
        assert!(items.contains(&Item::MovingObstacle(0)));
        assert!(items.contains(&Item::Landmark(1)));
        assert!(items.contains(&Item::Via(0)));
    }

    #[test]
    fn docking_pose_faces_the_landmark() {
        let w = world();
        let p = w.landmarks[0].docking_pose(1.0);
        assert!((p.translation.vector - V2::new(8.9, 4.0)).norm() < 1e-12);
        assert!(p.rotation.angle().abs() < 1e-12);
    }
}
