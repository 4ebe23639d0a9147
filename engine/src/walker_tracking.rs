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
        .filter_map(|&(p, v)| {
            let (_, u) = truth
                .iter()
                .map(|(q, u)| ((q - p).norm(), u))
                .filter(|(d, _)| *d <= MATCH_M)
                .min_by(|a, b| a.0.total_cmp(&b.0))?;
            heading_error(v, *u)
        })
        .collect()
}

/// The angle between velocity `v` and true velocity `u`, degrees (0 to 180), when both move
/// faster than [`MOVING_MPS`].
fn heading_error(v: V2, u: V2) -> Option<f64> {
    (v.norm() > MOVING_MPS && u.norm() > MOVING_MPS)
        .then(|| (v.x * u.y - v.y * u.x).abs().atan2(v.dot(&u)).to_degrees())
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

/// A moving obstacle unpaired with any walker for longer than this has gone from the robot's
/// sight: its next sighting starts afresh, seconds (about four SID cycles).
pub const SIGHTING_GAP_S: f64 = 1.0;
/// A walker tracked for less than this before it touched the robot was seen late, seconds.
pub const LATE_S: f64 = 1.5;

/// How the robot saw the moving obstacle it touched, in the run summary's contact.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ContactSighting {
    /// Whether a walker the tree acted on was paired with it (within [`MATCH_M`]) in the last
    /// [`SIGHTING_GAP_S`] before the contact.
    pub tracked: bool,
    /// For how long before the contact it had been, without a gap longer than
    /// [`SIGHTING_GAP_S`], seconds; `None` when not tracked.
    pub tracked_for_s: Option<f64>,
    /// How far off its true heading the walker's was, at worst, over the cycles of the last
    /// [`LATE_S`] before the contact that both moved (what the guard's last decisions went by),
    /// degrees; `None` when not tracked or not compared then.
    pub heading_error_deg: Option<f64>,
}

impl ContactSighting {
    /// `not_tracked`, `seen_late` (tracked less than [`LATE_S`]), `heading_wrong` (more than
    /// [`WRONG_DEG`] off) or `seen_well`: what a contact with a walker says about the tracking.
    pub const CLASSES: [&'static str; 4] = ["not_tracked", "seen_late", "heading_wrong", "seen_well"];

    /// The class of [`ContactSighting::CLASSES`] this sighting is in.
    pub fn class(&self) -> &'static str {
        match (self.tracked_for_s, self.heading_error_deg) {
            (None, _) => "not_tracked",
            (Some(s), _) if s < LATE_S => "seen_late",
            (_, Some(e)) if e > WRONG_DEG => "heading_wrong",
            _ => "seen_well",
        }
    }
}

/// Per moving obstacle, every cycle: when a walker the tree acted on was last paired with it,
/// since when without a gap, and that walker's heading error ([`Sightings::at_contact`]).
#[derive(Debug, Clone, Default)]
pub struct Sightings {
    movers: Vec<Option<Sighting>>,
}

#[derive(Debug, Clone)]
struct Sighting {
    since: f64,
    last: f64,
    /// (time, heading error in degrees) over the last [`LATE_S`].
    errors: Vec<(f64, f64)>,
}

impl Sightings {
    /// Take one cycle at time `t`: the walkers `seen` and the moving obstacles' `truth`
    /// ([`true_walkers`]). Each obstacle is paired with the nearest walker within [`MATCH_M`].
    pub fn update(&mut self, t: f64, seen: &[(P2, V2)], truth: &[(P2, V2)]) {
        self.movers.resize(truth.len(), None);
        for (k, &(q, u)) in truth.iter().enumerate() {
            let Some(&(_, v)) = seen
                .iter()
                .map(|w| (w, (w.0 - q).norm()))
                .filter(|(_, d)| *d <= MATCH_M)
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .map(|(w, _)| w)
            else {
                continue;
            };
            let error = heading_error(v, u);
            let slot = &mut self.movers[k];
            match slot {
                Some(s) if t - s.last <= SIGHTING_GAP_S => s.last = t,
                _ => *slot = Some(Sighting { since: t, last: t, errors: Vec::new() }),
            }
            if let Some(s) = slot {
                s.errors.retain(|(at, _)| t - at <= LATE_S);
                s.errors.extend(error.map(|e| (t, e)));
            }
        }
    }

    /// How moving obstacle `index` had been seen when it touched the robot at time `t`.
    pub fn at_contact(&self, index: usize, t: f64) -> ContactSighting {
        match self.movers.get(index).and_then(Option::as_ref).filter(|s| t - s.last <= SIGHTING_GAP_S) {
            Some(s) => ContactSighting {
                tracked: true,
                tracked_for_s: Some((t - s.since).max(0.0)),
                heading_error_deg: s
                    .errors
                    .iter()
                    .filter(|(at, _)| t - at <= LATE_S)
                    .map(|e| e.1)
                    .max_by(f64::total_cmp),
            },
            None => ContactSighting { tracked: false, tracked_for_s: None, heading_error_deg: None },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_contact_says_since_when_the_walker_was_tracked_and_how_far_off_its_heading_was() {
        let mut s = Sightings::default();
        // A person walking east along y = 0 at 0.5 m/s; the robot tracks them from 1.0 s
        // heading 90° off, then from 2.0 s straight (0.1 m behind on the near side): the last
        // 1.5 s before a contact at 3.6 s are all straight.
        for k in 0..=12 {
            let t = 0.25 * k as f64;
            let truth = [(P2::new(0.5 * t, 0.0), V2::new(0.5, 0.0))];
            let v = if t < 2.0 { V2::new(0.0, 0.4) } else { V2::new(0.45, 0.0) };
            let seen: Vec<(P2, V2)> =
                (t >= 1.0).then(|| (P2::new(0.5 * t - 0.1, 0.0), v)).into_iter().collect();
            s.update(t, &seen, &truth);
        }
        let c = s.at_contact(0, 3.6);
        assert!(c.tracked);
        assert!((c.tracked_for_s.unwrap() - 2.6).abs() < 1e-9, "{c:?}");
        assert!(c.heading_error_deg.unwrap() < 1e-9, "{c:?}");
        assert_eq!(c.class(), "seen_well");
        // At 3.1 s the last 1.5 s hold the 90° heading of 1.75 s: the worst is what counts.
        let c = s.at_contact(0, 3.1);
        assert!((c.heading_error_deg.unwrap() - 90.0).abs() < 1e-9, "{c:?}");
        assert_eq!(c.class(), "heading_wrong");
        // Nothing paired for longer than the gap: not tracked at the contact.
        let gone = s.at_contact(0, 3.0 + SIGHTING_GAP_S + 0.01);
        assert!(gone.heading_error_deg.is_none());
        assert_eq!((gone.tracked, gone.tracked_for_s, gone.class()), (false, None, "not_tracked"));
        // An obstacle never paired (index beyond the list) is not tracked either.
        assert!(!s.at_contact(3, 1.0).tracked);
    }

    #[test]
    fn a_sighting_after_a_gap_starts_afresh_and_an_unmeasured_heading_is_not_compared() {
        let mut s = Sightings::default();
        let truth = |t: f64| [(P2::new(0.0, 0.4 * t), V2::new(0.0, 0.4))];
        // Seen at 0.0–0.5 s, then unseen for 1.5 s, then from 2.0 s heading 60° off, then
        // standing still in the estimate (no heading to compare) at 2.5 s.
        for (t, v) in [(0.0, Some(0.0)), (0.25, Some(0.0)), (0.5, Some(0.0)), (2.0, Some(60.0)), (2.5, None)]
        {
            let seen = match v {
                Some(deg) => {
                    let a = (90.0f64 - deg).to_radians();
                    vec![(truth(t)[0].0, V2::new(a.cos(), a.sin()) * 0.4)]
                }
                None => vec![(truth(t)[0].0, V2::zeros())],
            };
            s.update(t, &seen, &truth(t));
        }
        let c = s.at_contact(0, 2.75);
        assert!((c.tracked_for_s.unwrap() - 0.75).abs() < 1e-9, "{c:?}");
        assert!((c.heading_error_deg.unwrap() - 60.0).abs() < 1e-9, "{c:?}");
        assert_eq!(c.class(), "seen_late");
        let later =
            ContactSighting { tracked: true, tracked_for_s: Some(2.0), heading_error_deg: Some(60.0) };
        assert_eq!(later.class(), "heading_wrong");
    }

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
