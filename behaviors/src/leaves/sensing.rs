//! The sensing leaf: fire the chosen sonars and infrared detectors and hand the scan, in the
//! world frame of the robot's pose estimate, to the mapping leaves.

use sparta_drivers::Echo;
use sparta_drivers::geometry::V2;

use crate::blackboard::{Value, ValueType};
use crate::fusion::{Grid, Scan};

/// How far the map reaches beyond the prior map's walls, metres: room for the pose estimate to
/// drift outside them.
pub const PRIOR_MARGIN_M: f64 = 3.0;
use crate::leaf::{Args, Input, KeySpec, Leaf, LeafKind, LeafSpec, Literal, ParamDir, ParamSpec, TickCtx};
use crate::status::Status;

/// The specs of the sensing leaves.
pub fn specs() -> Vec<LeafSpec> {
    vec![
        LeafSpec {
            name: "fuse",
            kind: LeafKind::Action,
            doc: "Integrates the latest scan from `sense` into the navigation map with `method` \
                  (`ut-ir` = Table 3.1, `sonar`, `elfes`, `bayes`, `himm`). The map covers the \
                  prior map's walls plus 3 m (or, without a prior map, `extent_m` on a side \
                  around where the robot was at the first fuse) and accumulates scans, so that \
                  cells a moving obstacle has left clear again; evidence not seen again fades \
                  with `half_life_s` (log-odds methods). Succeeds; fails without a \
                  scan or with an unknown method.",
            params: &const {
                [
                    ParamSpec {
                        name: "method",
                        dir: ParamDir::In,
                        ty: ValueType::Text,
                        unit: "",
                        default: Some(Literal::Text("ut-ir")),
                        doc: "map building method",
                    },
                    ParamSpec {
                        name: "resolution_m",
                        dir: ParamDir::In,
                        ty: ValueType::Float,
                        unit: "m",
                        default: Some(Literal::Float(0.05)),
                        doc: "cell side",
                    },
                    ParamSpec {
                        name: "half_life_s",
                        dir: ParamDir::In,
                        ty: ValueType::Float,
                        unit: "s",
                        default: Some(Literal::Float(4.0)),
                        doc: "evidence not seen again fades to half in this time; 0 keeps it",
                    },
                    ParamSpec {
                        name: "extent_m",
                        dir: ParamDir::In,
                        ty: ValueType::Float,
                        unit: "m",
                        default: Some(Literal::Float(30.0)),
                        doc: "side of the square map",
                    },
                ]
            },
            reads: &[],
            writes: &[KeySpec {
                name: "scans_fused",
                ty: ValueType::Int,
                doc: "scans integrated into the map",
            }],
            factory: |args: &Args| {
                let method = match args.literal("method")? {
                    Value::Text(m) => crate::fusion::Method::parse(&m)
                        .ok_or_else(|| format!("unknown method `{m}` (ut-ir, sonar, elfes, bayes, himm)"))?,
                    _ => return Err("`method` must be text".into()),
                };
                Ok(Box::new(Fuse {
                    method,
                    resolution: args.input("resolution_m")?,
                    half_life: args.input("half_life_s")?,
                    extent: args.input("extent_m")?,
                    fused: args.fixed_key("scans_fused")?,
                }))
            },
        },
        LeafSpec {
            name: "sense",
            kind: LeafKind::Action,
            doc: "Fires the sonars in `sonar_mask` and the infrared detectors in `ir_mask` (bit i = \
              sensor i) — one Sensing step of the SID cycle, whose cost the cycle then carries — \
              and keeps the scan for `fuse`; with `dither_deg`, then turns the turntable the rings \
              ride on to the other side of its dither, so that the next scan fills the gaps \
              between this one's beams. Writes the nearest sonar range. Succeeds; fails if a \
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
                    ParamSpec {
                        name: "dither_deg",
                        dir: ParamDir::In,
                        ty: ValueType::Float,
                        unit: "°",
                        default: Some(Literal::Float(0.0)),
                        doc: "after each scan, turn the turntable (and the rings on it) to the other of \
                              ±dither/2, so that the next scan hears in the gaps between this one's \
                              beams; 0 leaves the turntable alone",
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
                    dither: args.input("dither_deg")?,
                    nearest: args.fixed_key("nearest_range_m")?,
                    dither_up: false,
                }))
            },
        },
    ]
}

struct Fuse {
    method: crate::fusion::Method,
    resolution: Input,
    half_life: Input,
    extent: Input,
    fused: crate::blackboard::Key,
}

impl Leaf for Fuse {
    fn tick(&mut self, ctx: &mut TickCtx<'_>) -> Status {
        let Some(scan) = ctx.shared.scan.as_ref() else {
            ctx.say("no scan to fuse: run `sense` first");
            return Status::Failure;
        };
        if ctx.shared.map.is_none() {
            let (Some(res), Some(extent)) = (self.resolution.f64(ctx.bb), self.extent.f64(ctx.bb)) else {
                ctx.say("`resolution_m` and `extent_m` must be numbers");
                return Status::Failure;
            };
            if !(res > 0.0 && extent > res && extent / res <= 4000.0) {
                ctx.say("the map needs 0 < resolution_m < extent_m and at most 4000 cells a side");
                return Status::Failure;
            }
            let blank = match &ctx.shared.prior {
                // The prior map's walls, with room for the pose estimate to drift past them.
                Some(prior) => {
                    let m = V2::new(PRIOR_MARGIN_M, PRIOR_MARGIN_M);
                    Grid::covering(prior.min - m, prior.max + m, res, 0.5)
                }
                // Centre the map where the sensors are now.
                None => {
                    let n = scan.sonar.len().max(1) as f64;
                    let c = scan.sonar.iter().fold(V2::zeros(), |a, r| a + r.origin.coords) / n;
                    let half = V2::new(extent / 2.0, extent / 2.0);
                    Grid::covering((c - half).into(), (c + half).into(), res, 0.5)
                }
            };
            if blank.width > 4000 || blank.height > 4000 {
                ctx.say("the map would need more than 4000 cells a side: use larger cells");
                return Status::Failure;
            }
            let Some(robot) = ctx.robot() else { return Status::Failure };
            let models = crate::fusion::SensorModels::from_profile(robot.profile(), res);
            ctx.shared.map = Some(crate::fusion::MapBuilder::new(self.method, blank, models));
        }
        let Some(half_life) = self.half_life.f64(ctx.bb).filter(|h| *h >= 0.0) else {
            ctx.say("`half_life_s` must be a number ≥ 0");
            return Status::Failure;
        };
        if let (Some(map), Some(scan)) = (ctx.shared.map.as_mut(), ctx.shared.scan.as_ref()) {
            if half_life > 0.0 && ctx.dt > 0.0 {
                map.fade(0.5f64.powf(ctx.dt / half_life));
            }
            map.integrate(scan);
        }
        ctx.shared.scans_fused += 1;
        ctx.bb.set(self.fused, Value::Int(ctx.shared.scans_fused as i64));
        Status::Success
    }
}

struct Sense {
    sonar_mask: Input,
    ir_mask: Input,
    dither: Input,
    nearest: crate::blackboard::Key,
    /// Which side of the dither the turntable was last sent to (+ when true).
    dither_up: bool,
}

fn mask(v: Option<&Value>) -> Option<u32> {
    v.and_then(Value::as_i64).and_then(|m| u32::try_from(m).ok())
}

/// `mask` split into masks of at most `per` sensors each, lowest first; one group (perhaps
/// empty) when it fits.
fn sonar_groups(mask: u32, per: usize) -> Vec<u32> {
    if mask.count_ones() as usize <= per {
        return vec![mask];
    }
    let mut groups: Vec<u32> = vec![];
    for i in (0..32).filter(|i| mask & (1 << i) != 0) {
        match groups.last_mut() {
            Some(g) if (g.count_ones() as usize) < per => *g |= 1 << i,
            _ => groups.push(1 << i),
        }
    }
    groups
}

impl Leaf for Sense {
    fn tick(&mut self, ctx: &mut TickCtx<'_>) -> Status {
        let (Some(sonar_mask), Some(ir_mask)) =
            (mask(self.sonar_mask.get(ctx.bb)), mask(self.ir_mask.get(ctx.bb)))
        else {
            ctx.say("`sonar_mask` and `ir_mask` must be whole numbers ≥ 0");
            return Status::Failure;
        };
        let Some(dither) = self.dither.f64(ctx.bb).filter(|d| d.is_finite() && (0.0..=180.0).contains(d))
        else {
            ctx.say("`dither_deg` must be a number of degrees from 0 to 180");
            return Status::Failure;
        };
        self.dither_up = !self.dither_up;
        let dither_to =
            (dither > 0.0).then(|| 0.5 * dither.to_radians() * if self.dither_up { 1.0 } else { -1.0 });
        let correction = ctx.shared.pose_correction;
        let Some(robot) = ctx.robot() else { return Status::Failure };
        let result = (|| {
            // Each group the ring fires together is placed from the pose and turntable angle
            // read just before it: on hardware the robot and the turntable move on while later
            // groups are heard (a simulator fires them all at once: one group).
            let mut scan = Scan::default();
            for group in sonar_groups(sonar_mask, robot.sonar().fired_together()) {
                let pose = correction * robot.drive().odometry()?.pose;
                let pan = robot.pan().angle()?;
                let echoes = robot.sonar().fire(group)?;
                scan.sonar.extend(Scan::from_readings(robot.profile(), &pose, pan, &echoes, &[]).sonar);
            }
            let pose = correction * robot.drive().odometry()?.pose;
            let pan = robot.pan().angle()?;
            let seen = robot.ir().fire(ir_mask)?;
            scan.ir = Scan::from_readings(robot.profile(), &pose, pan, &[], &seen).ir;
            if let Some(angle) = dither_to {
                robot.pan().command(angle)?;
            }
            Ok::<_, sparta_drivers::DriverError>((scan, robot.profile().sonar.max_range_m))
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
