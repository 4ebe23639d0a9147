//! The vision-based final approach after `calibrate` (SPEC §4 "Vision-based plan" (iii)–(iv)):
//! `align_on_axis`, the docking manoeuvre onto the landmark's axis (§5.9), and `servo`, the
//! visual servo (eq. 5.33) that closes to the docking distance on the tracked disk.

use sparta_drivers::Robot;
use sparta_drivers::geometry::wrap_angle;

use super::calibrate::PAN_SETTLED;
use super::motion::{HEADING_GAIN, fail, stop};
use crate::blackboard::{Key, Value, ValueType};
use crate::hybrid::calibrate::LandmarkPose;
use crate::hybrid::manoeuvre::{Step, onto_axis};
use crate::hybrid::servo;
use crate::leaf::{Args, Input, KeySpec, Leaf, LeafKind, LeafSpec, Literal, ParamDir, ParamSpec, TickCtx};
use crate::status::Status;
use crate::vision::track::{Circle, TrackOptions, bearing_of_circle, track_circle};
use crate::vision::{LocateOptions, locate};

/// A turn is done within this, radians (0.1°).
const TURN_TOLERANCE: f64 = 0.1 * std::f64::consts::PI / 180.0;
/// Below this distance still to go a move creeps (m/s), so that it ends.
const CREEP_MPS: f64 = 0.02;
/// The deceleration `align_on_axis` slows into the end of a move at, m/s².
const BRAKING_MPS2: f64 = 0.5;
/// Frames in a row the servo may lose the disk before it gives up.
const LOST_FRAMES: u32 = 3;

pub fn specs() -> Vec<LeafSpec> {
    vec![
        LeafSpec {
            name: "align_on_axis",
            kind: LeafKind::Action,
            doc: "The docking manoeuvre (§5.9 iii) after `calibrate`: turns towards the point of the \
                  calibrated landmark's axis at the distance it was seen along it (at least \
                  `min_axis_m`), drives there, and turns to face the landmark — by odometry, which \
                  over these few metres errs little. Fails without a calibration.",
            params: &const {
                [
                    ParamSpec {
                        name: "min_axis_m",
                        dir: ParamDir::In,
                        ty: ValueType::Float,
                        unit: "m",
                        default: Some(Literal::Float(1.4)),
                        doc: "the nearest point of the axis to go to (room for the servo)",
                    },
                    ParamSpec {
                        name: "speed_mps",
                        dir: ParamDir::In,
                        ty: ValueType::Float,
                        unit: "m/s",
                        default: Some(Literal::Float(0.25)),
                        doc: "cruise speed",
                    },
                    ParamSpec {
                        name: "rate_deg",
                        dir: ParamDir::In,
                        ty: ValueType::Float,
                        unit: "°/s",
                        default: Some(Literal::Float(30.0)),
                        doc: "largest turn rate",
                    },
                ]
            },
            reads: &[],
            writes: &[],
            factory: |args: &Args| {
                Ok(Box::new(AlignOnAxis {
                    min_axis: Some(args.input("min_axis_m")?),
                    speed: args.input("speed_mps")?,
                    rate: args.input("rate_deg")?,
                    plan: None,
                }))
            },
        },
        LeafSpec {
            name: "face_axis",
            kind: LeafKind::Action,
            doc: "Turns on the spot until the pose estimate faces the calibrated landmark along its \
                  axis (the docking pose's heading), by odometry: after a `calibrate` at the dock, \
                  the fine heading from the secondary disk's parallax. Fails without a calibration.",
            params: &const {
                [ParamSpec {
                    name: "rate_deg",
                    dir: ParamDir::In,
                    ty: ValueType::Float,
                    unit: "°/s",
                    default: Some(Literal::Float(10.0)),
                    doc: "largest turn rate",
                }]
            },
            reads: &[],
            writes: &[],
            factory: |args: &Args| {
                Ok(Box::new(AlignOnAxis {
                    min_axis: None,
                    speed: Input::Literal(Value::Float(0.0)),
                    rate: args.input("rate_deg")?,
                    plan: None,
                }))
            },
        },
        LeafSpec {
            name: "servo",
            kind: LeafKind::Action,
            doc: "The visual servo (eq. 5.33): with the camera facing forwards, tracks the calibrated \
                  landmark's disk frame by frame (a circle Hough transform round the last detection), \
                  steers on its bearing and closes the distance to `distance_m` with the profile's gains \
                  and saturations; succeeds, stopped, within the profile's tolerance. θ_T aims the robot \
                  at the point of the landmark's axis `aim_past_m` past the dock (by the calibrated \
                  pose estimate), so that it closes onto the axis as it approaches. Fails when the \
                  disk is lost for 3 frames in a row, or a bumper closes.",
            params: &const {
                [
                    ParamSpec {
                        name: "distance_m",
                        dir: ParamDir::In,
                        ty: ValueType::Float,
                        unit: "m",
                        default: Some(Literal::Float(0.0)),
                        doc: "D_T, camera to landmark (0: the mission's dock_distance)",
                    },
                    ParamSpec {
                        name: "aim_past_m",
                        dir: ParamDir::In,
                        ty: ValueType::Float,
                        unit: "m",
                        default: Some(Literal::Float(0.1)),
                        doc: "how far past the dock along the axis to aim: nearer leaves less of the offset at the \
                              dock, but turns harder at the end (negative: θ_T = 0, eq. 5.33 as printed)",
                    },
                ]
            },
            reads: &[],
            writes: &[KeySpec {
                name: "servo_distance_m",
                ty: ValueType::Float,
                doc: "the distance the servo last measured, metres",
            }],
            factory: |args: &Args| {
                Ok(Box::new(Servo {
                    distance: args.input("distance_m")?,
                    aim_past: args.input("aim_past_m")?,
                    key: args.fixed_key("servo_distance_m")?,
                    last: None,
                    last_at: (0.0, 0.0, 0.0),
                    lost: 0,
                }))
            },
        },
    ]
}

/// The landmark of the last calibration, from the prior map; `None`, saying why, without one.
fn calibrated_landmark(ctx: &mut TickCtx<'_>) -> Option<sparta_drivers::world::Landmark> {
    let found = match ctx.shared.calibration.as_ref() {
        None => Err("no calibration: run `calibrate` first".to_owned()),
        Some(c) => ctx
            .shared
            .prior
            .as_ref()
            .and_then(|p| p.landmark(&c.landmark))
            .cloned()
            .ok_or_else(|| format!("landmark `{}` is not in the prior map", c.landmark)),
    };
    found.map_err(|why| ctx.say(why)).ok()
}

/// A manoeuvre step in the odometry frame: a heading to reach, or a distance to cover from a
/// start, holding a heading.
#[derive(Debug, Clone, Copy)]
enum Goal {
    Heading(f64),
    Distance { from: Option<f64>, length: f64, heading: f64 },
}

/// `align_on_axis`, or with no `min_axis` `face_axis` (its last turn only).
struct AlignOnAxis {
    min_axis: Option<Input>,
    speed: Input,
    rate: Input,
    /// The steps still to do, the current one last.
    plan: Option<Vec<Goal>>,
}

impl Leaf for AlignOnAxis {
    fn tick(&mut self, ctx: &mut TickCtx<'_>) -> Status {
        if !ctx.resumed {
            self.plan = None;
        }
        let min_axis = self.min_axis.as_ref().map(|m| m.f64(ctx.bb));
        let (Some(speed), Some(rate)) = (self.speed.f64(ctx.bb), self.rate.f64(ctx.bb)) else {
            ctx.say("`speed_mps` and `rate_deg` must be numbers");
            return Status::Failure;
        };
        if min_axis == Some(None) {
            ctx.say("`min_axis_m` must be a number");
            return Status::Failure;
        }
        let Some(landmark) = calibrated_landmark(ctx) else { return Status::Failure };
        let correction = ctx.shared.pose_correction;
        let dt = ctx.dt.max(0.0);
        let Some(robot) = ctx.robot() else { return Status::Failure };
        let odo = match robot.drive().odometry() {
            Ok(o) => o,
            Err(e) => return fail(ctx, e),
        };
        let plan = self.plan.get_or_insert_with(|| {
            let estimate = correction * odo.pose;
            let pose = LandmarkPose::from(&landmark);
            let out = estimate.translation.vector - pose.position.coords;
            let along = out.dot(&nalgebra::Vector2::new(pose.normal.cos(), pose.normal.sin()));
            // The steps in the odometry frame: the correction only turns and shifts them.
            let turn_frame = odo.pose.rotation.angle() - estimate.rotation.angle();
            let Some(Some(min_axis)) = min_axis else {
                return vec![Goal::Heading(wrap_angle(pose.normal + std::f64::consts::PI + turn_frame))];
            };
            let mut heading = estimate.rotation.angle();
            let mut goals = vec![];
            for step in onto_axis(&pose, &estimate, along.max(min_axis)) {
                match step {
                    Step::Turn(a) => {
                        heading += a;
                        goals.push(Goal::Heading(wrap_angle(heading + turn_frame)));
                    }
                    Step::Move(d) if d > 1e-3 => goals.push(Goal::Distance {
                        from: None,
                        length: d,
                        heading: wrap_angle(heading + turn_frame),
                    }),
                    Step::Move(_) => {}
                }
            }
            goals.reverse();
            goals
        });
        let next = loop {
            let Some(goal) = plan.last_mut() else { break None };
            let heading_err = |target: f64| wrap_angle(target - odo.pose.rotation.angle());
            match goal {
                Goal::Heading(target) => {
                    let err = heading_err(*target);
                    if err.abs() <= TURN_TOLERANCE {
                        plan.pop();
                        continue;
                    }
                    let max = rate.abs().to_radians();
                    let w = (HEADING_GAIN * err).clamp(-max, max);
                    let w = if w.abs() < 0.01 { 0.01 * err.signum() } else { w };
                    // A command holds for a whole cycle (≈ the last one): not past the heading.
                    break Some((0.0, if dt > 0.0 { w.clamp(-err.abs() / dt, err.abs() / dt) } else { w }));
                }
                Goal::Distance { from, length, heading } => {
                    let start = *from.get_or_insert(odo.distance_m);
                    let to_go = *length - (odo.distance_m - start);
                    if to_go <= 1e-3 {
                        plan.pop();
                        continue;
                    }
                    // Slow down into the end (at [`BRAKING_MPS2`]), never below a creep; a
                    // command holds for a whole cycle (≈ the last one, dt), so v·dt + v²/2a ≤ d.
                    let ad = BRAKING_MPS2 * dt;
                    let v_stop = -ad + (ad * ad + 2.0 * BRAKING_MPS2 * to_go).sqrt();
                    let v = speed.abs().min(v_stop).max(CREEP_MPS.min(speed.abs()));
                    break Some((v, HEADING_GAIN * heading_err(*heading)));
                }
            }
        };
        let Some((v, omega)) = next else {
            self.plan = None;
            return match robot.drive().stop() {
                Ok(()) => Status::Success,
                Err(e) => fail(ctx, e),
            };
        };
        match robot.drive().command(v, omega) {
            Ok(()) => Status::Running,
            Err(e) => {
                let _ = robot.drive().stop();
                self.plan = None;
                fail(ctx, e)
            }
        }
    }

    fn halt(&mut self, robot: Option<&mut dyn Robot>) {
        self.plan = None;
        stop(robot);
    }
}

struct Servo {
    distance: Input,
    aim_past: Input,
    key: Key,
    /// The disk as last tracked, its distance, and the odometry (distance driven, heading) then.
    last: Option<Circle>,
    last_at: (f64, f64, f64),
    /// Frames in a row without it.
    lost: u32,
}

impl Servo {
    fn reset(&mut self) {
        (self.last, self.lost) = (None, 0);
    }
}

impl Leaf for Servo {
    fn tick(&mut self, ctx: &mut TickCtx<'_>) -> Status {
        if !ctx.resumed {
            self.reset();
        }
        let target = match self.distance.f64(ctx.bb) {
            Some(d) if d > 0.0 => d,
            Some(_) => match ctx.shared.prior.as_ref().and_then(|p| p.mission.as_ref()) {
                Some(m) => m.dock_distance,
                None => {
                    ctx.say("no `distance_m` given and the world has no mission");
                    return Status::Failure;
                }
            },
            None => {
                ctx.say("`distance_m` must be a number");
                return Status::Failure;
            }
        };
        let Some(aim_past) = self.aim_past.f64(ctx.bb) else {
            ctx.say("`aim_past_m` must be a number");
            return Status::Failure;
        };
        let Some(landmark) = calibrated_landmark(ctx) else { return Status::Failure };
        let correction = ctx.shared.pose_correction;
        let Some(robot) = ctx.robot() else { return Status::Failure };
        let result = (|| -> Result<Option<(servo::ServoCommand, f64)>, String> {
            if robot.bumpers().pressed().map_err(|e| e.to_string())?.any() {
                return Err("a bumper closed while docking".into());
            }
            let pan = robot.pan().angle().map_err(|e| e.to_string())?;
            if self.last.is_none() && pan.abs() > PAN_SETTLED {
                // The camera faces forwards first, the robot standing, so that the disk does not
                // jump in the image between two frames.
                robot.drive().stop().map_err(|e| e.to_string())?;
                robot.pan().command(0.0).map_err(|e| e.to_string())?;
                return Ok(None);
            }
            let odo = robot.drive().odometry().map_err(|e| e.to_string())?;
            let frame = robot.camera().grab().map_err(|e| e.to_string())?;
            let profile = robot.profile();
            let r = landmark.geometry.primary_radius;
            let circle = match self.last {
                Some(last) => {
                    // Where the disk should be now: the robot turned and drove since the last frame
                    // (the tracker's window allows for little motion of its own).
                    let (distance, driven, heading) = self.last_at;
                    let turned = wrap_angle(odo.pose.rotation.angle() - heading);
                    let closer = (distance - (odo.distance_m - driven)).max(0.3 * distance);
                    let expected = Circle {
                        x: crate::vision::camera::rotate_column(&profile.camera, last.x, turned),
                        y: last.y,
                        r: last.r * distance / closer,
                    };
                    track_circle(&frame, &expected, &TrackOptions::default())
                }
                None => {
                    let options = LocateOptions { distance_range_m: (0.5, 4.0), ..LocateOptions::default() };
                    locate(&frame, &profile.camera, &landmark.geometry, &options).map(|d| {
                        let e = d.ellipse;
                        Circle { x: e.x0, y: e.y0, r: e.b.max(e.a) }
                    })
                }
            };
            let Some(circle) = circle else {
                self.lost += 1;
                if self.lost >= LOST_FRAMES {
                    return Err(format!("lost landmark {} for {LOST_FRAMES} frames", landmark.id));
                }
                robot.drive().stop().map_err(|e| e.to_string())?;
                return Ok(None);
            };
            self.lost = 0;
            // The rim's leftmost and rightmost points subtend atan(R/D) either side of the centre.
            let camera = &profile.camera;
            let half = 0.5
                * (crate::vision::camera::bearing_of_column(camera, circle.x - circle.r)
                    - crate::vision::camera::bearing_of_column(camera, circle.x + circle.r));
            let distance = r / half.tan();
            self.last = Some(circle);
            self.last_at = (distance, odo.distance_m, odo.pose.rotation.angle());
            let bearing = bearing_of_circle(camera, &circle) + pan;
            // Where the robot is, from this frame: the landmark at `distance` and `bearing` off the
            // estimate's heading (odometry turns err little; its distances do).
            let heading = (correction * odo.pose).rotation.angle();
            let seen_from = landmark.position
                - distance * nalgebra::Vector2::new((heading + bearing).cos(), (heading + bearing).sin());
            let aim = match aim_past {
                a if a >= 0.0 => servo::bearing_target(
                    &LandmarkPose::from(&landmark),
                    &nalgebra::Isometry2::new(seen_from.coords, heading),
                    target - a,
                ),
                _ => 0.0,
            };
            let command = servo::command(&profile.servo, bearing - aim, distance, target);
            Ok(Some((command, distance)))
        })();
        match result {
            Ok(None) => Status::Running,
            Ok(Some((command, distance))) => {
                ctx.bb.set(self.key, Value::Float(distance));
                let Some(robot) = ctx.robot() else { return Status::Failure };
                if command.arrived {
                    self.reset();
                    return match robot.drive().stop() {
                        Ok(()) => Status::Success,
                        Err(e) => fail(ctx, e),
                    };
                }
                match robot.drive().command(command.v_mps, command.omega_radps) {
                    Ok(()) => Status::Running,
                    Err(e) => {
                        self.reset();
                        fail(ctx, e)
                    }
                }
            }
            Err(why) => {
                self.reset();
                if let Some(r) = ctx.robot.as_deref_mut() {
                    let _ = r.drive().stop();
                }
                ctx.say(why);
                Status::Failure
            }
        }
    }

    fn halt(&mut self, robot: Option<&mut dyn Robot>) {
        self.reset();
        stop(robot);
    }
}
