//! Running a mission tree on the simulator: the SID loop with simulated time.
//!
//! Each cycle: the loop publishes the provided keys (`robot_pose`, `bumper`, `time_s`), ticks the
//! tree once with the simulated robot attached, then ends the cycle — the simulator advances by
//! the cycle's μ (the sensors the tree fired, plus decision and ODF time, eq. 4.2) — and feeds
//! that μ to the next tick as `dt`.

use std::sync::Arc;
use std::time::Instant;

use sparta_behaviors::{Status, Value};
use sparta_drivers::geometry::wrap_angle;
use sparta_drivers::sim::Sim;
use sparta_drivers::{DriveBase, Profile, World};

use crate::runtime::Mission;
use crate::tree::Program;

/// How to run.
#[derive(Debug, Clone)]
pub struct RunOptions {
    pub seed: u64,
    /// Stop with outcome "timeout" after this much simulated time.
    pub max_time_s: f64,
    /// Pace the run to the wall clock.
    pub realtime: bool,
}

/// The run summary (FORMATS.md `sparta run --json`).
#[derive(Debug, Clone, serde::Serialize)]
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
    pub calibrations: u32,
    pub wall_time_s: f64,
    pub seed: u64,
}

/// Publish the keys the tick loop provides, where the tree uses them.
pub fn publish(mission: &mut Mission, robot: &mut dyn sparta_drivers::Robot, now: f64) {
    let layout = mission.blackboard().layout().clone();
    if let Some(k) = layout.key("robot_pose")
        && let Ok(o) = robot.drive().odometry()
    {
        let p = o.pose;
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
    let mut sim = Sim::new(world, profile, opts.seed);
    let mut dt = 0.0;
    let status = loop {
        let now = sim.time();
        publish(&mut mission, &mut sim, now);
        let status = mission.tick_on(dt, Some(&mut sim));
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
    Ok(RunReport {
        outcome: match status {
            Status::Success => "success",
            Status::Failure => "failure",
            Status::Running => "timeout",
        },
        sim_time_s: t,
        sid_cycles: mission.ticks(),
        distance_m: stats.distance_m,
        mean_speed_mps: if t > 0.0 { stats.distance_m / t } else { 0.0 },
        top_speed_mps: stats.top_speed_mps,
        collisions: stats.collisions,
        min_clearance_m: stats.min_clearance_m,
        final_position_error_m: pos_err,
        final_heading_error_deg: head_err,
        calibrations: 0,
        wall_time_s: wall.elapsed().as_secs_f64(),
        seed: opts.seed,
    })
}
