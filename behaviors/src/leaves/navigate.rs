//! The navigation leaf: on-line obstacle avoidance and path following by dead reckoning. Every
//! SID cycle it re-plans with A* on a cost map of the navigation map (fused sensing plus the
//! prior map, inflated by the robot's radius) and follows the path by pure pursuit at the speed
//! the tree gives it; at the goal it turns to the goal heading.
//!
//! **What it plans on.** Within `horizon_m` of the robot, everything the sensors show; beyond
//! it, the prior map and what the fused map has held occupied for 12 scans or more with no walker
//! tracked on it — a crate nobody mapped, not a person's trail — so that, having turned back
//! from an aisle a crate closes, the robot does not turn back into it once the crate is out of
//! sight. When that leaves no way, it plans beyond the horizon on the prior map alone.
//!
//! **People and other things that move.** Echoes nothing settled explains are tracked; where
//! tracked walkers will be over the next 2 s is kept a wider berth (within the sensing horizon),
//! and their lane is made costly, so the path crosses it rather than follows it, and one met
//! head-on is passed on the right. Without a path, the robot waits beside a walker's lane rather
//! than in it, and with a walker near it steps out of the way — never towards a walker. Every
//! command is last checked against the walkers' predicted positions ([`Guard`]: a small dynamic
//! window): one that would let a walker come within the robot's radius + 0.15 m in the next 2 s
//! — closing from behind, or arriving as the robot cuts across its lane; a walker heard at range
//! d may be d·tan(ω/2) across the beam from where it is tracked — is swapped for the nearest one
//! that would not. The route it follows is kept while it stays free and within 25 % of the cost
//! of a fresh plan, so it does not flip between two ways round.
//!
//! **The lanes people walk.** A walker followed along a straight line for 2 s leaves its lane in
//! memory for the rest of the mission ([`crate::nav::lanes`]), and one tracked on it later is
//! taken to walk along it (sonar's first headings of a walker swing 40–60°). Before its path
//! goes into a remembered lane the robot looks both ways: while someone is coming along it, or
//! part of it from which a walker could meet the robot inside is out of the sonar's hearing —
//! beyond its range, or behind something standing that returns the beam's echo first (a drip
//! stand in front of a ward's lane) — the robot waits outside, until it hears the lane clear,
//! someone has just walked by going away, or 20 s have passed. A remembered lane also costs
//! more to follow (half as much as a walker's own), so the path crosses it rather than drive
//! down it: sonar hears someone coming head-on late.
//!
//! **When dead reckoning puts the goal out of reach.** The goal is a pose in the world frame and
//! the robot only knows its own pose by odometry (15–20 % of distance travelled on SPARTA, SPEC
//! §5). When the robot has overshot in truth, the sensors show the goal wall *before* the
//! estimated goal: the goal lies inside what the robot senses, or behind it. Within the pose
//! estimate's uncertainty σ of the goal — the position standard deviation `localize` keeps, or
//! without it dead reckoning's σ = e·(distance driven) — such a goal cannot be told
//! from the robot being where it thinks the goal is, so the leaf stops and succeeds there (the
//! target zone of SPEC §5; vision-based approach takes over from it), writing
//! `goal_blocked = true` and saying how far short it stopped. Farther away it keeps trying.

use nalgebra::Isometry2;
use sparta_drivers::Robot;
use sparta_drivers::geometry::{P2, V2, wrap_angle};

use crate::ans::free_range;
use crate::blackboard::{Key, Value, ValueType};
use crate::fusion::Grid;
use crate::leaf::{Args, Input, KeySpec, Leaf, LeafKind, LeafSpec, Literal, ParamDir, ParamSpec, TickCtx};
use crate::nav::costmap::OCCUPIED;
use crate::nav::lanes::crossing_ahead;
use crate::nav::movers::MoverTracker;
use crate::nav::{CostMap, Guard, lookahead_point, path_cost, plan, rest_of, steer};
use crate::shared::dead_reckoning_sd;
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
/// A walker's lane (the line it walks, [`CostMap::avoid_lane`]): its half width, how far along
/// it, and the most it adds to a cell's cost. A path crosses it rather than follow it: someone
/// walking a corridor comes back down it.
const LANE_HALF_WIDTH_M: f64 = 1.0;
const LANE_REACH_M: f64 = 5.0;
const LANE_WEIGHT: f64 = 3.0;
/// ... and a lane remembered with nobody on it now ([`avoid_remembered_lanes`]).
const REMEMBERED_LANE_WEIGHT: f64 = 1.5;
/// Waiting for a path in a walker's lane, the robot moves to wait beside it, at most this far.
const YIELD_REACH_M: f64 = 2.0;
/// The path followed last cycle is kept while it stays free and costs at most this much more
/// than the new plan: a route does not flip back and forth as the map changes by a cell.
const KEEP_COURSE: f64 = 1.25;
/// ... farther than this from the goal (closer, the plan is the final approach).
const KEEP_COURSE_BEYOND_M: f64 = 1.5;
/// [`Guard`] may pick up to this speed to get out of a walker's way even when the tree's speed
/// is lower (its rollouts keep the static clearance), m/s.
pub(crate) const GUARD_MIN_TOP_MPS: f64 = 0.5;
/// Cells this near a tracked walker's point are walked on ([`crate::shared::Shared::mark_walked`]),
/// metres: a person's width, from the middle of their echoes.
pub(crate) const WALKED_RADIUS_M: f64 = 0.4;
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
              profile's top speed, slowing for turns and to stop at the goal. Walkers it tracks \
              get their lane avoided (passed on the right when met head-on) and room made for \
              them when near; a command that would let one within the robot's radius + 0.15 m \
              in the next 2 s (allowing that it may be anywhere across the beam that heard it) \
              is swapped for the nearest that would not. It waits outside a lane it has seen walked \
              while someone comes along it, or while it cannot hear far enough along it (up to \
              20 s). Within `tolerance_m` it turns \
              to the goal heading and succeeds. A goal the sensors show cut off, within \
              `zone_sigmas` σ of the pose estimate's uncertainty, ends the drive there: success with \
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
                    "all that is sensed counts within this of the robot, beyond it only what has \
                     stood a while (known or found); 0: the sonar range",
                ),
                param(
                    "zone_sigmas",
                    ValueType::Float,
                    "",
                    Some(Literal::Float(1.0)),
                    "target zone radius in σ of the pose estimate; 0 never stops short",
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
                guard: None,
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
    /// The path followed last cycle (to the goal).
    path: Vec<P2>,
    /// Seconds waited outside a walker's lane for it to be clear ([`wait_at_lane`]).
    lane_wait_s: f64,
    /// When a walker was last seen walking away from where the path enters a lane.
    walked_by: Option<f64>,
    /// Whether a goal sensed walled off was checked against the prior map, to doubt the pose
    /// estimate by (once a goal: the prior map does not change).
    doubt_checked: bool,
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
    tracker: MoverTracker,
    /// This cycle's [`Guard`] and the pose it checks from (none before the map is read).
    guard: Option<(Guard, Isometry2<f64>)>,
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
        self.guard = None;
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

        let Some(map) = ctx.shared.nav_map() else {
            ctx.say(super::NO_MAP);
            return self.finish(ctx, Status::Failure);
        };
        let horizon = if p.horizon > 0.0 { p.horizon } else { profile.sonar.max_range_m };
        let factor = (p.plan_resolution / map.resolution).round().max(1.0) as usize;
        // Something that moved in may come V_obs closer while the robot reacts.
        let extra = profile.v_obs_mps * MOVER_REACTION_S;
        let mover_close = ctx.shared.movers().any(|m| (m - here).norm() < MOVER_CLOSE_M);
        // Where what walks will be: keep away from its path over the next seconds too.
        self.tracker.update(ctx.now, ctx.shared.new_movers());
        // Within the horizon only, as for what is sensed: farther off, an echo arc is too wide to
        // say where across the way something walks, and it will be sensed again nearer.
        let near = |m: &P2| (m - here).norm() <= horizon;
        // On a lane seen walked before, a walker walks along it ([`crate::nav::lanes`]), and is
        // predicted to; any other by the tracker's filter.
        let (walkers, on_lane) = ctx.shared.walkers_on_lanes(&self.tracker, ctx.now);
        ctx.shared.walkers_seen.clone_from(&walkers);
        let predicted: Vec<P2> = self
            .tracker
            .predicted(ctx.now, PREDICT_S, PREDICT_STEP_S)
            .into_iter()
            .zip(walkers.iter().zip(&on_lane))
            .flat_map(|(ahead, (&(at, v), &on))| -> Vec<P2> {
                if !on {
                    return ahead;
                }
                (1..=ahead.len()).map(|k| at + v * (k as f64 * PREDICT_STEP_S)).collect()
            })
            .filter(near)
            .collect();
        ctx.shared.mark_walked(walkers.iter().map(|(at, _)| *at), WALKED_RADIUS_M);
        let inflation = profile.drive.robot_radius_m + p.clearance;
        // The plan: beyond the horizon on what is known there — the prior and the obstacles found
        // and still held (so that the robot does not turn back for a crate it drove round once
        // out of sight of it) — or, when that leaves no way, on the prior alone.
        let mut planned = None;
        let lanes = ctx.shared.lanes.clone();
        for remember in [true, false] {
            let Some((map, prior, known)) = ctx.shared.nav_prior_known() else { break };
            let beyond = if remember { known } else { prior };
            let coarse: Grid = within_horizon(map, beyond, here, horizon).coarsened_max(factor);
            let mut cost = CostMap::new(&coarse, None, inflation);
            let what_stands = cost.clone();
            // The echoes themselves are in the navigation map already, on the beam's axis; their
            // arcs are not kept away from as a whole — at 2 m an arc is 0.9 m wide and one heard
            // across a corridor closes it. Where across its beam a walker is, the guard allows for.
            for &m in &predicted {
                cost.keep_away(m, extra);
            }
            avoid_walkers(&mut cost, here, &walkers);
            avoid_remembered_lanes(&mut cost, &lanes);
            let path = plan(&cost, here, goal_at);
            let found = path.is_some();
            planned = Some((coarse, cost, what_stands, path));
            if found || known.cells == prior.cells {
                break;
            }
        }
        let Some((coarse, cost, what_stands, path)) = planned else {
            ctx.say(super::NO_MAP);
            return self.finish(ctx, Status::Failure);
        };
        let goal_stands_free = what_stands.grid.index_of(goal_at).is_none_or(|k| what_stands.free(k));
        // Every command from here on is checked against the walkers ([`Guard`]).
        self.guard = Some((
            Guard::new(walkers.clone(), what_stands, &profile, odo.motion(), p.speed.max(GUARD_MIN_TOP_MPS)),
            pose,
        ));
        let path_length = path.as_deref().map_or(f64::INFINITY, length);
        ctx.bb.set(
            self.keys.path_length,
            Value::Float(if path_length.is_finite() { path_length } else { -1.0 }),
        );

        // Cut off: no path, a goal inside an obstacle's clearance, or only a long way round.
        let goal_free = coarse.index_of(goal_at).is_some_and(|k| cost.free(k));
        let end_reached = path.as_ref().is_some_and(|pts| {
            pts.last().is_some_and(|e| (e - here).norm() <= p.tolerance.max(coarse.resolution * 1.5))
        });
        let cut_off = path.is_none()
            || (!goal_free && end_reached)
            || path_length > DETOUR_FACTOR * to_goal + DETOUR_SLACK_M;
        // A goal inside something sensed where the prior map has floor: an obstacle nobody
        // mapped standing on it, or — the robot stands short of it or past it — a pose estimate
        // out by as much. Dead reckoning's own uncertainty is what the estimate is worth then;
        // `localize` widens to it, and the readings it refused put the estimate right.
        // (Once a goal: an obstacle that does stand on it is left to the target zone.)
        if cut_off && !self.state.doubt_checked && !goal_stands_free {
            self.state.doubt_checked = true;
            let sd = dead_reckoning_sd(&profile, odo.distance_m);
            if prior_free(ctx, goal_at, factor, inflation)
                && ctx.shared.position_sd(&profile, odo.distance_m) < sd
            {
                ctx.shared.pose_doubt_m = Some(sd);
                ctx.say(format!(
                    "the goal at ({:.2}, {:.2}) lies in something sensed where the prior map has floor: \
                     the pose estimate is taken to be as uncertain as dead reckoning, {sd:.2} m",
                    goal_at.x, goal_at.y
                ));
                // Stand for the cycle that puts the estimate right before planning on it.
                return command(self, ctx, 0.0, 0.0);
            }
        }
        let sigma = ctx.shared.position_sd(&profile, odo.distance_m);
        if cut_off && p.zone_sigmas > 0.0 && to_goal <= p.zone_sigmas * sigma {
            ctx.bb.set(self.keys.blocked, Value::Bool(true));
            ctx.say(format!(
                "the goal is cut off by what the sensors see, {to_goal:.2} m away: within {:.1} σ = {:.2} m \
                 of the pose estimate, so this is as close as it can tell (target zone)",
                p.zone_sigmas,
                p.zone_sigmas * sigma
            ));
            return self.finish(ctx, Status::Success);
        }
        // The way to follow: to the goal, or, with none open, to a place beside a walker's lane.
        let route = path.filter(|_| goal_free || !end_reached).map(|path| {
            let kept = rest_of(&self.state.path, here);
            if to_goal > KEEP_COURSE_BEYOND_M
                && kept.len() >= 2
                && path_cost(&cost, &kept) <= KEEP_COURSE * path_cost(&cost, &path)
            {
                kept
            } else {
                path
            }
        });
        let (path, end, stop_short) = match route {
            Some(path) => {
                self.state.no_path_s = 0.0;
                self.state.path = path.clone();
                if let Some(status) =
                    wait_at_lane(self, ctx, &coarse, &path, &pose, odo.v_mps, &walkers, &profile, p.speed, dt)
                {
                    return status;
                }
                (path, goal_at, 0.5 * p.tolerance)
            }
            None => {
                self.state.no_path_s += dt;
                if self.state.no_path_s > p.patience {
                    ctx.say(format!(
                        "no path to the goal for {:.1} s ({to_goal:.2} m away)",
                        self.state.no_path_s
                    ));
                    return self.finish(ctx, Status::Failure);
                }
                ctx.say("no path to the goal: waiting for one to open");
                self.state.path.clear();
                // Inside something's clearance (it came closer): out of its way, straight; not
                // towards a walker.
                if inside_clearance(&cost, here) {
                    if walker_near(&walkers, here) {
                        return make_way(self, ctx, &coarse, &cost, &pose, &walkers, &profile);
                    }
                    if mover_close && let Some(out) = way_out(&cost, here) {
                        return escape(self, ctx, &coarse, &pose, out, &profile, BACK_OFF_MPS);
                    }
                    if let Some(out) = way_out(&cost, here) {
                        return back_off_or_turn(self, ctx, &coarse, &pose, out, &profile);
                    }
                }
                // Waiting in a walker's lane: wait beside it, where it will not walk into the robot.
                let aside = yield_spot(&cost, here, &walkers)
                    .filter(|s| (s - here).norm() > coarse.resolution)
                    .and_then(|s| plan(&cost, here, s).map(|path| (path, s)));
                match aside {
                    Some((path, spot)) => (path, spot, 0.0),
                    None => return command(self, ctx, 0.0, 0.0),
                }
            }
        };

        // Follow: pure pursuit, slowing to stop at the end and on sharp turns.
        let target = lookahead_point(&path, here, p.lookahead).unwrap_or(end);
        let a = profile.drive.max_decel_mps2;
        // Stop at the end although a command holds for a whole cycle (≈ the last one, dt):
        // v·dt + v²/(2a) ≤ d.
        let (ad, d) = (a * dt.max(0.0), ((end - here).norm() - stop_short).max(0.0));
        let v_stop = -ad + (ad * ad + 2.0 * a * d).sqrt();
        let v = p.speed.min(profile.drive.top_speed_mps).min(v_stop);
        let bearing = wrap_angle((target - here).y.atan2((target - here).x) - pose.rotation.angle());
        let max_omega = profile.drive.max_omega_radps;
        if walker_near(&walkers, here) && inside_clearance(&cost, here) {
            return make_way(self, ctx, &coarse, &cost, &pose, &walkers, &profile);
        }
        if mover_close && let Some(out) = way_out(&cost, here) {
            return escape(self, ctx, &coarse, &pose, out, &profile, BACK_OFF_MPS);
        }
        if inside_clearance(&cost, here) && bearing.abs() > BACK_OFF_RAD {
            return back_off_or_turn(self, ctx, &coarse, &pose, target, &profile);
        }
        // Slower into a turn ...
        let v = v * bearing.cos().max(0.0).powi(2).max(0.2);
        if v < MIN_SPEED_MPS {
            // ... and, slow (blocked straight ahead, turning hard, or told to stand), face the
            // path at the turning gain, not at pure pursuit's rate for a creeping speed: a round
            // robot turning on the spot comes no closer to anything. Far off the heading it
            // turns on the spot.
            let omega = (TURN_GAIN * bearing).clamp(-max_omega, max_omega);
            let v = if bearing.abs() > TURN_FIRST_RAD { 0.0 } else { v };
            return command(self, ctx, v, omega);
        }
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

/// A lane's band: this much beyond the robot's radius of a lane's line, the robot is in it
/// (half a person's width and the walker guard's margin), metres.
const LANE_BAND_M: f64 = 0.4;
/// The longest the robot waits outside a lane for it to be clear, seconds. 10 s was too short
/// in the clinic: the nurse, hidden behind a drip stand at the far end of the ward, came back
/// just after the robot had given up waiting and gone in.
const LANE_WAIT_S: f64 = 20.0;
/// A walker seen walking away from where the path enters a lane this recently has just walked
/// it, seconds: the part of the lane it came along is clear of it.
const WALKED_BY_S: f64 = 3.0;
/// A point of a lane counts as heard when no obstacle in the beam pointed at it is nearer than
/// it by this much, metres (the walker's own echo, and the cells round it).
const HEARD_MARGIN_M: f64 = 0.5;
/// Slack on the time the robot takes through a lane, seconds (it slows for turns).
const CROSSING_SLACK_S: f64 = 1.0;

/// Look both ways before going into a walker's lane ([`crate::nav::lanes`]). When the path
/// enters a remembered lane within the robot's stopping distance, and someone is coming along
/// it, or a walker could meet the robot in it from where the robot cannot hear — beyond the
/// sonar's range, or behind something that shadows the beam — the robot stands outside
/// (`Some`: the command is sent) until the lane is heard clear, someone has just walked by
/// going away, or [`LANE_WAIT_S`] has passed. `None`: go on.
#[allow(clippy::too_many_arguments)]
fn wait_at_lane(
    leaf: &mut Navigate,
    ctx: &mut TickCtx<'_>,
    grid: &Grid,
    path: &[P2],
    pose: &Isometry2<f64>,
    v_now: f64,
    walkers: &[(P2, V2)],
    profile: &sparta_drivers::Profile,
    speed: f64,
    dt: f64,
) -> Option<Status> {
    let here = P2::from(pose.translation.vector);
    let band = profile.drive.robot_radius_m + LANE_BAND_M;
    let lanes = &ctx.shared.lanes;
    if lanes.lane_at(here, band).is_some() {
        // In a lane already: get through it.
        leaf.state.lane_wait_s = 0.0;
        return None;
    }
    // Decide while the robot can still stop outside (a command holds for a cycle).
    let look = v_now.abs() * dt.max(0.1) + v_now * v_now / (2.0 * profile.drive.max_decel_mps2) + 0.3;
    // Where a walker (at V_obs at most) who would meet the robot in the lane is now.
    let keep = profile.drive.robot_radius_m + crate::nav::guard::WALKER_KEEP_M;
    let reach =
        |inside: f64| profile.v_obs_mps * ((look + inside) / speed.max(0.1) + CROSSING_SLACK_S) + keep;
    let crossing = crossing_ahead(lanes, path, band, look, reach)?;
    if crossing.walked_away(walkers) {
        leaf.state.walked_by = Some(ctx.now);
    }
    let coming = crossing.coming(walkers);
    let walked_by = leaf.state.walked_by.is_some_and(|t| ctx.now - t <= WALKED_BY_S);
    // Whether the lane can be heard matters only while nobody comes nor has just walked by (the
    // beams' cells are scanned for every point watched).
    let sonar = &profile.sonar;
    let unheard = || crossing.unheard(grid, here, sonar.max_range_m, sonar.beam_half_angle, HEARD_MARGIN_M);
    if leaf.state.lane_wait_s >= LANE_WAIT_S || !coming && (walked_by || !unheard()) {
        return None;
    }
    if leaf.state.lane_wait_s == 0.0 {
        ctx.say(format!(
            "waiting outside a walker's lane at ({:.2}, {:.2}): {}",
            crossing.entry.x,
            crossing.entry.y,
            if coming { "someone is coming along it" } else { "it cannot hear far enough along it" }
        ));
    }
    leaf.state.lane_wait_s += dt;
    Some(command(leaf, ctx, 0.0, 0.0))
}

/// Whether `goal` lies clear of the prior map's obstacles by `inflation`, on the planning cells
/// (`factor` × the map's).
fn prior_free(ctx: &mut TickCtx<'_>, goal: P2, factor: usize, inflation: f64) -> bool {
    let Some((_, prior, _)) = ctx.shared.nav_prior_known() else { return false };
    let prior = CostMap::new(&prior.coarsened_max(factor), None, inflation);
    prior.grid.index_of(goal).is_some_and(|k| prior.free(k))
}

/// Whether a walker of `walkers` is within [`MOVER_CLOSE_M`] of `here`.
fn walker_near(walkers: &[(P2, V2)], here: P2) -> bool {
    walkers.iter().any(|(at, _)| (here - at).norm() < MOVER_CLOSE_M)
}

/// Length of a polyline.
fn length(path: &[P2]) -> f64 {
    path.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
}

/// The planning view of `map`: within `horizon` of `here` what the robot senses (and knows),
/// beyond it only `beyond` — the prior map, with or without what the robot found and the fused
/// map still holds settled: a sensed obstacle far away may have moved on (a person's trail) and
/// is sensed again before the robot gets there, but a crate it drove round is still there.
fn within_horizon(map: &Grid, beyond: &Grid, here: P2, horizon: f64) -> Grid {
    let mut out = beyond.clone();
    for k in map.cells_within(here, horizon) {
        out.cells[k] = map.cells[k];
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

/// Where to wait for a path when the robot stands in a walker's lane: the [`aside`] spot, when
/// it is clearly less in a lane than here. `None` outside lanes.
fn yield_spot(cost: &CostMap, here: P2, walkers: &[(P2, V2)]) -> Option<P2> {
    let g = &cost.grid;
    let here_penalty = g.index_of(here).map_or(0.0, |k| cost.penalty[k]);
    if here_penalty <= 0.0 {
        return None;
    }
    aside(cost, here, walkers).filter(|&(_, penalty)| penalty < 0.5 * here_penalty).map(|(p, _)| p)
}

/// The free cell within [`YIELD_REACH_M`] that is least in any lane (nearer ones preferred: 0.2
/// of the full lane weight per metre) and no nearer any walker of `walkers` than the robot is — it
/// does not step towards what it makes way for — with its lane penalty.
fn aside(cost: &CostMap, here: P2, walkers: &[(P2, V2)]) -> Option<(P2, f64)> {
    let away = |p: P2| walkers.iter().all(|(at, _)| (p - at).norm() >= (here - at).norm() - 0.1);
    let g = &cost.grid;
    let (i0, j0) = g.cell_of(here)?;
    let score = |k: usize, d: f64| cost.penalty[k] / LANE_WEIGHT + 0.2 * d;
    let mut seen = vec![false; g.cells.len()];
    let mut queue = std::collections::VecDeque::from([(i0, j0)]);
    seen[g.index(i0, j0)] = true;
    let mut best: Option<(f64, usize)> = None;
    while let Some((i, j)) = queue.pop_front() {
        let k = g.index(i, j);
        let d = (g.center(i, j) - here).norm();
        if cost.free(k) && away(g.center(i, j)) && best.is_none_or(|(s, _)| score(k, d) < s) {
            best = Some((score(k, d), k));
        }
        for (ni, nj) in g.neighbours4(i, j) {
            let nk = g.index(ni, nj);
            if !seen[nk] && (g.center(ni, nj) - here).norm() <= YIELD_REACH_M {
                seen[nk] = true;
                queue.push_back((ni, nj));
            }
        }
    }
    best.map(|(_, k)| (g.center(k % g.width, k / g.width), cost.penalty[k]))
}

/// Draw every walker's lane on `cost` ([`CostMap::avoid_lane`]): along its velocity, and, when
/// it is closing in on the robot at `here`, also as if heading straight for the robot (a
/// walker's heading is uncertain, most of all as it turns round), half a lane to the robot's
/// left of it, so the robot passes it on the right. Both: with only the lane at the robot, the
/// robot stepped across the walker's own lane in front of it.
fn avoid_walkers(cost: &mut CostMap, here: P2, walkers: &[(P2, V2)]) {
    for &(at, v) in walkers {
        let dir = v.normalize();
        let to = at - here;
        if to.norm() > 1e-6 && dir.dot(&-to.normalize()) > 0.0 {
            let u = to.normalize();
            let beside = at + V2::new(-u.y, u.x) * (0.5 * LANE_HALF_WIDTH_M);
            cost.avoid_lane(beside, -u, LANE_HALF_WIDTH_M, LANE_REACH_M, LANE_WEIGHT);
        }
        cost.avoid_lane(at, dir, LANE_HALF_WIDTH_M, LANE_REACH_M, LANE_WEIGHT);
    }
}

/// Draw the lanes remembered ([`crate::nav::lanes`]) on `cost`, lighter than a walker's own
/// ([`REMEMBERED_LANE_WEIGHT`]): a path crosses a lane people walk rather than follow it, even
/// while nobody is heard on it — sonar hears someone coming head-on late (their echoes fit a
/// thing standing still for a few scans), and a robot driving down a lane meets them there.
fn avoid_remembered_lanes(cost: &mut CostMap, lanes: &crate::nav::lanes::Lanes) {
    for q in &lanes.points {
        cost.avoid_lane(
            q.at,
            q.axis,
            LANE_HALF_WIDTH_M,
            crate::nav::lanes::SPACING_M,
            REMEMBERED_LANE_WEIGHT,
        );
    }
}

/// Whether the robot at `here` stands inside some obstacle's clearance (its cell is not free).
fn inside_clearance(cost: &CostMap, here: P2) -> bool {
    cost.grid.index_of(here).is_some_and(|k| !cost.free(k))
}

/// Something walked up to the robot: [`escape`] to the [`aside`] spot at the [`Guard`]'s top
/// speed — faster than a person walks (V_obs), where backing off's 0.3 m/s let a walker met
/// head-on catch the robot before it was off the walker's line — or stand when every way out is
/// towards a walker.
fn make_way(
    leaf: &mut Navigate,
    ctx: &mut TickCtx<'_>,
    grid: &Grid,
    cost: &CostMap,
    pose: &Isometry2<f64>,
    walkers: &[(P2, V2)],
    profile: &sparta_drivers::Profile,
) -> Status {
    match aside(cost, P2::from(pose.translation.vector), walkers) {
        Some((spot, _)) => {
            let speed = leaf.guard.as_ref().map_or(BACK_OFF_MPS, |(g, _)| g.top_speed);
            escape(leaf, ctx, grid, pose, spot, profile, speed)
        }
        None => command(leaf, ctx, 0.0, 0.0),
    }
}

/// Get out of the way of something that walked up, towards `out`, without turning on the spot
/// in front of it: forwards on an arc when `out` is ahead, backwards (as far as the room behind
/// allows) when it is behind, at up to `speed`.
fn escape(
    leaf: &mut Navigate,
    ctx: &mut TickCtx<'_>,
    grid: &Grid,
    pose: &Isometry2<f64>,
    out: P2,
    profile: &sparta_drivers::Profile,
    speed: f64,
) -> Status {
    let here = P2::from(pose.translation.vector);
    let bearing = wrap_angle((out - here).y.atan2((out - here).x) - pose.rotation.angle());
    let backwards = bearing.abs() > std::f64::consts::FRAC_PI_2;
    let facing = if backwards { pose.rotation.angle() + std::f64::consts::PI } else { pose.rotation.angle() };
    let room = free_range(grid, here, facing, 1.0, profile.drive.robot_radius_m, OCCUPIED);
    let v = speed.min((2.0 * profile.drive.max_decel_mps2 * (room - 0.05).max(0.0)).sqrt());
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
    escape(leaf, ctx, grid, pose, target, profile, BACK_OFF_MPS)
}

/// Command the base; a refusal (pressed bumper) or link failure fails the leaf.
fn command(leaf: &mut Navigate, ctx: &mut TickCtx<'_>, v: f64, omega: f64) -> Status {
    let (v, omega) = match &leaf.guard {
        Some((guard, pose)) => guard.filter(pose, v, omega),
        None => (v, omega),
    };
    let Some(robot) = ctx.robot() else { return Status::Failure };
    match robot.drive().command(v, omega) {
        Ok(()) => Status::Running,
        Err(e) => {
            ctx.say(e.to_string());
            leaf.finish(ctx, Status::Failure)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_walker_closing_in_keeps_its_own_lane_as_well_as_the_one_at_the_robot() {
        // A walker at (1, 1) going north; the robot east of it and a little ahead, so it closes.
        let mut c = open();
        let (walker, here) = ((P2::new(1.05, 1.05), V2::new(0.0, 0.3)), P2::new(2.95, 1.55));
        avoid_walkers(&mut c, here, &[walker]);
        let penalty = |x: f64, y: f64| c.penalty[c.grid.index_of(P2::new(x, y)).unwrap()];
        // Its own lane ahead of it, far from the line at the robot ...
        assert!(penalty(1.05, 3.45) > 0.0);
        // ... and the line at the robot, far from its own lane.
        assert!(penalty(2.45, 1.45) > 0.0);
        // Behind it and off both, nothing.
        assert_eq!(penalty(3.45, 3.45), 0.0);
    }

    /// Open floor 4 m × 4 m at 0.1 m, walls all round (inflation 0.3 m).
    fn open() -> CostMap {
        CostMap::new(&crate::fusion::grid::walled_square(40, 0.1), None, 0.3)
    }

    #[test]
    fn a_path_crosses_a_remembered_lane_rather_than_follow_it() {
        // 6 m × 6 m; a lane remembered along y = 3 across it, nobody on it now.
        let mut c = CostMap::new(&crate::fusion::grid::walled_square(60, 0.1), None, 0.3);
        let lanes = crate::nav::lanes::Lanes {
            points: (0..12)
                .map(|k| crate::nav::lanes::LanePoint {
                    at: P2::new(0.25 + 0.5 * k as f64, 3.0),
                    axis: V2::new(1.0, 0.0),
                })
                .collect(),
        };
        let (from, to) = (P2::new(1.05, 2.95), P2::new(4.95, 2.95));
        let straight = plan(&c, from, to).unwrap();
        assert!(straight.iter().all(|p| (p.y - 2.95).abs() < 0.15), "{straight:?}");
        avoid_remembered_lanes(&mut c, &lanes);
        let penalty = |x: f64, y: f64| c.penalty[c.grid.index_of(P2::new(x, y)).unwrap()];
        // Most on the line, half at half the lane's width, nothing beyond it.
        assert!(
            (penalty(3.05, 3.05) - REMEMBERED_LANE_WEIGHT * (1.0 - 0.05 / LANE_HALF_WIDTH_M)).abs() < 1e-9
        );
        assert!(
            (penalty(3.05, 3.55) - REMEMBERED_LANE_WEIGHT * (1.0 - 0.55 / LANE_HALF_WIDTH_M)).abs() < 1e-9
        );
        assert_eq!(penalty(3.05, 4.05), 0.0);
        // Along the lane's line from end to end, the path steps out of it (beyond 0.9 m).
        let around = plan(&c, from, to).unwrap();
        assert!(around.iter().map(|p| (p.y - 3.0).abs()).fold(0.0, f64::max) >= 0.9, "{around:?}");
    }

    #[test]
    fn a_walker_within_a_metre_and_a_half_is_near() {
        let here = P2::new(2.0, 2.0);
        assert!(walker_near(&[(P2::new(2.0, 3.0), V2::new(0.0, -0.3))], here));
        assert!(walker_near(&[(P2::new(2.0, 3.0), V2::new(0.0, 0.3))], here), "walking off, still near");
        assert!(!walker_near(&[(P2::new(2.0, 3.6), V2::new(0.0, -0.3))], here), "beyond 1.5 m");
    }

    #[test]
    fn the_robot_waits_beside_a_lane_and_never_steps_towards_the_walker() {
        let mut c = open();
        // A walker at (2, 3.5) coming south down x = 2; its lane 1 m each side.
        let walker = (P2::new(2.05, 3.45), V2::new(0.0, -1.0));
        c.avoid_lane(walker.0, walker.1, 1.0, 5.0, LANE_WEIGHT);
        let here = P2::new(2.05, 1.55);
        let spot = yield_spot(&c, here, &[walker]).unwrap();
        assert!((spot.x - 2.05).abs() >= 0.95, "out of the lane: {spot:?}");
        assert!((spot - walker.0).norm() >= (here - walker.0).norm() - 0.1, "not towards it: {spot:?}");
        // Outside every lane there is nothing to yield.
        assert_eq!(yield_spot(&c, P2::new(3.45, 1.55), &[walker]), None);
        // A walker below instead: the spot is no nearer it either.
        let (spot, _) = aside(&c, here, &[(P2::new(2.05, 0.9), V2::new(0.0, 1.0))]).unwrap();
        assert!((spot - P2::new(2.05, 0.9)).norm() >= (here - P2::new(2.05, 0.9)).norm() - 0.1);
    }
}
