//! The sensing leaf: fire the chosen sonars and infrared detectors and hand the scan, in the
//! world frame of the robot's pose estimate, to the mapping leaves.

use sparta_drivers::Echo;

use crate::blackboard::{Value, ValueType};
use crate::fusion::{IrReading, Scan, SonarReading};
use crate::leaf::{Args, Input, KeySpec, Leaf, LeafKind, LeafSpec, Literal, ParamDir, ParamSpec, TickCtx};
use crate::status::Status;

/// The specs of the sensing leaves.
pub fn specs() -> Vec<LeafSpec> {
    vec![LeafSpec {
        name: "sense",
        kind: LeafKind::Action,
        doc: "Fires the sonars in `sonar_mask` and the infrared detectors in `ir_mask` (bit i = \
              sensor i) — one Sensing step of the SID cycle, whose cost the cycle then carries — \
              and keeps the scan for `fuse`. Writes the nearest sonar range. Succeeds; fails if a \
              device fails.",
        params: &const {
            [
                ParamSpec {
                    name: "sonar_mask",
                    dir: ParamDir::In,
                    ty: ValueType::Int,
                    unit: "",
                    default: Some(Literal::Int(0xFF)),
                    doc: "sonars to fire (the sensor configuration Φ)",
                },
                ParamSpec {
                    name: "ir_mask",
                    dir: ParamDir::In,
                    ty: ValueType::Int,
                    unit: "",
                    default: Some(Literal::Int(0xFF)),
                    doc: "infrared detectors to fire",
                },
            ]
        },
        reads: &[],
        writes: &[KeySpec {
            name: "nearest_range_m",
            ty: ValueType::Float,
            doc: "nearest sonar echo of the last scan (the sonar range limit when none)",
        }],
        factory: |args: &Args| {
            Ok(Box::new(Sense {
                sonar_mask: args.input("sonar_mask")?,
                ir_mask: args.input("ir_mask")?,
                nearest: args.fixed_key("nearest_range_m")?,
            }))
        },
    }]
}

struct Sense {
    sonar_mask: Input,
    ir_mask: Input,
    nearest: crate::blackboard::Key,
}

fn mask(v: Option<&Value>) -> Option<u32> {
    v.and_then(Value::as_i64).and_then(|m| u32::try_from(m).ok())
}

impl Leaf for Sense {
    fn tick(&mut self, ctx: &mut TickCtx<'_>) -> Status {
        let (Some(sonar_mask), Some(ir_mask)) =
            (mask(self.sonar_mask.get(ctx.bb)), mask(self.ir_mask.get(ctx.bb)))
        else {
            ctx.say("`sonar_mask` and `ir_mask` must be whole numbers ≥ 0");
            return Status::Failure;
        };
        let Some(robot) = ctx.robot() else { return Status::Failure };
        let result = (|| {
            let pose = robot.drive().odometry()?.pose;
            let pan = robot.pan().angle()?;
            let echoes = robot.sonar().fire(sonar_mask)?;
            let seen = robot.ir().fire(ir_mask)?;
            let profile = robot.profile();
            let sonar = echoes
                .iter()
                .enumerate()
                .filter(|(_, e)| !matches!(e, Echo::NotFired))
                .map(|(i, &echo)| {
                    let (origin, heading) = profile.sonar_mount(&pose, pan, i);
                    SonarReading { origin, heading, echo }
                })
                .collect();
            let ir = seen
                .iter()
                .enumerate()
                .filter_map(|(i, s)| {
                    s.map(|seen| {
                        let (origin, heading) = profile.ir_mount(&pose, pan, i);
                        IrReading { origin, heading, seen }
                    })
                })
                .collect();
            Ok::<_, sparta_drivers::DriverError>((Scan { sonar, ir }, profile.sonar.max_range_m))
        })();
        match result {
            Ok((scan, max_range)) => {
                let nearest = scan
                    .sonar
                    .iter()
                    .filter_map(|r| match r.echo {
                        Echo::Range(d) => Some(d),
                        _ => None,
                    })
                    .fold(max_range, f64::min);
                ctx.bb.set(self.nearest, Value::Float(nearest));
                ctx.shared.scan = Some(scan);
                ctx.shared.scans_taken += 1;
                Status::Success
            }
            Err(e) => {
                ctx.say(e.to_string());
                Status::Failure
            }
        }
    }
}
