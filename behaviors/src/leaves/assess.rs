//! The assessment leaf of the Adaptive Navigation Strategy: how cluttered the way ahead is
//! (WODF, eq. 4.11), what the chosen sensing costs (μ, eq. 4.2) and how fast the robot may go
//! (Prop. 4.1, or the braking-aware law).

use crate::ans::{SensorConfig, SpeedLaw, WodfKernel, cycle_time, free_range, gamma_s};
use crate::blackboard::{Key, Value, ValueType};
use crate::leaf::{Args, Input, KeySpec, Leaf, LeafKind, LeafSpec, Literal, ParamDir, ParamSpec, TickCtx};
use crate::nav::costmap::OCCUPIED;
use crate::status::Status;

/// The specs of the assessment leaves.
pub fn specs() -> Vec<LeafSpec> {
    vec![LeafSpec {
        name: "assess",
        kind: LeafKind::Action,
        doc: "From the navigation map (the map `fuse` builds with the prior map burnt in) writes \
              the WODF ahead of the robot (eq. 4.11 over radius `radius_m`), the free range γ_s \
              (how far the robot's disc can move straight ahead through the critical region, \
              Def. 4.3, before it touches an obstacle; at most `radius_m`), the SID cycle time μ of the sensing in \
              `sonar_mask`/`ir_mask` (eq. 4.2) and the safe speed for `law` (`braking`, the \
              default, or `seed`: Prop. 4.1, eq. 4.13). Succeeds; fails without a map.",
        params: &const {
            [
                ParamSpec {
                    name: "radius_m",
                    dir: ParamDir::In,
                    ty: ValueType::Float,
                    unit: "m",
                    default: Some(Literal::Float(1.5)),
                    doc: "R_s: the disc the WODF averages over",
                },
                ParamSpec {
                    name: "sonar_mask",
                    dir: ParamDir::In,
                    ty: ValueType::Int,
                    unit: "",
                    default: Some(Literal::Int(0xFF)),
                    doc: "sonars the cycle fires (Φ)",
                },
                ParamSpec {
                    name: "ir_mask",
                    dir: ParamDir::In,
                    ty: ValueType::Int,
                    unit: "",
                    default: Some(Literal::Int(0xFF)),
                    doc: "infrared detectors the cycle fires",
                },
                ParamSpec {
                    name: "danger_radius_m",
                    dir: ParamDir::In,
                    ty: ValueType::Float,
                    unit: "m",
                    default: Some(Literal::Float(2.5)),
                    doc: "how near an unexplained echo counts in `movers_near`",
                },
                ParamSpec {
                    name: "danger_hold_s",
                    dir: ParamDir::In,
                    ty: ValueType::Float,
                    unit: "s",
                    default: Some(Literal::Float(0.0)),
                    doc: "how long `movers_near` stays ≥ 1 after the last such echo (someone \
                          out of the sparse sensing's sight has not gone away)",
                },
                ParamSpec {
                    name: "law",
                    dir: ParamDir::In,
                    ty: ValueType::Text,
                    unit: "",
                    default: Some(Literal::Text("braking")),
                    doc: "speed law: `braking` or `seed`",
                },
            ]
        },
        reads: &[],
        writes: &[
            KeySpec { name: "wodf", ty: ValueType::Float, doc: "weighted obstacle density ahead, 0–1" },
            KeySpec { name: "gamma_s_m", ty: ValueType::Float, doc: "free range ahead γ_s, m" },
            KeySpec { name: "mu_s", ty: ValueType::Float, doc: "SID cycle time of the sensing, s" },
            KeySpec { name: "v_max_mps", ty: ValueType::Float, doc: "safe speed, m/s" },
            KeySpec {
                name: "movers_near",
                ty: ValueType::Int,
                doc: "echoes within `danger_radius_m` that nothing known explains (something moved \
                      in); 1 while there are none, for `danger_hold_s` after there were",
            },
        ],
        factory: |args: &Args| {
            let law = match args.literal("law")? {
                Value::Text(t) => SpeedLaw::from_name(&t)
                    .ok_or_else(|| format!("unknown speed law `{t}` (braking or seed)"))?,
                _ => return Err("`law` must be text".into()),
            };
            Ok(Box::new(Assess {
                radius: args.input("radius_m")?,
                sonar_mask: args.input("sonar_mask")?,
                ir_mask: args.input("ir_mask")?,
                law,
                keys: [
                    args.fixed_key("wodf")?,
                    args.fixed_key("gamma_s_m")?,
                    args.fixed_key("mu_s")?,
                    args.fixed_key("v_max_mps")?,
                ],
                movers_near: args.fixed_key("movers_near")?,
                danger_radius: args.input("danger_radius_m")?,
                danger_hold: args.input("danger_hold_s")?,
                last_danger_s: None,
                kernel: None,
            }))
        },
    }]
}

struct Assess {
    radius: Input,
    sonar_mask: Input,
    ir_mask: Input,
    law: SpeedLaw,
    keys: [Key; 4],
    movers_near: Key,
    danger_radius: Input,
    danger_hold: Input,
    /// Mission time of the last cycle with an unexplained echo within the danger radius.
    last_danger_s: Option<f64>,
    kernel: Option<WodfKernel>,
}

impl Leaf for Assess {
    fn tick(&mut self, ctx: &mut TickCtx<'_>) -> Status {
        let mask = |i: &Input, ctx: &TickCtx<'_>| {
            i.get(ctx.bb).and_then(Value::as_i64).and_then(|m| u32::try_from(m).ok())
        };
        let (Some(r_s), Some(sonar_mask), Some(ir_mask), Some(hold)) = (
            self.radius.f64(ctx.bb).filter(|r| *r > 0.0),
            mask(&self.sonar_mask, ctx),
            mask(&self.ir_mask, ctx),
            self.danger_hold.f64(ctx.bb).filter(|h| *h >= 0.0),
        ) else {
            ctx.say("`radius_m` must be > 0, `danger_hold_s` ≥ 0 and the masks whole numbers ≥ 0");
            return Status::Failure;
        };
        let Some(robot) = ctx.robot() else { return Status::Failure };
        let pose = match robot.drive().odometry() {
            Ok(o) => o.pose,
            Err(e) => {
                ctx.say(e.to_string());
                return Status::Failure;
            }
        };
        let profile = robot.profile().clone();
        let pose = ctx.shared.pose(&pose);
        let Some(map) = ctx.shared.nav_map() else {
            ctx.say(super::NO_MAP);
            return Status::Failure;
        };
        let kernel = WodfKernel::cached(&mut self.kernel, r_s, map.resolution);
        let m = sparta_drivers::geometry::P2::from(pose.translation.vector);
        let g = kernel.wodf(map, m, pose.rotation.angle());
        // γ_s (eq. 4.13): the free range ahead of the robot's disc in the critical region.
        let heading = pose.rotation.angle();
        let ahead = free_range(map, m, heading, r_s, profile.drive.robot_radius_m, OCCUPIED);
        ctx.shared.speed_law = Some(self.law);
        let mu = cycle_time(&profile, &SensorConfig { sonar_mask, ir_mask, camera: false });
        let gamma = gamma_s(r_s, ahead);
        let v = self.law.speed(
            gamma,
            mu,
            profile.v_obs_mps,
            profile.drive.max_decel_mps2,
            profile.drive.top_speed_mps,
        );
        for (k, x) in self.keys.iter().zip([g, gamma, mu, v]) {
            ctx.bb.set(*k, Value::Float(x));
        }
        let danger = self.danger_radius.f64(ctx.bb).unwrap_or(0.0);
        let mut near = ctx.shared.movers().filter(|p| (p - m).norm() <= danger).count();
        if near > 0 {
            self.last_danger_s = Some(ctx.now);
        } else if self.last_danger_s.is_some_and(|t| ctx.now - t < hold) {
            // Heard a moment ago and not since: with the sparse sensing facing away (the robot
            // turning), someone walking up from behind is not heard at all.
            near = 1;
        }
        ctx.bb.set(self.movers_near, Value::Int(near as i64));
        Status::Success
    }
}
