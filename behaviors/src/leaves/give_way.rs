//! `give_way`: keep out of people's way while the robot works in one place — calibrating at a
//! landmark, lining up on its axis, servoing to the dock — where `navigate`, which steps aside
//! for walkers on its own, is not running. A simulated (or a distracted) person does not step
//! aside, and a docking axis can cross a walker's lane.
//!
//! Every cycle the leaf takes the echoes nothing settled explains (`sense` and `fuse` must run
//! in the same cycle), tracks them (a walker on a lane seen walked before is turned to walk
//! along it, [`crate::nav::lanes`]), and asks the walker [`Guard`] whether standing still keeps
//! every walker at the robot's radius + 0.15 m over the next 2 s. If it does, the leaf succeeds
//! without commanding anything — in a `reactive_sequence`, the work after it goes on. If not, it
//! drives the guard's nearest safe command (out of the lane, never nearer anything standing than
//! the robot is) and stays running: the work after it is halted, and starts afresh once the way
//! is clear.

use crate::fusion::Grid;
use crate::leaf::{Leaf, LeafKind, LeafSpec, TickCtx};
use crate::leaves::motion::{fail, stop};
use crate::leaves::navigate::GUARD_MIN_TOP_MPS;
use crate::nav::guard::WALKER_KEEP_M;
use crate::nav::movers::MoverTracker;
use crate::nav::{CostMap, Guard};
use crate::status::Status;
use sparta_drivers::geometry::P2;

/// Cell side of the map the guard's static clearance is taken on, metres (as `navigate` plans).
const STANDING_RESOLUTION_M: f64 = 0.1;

pub fn specs() -> Vec<LeafSpec> {
    vec![LeafSpec {
        name: "give_way",
        kind: LeafKind::Action,
        doc: "Keeps the robot out of the way of people walking by while it works in one place \
              (calibrating, docking): succeeds at once while standing still keeps every tracked \
              walker at the robot's radius + 0.15 m for the next 2 s; otherwise steps out of the \
              way (the walker guard's nearest safe command) and runs. Needs `sense` and `fuse` in \
              the same cycle; put it first in a `reactive_sequence` before the work it guards.",
        params: &[],
        reads: &[],
        writes: &[],
        factory: |_| Ok(Box::new(GiveWay::default())),
    }]
}

#[derive(Default)]
struct GiveWay {
    tracker: MoverTracker,
    /// The fused scan the tracker last took (a cycle without a new scan adds nothing).
    scan: Option<u64>,
    /// Stepping aside: the base is under this leaf's command.
    moving: bool,
}

impl GiveWay {
    /// Stand clear: stop the base if this leaf moved it, and let the work go on.
    fn clear(&mut self, ctx: &mut TickCtx<'_>) -> Status {
        if std::mem::take(&mut self.moving)
            && let Some(robot) = ctx.robot()
            && let Err(e) = robot.drive().stop()
        {
            return fail(ctx, e);
        }
        Status::Success
    }
}

impl Leaf for GiveWay {
    fn tick(&mut self, ctx: &mut TickCtx<'_>) -> Status {
        let Some(robot) = ctx.robot() else { return Status::Failure };
        let profile = robot.profile().clone();
        let odometry = match robot.drive().odometry() {
            Ok(o) => o,
            Err(e) => return fail(ctx, e),
        };
        let pose = ctx.shared.pose(&odometry.pose);
        let stamp = ctx.shared.scans_fused;
        let Some(map) = ctx.shared.nav_map() else {
            ctx.say(super::NO_MAP);
            return Status::Failure;
        };
        let resolution = map.resolution;
        if self.scan != Some(stamp) {
            self.scan = Some(stamp);
            self.tracker.update(ctx.now, ctx.shared.new_movers());
        }
        // On a lane seen walked before, a walker walks along it ([`crate::nav::lanes`]).
        let (walkers, _) = ctx.shared.walkers_on_lanes(&self.tracker, ctx.now);
        ctx.shared.walkers_seen.clone_from(&walkers);
        if walkers.is_empty() {
            return self.clear(ctx);
        }
        // What stands, for the guard's static clearance: only with someone to give way to.
        let Some(map) = ctx.shared.nav_map() else {
            ctx.say(super::NO_MAP);
            return Status::Failure;
        };
        let factor = (STANDING_RESOLUTION_M / resolution).round().max(1.0) as usize;
        let standing: Grid = map.coarsened_max(factor);
        let standing = CostMap::new(&standing, None, profile.drive.robot_radius_m + WALKER_KEEP_M);
        let guard = Guard::new(walkers, standing, &profile, odometry.motion(), GUARD_MIN_TOP_MPS);
        if guard.safe(&pose, 0.0, 0.0) {
            return self.clear(ctx);
        }
        // Out of the way; with no safe way, where the walkers keep farthest (standing, maybe).
        let (v, omega) = guard.filter(&pose, 0.0, 0.0);
        let here = P2::from(pose.translation.vector);
        if let Some((at, _)) =
            guard.walkers.iter().min_by(|a, b| (a.0 - here).norm().total_cmp(&(b.0 - here).norm()))
        {
            ctx.say(format!(
                "giving way to someone walking by {:.2} m off, at ({:.2}, {:.2})",
                (at - here).norm(),
                at.x,
                at.y
            ));
        }
        let Some(robot) = ctx.robot() else { return Status::Failure };
        match robot.drive().command(v, omega) {
            Ok(()) => {
                self.moving = true;
                Status::Running
            }
            Err(e) => fail(ctx, e),
        }
    }

    fn halt(&mut self, robot: Option<&mut dyn sparta_drivers::Robot>) {
        if std::mem::take(&mut self.moving) {
            stop(robot);
        }
    }
}
