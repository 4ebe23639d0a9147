//! The navigation leaf: on-line obstacle avoidance and path following by dead reckoning. Every
//! SID cycle it re-plans with A* on a cost map of the navigation map (fused sensing plus the
//! prior map, inflated by the robot's radius) and follows the path by pure pursuit at the speed
//! the tree gives it; at the goal it turns to the goal heading.
//!
//! **When dead reckoning puts the goal out of reach.** The goal is a pose in the world frame and
//! the robot only knows its own pose by odometry (15–20 % of distance travelled on SPARTA, SPEC
//! §5). When the robot has overshot in truth, the sensors show the goal wall *before* the
//! estimated goal: the goal lies inside what the robot senses, or behind it. Within the
//! dead-reckoning uncertainty σ = e·(distance driven) of the goal such a goal cannot be told
//! from the robot being where it thinks the goal is, so the leaf stops and succeeds there (the
//! target zone of SPEC §5; vision-based approach takes over from it), writing
//! `goal_blocked = true` and saying how far short it stopped. Farther away it keeps trying.

use nalgebra::Isometry2;
use sparta_drivers::Robot;
use sparta_drivers::geometry::{P2, wrap_angle};

use crate::ans::free_range;
use crate::blackboard::{Key, Value, ValueType};
use crate::fusion::Grid;
use crate::leaf::{Args, Input, KeySpec, Leaf, LeafKind, LeafSpec, Literal, ParamDir, ParamSpec, TickCtx};
use crate::nav::costmap::OCCUPIED;
use crate::nav::{CostMap, lookahead_point, plan, steer};
use crate::status::Status;

/// Turn gain at the goal (1/s per radian of heading error).
const TURN_GAIN: f64 = 2.0;
/// The robot counts as standing below this speed, m/s.
const SETTLED_MPS: f64 = 0.02;
/// Below this speed the robot turns on the spot towards the path instead of creeping.
const MIN_SPEED_MPS: f64 = 0.15;
/// ... when the path lies more than this off the heading.
const TURN_FIRST_RAD: f64 = 10.0 * std::f64::consts::PI / 180.0;
/// Inside an obstacle's clearance with the path more than this off the heading, back off...
const BACK_OFF_RAD: f64 = 120.0 * std::f64::consts::PI / 180.0;
/// ... at up to this speed.
const BACK_OFF_MPS: f64 = 0.3;
/// How long the robot is given to react to something that moved in: the robot keeps V_obs times
/// this farther away from it.
const MOVER_REACTION_S: f64 = 0.3;
/// A mover this close makes a robot inside an obstacle's clearance get out of the way rather
/// than turn on the spot.
const MOVER_CLOSE_M: f64 = 1.5;
/// How far ahead a mover's path is kept clear of, and at what spacing, seconds.
const PREDICT_S: f64 = 2.0;
const PREDICT_STEP_S: f64 = 0.25;
/// The planned path may be this much longer than the straight line before the goal counts as
/// cut off (with [`DETOUR_SLACK_M`]): a path around the whole obstacle the goal is behind.
const DETOUR_FACTOR: f64 = 1.5;
const DETOUR_SLACK_M: f64 = 1.0;

const fn param(
    name: &'static str,
    ty: ValueType,
    unit: &'static str,
    default: Option<Literal>,
    doc: &'static str,
) -> ParamSpec {
    ParamSpec { name, dir: ParamDir::In, ty, unit, default, doc }
}

/// The specs of the navigation leaves.
pub fn specs() -> Vec<LeafSpec> {
    vec![LeafSpec {
        name: "navigate",
        kind: LeafKind::Action,
        doc: "Drives to the pose `goal` ([x m, y m, heading rad]) by dead reckoning, avoiding \
              obstacles on line: each cycle it plans with A* on the navigation map (`fuse`'s map \
              with the prior map burnt in) inflated by the robot radius plus `clearance_m`, and \
              follows the path by pure pursuit at `speed_mps`, capped by `max_speed_mps` and the \
              profile's top speed, slowing for turns and to stop at the goal. Within `tolerance_m` it turns \
              to the goal heading and succeeds. A goal the sensors show cut off, within \
              `zone_sigmas` σ of dead-reckoning uncertainty, ends the drive there: success with \
              `goal_blocked`. Fails when no path opens for `patience_s`, without a map, or if the \
              base fails; stops the base when halted.",
        params: &const {
            [
                param("goal", ValueType::Numbers, "", None, "goal pose [x m, y m, heading rad]"),
                param(
                    "speed_mps",
                    ValueType::Float,
                    "m/s",
                    Some(Literal::Float(0.5)),
                    "speed (the safe speed)",
                ),
                param(
                    "max_speed_mps",
                    ValueType::Float,
                    "m/s",
                    Some(Literal::Float(f64::INFINITY)),
                    "a cap on `speed_mps` (the tree's rules)",
                ),
                param("tolerance_m", ValueType::Float, "m", Some(Literal::Float(0.1)), "goal radius"),
                param(
                    "heading_tolerance_deg",
                    ValueType::Float,
                    "°",
                    Some(Literal::Float(2.0)),
                    "goal heading tolerance",
                ),
                param(
                    "clearance_m",
                    ValueType::Float,
                    "m",
                    Some(Literal::Float(0.15)),
                    "margin kept beyond the robot radius",
                ),
                param(
                    "lookahead_m",
                    ValueType::Float,
                    "m",
                    Some(Literal::Float(0.5)),
                    "pure-pursuit lookahead",
                ),
                param(
                    "plan_resolution_m",
                    ValueType::Float,
                    "m",
                    Some(Literal::Float(0.1)),
                    "planning cell side (a multiple of the map's)",
                ),
                param(
                    "horizon_m",
                    ValueType::Float,
                    "m",
                    Some(Literal::Float(2.0)),
                    "sensed obstacles count within this of the robot; 0: the sonar range",
                ),
                param(
                    "zone_sigmas",
                    ValueType::Float,
                    "",
                    Some(Literal::Float(1.0)),
                    "target zone radius in σ of dead reckoning; 0 never stops short",
                ),
                param(
                    "patience_s",
                    ValueType::Float,
                    "s",
                    Some(Literal::Float(120.0)),
                    "how long to wait for a path to open",
                ),
            ]
        },
        reads: &[],
        writes: &[
            KeySpec { name: "goal_distance_m", ty: ValueType::Float, doc: "estimated distance to the goal" },
            KeySpec { name: "path_length_m", ty: ValueType::Float, doc: "length of the current plan" },
            KeySpec {
                name: "goal_blocked",
                ty: ValueType::Bool,
                doc: "the drive ended in the target zone short of a goal the sensors show cut off",
            },
        ],
        factory: |args: &Args| {
            Ok(Box::new(Navigate {
                goal: args.input("goal")?,
                speed: args.input("speed_mps")?,
                max_speed: args.input("max_speed_mps")?,
                tolerance: args.input("tolerance_m")?,
                heading_tolerance: args.input("heading_tolerance_deg")?,
                clearance: args.input("clearance_m")?,
                lookahead: args.input("lookahead_m")?,
                plan_resolution: args.input("plan_resolution_m")?,
                horizon: args.input("horizon_m")?,
                zone_sigmas: args.input("zone_sigmas")?,
                patience: args.input("patience_s")?,
                keys: Keys {
                    goal_distance: args.fixed_key("goal_distance_m")?,
                    path_length: args.fixed_key("path_length_m")?,
                    blocked: args.fixed_key("goal_blocked")?,
                },
                state: State::default(),
                tracker: Default::default(),
            }))
        },
    }]
}

struct Keys {
    goal_distance: Key,
    path_length: Key,
    blocked: Key,
}

/// Progress of one drive.
#[derive(Default)]
struct State {
    /// At the goal position, turning to its heading.
    turning: bool,
    /// Seconds without a path.
    no_path_s: f64,
}

struct Navigate {
    goal: Input,
    speed: Input,
    max_speed: Input,
    tolerance: Input,
    heading_tolerance: Input,
    clearance: Input,
    lookahead: Input,
    plan_resolution: Input,
    horizon: Input,
    zone_sigmas: Input,
    patience: Input,
    keys: Keys,
    state: State,
    tracker: crate::nav::movers::MoverTracker,
}

/// The numeric parameters of one tick, checked.
struct Params {
    goal: Isometry2<f64>,
    speed: f64,
    tolerance: f64,
    heading_tolerance: f64,
    clearance: f64,
    lookahead: f64,
    plan_resolution: f64,
    horizon: f64,
    zone_sigmas: f64,
    patience: f64,
}

impl Navigate {
    fn params(&self, ctx: &TickCtx<'_>) -> Result<Params, String> {
        let goal = match self.goal.get(ctx.bb) {
            Some(Value::Numbers(v)) if v.len() == 3 && v.iter().all(|x| x.is_finite()) => {
                Isometry2::new(nalgebra::Vector2::new(v[0], v[1]), v[2])
            }
            Some(_) => return Err("`goal` must be three numbers [x m, y m, heading rad]".into()),
            None => return Err("`goal` is not set (is there a mission?)".into()),
        };
        let num = |i: &Input, name: &str, ok: fn(f64) -> bool| {
            i.f64(ctx.bb)
                .filter(|x| x.is_finite() && ok(*x))
                .ok_or_else(|| format!("`{name}` is out of range"))
        };
        Ok(Params {
            goal,
            speed: num(&self.speed, "speed_mps", |x| x >= 0.0)?.min(
                self.max_speed.f64(ctx.bb).filter(|x| *x >= 0.0).ok_or("`max_speed_mps` is out of range")?,
            ),
            tolerance: num(&self.tolerance, "tolerance_m", |x| x > 0.0)?,
            heading_tolerance: num(&self.heading_tolerance, "heading_tolerance_deg", |x| x > 0.0)?
                .to_radians(),
            clearance: num(&self.clearance, "clearance_m", |x| x >= 0.0)?,
            lookahead: num(&self.lookahead, "lookahead_m", |x| x > 0.0)?,
            plan_resolution: num(&self.plan_resolution, "plan_resolution_m", |x| x > 0.0)?,
            horizon: num(&self.horizon, "horizon_m", |x| x >= 0.0)?,
            zone_sigmas: num(&self.zone_sigmas, "zone_sigmas", |x| x >= 0.0)?,
            patience: num(&self.patience, "patience_s", |x| x >= 0.0)?,
        })
    }

    fn finish(&mut self, ctx: &mut TickCtx<'_>, status: Status) -> Status {
        self.state = State::default();
        if let Some(robot) = ctx.robot()
            && let Err(e) = robot.drive().stop()
        {
            ctx.say(e.to_string());
            return Status::Failure;
        }
        status
    }
}

impl Leaf for Navigate {
    fn tick(&mut self, ctx: &mut TickCtx<'_>) -> Status {
        if !ctx.resumed {
            self.state = State::default();
        }
        let p = match self.params(ctx) {
            Ok(p) => p,
            Err(e) => {
                ctx.say(e);
                return self.finish(ctx, Status::Failure);
            }
        };
        let dt = ctx.dt;
        let Some(robot) = ctx.robot() else { return Status::Failure };
        let odo = match robot.drive().odometry() {
            Ok(o) => o,
            Err(e) => {
                ctx.say(e.to_string());
                return self.finish(ctx, Status::Failure);
            }
        };
        let profile = robot.profile().clone();
        let pose = ctx.shared.pose(&odo.pose);
        let here = P2::from(pose.translation.vector);
        let goal_at = P2::from(p.goal.translation.vector);
        let to_goal = (goal_at - here).norm();
        ctx.bb.set(self.keys.goal_distance, Value::Float(to_goal));
        ctx.bb.set(self.keys.blocked, Value::Bool(false));

        // At the goal position: turn to its heading. Coasting out of the tolerance (the last
        // command held for a whole cycle) sends the robot back to the approach.
        if self.state.turning && to_goal > p.tolerance {
            self.state.turning = false;
        }
        if self.state.turning || to_goal <= p.tolerance {
            self.state.turning = true;
            ctx.bb.set(self.keys.path_length, Value::Float(0.0));
            let err = wrap_angle(p.goal.rotation.angle() - pose.rotation.angle());
            if err.abs() <= p.heading_tolerance && odo.v_mps.abs() < SETTLED_MPS {
                return self.finish(ctx, Status::Success);
            }
            let omega =
                (TURN_GAIN * err).clamp(-profile.drive.max_omega_radps, profile.drive.max_omega_radps);
            return command(self, ctx, 0.0, omega);
        }

        let Some((map, prior)) = ctx.shared.nav_and_prior() else {
            ctx.say("no navigation map: run `sense` and `fuse` first");
            return self.finish(ctx, Status::Failure);
        };
        let horizon = if p.horizon > 0.0 { p.horizon } else { profile.sonar.max_range_m };
        let factor = (p.plan_resolution / map.resolution).round().max(1.0) as usize;
        let coarse: Grid = within_horizon(map, prior, here, horizon).coarsened_max(factor);
        let mut cost = CostMap::new(&coarse, None, profile.drive.robot_radius_m + p.clearance);
        // Something that moved in may come V_obs closer while the robot reacts.
        let extra = profile.v_obs_mps * MOVER_REACTION_S;
        let mover_close = ctx.shared.movers().any(|m| (m - here).norm() < MOVER_CLOSE_M);
        // Where what walks will be: keep away from its path over the next seconds too.
        let fresh: Vec<P2> = ctx.shared.new_movers().collect();
        self.tracker.update(ctx.now, &fresh);
        for m in self.tracker.predicted(ctx.now, PREDICT_S, PREDICT_STEP_S) {
            cost.keep_away(m, extra);
        }
        for m in ctx.shared.movers() {
            cost.keep_away(m, extra);
        }
        let path = plan(&cost, here, goal_at);
        let path_length = path.as_deref().map_or(f64::INFINITY, length);
        ctx.bb.set(
            self.keys.path_length,
            Value::Float(if path_length.is_finite() { path_length } else { -1.0 }),
        );

        // Cut off: no path, a goal inside an obstacle's clearance, or only a long way round.
        let goal_free = coarse.cell_of(goal_at).is_some_and(|(i, j)| cost.free(coarse.index(i, j)));
        let end_reached = path.as_ref().is_some_and(|pts| {
            pts.last().is_some_and(|e| (e - here).norm() <= p.tolerance.max(coarse.resolution * 1.5))
        });
        let cut_off = path.is_none()
            || (!goal_free && end_reached)
            || path_length > DETOUR_FACTOR * to_goal + DETOUR_SLACK_M;
        let sigma = profile.odometry.error_fraction * odo.distance_m.abs();
        if cut_off && p.zone_sigmas > 0.0 && to_goal <= p.zone_sigmas * sigma {
            ctx.bb.set(self.keys.blocked, Value::Bool(true));
            ctx.say(format!(
                "the goal is cut off by what the sensors see, {to_goal:.2} m away: within {:.1} σ = {:.2} m \
                 of dead reckoning, so this is as close as the estimate can tell (target zone)",
                p.zone_sigmas,
                p.zone_sigmas * sigma
            ));
            return self.finish(ctx, Status::Success);
        }
        let Some(path) = path.filter(|_| goal_free || !end_reached) else {
            self.state.no_path_s += dt;
            if self.state.no_path_s > p.patience {
                ctx.say(format!(
                    "no path to the goal for {:.1} s ({to_goal:.2} m away)",
                    self.state.no_path_s
                ));
                return self.finish(ctx, Status::Failure);
            }
            ctx.say("no path to the goal: waiting for one to open");
            if mover_close && let Some(out) = way_out(&cost, here) {
                return escape(self, ctx, &coarse, &pose, out, &profile);
            }
            // Waiting inside something's clearance (it came closer): step out of its way.
            if let Some(out) = way_out(&cost, here) {
                return back_off_or_turn(self, ctx, &coarse, &pose, out, &profile);
            }
            return command(self, ctx, 0.0, 0.0);
        };
        self.state.no_path_s = 0.0;

        // Follow: pure pursuit, slowing to stop at the goal and on sharp turns.
        let target = lookahead_point(&path, here, p.lookahead).unwrap_or(goal_at);
        let a = profile.drive.max_decel_mps2;
        // Stop at the goal although a command holds for a whole cycle (≈ the last one, dt):
        // v·dt + v²/(2a) ≤ d.
        let (ad, d) = (a * dt.max(0.0), (to_goal - 0.5 * p.tolerance).max(0.0));
        let v_stop = -ad + (ad * ad + 2.0 * a * d).sqrt();
        let v = p.speed.min(profile.drive.top_speed_mps).min(v_stop);
        let bearing = wrap_angle((target - here).y.atan2((target - here).x) - pose.rotation.angle());
        let max_omega = profile.drive.max_omega_radps;
        if mover_close && let Some(out) = way_out(&cost, here) {
            return escape(self, ctx, &coarse, &pose, out, &profile);
        }
        if inside_clearance(&cost, here) && bearing.abs() > BACK_OFF_RAD {
            return back_off_or_turn(self, ctx, &coarse, &pose, target, &profile);
        }
        if v < MIN_SPEED_MPS && bearing.abs() > TURN_FIRST_RAD {
            // Blocked straight ahead (or told to stand): face the path on the spot.
            return command(self, ctx, 0.0, (TURN_GAIN * bearing).clamp(-max_omega, max_omega));
        }
        let v = v * bearing.cos().max(0.0).powi(2).max(0.2);
        let (v, omega) = steer(&pose, target, v, max_omega);
        command(self, ctx, v.unwrap_or(0.0), omega)
    }

    fn halt(&mut self, robot: Option<&mut dyn Robot>) {
        self.state = State::default();
        if let Some(r) = robot {
            let _ = r.drive().stop();
        }
    }
}

/// Length of a polyline.
fn length(path: &[P2]) -> f64 {
    path.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
}

/// The planning view of `map`: within `horizon` of `here` what the robot senses (and knows),
/// beyond it only the prior map — a sensed obstacle far away may have moved on (a person's trail)
/// and is sensed again before the robot gets there.
fn within_horizon(map: &Grid, prior: &Grid, here: P2, horizon: f64) -> Grid {
    let mut out = prior.clone();
    let (is, js) = map.window(here, horizon);
    for j in js {
        for i in is.clone() {
            if (map.center(i, j) - here).norm() <= horizon {
                let k = map.index(i, j);
                out.cells[k] = map.cells[k];
            }
        }
    }
    out
}

/// Where to go first when the robot stands inside something's clearance: the nearest cell it
/// may stand in. `None` when it is clear.
fn way_out(cost: &CostMap, here: P2) -> Option<P2> {
    if !inside_clearance(cost, here) {
        return None;
    }
    let g = &cost.grid;
    crate::nav::costmap::nearest_free(cost, here).map(|(i, j)| g.center(i, j))
}

/// Whether the robot at `here` stands inside some obstacle's clearance (its cell is not free).
fn inside_clearance(cost: &CostMap, here: P2) -> bool {
    let g = &cost.grid;
    g.cell_of(here).is_some_and(|(i, j)| !cost.free(g.index(i, j)))
}

/// Get out of the way of something that walked up, towards `out`, without turning on the spot
/// in front of it: forwards on an arc when `out` is ahead, backwards (as far as the room behind
/// allows) when it is behind, at up to [`BACK_OFF_MPS`].
fn escape(
    leaf: &mut Navigate,
    ctx: &mut TickCtx<'_>,
    grid: &Grid,
    pose: &Isometry2<f64>,
    out: P2,
    profile: &sparta_drivers::Profile,
) -> Status {
    let here = P2::from(pose.translation.vector);
    let bearing = wrap_angle((out - here).y.atan2((out - here).x) - pose.rotation.angle());
    let backwards = bearing.abs() > std::f64::consts::FRAC_PI_2;
    let facing = if backwards { pose.rotation.angle() + std::f64::consts::PI } else { pose.rotation.angle() };
    let room = free_range(grid, here, facing, 1.0, profile.drive.robot_radius_m, OCCUPIED);
    let v = BACK_OFF_MPS.min((2.0 * profile.drive.max_decel_mps2 * (room - 0.05).max(0.0)).sqrt());
    let (_, omega) =
        steer(&Isometry2::new(pose.translation.vector, facing), out, v, profile.drive.max_omega_radps);
    command(leaf, ctx, if backwards { -v } else { v }, omega)
}

/// Too close to something (one walking in, say): with the way out `target` more than
/// [`BACK_OFF_RAD`] off the heading, back off towards it ([`escape`]) rather than turn on the spot
/// in front of it; otherwise turn towards it.
fn back_off_or_turn(
    leaf: &mut Navigate,
    ctx: &mut TickCtx<'_>,
    grid: &Grid,
    pose: &Isometry2<f64>,
    target: P2,
    profile: &sparta_drivers::Profile,
) -> Status {
    let here = P2::from(pose.translation.vector);
    let bearing = wrap_angle((target - here).y.atan2((target - here).x) - pose.rotation.angle());
    if bearing.abs() <= BACK_OFF_RAD {
        let max_omega = profile.drive.max_omega_radps;
        return command(leaf, ctx, 0.0, (TURN_GAIN * bearing).clamp(-max_omega, max_omega));
    }
    // Behind: [`escape`] backs off towards it.
    escape(leaf, ctx, grid, pose, target, profile)
}

/// Command the base; a refusal (pressed bumper) or link failure fails the leaf.
fn command(leaf: &mut Navigate, ctx: &mut TickCtx<'_>, v: f64, omega: f64) -> Status {
    let Some(robot) = ctx.robot() else { return Status::Failure };
    match robot.drive().command(v, omega) {
        Ok(()) => Status::Running,
        Err(e) => {
            ctx.say(e.to_string());
            leaf.finish(ctx, Status::Failure)
        }
    }
}
