//! `calibrate`: self-calibration at a landmark (SPEC §4, Def. 5.1; §5.9 (i) and (iii)). The
//! robot stands, turns its camera to where the landmark should be by the pose estimate, scans
//! either side when it is not there, locates it (MEHT, `vision::locate`), and replaces the pose
//! estimate by the pose the sighting gives.

use nalgebra::Isometry2;
use sparta_drivers::geometry::wrap_angle;

use crate::blackboard::{Key, Value, ValueType};
use crate::hybrid::calibrate::{LandmarkPose, Sighting, pan_towards, pose_from_sighting};
use crate::leaf::{Args, Input, KeySpec, Leaf, LeafKind, LeafSpec, Literal, ParamDir, ParamSpec, TickCtx};
use crate::shared::Calibration;
use crate::status::Status;
use crate::vision::{LocateOptions, locate};

/// The turntable is where it was sent within this, radians.
pub(crate) const PAN_SETTLED: f64 = 0.5 * std::f64::consts::PI / 180.0;
/// Ticks to wait for the turntable before giving up on a pan angle.
const PAN_PATIENCE: u32 = 40;
/// A sighting may move the estimate this many times its position uncertainty (1 σ, √(P_xx +
/// P_yy)) when that is more than `max_jump_m`: dead reckoning that has driven a long way along
/// a corridor, where no wall tells the distance, is honestly metres out.
pub const JUMP_SIGMAS: f64 = 3.0;

pub fn specs() -> Vec<LeafSpec> {
    vec![LeafSpec {
        name: "calibrate",
        kind: LeafKind::Action,
        doc: "Self-calibration (Def. 5.1): stops the robot, pans the camera to where `landmark` should \
              be by the pose estimate, scans `step_deg` at a time up to `scan_deg` either side when it \
              is not there, locates it in the image, and replaces the pose estimate by the pose the \
              sighting gives (distance, aspect, bearing and the pan angle, with the landmark's pose from \
              the prior map). A sighting that would move the estimate further than `max_jump_m` (or, \
              when more, 3 σ of its position uncertainty) is taken only when two looks agree on the \
              pose (within 0.1 m and 2°), the robot there stands on the prior map's floor, and no \
              other landmark of the same look explains it with a pose nearer the estimate. Fails, \
              saying so, when the landmark is not found, or only where it would move the estimate \
              further than that.",
        params: &const {
            [
                ParamSpec {
                    name: "landmark",
                    dir: ParamDir::In,
                    ty: ValueType::Text,
                    unit: "",
                    default: Some(Literal::Text("")),
                    doc: "the landmark's id in the world file (empty: the current mission leg's, see `next_leg`)",
                },
                ParamSpec {
                    name: "scan_deg",
                    dir: ParamDir::In,
                    ty: ValueType::Float,
                    unit: "°",
                    default: Some(Literal::Float(60.0)),
                    doc: "how far either side of the expected bearing to look",
                },
                ParamSpec {
                    name: "step_deg",
                    dir: ParamDir::In,
                    ty: ValueType::Float,
                    unit: "°",
                    default: Some(Literal::Float(20.0)),
                    doc: "pan step of the scan (less than the camera's field of view)",
                },
                ParamSpec {
                    name: "max_jump_m",
                    dir: ParamDir::In,
                    ty: ValueType::Float,
                    unit: "m",
                    default: Some(Literal::Float(2.5)),
                    doc: "a sighting that moves the estimate further than this (or 3 σ of its position uncertainty, when more) is taken for a false one, unless two agree",
                },
            ]
        },
        reads: &[],
        writes: &[
            KeySpec { name: "calibrations", ty: ValueType::Int, doc: "self-calibrations so far" },
            KeySpec {
                name: "landmark_distance_m",
                ty: ValueType::Float,
                doc: "D of the last calibration, metres",
            },
            KeySpec {
                name: "landmark_aspect_deg",
                ty: ValueType::Float,
                doc: "θ of the last calibration, degrees",
            },
            KeySpec {
                name: "facing_error_deg",
                ty: ValueType::Float,
                doc: "the calibrated heading less the heading that faces the landmark along its axis, degrees",
            },
        ],
        factory: |args: &Args| {
            Ok(Box::new(Calibrate {
                landmark: args.input("landmark")?,
                scan: args.input("scan_deg")?,
                step: args.input("step_deg")?,
                max_jump: args.input("max_jump_m")?,
                keys: [
                    args.fixed_key("calibrations")?,
                    args.fixed_key("landmark_distance_m")?,
                    args.fixed_key("landmark_aspect_deg")?,
                    args.fixed_key("facing_error_deg")?,
                ],
                state: None,
            }))
        },
    }]
}

/// Where a calibration in progress stands.
struct Looking {
    landmark: sparta_drivers::world::Landmark,
    /// The pan angles still to try, in order.
    pans: Vec<f64>,
    /// The one the turntable was sent to, and the ticks waited for it.
    target: f64,
    waited: u32,
    /// Sightings refused as too far from the estimate.
    refused: u32,
    /// The pose the last of them gave, when it was one the prior map allows ([`plausible`]).
    refused_pose: Option<Isometry2<f64>>,
}

struct Calibrate {
    landmark: Input,
    scan: Input,
    step: Input,
    max_jump: Input,
    keys: [Key; 4],
    state: Option<Looking>,
}

/// Two sightings agree on a pose within this, metres and radians.
const AGREE_M: f64 = 0.1;
const AGREE_RAD: f64 = 2.0 * std::f64::consts::PI / 180.0;

/// Whether two poses agree within [`AGREE_M`] and [`AGREE_RAD`].
fn agree(a: &Isometry2<f64>, b: &Isometry2<f64>) -> bool {
    (a.translation.vector - b.translation.vector).norm() <= AGREE_M
        && wrap_angle(a.rotation.angle() - b.rotation.angle()).abs() <= AGREE_RAD
}

/// Whether `pose`, what `sighting` of `landmark` gives, is one the prior map allows: the robot
/// (of radius `radius`) standing on its floor, clear of the walls and of every known obstacle,
/// and no other landmark of the map of the same look explaining the sighting with a pose nearer
/// the estimate.
fn plausible(
    prior: &crate::nav::PriorMap,
    landmark: &sparta_drivers::world::Landmark,
    sighting: &Sighting,
    pose: &Isometry2<f64>,
    estimate: &Isometry2<f64>,
    radius: f64,
) -> bool {
    let at = sparta_drivers::geometry::P2::from(pose.translation.vector);
    let inside = (prior.min.x..=prior.max.x).contains(&at.x) && (prior.min.y..=prior.max.y).contains(&at.y);
    if !inside || prior.scene().clearance(at) < radius {
        return false;
    }
    let jump = |p: &Isometry2<f64>| (p.translation.vector - estimate.translation.vector).norm();
    let own = jump(pose);
    prior
        .landmarks
        .iter()
        .filter(|l| l.id != landmark.id && l.geometry == landmark.geometry)
        .all(|other| jump(&pose_from_sighting(&LandmarkPose::from(other), sighting)) > own)
}

/// The pan angles of a scan round `centre`: the centre, then `step` either side by turns, out
/// to `scan`, all within `[min, max]` (repeats dropped).
pub fn scan_pans(centre: f64, step: f64, scan: f64, min: f64, max: f64) -> Vec<f64> {
    let mut out: Vec<f64> = vec![centre.clamp(min, max)];
    let n = if step > 0.0 { (scan / step).floor() as usize } else { 0 };
    for k in 1..=n {
        for side in [1.0, -1.0] {
            let p = (centre + side * k as f64 * step).clamp(min, max);
            if out.iter().all(|q| (q - p).abs() > 1e-6) {
                out.push(p);
            }
        }
    }
    out
}

impl Leaf for Calibrate {
    fn tick(&mut self, ctx: &mut TickCtx<'_>) -> Status {
        if !ctx.resumed {
            self.state = None;
        }
        let (Some(scan), Some(step), Some(max_jump)) =
            (self.scan.f64(ctx.bb), self.step.f64(ctx.bb), self.max_jump.f64(ctx.bb))
        else {
            ctx.say("`scan_deg`, `step_deg` and `max_jump_m` must be numbers");
            return Status::Failure;
        };
        if !(scan >= 0.0 && step > 0.0 && max_jump > 0.0) {
            ctx.say("`scan_deg` must be ≥ 0, `step_deg` and `max_jump_m` > 0");
            return Status::Failure;
        }
        let id = match self.landmark.get(ctx.bb) {
            Some(Value::Text(t)) if !t.is_empty() => t.clone(),
            _ => match ctx.shared.current_leg() {
                Some(leg) => leg.landmark.clone(),
                None => {
                    ctx.say("no `landmark` given and the world has no mission");
                    return Status::Failure;
                }
            },
        };
        let correction = ctx.shared.pose_correction;
        let shared = &*ctx.shared;
        let prior = shared.prior.as_ref();
        let prior_landmark = prior.and_then(|p| p.landmark(&id)).cloned();
        let Some(robot) = ctx.robot.as_deref_mut() else {
            ctx.say("no robot is attached to this run");
            return Status::Failure;
        };
        let result = (|| -> Result<Option<(Calibration, Isometry2<f64>)>, String> {
            robot.drive().stop().map_err(|e| e.to_string())?;
            let reading = robot.drive().odometry().map_err(|e| e.to_string())?;
            let odometry = reading.pose;
            let estimate = correction * odometry;
            let max_jump =
                max_jump.max(JUMP_SIGMAS * shared.position_sd(robot.profile(), reading.distance_m));
            let pan_limits = (robot.profile().pan.min_angle, robot.profile().pan.max_angle);
            if self.state.is_none() {
                let Some(landmark) = prior_landmark.clone() else {
                    return Err(format!("no landmark `{id}` in the prior map"));
                };
                let centre =
                    pan_towards(&LandmarkPose::from(&landmark), &estimate, pan_limits.0, pan_limits.1);
                let mut pans =
                    scan_pans(centre, step.to_radians(), scan.to_radians(), pan_limits.0, pan_limits.1);
                pans.reverse();
                let target = pans.pop().unwrap_or(centre);
                robot.pan().command(target).map_err(|e| e.to_string())?;
                self.state =
                    Some(Looking { landmark, pans, target, waited: 0, refused: 0, refused_pose: None });
                return Ok(None);
            }
            let Some(state) = self.state.as_mut() else { return Ok(None) };
            let angle = robot.pan().angle().map_err(|e| e.to_string())?;
            if wrap_angle(angle - state.target).abs() > PAN_SETTLED && state.waited < PAN_PATIENCE {
                state.waited += 1;
                return Ok(None);
            }
            let frame = robot.camera().grab().map_err(|e| e.to_string())?;
            let profile = robot.profile();
            let options = LocateOptions {
                distance_range_m: (0.6, profile.landmark_range_m + 0.5),
                ..LocateOptions::default()
            };
            let found = locate(&frame, &profile.camera, &state.landmark.geometry, &options);
            if let Some(d) = found {
                let sighting =
                    Sighting { distance_m: d.distance_m, aspect: d.aspect, bearing: d.bearing, pan: angle };
                let pose = pose_from_sighting(&LandmarkPose::from(&state.landmark), &sighting);
                let jump = (pose.translation.vector - estimate.translation.vector).norm();
                let calibration =
                    |sighting, pose| Calibration { landmark: state.landmark.id.clone(), sighting, pose };
                if jump <= max_jump {
                    return Ok(Some((calibration(sighting, pose), odometry)));
                }
                // Farther than that, two sightings from different pans that agree on a pose the
                // prior map allows are the landmark, and the estimate was out by that much.
                let allowed = prior.is_some_and(|p| {
                    plausible(
                        p,
                        &state.landmark,
                        &sighting,
                        &pose,
                        &estimate,
                        robot.profile().drive.robot_radius_m,
                    )
                });
                if allowed && state.refused_pose.is_some_and(|q| agree(&q, &pose)) {
                    return Ok(Some((calibration(sighting, pose), odometry)));
                }
                state.refused += 1;
                state.refused_pose = allowed.then_some(pose);
            }
            let Some(next) = state.pans.pop() else {
                let refused = match state.refused {
                    0 => String::new(),
                    n => format!(" ({n} sightings refused: more than {max_jump:.2} m from the estimate)"),
                };
                return Err(format!(
                    "landmark {} not found: looked {scan:.0}° either side of where it should be{refused}",
                    state.landmark.id
                ));
            };
            robot.pan().command(next).map_err(|e| e.to_string())?;
            (state.target, state.waited) = (next, 0);
            Ok(None)
        })();
        match result {
            Ok(None) => Status::Running,
            Ok(Some((calibration, odometry))) => {
                self.state = None;
                let before = correction * odometry;
                let s = &calibration.sighting;
                let text = format!(
                    "{}: D {:.3} m, aspect {:+.2}°, bearing {:+.2}° at pan {:+.1}°; the estimate moved {:.3} m, {:+.2}°",
                    calibration.landmark,
                    s.distance_m,
                    s.aspect.to_degrees(),
                    s.bearing.to_degrees(),
                    s.pan.to_degrees(),
                    (calibration.pose.translation.vector - before.translation.vector).norm(),
                    wrap_angle(calibration.pose.rotation.angle() - before.rotation.angle()).to_degrees()
                );
                ctx.say(text);
                // From now on the estimate is the calibrated pose, carried by odometry.
                ctx.shared.pose_correction = calibration.pose * odometry.inverse();
                ctx.shared.calibrations += 1;
                ctx.bb.set(self.keys[0], Value::Int(ctx.shared.calibrations as i64));
                ctx.bb.set(self.keys[1], Value::Float(calibration.sighting.distance_m));
                ctx.bb.set(self.keys[2], Value::Float(calibration.sighting.aspect.to_degrees()));
                let facing = match prior_landmark.as_ref() {
                    Some(l) => {
                        wrap_angle(calibration.pose.rotation.angle() - l.normal - std::f64::consts::PI)
                    }
                    None => 0.0,
                };
                ctx.bb.set(self.keys[3], Value::Float(facing.to_degrees()));
                ctx.shared.calibration = Some(calibration);
                Status::Success
            }
            Err(why) => {
                self.state = None;
                ctx.say(why);
                Status::Failure
            }
        }
    }

    fn halt(&mut self, robot: Option<&mut dyn sparta_drivers::Robot>) {
        self.state = None;
        super::motion::stop(robot);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_scan_alternates_sides_outwards_within_the_turntable_limits() {
        let deg = f64::to_radians;
        let got: Vec<f64> = scan_pans(0.0, deg(20.0), deg(60.0), deg(-180.0), deg(180.0))
            .into_iter()
            .map(f64::to_degrees)
            .collect();
        let want = [0.0, 20.0, -20.0, 40.0, -40.0, 60.0, -60.0];
        assert!(got.iter().zip(want).all(|(g, w)| (g - w).abs() < 1e-9) && got.len() == 7, "{got:?}");
        // Against a limit at 30°: the side beyond it collapses to the limit, once.
        let got: Vec<f64> = scan_pans(deg(20.0), deg(20.0), deg(40.0), deg(-90.0), deg(30.0))
            .into_iter()
            .map(f64::to_degrees)
            .collect();
        let want = [20.0, 30.0, 0.0, -20.0];
        assert!(got.iter().zip(want).all(|(g, w)| (g - w).abs() < 1e-9) && got.len() == 4, "{got:?}");
        // No scan: only the centre.
        assert_eq!(scan_pans(0.3, 0.1, 0.0, -1.0, 1.0), vec![0.3]);
    }
}
