//! The docking manoeuvre (SPEC §4 "Vision-based plan" (iii), dissertation §5.9): after
//! self-calibration, get onto the landmark's axis, facing it, so that the visual servo starts
//! where the landmark projects as a circle.
//!
//! As printed, for a robot facing the landmark at distance D and aspect θ: rotate π/2 − θ, move
//! D sin θ, rotate −π/2. It moves perpendicular to the axis onto its foot point, at D cos θ from
//! the face. For θ < 0 the printed move is backwards; [`printed`] goes forwards instead (rotate
//! −π/2 − θ, move D |sin θ|, rotate π/2), since a robot's bumper and sonars face forwards.
//! [`onto_axis`] plans the same from any calibrated pose (the robot need not face the landmark,
//! the camera may be panned), onto the axis at a chosen distance.

use nalgebra::{Isometry2, Vector2};

use super::calibrate::LandmarkPose;
use super::wrap;

/// One step of the manoeuvre: turn on the spot (radians, positive counter-clockwise) or move
/// straight (metres, positive forwards).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Step {
    Turn(f64),
    Move(f64),
}

/// §5.9 (iii) for a robot facing the landmark at `distance_m` and `aspect` θ.
pub fn printed(distance_m: f64, aspect: f64) -> [Step; 3] {
    let side = if aspect >= 0.0 { 1.0 } else { -1.0 };
    let half = std::f64::consts::FRAC_PI_2;
    [Step::Turn(side * half - aspect), Step::Move(distance_m * aspect.sin().abs()), Step::Turn(-side * half)]
}

/// Turn towards the point of the landmark's axis `axis_distance_m` out from its face, move
/// there, turn to face the landmark: from `pose` (the calibrated pose).
pub fn onto_axis(landmark: &LandmarkPose, pose: &Isometry2<f64>, axis_distance_m: f64) -> [Step; 3] {
    let normal = Vector2::new(landmark.normal.cos(), landmark.normal.sin());
    let foot = landmark.position.coords + normal * axis_distance_m;
    let way = foot - pose.translation.vector;
    let heading = pose.rotation.angle();
    let facing = landmark.normal + std::f64::consts::PI;
    // Already there (within a millimetre): only the final turn.
    if way.norm() < 1e-3 {
        return [Step::Turn(0.0), Step::Move(0.0), Step::Turn(wrap(facing - heading))];
    }
    let first = wrap(way.y.atan2(way.x) - heading);
    [Step::Turn(first), Step::Move(way.norm()), Step::Turn(wrap(facing - heading - first))]
}

/// Where `steps` take a robot starting at `pose`, exactly.
pub fn apply(pose: &Isometry2<f64>, steps: &[Step]) -> Isometry2<f64> {
    let (mut p, mut h) = (pose.translation.vector, pose.rotation.angle());
    for s in steps {
        match *s {
            Step::Turn(a) => h = wrap(h + a),
            Step::Move(d) => p += d * Vector2::new(h.cos(), h.sin()),
        }
    }
    Isometry2::new(p, h)
}

#[cfg(test)]
mod tests {
    use std::f64::consts::{FRAC_PI_2, PI};

    use nalgebra::Point2;

    use super::*;
    use crate::hybrid::calibrate::{Sighting, pose_from_sighting};

    /// At the origin, facing +x.
    fn landmark() -> LandmarkPose {
        LandmarkPose { position: Point2::origin(), normal: 0.0 }
    }

    fn assert_steps(got: [Step; 3], want: [Step; 3]) {
        for (g, w) in got.iter().zip(want) {
            match (g, w) {
                (Step::Turn(a), Step::Turn(b)) | (Step::Move(a), Step::Move(b)) => {
                    assert!((a - b).abs() < 1e-12, "{got:?} vs {want:?}")
                }
                _ => panic!("{got:?} vs {want:?}"),
            }
        }
    }

    #[test]
    fn as_printed_at_30_degrees_and_2_m() {
        // Rotate π/2 − 30° = 60°, move 2 sin 30° = 1 m, rotate −90°.
        assert_steps(
            printed(2.0, 30f64.to_radians()),
            [Step::Turn(60f64.to_radians()), Step::Move(1.0), Step::Turn(-FRAC_PI_2)],
        );
        // Mirrored, forwards: rotate −60°, move 1 m, rotate +90°.
        assert_steps(
            printed(2.0, -30f64.to_radians()),
            [Step::Turn(-60f64.to_radians()), Step::Move(1.0), Step::Turn(FRAC_PI_2)],
        );
    }

    #[test]
    fn the_printed_manoeuvre_ends_on_the_axis_at_d_cos_theta_facing_the_landmark() {
        for deg in [-55.0, -30.0, -5.0, 0.0, 12.0, 30.0, 60.0] {
            let theta = f64::to_radians(deg);
            let d = 2.5;
            let start = pose_from_sighting(
                &landmark(),
                &Sighting { distance_m: d, aspect: theta, bearing: 0.0, pan: 0.0 },
            );
            let end = apply(&start, &printed(d, theta));
            assert!(
                (end.translation.vector - Vector2::new(d * theta.cos(), 0.0)).norm() < 1e-12,
                "{deg}°: {end}"
            );
            assert!(wrap(end.rotation.angle() - PI).abs() < 1e-12, "{deg}°");
        }
    }

    #[test]
    fn from_a_facing_pose_onto_axis_is_the_printed_manoeuvre() {
        let (d, theta) = (2.0, 25f64.to_radians());
        let start = pose_from_sighting(
            &landmark(),
            &Sighting { distance_m: d, aspect: theta, bearing: 0.0, pan: 0.0 },
        );
        assert_steps(onto_axis(&landmark(), &start, d * theta.cos()), printed(d, theta));
    }

    #[test]
    fn from_any_calibrated_pose_it_ends_on_the_axis_at_the_distance_asked_facing_the_landmark() {
        let l = LandmarkPose { position: Point2::new(9.95, 4.0), normal: PI };
        for i in 0..50 {
            let f = i as f64;
            let s = Sighting {
                distance_m: 1.0 + (f * 0.29) % 2.5,
                aspect: ((f * 0.53) % 2.0) - 1.0,
                bearing: ((f * 0.11) % 0.6) - 0.3,
                pan: ((f * 0.7) % 3.0) - 1.5,
            };
            let start = pose_from_sighting(&l, &s);
            let end = apply(&start, &onto_axis(&l, &start, 1.3));
            assert!((end.translation.vector - Vector2::new(8.65, 4.0)).norm() < 1e-9, "{end}");
            assert!(end.rotation.angle().abs() < 1e-9);
        }
    }

    #[test]
    fn already_on_the_axis_only_the_last_turn_remains() {
        let start = Isometry2::new(Vector2::new(1.5, 0.0), PI - 0.2);
        assert_steps(
            onto_axis(&landmark(), &start, 1.5),
            [Step::Turn(0.0), Step::Move(0.0), Step::Turn(0.2)],
        );
    }
}
