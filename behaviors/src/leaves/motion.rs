//! Motion leaves on the drive base: drive a distance, turn by an angle, stop, and the bumpers.
//! They command the base every tick (so a board's watchdog stays fed), measure progress by
//! odometry, and stop the base when they finish, fail or are halted.

use sparta_drivers::geometry::wrap_angle;
use sparta_drivers::{DriverError, Robot};

use crate::blackboard::ValueType;
use crate::leaf::{Args, Input, KeySpec, Leaf, LeafKind, LeafSpec, Literal, ParamDir, ParamSpec, TickCtx};
use crate::status::Status;

const NO_KEYS: &[KeySpec] = &[];

/// Heading-hold and turn gains (1/s): the commanded turn rate per radian of heading error.
const HEADING_GAIN: f64 = 2.0;
/// A turn is done within this many radians of its target.
const TURN_TOLERANCE: f64 = 0.25 * std::f64::consts::PI / 180.0;

/// The specs of the motion leaves.
pub fn specs() -> Vec<LeafSpec> {
    vec![
        LeafSpec {
            name: "drive_distance",
            kind: LeafKind::Action,
            doc: "Drives straight (holding the heading it started with) until odometry says it has \
                  covered `distance_m`, then stops and succeeds. Fails if the base refuses (a pressed \
                  bumper) or the link fails; stops the base when halted.",
            params: &const {
                [
                    ParamSpec {
                        name: "distance_m",
                        dir: ParamDir::In,
                        ty: ValueType::Float,
                        unit: "m",
                        default: None,
                        doc: "how far; negative drives backwards",
                    },
                    ParamSpec {
                        name: "speed_mps",
                        dir: ParamDir::In,
                        ty: ValueType::Float,
                        unit: "m/s",
                        default: Some(Literal::Float(0.3)),
                        doc: "cruise speed",
                    },
                ]
            },
            reads: NO_KEYS,
            writes: NO_KEYS,
            factory: |args: &Args| {
                Ok(Box::new(DriveDistance {
                    distance: args.input("distance_m")?,
                    speed: args.input("speed_mps")?,
                    start: None,
                }))
            },
        },
        LeafSpec {
            name: "turn_by",
            kind: LeafKind::Action,
            doc: "Turns on the spot by `angle_deg` (positive counter-clockwise) as measured by \
                  odometry, then stops and succeeds. Stops the base when halted.",
            params: &const {
                [
                    ParamSpec {
                        name: "angle_deg",
                        dir: ParamDir::In,
                        ty: ValueType::Float,
                        unit: "°",
                        default: None,
                        doc: "how far to turn",
                    },
                    ParamSpec {
                        name: "rate_deg",
                        dir: ParamDir::In,
                        ty: ValueType::Float,
                        unit: "°/s",
                        default: Some(Literal::Float(45.0)),
                        doc: "largest turn rate",
                    },
                ]
            },
            reads: NO_KEYS,
            writes: NO_KEYS,
            factory: |args: &Args| {
                Ok(Box::new(TurnBy {
                    angle: args.input("angle_deg")?,
                    rate: args.input("rate_deg")?,
                    target: None,
                }))
            },
        },
        LeafSpec {
            name: "stop",
            kind: LeafKind::Action,
            doc: "Brakes the base to zero and succeeds; fails if the base cannot be reached.",
            params: &[],
            reads: NO_KEYS,
            writes: NO_KEYS,
            factory: |_| Ok(Box::new(Stop)),
        },
        LeafSpec {
            name: "bumper_pressed",
            kind: LeafKind::Condition,
            doc: "Holds while a bumper (front or back) is pressed.",
            params: &[],
            reads: NO_KEYS,
            writes: NO_KEYS,
            factory: |_| Ok(Box::new(BumperPressed)),
        },
    ]
}

fn fail(ctx: &mut TickCtx<'_>, e: DriverError) -> Status {
    ctx.say(e.to_string());
    Status::Failure
}

fn stop(robot: Option<&mut dyn Robot>) {
    if let Some(r) = robot {
        let _ = r.drive().stop();
    }
}

struct DriveDistance {
    distance: Input,
    speed: Input,
    /// Odometry distance and heading at the start.
    start: Option<(f64, f64)>,
}

impl Leaf for DriveDistance {
    fn tick(&mut self, ctx: &mut TickCtx<'_>) -> Status {
        let (Some(distance), Some(speed)) = (self.distance.f64(ctx.bb), self.speed.f64(ctx.bb)) else {
            ctx.say("`distance_m` or `speed_mps` is not set");
            return Status::Failure;
        };
        if !ctx.resumed {
            self.start = None;
        }
        let Some(robot) = ctx.robot() else { return Status::Failure };
        let odo = match robot.drive().odometry() {
            Ok(o) => o,
            Err(e) => return fail(ctx, e),
        };
        let (d0, heading0) = *self.start.get_or_insert((odo.distance_m, odo.pose.rotation.angle()));
        if (odo.distance_m - d0).abs() >= distance.abs() {
            self.start = None;
            return match robot.drive().stop() {
                Ok(()) => Status::Success,
                Err(e) => fail(ctx, e),
            };
        }
        let omega = HEADING_GAIN * wrap_angle(heading0 - odo.pose.rotation.angle());
        let v = speed.abs() * distance.signum();
        match robot.drive().command(v, omega) {
            Ok(()) => Status::Running,
            Err(e) => {
                let _ = robot.drive().stop();
                self.start = None;
                fail(ctx, e)
            }
        }
    }

    fn halt(&mut self, robot: Option<&mut dyn Robot>) {
        self.start = None;
        stop(robot);
    }
}

struct TurnBy {
    angle: Input,
    rate: Input,
    /// Target heading.
    target: Option<f64>,
}

impl Leaf for TurnBy {
    fn tick(&mut self, ctx: &mut TickCtx<'_>) -> Status {
        let (Some(angle), Some(rate)) = (self.angle.f64(ctx.bb), self.rate.f64(ctx.bb)) else {
            ctx.say("`angle_deg` or `rate_deg` is not set");
            return Status::Failure;
        };
        if !ctx.resumed {
            self.target = None;
        }
        let Some(robot) = ctx.robot() else { return Status::Failure };
        let heading = match robot.drive().odometry() {
            Ok(o) => o.pose.rotation.angle(),
            Err(e) => return fail(ctx, e),
        };
        let target = *self.target.get_or_insert(heading + angle.to_radians());
        let err = wrap_angle(target - heading);
        if err.abs() <= TURN_TOLERANCE {
            self.target = None;
            return match robot.drive().stop() {
                Ok(()) => Status::Success,
                Err(e) => fail(ctx, e),
            };
        }
        let max = rate.abs().to_radians();
        let omega = (HEADING_GAIN * err).clamp(-max, max);
        // Never crawl: keep at least 2°/s so the turn ends.
        let omega = if omega.abs() < 2f64.to_radians() { 2f64.to_radians() * err.signum() } else { omega };
        match robot.drive().command(0.0, omega) {
            Ok(()) => Status::Running,
            Err(e) => fail(ctx, e),
        }
    }

    fn halt(&mut self, robot: Option<&mut dyn Robot>) {
        self.target = None;
        stop(robot);
    }
}

struct Stop;

impl Leaf for Stop {
    fn tick(&mut self, ctx: &mut TickCtx<'_>) -> Status {
        let Some(robot) = ctx.robot() else { return Status::Failure };
        match robot.drive().stop() {
            Ok(()) => Status::Success,
            Err(e) => fail(ctx, e),
        }
    }
}

struct BumperPressed;

impl Leaf for BumperPressed {
    fn tick(&mut self, ctx: &mut TickCtx<'_>) -> Status {
        let Some(robot) = ctx.robot() else { return Status::Failure };
        match robot.bumpers().pressed() {
            Ok(b) if b.any() => Status::Success,
            Ok(_) => Status::Failure,
            Err(e) => {
                stop(Some(robot));
                fail(ctx, e)
            }
        }
    }
}
