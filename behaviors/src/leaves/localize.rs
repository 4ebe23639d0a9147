//! The localization leaf: keep dead reckoning on the prior map by comparing each scan's sonar
//! ranges with the ranges the prior map predicts (`nav::localize`).

use sparta_drivers::geometry::P2;
use sparta_drivers::sim::Scene;

use crate::blackboard::{Key, Value, ValueType};
use crate::fusion::Scan;
use crate::leaf::{Args, Input, KeySpec, Leaf, LeafKind, LeafSpec, Literal, ParamDir, ParamSpec, TickCtx};
use crate::nav::localize::PoseFilter;
use crate::status::Status;

/// The specs of the localization leaves.
pub fn specs() -> Vec<LeafSpec> {
    vec![LeafSpec {
        name: "localize",
        kind: LeafKind::Action,
        doc: "Corrects the dead-reckoned pose against the prior map with an extended Kalman \
              filter that also learns the odometry's scale error and heading drift: the pose \
              uncertainty grows with the distance driven (the profile's odometry error model) \
              and shrinks with each sonar range of the latest scan (from \
              `sense`) that lies within `gate_sigmas` of what the walls and known obstacles \
              predict; the scan is moved with the correction before `fuse`. Echoes of unknown \
              or moving obstacles fail the gate. Writes the 1 σ position uncertainty. Succeeds \
              (with or without a correction); fails without a scan or a prior map.",
        params: &const {
            [ParamSpec {
                name: "gate_sigmas",
                dir: ParamDir::In,
                ty: ValueType::Float,
                unit: "σ",
                default: Some(Literal::Float(3.5)),
                doc: "largest innovation of a matching reading",
            }]
        },
        reads: &[],
        writes: &[
            KeySpec {
                name: "localize_matches",
                ty: ValueType::Int,
                doc: "sonar readings that matched the prior map in the last scan (0: no correction)",
            },
            KeySpec { name: "pose_sd_m", ty: ValueType::Float, doc: "1 σ position uncertainty, metres" },
        ],
        factory: |args: &Args| {
            Ok(Box::new(Localize {
                gate: args.input("gate_sigmas")?,
                keys: [args.fixed_key("localize_matches")?, args.fixed_key("pose_sd_m")?],
                scene: None,
                filter: None,
            }))
        },
    }]
}

struct Localize {
    gate: Input,
    keys: [Key; 2],
    scene: Option<Scene>,
    filter: Option<PoseFilter>,
}

impl Leaf for Localize {
    fn tick(&mut self, ctx: &mut TickCtx<'_>) -> Status {
        let Some(gate) = self.gate.f64(ctx.bb).filter(|g| *g > 0.0) else {
            ctx.say("`gate_sigmas` must be > 0");
            return Status::Failure;
        };
        let Some(robot) = ctx.robot() else { return Status::Failure };
        let (odometry, profile) = match robot.drive().odometry() {
            Ok(o) => (o.pose, robot.profile().clone()),
            Err(e) => {
                ctx.say(e.to_string());
                return Status::Failure;
            }
        };
        let Some(prior) = ctx.shared.prior.as_ref() else {
            ctx.say("no prior map to localize against");
            return Status::Failure;
        };
        let scene = self.scene.get_or_insert_with(|| prior.scene());
        let filter = self.filter.get_or_insert_with(|| PoseFilter::new(&profile, gate));
        filter.gate_sigmas = gate;
        if let Some(sd) = ctx.shared.pose_doubt_m.take() {
            filter.widen_position(sd);
        }
        let Some(scan) = ctx.shared.scan.as_mut() else {
            ctx.say("no scan: run `sense` first");
            return Status::Failure;
        };
        // Dead reckoning corrected for the odometry errors learnt so far.
        let motion = filter.predict(&profile, &odometry, &(ctx.shared.pose_correction * odometry));
        ctx.shared.pose_correction = motion * ctx.shared.pose_correction;
        move_scan(scan, &motion);
        let pose = ctx.shared.pose_correction * odometry;
        let found = filter.update(scene, &profile, &scan.sonar, P2::from(pose.translation.vector));
        if let Some(c) = found {
            ctx.shared.pose_correction = c.delta * ctx.shared.pose_correction;
            move_scan(scan, &c.delta);
        }
        let sd = filter.position_sd();
        ctx.shared.position_sd_m = Some(sd);
        ctx.bb.set(self.keys[0], Value::Int(found.map_or(0, |c| c.inliers) as i64));
        ctx.bb.set(self.keys[1], Value::Float(sd));
        Status::Success
    }
}

/// Move every reading of `scan` by the rigid motion `delta`.
fn move_scan(scan: &mut Scan, delta: &nalgebra::Isometry2<f64>) {
    let turn = delta.rotation.angle();
    for r in &mut scan.sonar {
        r.origin = delta * r.origin;
        r.heading += turn;
    }
    for r in &mut scan.ir {
        r.origin = delta * r.origin;
        r.heading += turn;
    }
}
