//! The last check on every drive command while people walk near: a dynamic window (Fox, Burgard
//! & Thrun 1997) over a handful of commands, against the walkers the robot tracks, taken to keep
//! their velocity. The plan already avoids walkers' lanes; this catches the moments it cannot —
//! a walker closing in from behind or from the side, or the robot about to cut across a lane
//! just as someone arrives — since a simulated (or a distracted) person does not step aside.
//!
//! A command is rolled out for [`REACT_S`] (about two SID cycles: the next cycles decide
//! again), then braked at the profile's deceleration to a stand, and the robot is held there to
//! [`HORIZON_S`] — from the speeds the base has now, reaching each command within its
//! accelerations ([`sparta_drivers::kinematics`], the model the simulator drives by): a robot
//! driving on at 0.7 m/s, told to back off, goes on forward 0.245 m before it backs at all.
//! Without that, the guard took backing off for an escape while the robot coasted on into a
//! visitor's path (clinic, hybrid seed 137). It is safe when it keeps [`Guard::keep`] from
//! every walker over that time — or, with a walker nearer than that already, no less than it
//! has now — and keeps its distance from what stands still (never nearer than it stands, nor
//! than stopping now takes it). A walker's distance is counted from where it may be, not only
//! from where it is tracked: sonar hears a range sharply but not where across its beam the
//! echo came from, so a walker `d` away is taken to be up to [`Guard::spread`]·`d` nearer
//! (tan 12.5° ≈ 0.22 m at 1 m on SPARTA). Without that, a walker at the edge of a rear beam,
//! tracked on the beam's axis 0.3 m from where it walks, was let walk into a robot that stood
//! aside too little. An unsafe command is replaced by the safe candidate nearest it; with none
//! safe, by the one that, kept up for [`ESCAPE_HORIZON_S`], keeps farthest from the walkers
//! (getting out of a walker's way takes longer than one cycle).

use nalgebra::Isometry2;
use sparta_drivers::geometry::{P2, V2};
use sparta_drivers::kinematics::{self, Motion};
use sparta_drivers::profile::Drive;

use crate::nav::CostMap;

/// How long a command is held before braking, seconds.
pub const REACT_S: f64 = 0.5;
/// How far ahead walkers are predicted, seconds.
pub const HORIZON_S: f64 = 2.0;
/// How far ahead an escape is ranked, once nothing is safe, seconds: a base that reaches its
/// speeds at 0.5 m/s² gets off a walker's line only after 2–3 s, and over 2 s backing off
/// straight looked best while the walker came on faster.
pub const ESCAPE_HORIZON_S: f64 = 4.0;
/// Rollout step, seconds.
const STEP_S: f64 = 0.1;
/// Walkers farther than this are not checked, metres.
pub const RANGE_M: f64 = 3.0;
/// Candidate speeds (m/s, capped by [`Guard::top_speed`]) and turn rates (fractions of the most).
const SPEEDS: [f64; 8] = [-0.3, -0.15, 0.0, 0.15, 0.3, 0.5, 0.7, 0.85];
const TURNS: [f64; 5] = [-1.0, -0.5, 0.0, 0.5, 1.0];
/// Distance kept beyond the robot's radius from a walker's tracked point (the middle of its
/// echoes, on the near side of the person), metres.
pub const WALKER_KEEP_M: f64 = 0.15;
/// Static clearance kept beyond the robot's radius, metres (to the side of the nearest occupied
/// cell: see [`Guard::clearance_at`]).
const STATIC_MARGIN_M: f64 = 0.03;
/// How much nearer than the floor a rollout may come to what stands (rounding), metres.
const FLOOR_SLACK_M: f64 = 0.002;

/// What the guard checks against.
#[derive(Debug, Clone)]
pub struct Guard {
    /// Tracked walkers: where each is now and its velocity.
    pub walkers: Vec<(P2, V2)>,
    /// The cost map of what stands still (before anything that moves is kept away from): its
    /// clearance is what a rollout keeps.
    pub standing: CostMap,
    /// The robot's radius, metres.
    pub robot_radius: f64,
    /// Distance kept from a walker's tracked point (the middle of its echoes), metres.
    pub keep: f64,
    /// The base's speeds now (measured): a rollout starts from them.
    pub motion: Motion,
    /// The base's limits: a rollout reaches each command at its accelerations
    /// ([`kinematics::step`]), and brakes at its deceleration.
    pub drive: Drive,
    /// The fastest candidate speed, m/s.
    pub top_speed: f64,
    /// The fastest candidate turn rate, rad/s.
    pub max_omega: f64,
    /// How uncertain a walker's tracked point is across the beam that heard it, metres per
    /// metre of range (the tangent of the sonar's half-angle): a walker `d` away may be this
    /// times `d` nearer to any point than where it is tracked.
    pub spread: f64,
}

/// How a rollout ends.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Braking {
    /// Braked to a stand after [`REACT_S`]: the next cycles decide again.
    AfterReacting,
    /// Never: the command kept up to [`ESCAPE_HORIZON_S`] (an escape, once nothing is safe).
    Never,
}

/// What every rollout from one pose starts from ([`Guard::from`]).
struct Start {
    pose: Isometry2<f64>,
    /// How much nearer than tracked each walker may be ([`Guard::spreads`]).
    spread: Vec<f64>,
    /// The least clearance from what stands a rollout may come to.
    floor: f64,
    /// The least distance to a walker now.
    walker_m: f64,
    /// The least distance to a walker a safe rollout keeps: [`Guard::keep`], or, with a walker
    /// nearer than that already, no less than now.
    needed: f64,
}

impl Start {
    /// Whether a rollout from here is safe: clear of what stands, and keeping `needed`.
    fn safe(&self, r: &Rollout) -> bool {
        r.static_ok && r.walker_m >= self.needed
    }
}

/// How a rollout went.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Rollout {
    /// The least distance to any walker.
    walker_m: f64,
    /// Whether it kept clear of what stands still.
    static_ok: bool,
}

impl Guard {
    /// The guard of a robot of `profile` moving at `motion` against `walkers`, over `standing`,
    /// picking speeds up to `top_speed` (capped by the profile's).
    pub fn new(
        walkers: Vec<(P2, V2)>,
        standing: CostMap,
        profile: &sparta_drivers::Profile,
        motion: Motion,
        top_speed: f64,
    ) -> Self {
        Guard {
            walkers,
            standing,
            robot_radius: profile.drive.robot_radius_m,
            keep: profile.drive.robot_radius_m + WALKER_KEEP_M,
            motion,
            drive: profile.drive.clone(),
            top_speed: top_speed.min(profile.drive.top_speed_mps),
            max_omega: profile.drive.max_omega_radps,
            spread: profile.sonar.beam_half_angle.tan(),
        }
    }

    /// Whether any walker is within [`RANGE_M`] of `here`.
    pub fn active(&self, here: P2) -> bool {
        self.walkers.iter().any(|(at, _)| (at - here).norm() < RANGE_M)
    }

    /// The command to send instead of (`v`, `omega`) for a robot at `pose` (module doc).
    pub fn filter(&self, pose: &Isometry2<f64>, v: f64, omega: f64) -> (f64, f64) {
        let from = self.from(pose);
        if self.safe_from(&from, v, omega) {
            return (v, omega);
        }
        let top = self.top_speed;
        let candidates: Vec<(f64, f64)> = SPEEDS
            .iter()
            .map(|s| s.clamp(-top, top))
            .flat_map(|s| TURNS.iter().map(move |t| (s, t * self.max_omega)).chain([(s, omega)]))
            .collect();
        let mut nearest: Option<(f64, (f64, f64))> = None;
        for &c in &candidates {
            if from.safe(&self.rollout_from(&from, c.0, c.1, Braking::AfterReacting)) {
                let d = (c.0 - v).abs() + 0.2 * (c.1 - omega).abs();
                if nearest.is_none_or(|(b, _)| d < b) {
                    nearest = Some((d, c));
                }
            }
        }
        if let Some((_, c)) = nearest {
            return c;
        }
        // None is safe: getting out of the way takes more than the next cycles, so each command
        // is taken as kept up — braked after half a second, backing off at 0.3 m/s looked as
        // good as driving out of the lane, and the robot swapped between the two while the
        // walker came on.
        let mut farthest: Option<(f64, (f64, f64))> = None;
        for &c in &candidates {
            let r = self.rollout_from(&from, c.0, c.1, Braking::Never);
            if r.static_ok && farthest.is_none_or(|(b, _)| r.walker_m > b) {
                farthest = Some((r.walker_m, c));
            }
        }
        farthest.map_or((0.0, 0.0), |(_, c)| c)
    }

    /// Whether (`v`, `omega`) is safe for a robot at `pose` (module doc); any command is, while
    /// no walker is within [`RANGE_M`].
    pub fn safe(&self, pose: &Isometry2<f64>, v: f64, omega: f64) -> bool {
        self.safe_from(&self.from(pose), v, omega)
    }

    /// [`Guard::safe`] from a start already worked out.
    fn safe_from(&self, from: &Start, v: f64, omega: f64) -> bool {
        !self.active(P2::from(from.pose.translation.vector))
            || from.safe(&self.rollout_from(from, v, omega, Braking::AfterReacting))
    }

    /// What every rollout from `pose` starts from ([`Start`]).
    fn from(&self, pose: &Isometry2<f64>) -> Start {
        let here = P2::from(pose.translation.vector);
        let spread = self.spreads(here);
        // Never nearer than it stands when already within the margin (a command a cycle, each a
        // little nearer, would walk it into the wall) — or than stopping now takes it, which no
        // command avoids.
        let floor = self
            .clearance_at(here)
            .min(self.robot_radius + STATIC_MARGIN_M)
            .min(self.stopping_clearance(pose))
            - FLOOR_SLACK_M;
        let walker_m = self.walker_distance(here, 0.0, &spread);
        Start { pose: *pose, spread, floor, walker_m, needed: self.keep.min(walker_m - 0.05) }
    }

    /// How much nearer than tracked each walker may be, seen from `here` ([`Guard::spread`]).
    fn spreads(&self, here: P2) -> Vec<f64> {
        self.walkers.iter().map(|(at, _)| self.spread * (at - here).norm()).collect()
    }

    /// The least distance from `p` to a walker at time `t` from now, each brought `spread` nearer.
    fn walker_distance(&self, p: P2, t: f64, spread: &[f64]) -> f64 {
        self.walkers
            .iter()
            .zip(spread)
            .map(|((at, vel), u)| (at + vel * t - p).norm() - u)
            .fold(f64::INFINITY, f64::min)
    }

    /// The clearance from what stands still at `p`: the cost map's distances (between cell
    /// centres) interpolated bilinearly between the centres round `p`, less half a cell (from an
    /// occupied cell's centre to its side). Continuous, so that a rollout creeping towards a wall
    /// within one cell shows it; 0 off the grid.
    fn clearance_at(&self, p: P2) -> f64 {
        let g = &self.standing.grid;
        let (fx, fy) = ((p.x - g.origin.x) / g.resolution - 0.5, (p.y - g.origin.y) / g.resolution - 0.5);
        let (i0, j0) = (fx.floor(), fy.floor());
        let inside =
            |i: f64, j: f64| i >= 0.0 && j >= 0.0 && (i as usize) < g.width && (j as usize) < g.height;
        if !(inside(i0, j0) && inside(i0 + 1.0, j0 + 1.0)) {
            return g.index_of(p).map_or(0.0, |k| (self.standing.clearance[k] - 0.5 * g.resolution).max(0.0));
        }
        let at = |di: usize, dj: usize| self.standing.clearance[g.index(i0 as usize + di, j0 as usize + dj)];
        let (tx, ty) = (fx - i0, fy - j0);
        let d = (1.0 - ty) * ((1.0 - tx) * at(0, 0) + tx * at(1, 0))
            + ty * ((1.0 - tx) * at(0, 1) + tx * at(1, 1));
        (d - 0.5 * g.resolution).max(0.0)
    }

    /// The least clearance from what stands while the base brakes to a stand from its speeds now.
    fn stopping_clearance(&self, pose: &Isometry2<f64>) -> f64 {
        let (mut at, mut motion) = (*pose, self.motion);
        let mut least = f64::INFINITY;
        // (Bounded: braking from the top speed takes about a second.)
        for _ in 0..100 {
            if motion.v == 0.0 || !motion.v.is_finite() {
                break;
            }
            let (m, next, _, _) = kinematics::step(&self.drive, at, motion, (0.0, 0.0), STEP_S);
            (at, motion) = (next, m);
            least = least.min(self.clearance_at(P2::from(at.translation.vector)));
        }
        least
    }

    /// Drive (`v`, `omega`) for [`REACT_S`], brake to a stand, hold to [`HORIZON_S`] — or, with
    /// [`Braking::Never`], drive it all the way to [`ESCAPE_HORIZON_S`]. From the speeds the base has
    /// now, within its accelerations: a command is a target, not a speed.
    #[cfg(test)]
    fn rollout(&self, pose: &Isometry2<f64>, v: f64, omega: f64, braking: Braking) -> Rollout {
        self.rollout_from(&self.from(pose), v, omega, braking)
    }

    /// [`Guard::rollout`] from a start already worked out: every candidate of one cycle starts
    /// from the same one.
    fn rollout_from(&self, from: &Start, v: f64, omega: f64, braking: Braking) -> Rollout {
        let (mut at, mut motion) = (from.pose, self.motion);
        let mut out = Rollout { walker_m: from.walker_m, static_ok: true };
        let horizon = match braking {
            Braking::AfterReacting => HORIZON_S,
            Braking::Never => ESCAPE_HORIZON_S,
        };
        let steps = (horizon / STEP_S).round() as usize;
        for n in 1..=steps {
            let t = n as f64 * STEP_S;
            let braking_now = t > REACT_S + 1e-9 && braking == Braking::AfterReacting;
            let target = if braking_now { (0.0, 0.0) } else { (v, omega) };
            let (m, next, ds, _) = kinematics::step(&self.drive, at, motion, target, STEP_S);
            (at, motion) = (next, m);
            let p = P2::from(at.translation.vector);
            if ds != 0.0 && self.clearance_at(p) < from.floor {
                out.static_ok = false;
            }
            out.walker_m = out.walker_m.min(self.walker_distance(p, t, &from.spread));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Open floor 6 m × 6 m at 0.1 m, walls all round.
    fn floor() -> CostMap {
        CostMap::new(&crate::fusion::grid::walled_square(60, 0.1), None, 0.38)
    }

    fn guard(walkers: &[(P2, V2)], standing: &CostMap) -> Guard {
        Guard {
            walkers: walkers.to_vec(),
            standing: standing.clone(),
            robot_radius: 0.38,
            keep: 0.53,
            motion: Motion::default(),
            drive: sparta_drivers::Profile::sparta().drive,
            top_speed: 0.85,
            max_omega: 1.57,
            spread: 0.0,
        }
    }

    fn pose(x: f64, y: f64, heading_deg: f64) -> Isometry2<f64> {
        Isometry2::new(nalgebra::Vector2::new(x, y), heading_deg.to_radians())
    }

    #[test]
    fn a_robot_driving_on_cannot_back_off_at_once() {
        let f = floor();
        // Someone walks west along y = 3 at 0.3 m/s, 1.3 m ahead of the robot's centre.
        let w = [(P2::new(3.3, 3.0), V2::new(-0.3, 0.0))];
        let at_rest = guard(&w, &f);
        let start = pose(2.0, 3.0, 0.0);
        // From a stand, backing at 0.3 m/s (0.5 m/s² for 0.5 s, to 0.25 m/s, then braked at
        // 1 m/s² in 0.1 s steps, trapezoids) takes the robot back 0.0625 + 0.0325 m; at 2 s the
        // walker is at x = 2.7, 0.795 m from it.
        let r = at_rest.rollout(&start, -0.3, 0.0, Braking::AfterReacting);
        assert!((r.walker_m - (0.7 + 0.0625 + 0.0325)).abs() < 1e-9, "{r:?}");
        assert!(at_rest.safe(&start, -0.3, 0.0));
        // Driving east at 0.7 m/s, the same command first brakes it to a stand 0.7²/2 = 0.245 m
        // on: at 2 s the walker is 0.455 m from it, inside the 0.53 m kept.
        let driving = Guard { motion: Motion { v: 0.7, omega: 0.0 }, ..at_rest };
        let r = driving.rollout(&start, -0.3, 0.0, Braking::AfterReacting);
        assert!((r.walker_m - (0.7 - 0.245)).abs() < 1e-9, "{r:?}");
        assert!(!driving.safe(&start, -0.3, 0.0));
    }

    #[test]
    fn stopping_is_never_unsafe_for_what_stopping_cannot_avoid() {
        let f = floor();
        // Driving west at 0.3 m/s, a little outside the static margin of the west wall: braking
        // takes it 0.045 m on, within the margin, as every command does. Stopping stays allowed
        // (a walker 2.5 m off puts the guard on), and driving on is not.
        let w = [(P2::new(3.0, 3.0), V2::zeros())];
        let gd = Guard { motion: Motion { v: 0.3, omega: 0.0 }, ..guard(&w, &f) };
        let start = pose(0.54, 3.0, 180.0);
        assert!(gd.active(P2::new(0.54, 3.0)));
        assert!(gd.safe(&start, 0.0, 0.0));
        assert!(!gd.safe(&start, 0.3, 0.0));
    }

    #[test]
    fn a_command_clear_of_every_walker_passes_unchanged() {
        let f = floor();
        // Walking away, 2 m ahead, slower than the robot brakes to.
        let w = [(P2::new(4.0, 3.0), V2::new(0.3, 0.0))];
        assert_eq!(guard(&w, &f).filter(&pose(2.0, 3.0, 0.0), 0.3, 0.0), (0.3, 0.0));
        // Nobody within range.
        let far = [(P2::new(5.5, 5.5), V2::new(-0.3, 0.0))];
        assert_eq!(guard(&far, &f).filter(&pose(1.0, 1.0, 0.0), 0.5, 0.2), (0.5, 0.2));
    }

    #[test]
    fn crossing_a_lane_as_someone_comes_along_it_the_robot_drives_on_across() {
        let f = floor();
        // Driving north at 0.5 m/s across the line y = 3 that someone walks west along at
        // 0.4 m/s, 1 m east of the robot: stopping (0.125 m on) leaves the robot in their way
        // (0.24 m from them in 2 s), and so does driving on at 0.5 m/s (0.42 m). Speeding up to
        // the top speed clears it.
        let w = [(P2::new(3.5, 3.0), V2::new(-0.4, 0.0))];
        let gd = Guard { motion: Motion { v: 0.5, omega: 0.0 }, ..guard(&w, &f) };
        let start = pose(2.5, 3.0, 90.0);
        assert!(!gd.safe(&start, 0.0, 0.0) && !gd.safe(&start, 0.5, 0.0));
        let (v, omega) = gd.filter(&start, 0.0, 0.0);
        assert!(v > 0.5, "({v}, {omega})");
        let r = gd.rollout(&start, v, omega, Braking::AfterReacting);
        assert!(r.static_ok && r.walker_m >= 0.53, "{r:?} for ({v}, {omega})");
    }

    #[test]
    fn a_walker_closing_from_behind_is_outrun() {
        let f = floor();
        // Driving east at 0.5 m/s, told to creep at 0.15 m/s, with someone walking east 0.9 m
        // behind at 0.4 m/s: the creep would be caught up; the guard keeps the robot going.
        let w = [(P2::new(1.6, 3.0), V2::new(0.4, 0.0))];
        let gd = Guard { motion: Motion { v: 0.5, omega: 0.0 }, ..guard(&w, &f) };
        let start = pose(2.5, 3.0, 0.0);
        assert!(
            gd.rollout(&start, 0.15, 0.0, Braking::AfterReacting).walker_m < 0.53,
            "the creep would be caught up"
        );
        let (v, omega) = gd.filter(&start, 0.15, 0.0);
        assert!(v >= 0.5, "({v}, {omega})");
        let r = gd.rollout(&start, v, omega, Braking::AfterReacting);
        assert!(r.static_ok && r.walker_m >= 0.53, "{r:?} for ({v}, {omega})");
    }

    #[test]
    fn a_walker_may_be_anywhere_across_the_beam_that_heard_it() {
        let f = floor();
        // Driving north at 0.3 m/s; someone tracked 0.8 m behind and 0.6 m to the side (1 m
        // away) walks north at 0.3 m/s. Stopped (0.045 m on), the robot has them 0.65 m from its
        // centre in 2 s, beyond the 0.53 m kept. Heard by a beam of half-angle 12.5°, they may be
        // 1 m · tan 12.5° = 0.22 m nearer — 0.43 m: not safe; driving on is.
        let w = [(P2::new(3.6, 2.2), V2::new(0.0, 0.3))];
        let start = pose(3.0, 3.0, 90.0);
        let sure = Guard { motion: Motion { v: 0.3, omega: 0.0 }, ..guard(&w, &f) };
        assert_eq!(sure.filter(&start, 0.0, 0.0), (0.0, 0.0), "passes clear of the tracked point");
        let unsure = Guard { spread: 12.5f64.to_radians().tan(), ..sure };
        let (v, omega) = unsure.filter(&start, 0.0, 0.0);
        assert_ne!((v, omega), (0.0, 0.0), "may pass within reach: the guard moves the robot");
        let r = unsure.rollout(&start, v, omega, Braking::AfterReacting);
        assert!(r.static_ok && r.walker_m >= 0.53, "{r:?} for ({v}, {omega})");
    }

    #[test]
    fn with_no_safe_way_the_escape_is_ranked_kept_up_not_braked() {
        let f = floor();
        // Crossing a lane diagonally (heading −35°), 0.25 m short of its line y = 3.1, as someone
        // walks west along it 1.2 m off at 0.37 m/s, heard by a beam of half-angle 12.5°; the
        // guard's top speed 0.5 m/s (cluttered_hall, hybrid seed 24). Nothing braked after half
        // a second is safe. The pick is the command that, kept up, keeps farthest from the
        // walker — ranked braked, the pick would keep 0.1 m less once kept up.
        let w = [(P2::new(3.2, 3.1), V2::new(-0.37, 0.0))];
        let gd = Guard { spread: 12.5f64.to_radians().tan(), top_speed: 0.5, ..guard(&w, &f) };
        let start = pose(2.0, 2.85, -35.0);
        let candidates: Vec<(f64, f64)> = SPEEDS
            .iter()
            .map(|s| s.clamp(-0.5, 0.5))
            .flat_map(|s| TURNS.iter().map(move |t| (s, t * 1.57)))
            .collect();
        assert!(candidates.iter().all(|c| !gd.safe(&start, c.0, c.1)), "nothing is safe here");
        let kept = |c: (f64, f64)| gd.rollout(&start, c.0, c.1, Braking::Never).walker_m;
        let braked = |c: (f64, f64)| gd.rollout(&start, c.0, c.1, Braking::AfterReacting).walker_m;
        let pick = gd.filter(&start, 0.0, 0.0);
        assert!(candidates.iter().all(|&c| kept(pick) >= kept(c)), "{pick:?}");
        let by_braking = candidates.iter().copied().max_by(|a, b| braked(*a).total_cmp(&braked(*b))).unwrap();
        assert!(
            kept(by_braking) < kept(pick) - 0.09,
            "{by_braking:?}: {} against {}",
            kept(by_braking),
            kept(pick)
        );
    }

    #[test]
    fn no_escape_runs_into_a_wall() {
        let f = floor();
        // Backed against the west wall (clearance 0.45 m), a walker coming straight at it along
        // y = 3: whatever the guard picks keeps off the wall.
        let w = [(P2::new(1.8, 3.0), V2::new(-0.4, 0.0))];
        let gd = guard(&w, &f);
        let start = pose(0.55, 3.0, 180.0);
        let (v, omega) = gd.filter(&start, 0.0, 0.0);
        assert!(gd.rollout(&start, v, omega, Braking::AfterReacting).static_ok, "({v}, {omega})");
    }

    #[test]
    fn within_the_margin_a_rollout_may_not_creep_nearer_a_wall() {
        let f = floor();
        let gd = guard(&[], &f);
        // Beside the west wall (its cells end at x = 0.1), 0.35 m from it: within radius +
        // margin already. Along the wall, or away from it, is clear of what stands ...
        let here = P2::new(0.45, 3.0);
        assert!((gd.clearance_at(here) - 0.35).abs() < 1e-9, "{}", gd.clearance_at(here));
        assert!(gd.rollout(&pose(0.45, 3.0, 90.0), 0.15, 0.0, Braking::AfterReacting).static_ok);
        assert!(gd.rollout(&pose(0.45, 3.0, 60.0), 0.15, 0.0, Braking::AfterReacting).static_ok);
        // ... but 10° towards it is not: 0.15 m/s for 0.5 s and braking comes 1.5 cm nearer,
        // inside the same 10 cm cell (a cell's distance alone would let it creep in, cycle by
        // cycle).
        assert!(!gd.rollout(&pose(0.45, 3.0, 100.0), 0.15, 0.0, Braking::AfterReacting).static_ok);
        // Between cell centres the clearance is interpolated.
        assert!((gd.clearance_at(P2::new(0.42, 3.0)) - 0.32).abs() < 1e-9);
    }
}
