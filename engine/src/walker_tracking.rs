//! How well the walkers the robot acts on match the simulator's moving obstacles: every cycle,
//! each walker `navigate` or `give_way` took ([`sparta_behaviors::Shared::walkers_seen`]) is
//! paired with the moving obstacle nearest it, and its heading compared with that obstacle's true
//! heading. The guard and the planner predict a walker along its heading, so a heading far off
//! is a walker expected where it is not going (README, Hybrid navigation). At the end of a run,
//! the lanes the robot remembered ([`sparta_behaviors::nav::lanes`]) are checked the same way:
//! how many lie on a path something walked, along it ([`LaneAccuracy`]).

use serde::Serialize;
use sparta_behaviors::nav::lanes::LanePoint;
use sparta_drivers::geometry::{P2, V2};
use sparta_drivers::world::MovingObstacle;

use crate::experiment::median;

/// A walker is paired with the nearest moving obstacle whose reference point (a circle's centre)
/// lies within this, metres: a person's radius and the spread of their echoes.
pub const MATCH_M: f64 = 1.0;
/// Headings of things slower than this are not compared (a walker turning round), m/s.
pub const MOVING_MPS: f64 = 0.1;
/// A heading farther off than this counts as wrong, degrees.
pub const WRONG_DEG: f64 = 45.0;
/// A remembered lane point lies on a walked path within this of the path's line, metres: a
/// person's radius (the point is the middle of their echoes, on the near side) and a margin.
pub const LANE_MATCH_M: f64 = 0.5;
/// ... with its axis within this of the path's, degrees.
pub const LANE_AXIS_DEG: f64 = 20.0;
/// Half the interval of the central difference that gives a moving obstacle's velocity, seconds.
const HALF_STEP_S: f64 = 0.05;

/// Where each of `movers` is at time `t` (its reference point) and its velocity.
pub fn true_walkers(movers: &[MovingObstacle], t: f64) -> Vec<(P2, V2)> {
    movers
        .iter()
        .map(|m| {
            let (from, to) = ((t - HALF_STEP_S).max(0.0), t + HALF_STEP_S);
            (m.position_at(t), (m.position_at(to) - m.position_at(from)) / (to - from))
        })
        .collect()
}

/// For each walker of `seen` moving faster than [`MOVING_MPS`], paired with the nearest of
/// `truth` within [`MATCH_M`] that moves faster than that too: the angle between the two
/// velocities, degrees (0 to 180).
pub fn heading_errors(seen: &[(P2, V2)], truth: &[(P2, V2)]) -> Vec<f64> {
    seen.iter()
        .filter(|(_, v)| v.norm() > MOVING_MPS)
        .filter_map(|(p, v)| {
            let (_, u) = truth
                .iter()
                .map(|(q, u)| ((q - p).norm(), u))
                .filter(|(d, _)| *d <= MATCH_M)
                .min_by(|a, b| a.0.total_cmp(&b.0))?;
            (u.norm() > MOVING_MPS).then(|| (v.x * u.y - v.y * u.x).abs().atan2(v.dot(u)).to_degrees())
        })
        .collect()
}

/// The heading errors of a run, over every cycle and walker ([`heading_errors`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HeadingErrors {
    /// Walker-cycles compared.
    pub samples: usize,
    pub median_deg: f64,
    /// The 90th percentile (nearest rank), degrees.
    pub p90_deg: f64,
    /// The share of samples more than [`WRONG_DEG`] off.
    pub wrong_share: f64,
}

impl HeadingErrors {
    /// Summarise `errors` (degrees); `None` without any.
    pub fn of(mut errors: Vec<f64>) -> Option<Self> {
        errors.sort_by(f64::total_cmp);
        let median_deg = median(errors.clone())?;
        let n = errors.len();
        let rank = |q: f64| errors[((q * n as f64).ceil() as usize).clamp(1, n) - 1];
        Some(HeadingErrors {
            samples: n,
            median_deg,
            p90_deg: rank(0.9),
            wrong_share: errors.iter().filter(|&&e| e > WRONG_DEG).count() as f64 / n as f64,
        })
    }
}

/// How well the lanes a run remembered match what walked ([`lane_accuracy`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LaneAccuracy {
    /// Lane points remembered by the end of the run.
    pub points: usize,
    /// The share of them within [`LANE_MATCH_M`] of a leg of some moving obstacle's waypoints,
    /// along it (their axes within [`LANE_AXIS_DEG`]).
    pub on_walked_path_share: f64,
}

/// How many of `lanes` lie on a path one of `movers` walks: near a leg between consecutive
/// waypoints, with the lane's axis along the leg. `None` without lanes.
pub fn lane_accuracy(lanes: &[LanePoint], movers: &[MovingObstacle]) -> Option<LaneAccuracy> {
    if lanes.is_empty() {
        return None;
    }
    let cos_max = LANE_AXIS_DEG.to_radians().cos();
    let on_path = |q: &LanePoint| {
        movers.iter().flat_map(|m| m.waypoints.windows(2)).any(|leg| {
            let d = leg[1] - leg[0];
            let Some(u) = d.try_normalize(1e-9) else { return false };
            let along = (q.at - leg[0]).dot(&u).clamp(0.0, d.norm());
            (leg[0] + u * along - q.at).norm() <= LANE_MATCH_M && q.axis.dot(&u).abs() >= cos_max
        })
    };
    let on = lanes.iter().filter(|q| on_path(q)).count();
    Some(LaneAccuracy { points: lanes.len(), on_walked_path_share: on as f64 / lanes.len() as f64 })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_walker_is_compared_with_the_nearest_moving_obstacle_only() {
        let truth = [(P2::new(0.3, 0.0), V2::new(0.0, 0.5)), (P2::new(0.0, 0.8), V2::new(0.5, 0.0))];
        // Tracked at the origin going east: nearest is the first (0.3 m), going north: 90°.
        let e = heading_errors(&[(P2::new(0.0, 0.0), V2::new(0.4, 0.0))], &truth);
        assert_eq!(e.len(), 1);
        assert!((e[0] - 90.0).abs() < 1e-9, "{e:?}");
        // Going south-west against a truth going north-east: 180°.
        let e = heading_errors(
            &[(P2::new(0.0, 0.0), V2::new(-0.3, -0.3))],
            &[(P2::new(0.1, 0.0), V2::new(0.2, 0.2))],
        );
        assert!((e[0] - 180.0).abs() < 1e-9, "{e:?}");
    }

    #[test]
    fn nothing_is_compared_beyond_the_match_or_below_walking_speed() {
        let far = [(P2::new(1.01, 0.0), V2::new(0.5, 0.0))];
        assert!(heading_errors(&[(P2::origin(), V2::new(0.5, 0.0))], &far).is_empty());
        let turning = [(P2::new(0.2, 0.0), V2::new(0.05, 0.0))];
        assert!(heading_errors(&[(P2::origin(), V2::new(0.5, 0.0))], &turning).is_empty());
        let slow = [(P2::new(0.2, 0.0), V2::new(0.5, 0.0))];
        assert!(heading_errors(&[(P2::origin(), V2::new(0.05, 0.0))], &slow).is_empty());
    }

    #[test]
    fn the_summary_has_the_median_the_90th_percentile_and_the_share_wrong() {
        // Ten samples 10°, 20°, …, 100°: median 55°, 90th percentile (rank 9) 90°, 6 of 10 > 45°.
        let s = HeadingErrors::of((1..=10).map(|k| 10.0 * k as f64).collect()).unwrap();
        assert_eq!(s.samples, 10);
        assert!((s.median_deg - 55.0).abs() < 1e-12 && (s.p90_deg - 90.0).abs() < 1e-12, "{s:?}");
        assert!((s.wrong_share - 0.6).abs() < 1e-12);
        assert_eq!(HeadingErrors::of(vec![]), None);
    }

    /// A person 0.25 m in radius walking `waypoints` at 0.5 m/s, from the first.
    fn person_walking(waypoints: Vec<P2>) -> MovingObstacle {
        MovingObstacle {
            shape: sparta_drivers::geometry::Shape::Circle(sparta_drivers::geometry::Circle {
                center: waypoints[0],
                radius: 0.25,
            }),
            waypoints,
            speed: 0.5,
            phase_s: 0.0,
        }
    }

    #[test]
    fn a_lane_point_counts_on_a_walked_path_when_near_a_leg_and_along_it() {
        let walker = person_walking(vec![P2::new(1.0, 5.0), P2::new(5.0, 5.0), P2::new(5.0, 1.0)]);
        let q = |x: f64, y: f64, deg: f64| LanePoint {
            at: P2::new(x, y),
            axis: V2::new(deg.to_radians().cos(), deg.to_radians().sin()),
        };
        let lanes = [
            q(3.0, 5.4, 180.0), // on the first leg, 0.4 m off, either way along it
            q(5.3, 2.0, 80.0),  // on the second, 10° off its axis
            q(3.0, 5.6, 0.0),   // 0.6 m off the first
            q(3.0, 5.0, 30.0),  // on it, 30° across
            q(6.0, 5.0, 0.0),   // beyond the first leg's end by 1 m, 1 m from the second
        ];
        let a = lane_accuracy(&lanes, &[walker]).unwrap();
        assert_eq!(a.points, 5);
        assert!((a.on_walked_path_share - 0.4).abs() < 1e-12, "{a:?}");
        assert_eq!(lane_accuracy(&[], &[]), None);
    }

    #[test]
    fn a_pacing_walker_goes_out_along_its_waypoints_and_comes_back() {
        let world = [person_walking(vec![P2::new(1.0, 5.0), P2::new(5.0, 5.0)])];
        // At 0.5 m/s over 4 m: east for 8 s, then west.
        let out = true_walkers(&world, 2.0);
        assert!((out[0].0 - P2::new(2.0, 5.0)).norm() < 1e-9 && (out[0].1 - V2::new(0.5, 0.0)).norm() < 1e-9);
        let back = true_walkers(&world, 10.0);
        assert!(
            (back[0].0 - P2::new(4.0, 5.0)).norm() < 1e-9 && (back[0].1 - V2::new(-0.5, 0.0)).norm() < 1e-9
        );
    }
}
