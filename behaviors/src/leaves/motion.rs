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
pub(crate) const HEADING_GAIN: f64 = 2.0;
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
            name: "abort",
            kind: LeafKind::Action,
            doc: "Stops the base, puts `reason` in the trace (the run summary reports it) and \
                  fails: the end of a safety guard.",
            params: &const {
                [ParamSpec {
                    name: "reason",
                    dir: ParamDir::In,
                    ty: ValueType::Text,
                    unit: "",
                    default: None,
                    doc: "why the robot stopped",
                }]
            },
            reads: NO_KEYS,
            writes: NO_KEYS,
            factory: |args: &Args| Ok(Box::new(Abort { reason: args.input("reason")? })),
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

/// Fail the leaf, saying what the driver said.
pub(crate) fn fail(ctx: &mut TickCtx<'_>, e: DriverError) -> Status {
    ctx.say(e.to_string());
    Status::Failure
}

/// Stop the drive base, if there is one (a leaf's `halt`).
pub(crate) fn stop(robot: Option<&mut dyn Robot>) {
    if let Some(r) = robot {
        let _ = r.drive().stop();
    }
}

struct Abort {
    reason: Input,
}

impl Leaf for Abort {
    fn tick(&mut self, ctx: &mut TickCtx<'_>) -> Status {
        let reason = match self.reason.get(ctx.bb) {
            Some(crate::blackboard::Value::Text(t)) => t.clone(),
            Some(v) => v.to_string(),
            None => "aborted".to_owned(),
        };
        let stopped = ctx.robot.as_deref_mut().map(|r| r.drive().stop());
        match stopped {
            Some(Err(e)) => ctx.say(format!("{reason} (and the base did not stop: {e})")),
            _ => ctx.say(reason),
        }
        Status::Failure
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

#[cfg(test)]
mod tests {
    use std::f64::consts::{FRAC_PI_2, PI};

    use sparta_drivers::hal::{BumperState, DriveBase, OdometryReading};
    use sparta_drivers::mock::{Call, Device, MockRobot};
    use sparta_drivers::sim::odometry::DeadReckoning;
    use sparta_drivers::{Bumpers, Camera, DriverResult, InfraredArray, PanUnit, Profile, SonarRing};

    use super::*;
    use crate::blackboard::{Blackboard, BlackboardLayout, Value};
    use crate::leaf::{Args, Registry};

    fn build(name: &str, args: &Args) -> Box<dyn Leaf> {
        (Registry::with_core().get(name).unwrap().factory)(args).unwrap()
    }

    fn float(x: f64) -> Input {
        Input::Literal(Value::Float(x))
    }

    fn drive(distance_m: f64, speed_mps: f64) -> Box<dyn Leaf> {
        build(
            "drive_distance",
            &Args::new()
                .with_input("distance_m", float(distance_m))
                .with_input("speed_mps", float(speed_mps)),
        )
    }

    fn turn(angle_deg: f64, rate_deg: f64) -> Box<dyn Leaf> {
        build(
            "turn_by",
            &Args::new().with_input("angle_deg", float(angle_deg)).with_input("rate_deg", float(rate_deg)),
        )
    }

    /// An odometry reading `distance_m` along the x axis, heading `heading` (radians).
    fn odo(distance_m: f64, heading: f64) -> OdometryReading {
        let mut dr = DeadReckoning::new(Default::default());
        dr.integrate(0.0, heading);
        dr.integrate(distance_m, 0.0);
        dr.reading(0.0, 0.0)
    }

    /// One tick of `leaf` on `robot`; returns the status and the note left.
    fn tick(leaf: &mut dyn Leaf, robot: Option<&mut dyn Robot>, resumed: bool) -> (Status, Option<String>) {
        let mut bb = Blackboard::new(BlackboardLayout::new());
        let mut note = None;
        // Reborrow so the context's lifetime can be shorter than the robot's.
        let robot = robot.map(|r| r as &mut dyn Robot);
        let mut shared = crate::shared::Shared::default();
        let mut ctx =
            TickCtx { bb: &mut bb, dt: 0.1, now: 0.0, resumed, note: &mut note, robot, shared: &mut shared };
        let status = leaf.tick(&mut ctx);
        (status, note)
    }

    /// Tick `leaf` once per scripted reading (the first tick starts, the rest resume).
    fn run(leaf: &mut dyn Leaf, robot: &mut MockRobot, n: usize) -> Vec<Status> {
        (0..n).map(|i| tick(leaf, Some(robot), i > 0).0).collect()
    }

    use Status::{Failure, Running, Success};

    #[test]
    fn drive_distance_drives_until_odometry_covers_the_distance_then_stops() {
        // 1 m at 0.3 m/s; odometry 0 → 0.4 → 0.8 → 0.999 → 1.0 m: four ticks drive, the fifth
        // sees |1.0 − 0| ≥ 1 and stops.
        let mut robot = MockRobot::new();
        for d in [0.0, 0.4, 0.8, 0.999, 1.0] {
            robot.push_odometry(odo(d, 0.0));
        }
        let mut leaf = drive(1.0, 0.3);
        assert_eq!(run(&mut *leaf, &mut robot, 5), vec![Running, Running, Running, Running, Success]);
        assert_eq!(robot.drive_commands(), vec![(0.3, 0.0); 4]);
        assert_eq!(robot.stops(), 1);
        assert_eq!(robot.motions().last(), Some(&Call::Stop));
    }

    #[test]
    fn drive_distance_holds_its_starting_heading_and_measures_from_its_start() {
        // Starts at odometry 2.0 m heading 0.1 rad; then the heading drifts to 0.15 rad:
        // ω = 2 (0.1 − 0.15) = −0.1 rad/s. Done at 2.5 m (0.5 m from its start).
        let mut robot = MockRobot::new();
        for (d, h) in [(2.0, 0.1), (2.2, 0.15), (2.5, 0.15)] {
            robot.push_odometry(odo(d, h));
        }
        let mut leaf = drive(0.5, 0.4);
        assert_eq!(run(&mut *leaf, &mut robot, 3), vec![Running, Running, Success]);
        let cmds = robot.drive_commands();
        assert_eq!(cmds.len(), 2);
        assert!((cmds[0].0 - 0.4).abs() < 1e-12 && cmds[0].1.abs() < 1e-12, "{cmds:?}");
        assert!((cmds[1].1 + 0.1).abs() < 1e-12, "{cmds:?}");
    }

    #[test]
    fn drive_distance_backwards_for_a_negative_distance() {
        // −0.5 m at 0.3 m/s: v = −0.3; odometry 0 → −0.25 → −0.5 m.
        let mut robot = MockRobot::new();
        for d in [0.0, -0.25, -0.5] {
            robot.push_odometry(odo(d, 0.0));
        }
        let mut leaf = drive(-0.5, 0.3);
        assert_eq!(run(&mut *leaf, &mut robot, 3), vec![Running, Running, Success]);
        assert_eq!(robot.drive_commands(), vec![(-0.3, 0.0); 2]);
        assert_eq!(robot.stops(), 1);
    }

    /// A mock whose drive base refuses every command, as the simulator does into a pressed
    /// bumper. (The mock injects failures per device, and the odometry read that comes first in
    /// a tick is a drive call too, so the refusal needs its own wrapper.)
    struct Refusing(MockRobot);

    impl DriveBase for Refusing {
        fn command(&mut self, _v: f64, _omega: f64) -> DriverResult<()> {
            Err(DriverError::Busy("front bumper pressed".into()))
        }
        fn stop(&mut self) -> DriverResult<()> {
            self.0.drive().stop()
        }
        fn odometry(&mut self) -> DriverResult<OdometryReading> {
            self.0.drive().odometry()
        }
    }

    impl Robot for Refusing {
        fn profile(&self) -> &Profile {
            self.0.profile()
        }
        fn drive(&mut self) -> &mut dyn DriveBase {
            self
        }
        fn sonar(&mut self) -> &mut dyn SonarRing {
            self.0.sonar()
        }
        fn ir(&mut self) -> &mut dyn InfraredArray {
            self.0.ir()
        }
        fn bumpers(&mut self) -> &mut dyn Bumpers {
            self.0.bumpers()
        }
        fn pan(&mut self) -> &mut dyn PanUnit {
            self.0.pan()
        }
        fn camera(&mut self) -> &mut dyn Camera {
            self.0.camera()
        }
    }

    #[test]
    fn drive_distance_fails_with_a_note_when_the_base_refuses() {
        let mut robot = Refusing(MockRobot::new());
        let mut leaf = drive(1.0, 0.3);
        let (status, note) = tick(&mut *leaf, Some(&mut robot), false);
        assert_eq!(status, Failure);
        assert_eq!(note.as_deref(), Some("busy: front bumper pressed"));
        assert_eq!(robot.0.stops(), 1, "it stops the base on the way out");

        // A Busy from the odometry read (the mock's next drive call) fails the same way.
        let mut robot = MockRobot::new().failing_next(Device::Drive, DriverError::Busy("motor board".into()));
        let (status, note) = tick(&mut *leaf, Some(&mut robot), false);
        assert_eq!(status, Failure);
        assert_eq!(note.as_deref(), Some("busy: motor board"));
        assert!(robot.drive_commands().is_empty());
    }

    #[test]
    fn motion_leaves_fail_without_a_robot() {
        for mut leaf in [
            drive(1.0, 0.3),
            turn(90.0, 45.0),
            build("stop", &Args::new()),
            build("bumper_pressed", &Args::new()),
        ] {
            let (status, note) = tick(&mut *leaf, None, false);
            assert_eq!(status, Failure);
            assert_eq!(note.as_deref(), Some("no robot is attached to this run"));
        }
    }

    #[test]
    fn halting_a_drive_stops_the_base_and_forgets_the_start() {
        let mut robot = MockRobot::new();
        for d in [0.0, 0.6, 0.7, 1.3] {
            robot.push_odometry(odo(d, 0.0));
        }
        let mut leaf = drive(1.0, 0.3);
        assert_eq!(run(&mut *leaf, &mut robot, 2), vec![Running, Running]);
        leaf.halt(Some(&mut robot));
        assert_eq!(robot.stops(), 1);
        assert_eq!(robot.motions().last(), Some(&Call::Stop));
        // Started afresh at 0.7 m: 1.3 m is only 0.6 m of the new metre.
        assert_eq!(tick(&mut *leaf, Some(&mut robot), false).0, Running);
        assert_eq!(tick(&mut *leaf, Some(&mut robot), true).0, Running);
        // Halting without a robot does not panic.
        leaf.halt(None);
    }

    #[test]
    fn turn_by_turns_the_right_way_and_succeeds_within_tolerance() {
        // +90° at ≤ 45°/s from heading 0: target π/2.
        //   heading 0      error π/2 → 2·π/2 = π rad/s, clamped to 45°/s = π/4
        //   heading π/2−0.1 error 0.1 → 0.2 rad/s
        //   heading π/2−0.01 error 0.01 → 0.02 rad/s, below the 2°/s floor → 2°/s = 0.0349
        //   heading π/2−0.004 (0.23° < 0.25°) → done
        let mut robot = MockRobot::new();
        for h in [0.0, FRAC_PI_2 - 0.1, FRAC_PI_2 - 0.01, FRAC_PI_2 - 0.004] {
            robot.push_odometry(odo(0.0, h));
        }
        let mut leaf = turn(90.0, 45.0);
        assert_eq!(run(&mut *leaf, &mut robot, 4), vec![Running, Running, Running, Success]);
        let w: Vec<f64> = robot.drive_commands().iter().map(|c| c.1).collect();
        assert!(robot.drive_commands().iter().all(|c| c.0 == 0.0), "on the spot");
        let expected = [PI / 4.0, 0.2, 2f64.to_radians()];
        assert!(w.iter().zip(expected).all(|(a, b)| (a - b).abs() < 1e-12), "{w:?}");
        assert_eq!(robot.stops(), 1);

        // −90° from heading 3.0 rad turns clockwise: ω = −45°/s. +90° from 3.0 rad crosses π:
        // target 4.571 rad, and at the reading −2.9 rad the error is wrap(4.571 + 2.9) =
        // 1.188 rad, still counter-clockwise.
        let mut robot = MockRobot::new().with_odometry(odo(0.0, 3.0));
        let mut leaf = turn(-90.0, 45.0);
        assert_eq!(run(&mut *leaf, &mut robot, 1), vec![Running]);
        assert!((robot.drive_commands()[0].1 + PI / 4.0).abs() < 1e-12);
        let mut robot = MockRobot::new().with_odometry(odo(0.0, 3.0)).with_odometry(odo(0.0, -2.9));
        let mut leaf = turn(90.0, 90.0);
        assert_eq!(run(&mut *leaf, &mut robot, 2), vec![Running, Running]);
        let w: Vec<f64> = robot.drive_commands().iter().map(|c| c.1).collect();
        assert!((w[0] - FRAC_PI_2).abs() < 1e-12 && w[1] > 0.0, "{w:?}");
        leaf.halt(Some(&mut robot));
        assert_eq!(robot.stops(), 1);
    }

    #[test]
    fn stop_brakes_and_bumper_pressed_follows_the_bumpers() {
        let mut robot = MockRobot::new();
        assert_eq!(tick(&mut *build("stop", &Args::new()), Some(&mut robot), false).0, Success);
        assert_eq!(robot.stops(), 1);

        let mut robot = MockRobot::new();
        let states = [(false, false), (true, false), (false, true), (true, true), (false, false)];
        for (front, back) in states {
            robot.push_bumpers(BumperState { front, back });
        }
        let mut leaf = build("bumper_pressed", &Args::new());
        let got: Vec<Status> = (0..5).map(|_| tick(&mut *leaf, Some(&mut robot), false).0).collect();
        assert_eq!(got, vec![Failure, Success, Success, Success, Failure]);
        // A bumper read that fails fails the condition and stops the base.
        robot.fail_next(Device::Bumpers, DriverError::LinkLost("bumper board".into()));
        let (status, note) = tick(&mut *leaf, Some(&mut robot), false);
        assert_eq!(status, Failure);
        assert_eq!(note.as_deref(), Some("link lost: bumper board"));
        assert_eq!(robot.stops(), 1);
    }
}
