//! Running a mission tree on the simulator: the SID loop with simulated time.
//!
//! Each cycle: the loop publishes the provided keys (`robot_pose`, `bumper`, `time_s`, `cycle_s`,
//! `goal_pose`), ticks the
//! tree once with the simulated robot attached, then ends the cycle — the simulator advances by
//! the cycle's μ (the sensors the tree fired, plus decision and ODF time, eq. 4.2) — and feeds
//! that μ to the next tick as `dt`.

use std::sync::Arc;
use std::time::Instant;

use sparta_behaviors::nav::PriorMap;
use sparta_behaviors::{Status, Value, ValueType};
use sparta_drivers::geometry::wrap_angle;
use sparta_drivers::sim::Sim;
use sparta_drivers::{DriveBase, Profile, World};

use crate::runtime::Mission;
use crate::tree::Program;
use crate::walker_tracking;

/// How to run.
#[derive(Debug, Clone)]
pub struct RunOptions {
    pub seed: u64,
    /// Stop with outcome "timeout" after this much simulated time.
    pub max_time_s: f64,
    /// Pace the run to the wall clock.
    pub realtime: bool,
    /// Initial blackboard values that replace the tree's own (by key name), e.g. to pin a
    /// sensor configuration level for a baseline.
    pub overrides: Vec<(String, Value)>,
    /// Where the world's moving obstacles are at mission time 0.
    pub walker_phase: WalkerPhase,
}

impl RunOptions {
    /// A run with `seed`, at most `max_time_s` simulated, not paced, no overrides, the walkers
    /// starting as the world file has them.
    pub fn new(seed: u64, max_time_s: f64) -> Self {
        Self { seed, max_time_s, realtime: false, overrides: Vec::new(), walker_phase: WalkerPhase::Written }
    }
}

/// Where the world's moving obstacles start their rounds.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum WalkerPhase {
    /// As the world file has them (`phase_s`, 0 by default: at the first waypoint).
    #[default]
    Written,
    /// Each at a point of its round drawn from the run's seed
    /// ([`World::with_random_walker_phases`]): the seeds then meet the walkers on different
    /// schedules, not one schedule with different sensor noise.
    Random,
}

/// The run summary (FORMATS.md `sparta run --json`).
#[derive(Debug, Clone, Default, serde::Serialize)]
pub struct RunReport {
    pub outcome: &'static str,
    pub sim_time_s: f64,
    pub sid_cycles: u64,
    pub distance_m: f64,
    pub mean_speed_mps: f64,
    pub top_speed_mps: f64,
    pub collisions: u32,
    pub min_clearance_m: f64,
    /// True pose against the docking pose (on the goal landmark's axis at `dock_distance`,
    /// facing it); `None` without a mission.
    pub final_position_error_m: Option<f64>,
    pub final_heading_error_deg: Option<f64>,
    /// The largest distance between the pose estimate the tree navigates by (dead reckoning as
    /// `localize` corrects it) and the true pose at any tick, metres.
    pub max_pose_error_m: f64,
    pub calibrations: u32,
    pub wall_time_s: f64,
    pub seed: u64,
    /// The speed law the tree's `assess` applied (`braking` or `seed`), if it ran.
    pub speed_law: Option<&'static str>,
    /// Why the run did not succeed: the last note of the final tick (a guard's reason, a leaf's
    /// error), or the time limit.
    pub reason: Option<String>,
    /// Whether a `navigate` drive ended in the target zone short of a goal the sensors showed cut
    /// off (the tree's `goal_blocked`), when the tree has that key.
    pub goal_blocked: Option<bool>,
    /// The first contact event: what the robot touched, where, when and how fast it was going.
    pub first_contact: Option<ContactReport>,
    /// How far off the true heading the walkers the tree acted on were, over every cycle
    /// ([`crate::walker_tracking`]); `None` when it tracked none near a moving obstacle.
    pub walker_heading_error: Option<crate::walker_tracking::HeadingErrors>,
    /// How many of the lanes the tree remembered lie on a path something walked
    /// ([`crate::walker_tracking::lane_accuracy`]); `None` when it remembered none.
    pub lanes: Option<crate::walker_tracking::LaneAccuracy>,
}

/// A contact event in the run summary.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ContactReport {
    pub time_s: f64,
    /// The robot's true centre [x, y], metres.
    pub position: [f64; 2],
    /// Its true forward speed just before, m/s (0: something reached it standing).
    pub robot_speed_mps: f64,
    /// `wall`, `known`, `unknown` or `moving`: the world file's list it is in.
    pub with: &'static str,
    /// Its index in that list (none for the wall).
    pub index: Option<usize>,
    /// For a moving obstacle: whether the tree was acting on it as a walker, since when, and
    /// how far off its heading was ([`walker_tracking::Sightings`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sighting: Option<walker_tracking::ContactSighting>,
}

impl ContactReport {
    fn from_contact(c: &sparta_drivers::sim::Contact, sightings: &walker_tracking::Sightings) -> Self {
        let with = c.with.list();
        let index = c.with.index();
        let sighting = match (with, index) {
            ("moving", Some(k)) => Some(sightings.at_contact(k, c.time_s)),
            _ => None,
        };
        Self {
            time_s: c.time_s,
            position: [c.position.x, c.position.y],
            robot_speed_mps: c.robot_speed_mps,
            with,
            index,
            sighting,
        }
    }
}

impl std::fmt::Display for ContactReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let what = match self.index {
            Some(i) => format!("{} obstacle {i}", self.with),
            None => self.with.to_owned(),
        };
        write!(
            f,
            "touched {what} at {:.1} s, robot at ({:.2}, {:.2}) going {:.2} m/s",
            self.time_s, self.position[0], self.position[1], self.robot_speed_mps
        )?;
        match self.sighting {
            Some(walker_tracking::ContactSighting { tracked_for_s: Some(s), heading_error_deg, .. }) => {
                write!(f, "; tracked for {s:.1} s")?;
                match heading_error_deg {
                    Some(e) => write!(f, ", heading {e:.0}° off"),
                    None => Ok(()),
                }
            }
            Some(_) => write!(f, "; not tracked"),
            None => Ok(()),
        }
    }
}

/// Publish the keys the tick loop provides, where the tree uses them.
pub fn publish(mission: &mut Mission, robot: &mut dyn sparta_drivers::Robot, now: f64, cycle_s: f64) {
    let layout = mission.blackboard().layout().clone();
    // One odometry reading serves every key (on a robot each reading is a round trip to the board).
    let odometry = robot.drive().odometry().ok();
    if let (Some(k), Some(o)) = (layout.key("robot_pose"), &odometry) {
        let p = mission.shared().pose(&o.pose);
        mission
            .blackboard_mut()
            .set(k, Value::Numbers(vec![p.translation.vector.x, p.translation.vector.y, p.rotation.angle()]));
    }
    if let Some(k) = layout.key("bumper")
        && let Ok(b) = robot.bumpers().pressed()
    {
        mission.blackboard_mut().set(k, Value::Bool(b.any()));
    }
    if let Some(k) = layout.key("time_s") {
        mission.blackboard_mut().set(k, Value::Float(now));
    }
    if let Some(k) = layout.key("cycle_s") {
        mission.blackboard_mut().set(k, Value::Float(cycle_s));
    }
    let goal = mission.shared().prior.as_ref().and_then(|p| p.goal());
    let leg = mission.shared().current_leg().map(|l| l.pose);
    let estimate = odometry.as_ref().map(|o| mission.shared().pose(&o.pose));
    for (pose_key, distance_key, pose) in
        [("goal_pose", "goal_distance_m", goal), ("leg_pose", "leg_distance_m", leg)]
    {
        let Some(pose) = pose else { continue };
        if let Some(k) = layout.key(pose_key) {
            let v = vec![pose.translation.vector.x, pose.translation.vector.y, pose.rotation.angle()];
            mission.blackboard_mut().set(k, Value::Numbers(v));
        }
        if let (Some(k), Some(p)) = (layout.key(distance_key), estimate) {
            let d = (p.translation.vector - pose.translation.vector).norm();
            mission.blackboard_mut().set(k, Value::Float(d));
        }
    }
    if let (Some(k), Some(o)) = (layout.key("leg_zone_m"), &odometry) {
        let profile = robot.profile();
        let shared = mission.shared();
        let region = sparta_behaviors::hybrid::zone::CalibrationRegion::of_profile(profile);
        if let Some(zone) = shared.leg_zone(&region, shared.position_sd(profile, o.distance_m)) {
            mission.blackboard_mut().set(k, Value::Float(zone.radius_m));
        }
    }
    if let Some(k) = layout.key("last_leg") {
        let last = mission.shared().on_last_leg();
        mission.blackboard_mut().set(k, Value::Bool(last));
    }
}

/// Apply `overrides` to the mission's blackboard: each must name a key of the tree, with a value
/// of its type (an integer is accepted for a number).
pub fn apply_overrides(mission: &mut Mission, overrides: &[(String, Value)]) -> Result<(), String> {
    let layout = mission.blackboard().layout().clone();
    for (name, value) in overrides {
        let Some(k) = layout.key(name) else {
            return Err(format!("the tree has no blackboard key `{name}`"));
        };
        let want = layout.value_type(k);
        let value = match (want, value) {
            (ValueType::Float, Value::Int(i)) => Value::Float(*i as f64),
            (w, v) if w.accepts(v.value_type()) => v.clone(),
            (w, v) => return Err(format!("`{name}` is {w} in the tree, not {}", v.value_type())),
        };
        mission.blackboard_mut().set(k, value);
    }
    Ok(())
}

/// Run `program` in `world` until the tree finishes or time runs out. `on_tick` sees the mission
/// and the simulator after every tick (for traces and logs).
pub fn run(
    program: Arc<Program>,
    world: World,
    profile: Profile,
    opts: &RunOptions,
    mut on_tick: impl FnMut(&Mission, &Sim),
) -> Result<RunReport, String> {
    let wall = Instant::now();
    let mut mission = Mission::new(program)?;
    apply_overrides(&mut mission, &opts.overrides)?;
    mission.shared_mut().prior = Some(PriorMap::from_world(&world));
    let world = match opts.walker_phase {
        WalkerPhase::Written => world,
        WalkerPhase::Random => world.with_random_walker_phases(opts.seed),
    };
    let mut sim = Sim::new(world, profile, opts.seed);
    let mut dt = 0.0;
    let mut max_pose_error_m: f64 = 0.0;
    let mut heading_errors = Vec::new();
    // How the robot saw each moving obstacle, up to the first contact (no further: the contact
    // happens while the last cycle's command is driven, so the cycles after it do not count).
    let mut sightings = walker_tracking::Sightings::default();
    let status = loop {
        let now = sim.time();
        publish(&mut mission, &mut sim, now, dt);
        mission.shared_mut().walkers_seen.clear();
        let status = mission.tick_on(dt, Some(&mut sim));
        max_pose_error_m = max_pose_error_m.max(pose_error(&mission, &sim));
        let seen = &mission.shared().walkers_seen;
        if !seen.is_empty() {
            let truth = walker_tracking::true_walkers(&sim.world().moving_obstacles, now);
            heading_errors.extend(walker_tracking::heading_errors(seen, &truth));
            if sim.stats().first_contact.is_none() {
                sightings.update(now, seen, &truth);
            }
        }
        on_tick(&mission, &sim);
        if status.is_done() {
            break status;
        }
        if sim.time() >= opts.max_time_s {
            mission.halt_all_on(Some(&mut sim));
            break Status::Running;
        }
        dt = sim.end_cycle();
        if opts.realtime {
            let ahead = sim.time() - wall.elapsed().as_secs_f64();
            if ahead > 0.0 {
                std::thread::sleep(std::time::Duration::from_secs_f64(ahead));
            }
        }
    };
    let _ = sim.stop();
    let stats = sim.stats();
    let (pos_err, head_err) = match sim
        .world()
        .mission
        .as_ref()
        .and_then(|m| sim.world().landmark(&m.goal_landmark).map(|l| (l, m)))
    {
        Some((landmark, m)) => {
            let dock = landmark.docking_pose(m.dock_distance);
            let truth = sim.true_pose();
            let e = (truth.translation.vector - dock.translation.vector).norm();
            let h = wrap_angle(truth.rotation.angle() - dock.rotation.angle()).to_degrees();
            (Some(e), Some(h.abs()))
        }
        None => (None, None),
    };
    let t = sim.time();
    let reason = reason(&mission, status, opts.max_time_s);
    let goal_blocked = mission
        .blackboard()
        .layout()
        .key("goal_blocked")
        .map(|k| matches!(mission.blackboard().get(k), Some(Value::Bool(true))));
    Ok(RunReport {
        outcome: outcome(status),
        sim_time_s: t,
        sid_cycles: mission.ticks(),
        distance_m: stats.distance_m,
        mean_speed_mps: if t > 0.0 { stats.distance_m / t } else { 0.0 },
        top_speed_mps: stats.top_speed_mps,
        collisions: stats.collisions,
        min_clearance_m: stats.min_clearance_m,
        first_contact: stats.first_contact.as_ref().map(|c| ContactReport::from_contact(c, &sightings)),
        walker_heading_error: walker_tracking::HeadingErrors::of(heading_errors),
        lanes: walker_tracking::lane_accuracy(&mission.shared().lanes.points, &sim.world().moving_obstacles),
        final_position_error_m: pos_err,
        final_heading_error_deg: head_err,
        max_pose_error_m,
        calibrations: mission.shared().calibrations,
        wall_time_s: wall.elapsed().as_secs_f64(),
        seed: opts.seed,
        speed_law: mission.shared().speed_law.map(|l| l.as_str()),
        reason,
        goal_blocked,
    })
}

/// A run's `outcome` key: how the tree ended (still running = the time limit came first).
pub fn outcome(status: Status) -> &'static str {
    match status {
        Status::Success => "success",
        Status::Failure => "failure",
        Status::Running => "timeout",
    }
}

/// Why a run did not succeed: the tree's last note, or the time limit of `max_time_s`.
pub fn reason(mission: &Mission, status: Status, max_time_s: f64) -> Option<String> {
    match status {
        Status::Success => None,
        Status::Failure => Some(
            mission.trace().notes.last().map_or_else(|| "the tree failed".to_owned(), |(_, n)| n.clone()),
        ),
        Status::Running => Some(format!("time limit of {max_time_s} s reached")),
    }
}

/// The pose estimate the tree navigates by: the simulator's dead reckoning as `localize` has
/// corrected it.
pub fn believed_pose(mission: &Mission, sim: &Sim) -> nalgebra::Isometry2<f64> {
    mission.shared().pose(&sim.estimated_pose())
}

/// How far [`believed_pose`] is from the truth, metres.
fn pose_error(mission: &Mission, sim: &Sim) -> f64 {
    (believed_pose(mission, sim).translation.vector - sim.true_pose().translation.vector).norm()
}

#[cfg(test)]
mod tests {
    use super::*;
    use sparta_drivers::geometry::{P2, V2};
    use sparta_drivers::sim::{Contact, Touched};

    #[test]
    fn a_contact_reads_as_the_world_files_list_and_index() {
        let c = Contact {
            time_s: 26.44,
            position: P2::new(10.341, 5.56),
            robot_speed_mps: 0.27,
            with: Touched::Moving(0),
        };
        let unseen = walker_tracking::Sightings::default();
        let r = ContactReport::from_contact(&c, &unseen);
        assert_eq!((r.with, r.index), ("moving", Some(0)));
        assert_eq!(
            r.to_string(),
            "touched moving obstacle 0 at 26.4 s, robot at (10.34, 5.56) going 0.27 m/s; not tracked"
        );
        // Tracked from 24.0 s, 0.3 m off, heading 30° off.
        let mut seen = walker_tracking::Sightings::default();
        let (q, u) = (P2::new(10.0, 6.0), V2::new(0.0, -0.4));
        let v = V2::new(0.2, -0.2 * 3f64.sqrt());
        for t in [24.0, 25.0, 26.0] {
            seen.update(t, &[(q + V2::new(0.3, 0.0), v)], &[(q, u)]);
        }
        let r = ContactReport::from_contact(&c, &seen);
        assert!(r.to_string().ends_with("; tracked for 2.4 s, heading 30° off"), "{r}");
        let wall = ContactReport::from_contact(&Contact { with: Touched::Wall, ..c }, &seen);
        assert_eq!((wall.with, wall.index, wall.sighting), ("wall", None, None));
        assert!(wall.to_string().starts_with("touched wall at 26.4 s"), "{wall}");
    }
}
