//! Self-calibration (SPEC §4, Def. 5.1, dissertation §5.5): from one sighting of a landmark —
//! its distance D, aspect θ and bearing φ in the image, and the pan angle ψ of the turntable the
//! camera rides on — and the landmark's known world position L and face normal α, recover the
//! robot's world position and heading.
//!
//! The camera sits on the pan axis, which is the robot's centre (SPEC §4), so the camera's
//! position is the robot's. With θ measured counter-clockwise from the face normal to the line
//! from the disk centre to the camera (SPEC §4's sign convention) and φ positive to the left of
//! the optical axis:
//!
//! - position: C = L + D (cos(α + θ), sin(α + θ));
//! - heading: the line of sight from C to L has world direction α + θ + π, and it is the robot's
//!   heading h turned by the pan ψ and the bearing φ, so h = α + θ + π − ψ − φ.

use nalgebra::{Isometry2, Point2, Vector2};

use super::wrap;

/// What the camera measured of a landmark, and where the turntable pointed it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sighting {
    /// D: camera to the disk centre, metres.
    pub distance_m: f64,
    /// θ: aspect, radians, signed (SPEC §4).
    pub aspect: f64,
    /// φ: bearing of the disk centre from the optical axis, radians, positive to the left.
    pub bearing: f64,
    /// ψ: the turntable's angle, robot frame, radians, positive to the left.
    pub pan: f64,
}

/// A landmark's pose in the world: where its disk centre is, and which way its face looks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LandmarkPose {
    pub position: Point2<f64>,
    /// α: heading of the face normal, radians, world frame.
    pub normal: f64,
}

impl From<&sparta_drivers::world::Landmark> for LandmarkPose {
    fn from(l: &sparta_drivers::world::Landmark) -> Self {
        Self { position: l.position, normal: l.normal }
    }
}

/// The robot's world pose from `sighting` of `landmark` (Def. 5.1).
pub fn pose_from_sighting(landmark: &LandmarkPose, sighting: &Sighting) -> Isometry2<f64> {
    let out = landmark.normal + sighting.aspect;
    let c = landmark.position.coords + sighting.distance_m * Vector2::new(out.cos(), out.sin());
    let heading = wrap(out + std::f64::consts::PI - sighting.pan - sighting.bearing);
    Isometry2::new(c, heading)
}

/// The sighting of `landmark` a robot at `pose` would make with the turntable at `pan`: the
/// inverse of [`pose_from_sighting`]. `None` when the robot stands at the landmark's centre.
/// (Whether the camera could see it — behind the face, out of the field of view, too oblique —
/// is not asked here.)
pub fn expected_sighting(landmark: &LandmarkPose, pose: &Isometry2<f64>, pan: f64) -> Option<Sighting> {
    let out = pose.translation.vector - landmark.position.coords;
    let distance_m = out.norm();
    if !(distance_m > 1e-9) {
        return None;
    }
    let aspect = wrap(out.y.atan2(out.x) - landmark.normal);
    let bearing = wrap((-out.y).atan2(-out.x) - pose.rotation.angle() - pan);
    Some(Sighting { distance_m, aspect, bearing, pan })
}

/// The turntable angle that centres `landmark` in the image of a robot at `pose`, within the
/// turntable's limits `[min, max]` (robot frame, radians).
pub fn pan_towards(landmark: &LandmarkPose, pose: &Isometry2<f64>, min: f64, max: f64) -> f64 {
    let to = landmark.position.coords - pose.translation.vector;
    wrap(to.y.atan2(to.x) - pose.rotation.angle()).clamp(min, max)
}

#[cfg(test)]
mod tests {
    use std::f64::consts::PI;

    use super::*;

    /// Landmark on an east wall at (10, 4), facing west.
    fn east_wall() -> LandmarkPose {
        LandmarkPose { position: Point2::new(10.0, 4.0), normal: PI }
    }

    #[test]
    fn a_sighting_straight_down_the_axis_puts_the_robot_on_it_facing_the_landmark() {
        let s = Sighting { distance_m: 1.5, aspect: 0.0, bearing: 0.0, pan: 0.0 };
        let p = pose_from_sighting(&east_wall(), &s);
        assert!((p.translation.vector - Vector2::new(8.5, 4.0)).norm() < 1e-12);
        assert!(p.rotation.angle().abs() < 1e-12);
    }

    #[test]
    fn an_oblique_sighting_with_the_camera_panned_is_worked_by_hand() {
        // The robot at (8, 5), heading 10°. From L = (10, 4): C − L = (−2, 1), so D = √5 and the
        // line to the camera points at atan2(1, −2) = 153.434949°; θ = 153.434949° − 180° =
        // −26.565051° (clockwise from the normal: the robot stands north of the axis of a
        // west-facing landmark). C → L points at −26.565051°; the robot's heading 10° and the
        // pan −30° leave the bearing φ = −26.565051° − 10° + 30° = −6.565051°.
        let deg = f64::to_radians;
        let s = Sighting {
            distance_m: 5f64.sqrt(),
            aspect: deg(-26.565_051_177_077_99),
            bearing: deg(-6.565_051_177_077_99),
            pan: deg(-30.0),
        };
        let p = pose_from_sighting(&east_wall(), &s);
        assert!((p.translation.vector - Vector2::new(8.0, 5.0)).norm() < 1e-9, "{p}");
        assert!((p.rotation.angle() - deg(10.0)).abs() < 1e-9);
        let back = expected_sighting(&east_wall(), &p, deg(-30.0)).unwrap();
        assert!((back.distance_m - s.distance_m).abs() < 1e-12);
        assert!((back.aspect - s.aspect).abs() < 1e-12);
        assert!((back.bearing - s.bearing).abs() < 1e-12);
    }

    #[test]
    fn a_sighting_and_the_pose_it_gives_are_inverse_everywhere_in_front_of_the_landmark() {
        let l = LandmarkPose { position: Point2::new(-1.0, 2.0), normal: 0.7 };
        for i in 0..200 {
            let f = i as f64;
            let (d, theta) = (0.8 + (f * 0.37) % 4.0, ((f * 0.61) % 2.6) - 1.3);
            let out = l.normal + theta;
            let c = l.position.coords + d * Vector2::new(out.cos(), out.sin());
            let pose = Isometry2::new(c, wrap(f * 1.7));
            let pan = ((f * 0.23) % 3.0) - 1.5;
            let s = expected_sighting(&l, &pose, pan).unwrap();
            assert!((s.distance_m - d).abs() < 1e-9 && (s.aspect - theta).abs() < 1e-9);
            let back = pose_from_sighting(&l, &s);
            assert!((back.translation.vector - c).norm() < 1e-9);
            assert!(wrap(back.rotation.angle() - pose.rotation.angle()).abs() < 1e-9);
        }
    }

    #[test]
    fn an_aspect_error_moves_the_position_across_the_line_of_sight_by_d_times_it() {
        // The sensitivity that sizes the calibration error: δC = D δθ, perpendicular to the
        // line of sight; the heading takes the same δθ.
        let s = Sighting { distance_m: 2.0, aspect: 0.3, bearing: 0.05, pan: 0.1 };
        let e = 1e-3;
        let a = pose_from_sighting(&east_wall(), &s);
        let b = pose_from_sighting(&east_wall(), &Sighting { aspect: s.aspect + e, ..s });
        let moved = b.translation.vector - a.translation.vector;
        assert!((moved.norm() - 2.0 * e).abs() < 1e-8);
        let sight = a.translation.vector - east_wall().position.coords;
        // A chord of the circle of radius D: at right angles to the line of sight to within δθ/2.
        assert!(moved.dot(&sight).abs() / (moved.norm() * sight.norm()) < e);
        assert!((wrap(b.rotation.angle() - a.rotation.angle()) - e).abs() < 1e-12);
    }

    #[test]
    fn the_pan_that_centres_the_landmark_respects_the_turntable_limits() {
        let pose = Isometry2::new(Vector2::new(8.0, 4.0), PI / 2.0);
        // The landmark is due east, 90° to the right.
        let free = pan_towards(&east_wall(), &pose, -PI, PI);
        assert!((free + PI / 2.0).abs() < 1e-12);
        assert_eq!(pan_towards(&east_wall(), &pose, -1.0, 1.0), -1.0);
        let s = expected_sighting(&east_wall(), &pose, free).unwrap();
        assert!(s.bearing.abs() < 1e-12);
    }
}
