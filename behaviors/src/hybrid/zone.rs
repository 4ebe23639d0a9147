//! Target zones (SPEC §5, dissertation ch. 6): how far dead reckoning may have drifted by the
//! end of a leg, and so how large a region round the goal the robot must be able to find its
//! landmark from.
//!
//! The position covariance at the end of a straight leg of length L (the first-order
//! propagation of Leonard & Durrant-Whyte, for the odometry error model of
//! `sparta_drivers::sim::odometry`, whose terms it takes): along the leg
//! σ_k² L² + σ_s² L, across it σ_b² L⁴/4 + σ_θ² L³/3 + σ_h0² L² (σ_h0: the heading's 1 σ at the
//! start), rotated into the world by the leg's direction, plus the start's position covariance.
//!
//! The zone is the circle round the goal that holds the end position with the chosen
//! confidence (k σ of the ellipse's major axis), no larger than the region the landmark can be
//! calibrated from: within the camera's range, outside the closest distance at which the disk
//! still fits the image, and within the largest aspect the measurement holds at.

use nalgebra::{Matrix2, Point2, Vector2};
use sparta_drivers::sim::odometry::OdometryErrors;

use super::calibrate::LandmarkPose;

/// k for a 95 % confidence region of a 2-D Gaussian: √χ²₂(0.95) = √(−2 ln 0.05).
pub const K_95: f64 = 2.447_746_830_680_816;

/// Position covariance at the end of the straight leg `from` → `to`, starting with position
/// covariance `start` and heading variance `heading_var` (rad²).
pub fn leg_covariance(
    errors: &OdometryErrors,
    from: Point2<f64>,
    to: Point2<f64>,
    start: Matrix2<f64>,
    heading_var: f64,
) -> Matrix2<f64> {
    let leg = to - from;
    let l = leg.norm();
    if l < 1e-12 {
        return start;
    }
    let along = errors.scale_sd.powi(2) * l * l + errors.distance_noise.powi(2) * l;
    let across = errors.drift_sd_radpm.powi(2) * l.powi(4) / 4.0
        + errors.heading_noise.powi(2) * l.powi(3) / 3.0
        + heading_var * l * l;
    let (u, n) = (leg / l, Vector2::new(-leg.y, leg.x) / l);
    start + along * u * u.transpose() + across * n * n.transpose()
}

/// The 1 σ ellipse of a position covariance: semi-axes (major ≥ minor) and the major axis'
/// direction, radians.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SigmaEllipse {
    pub major_m: f64,
    pub minor_m: f64,
    pub angle: f64,
}

impl SigmaEllipse {
    pub fn of(cov: &Matrix2<f64>) -> Self {
        let (a, b, c) = (cov[(0, 0)], cov[(0, 1)], cov[(1, 1)]);
        let mean = (a + c) / 2.0;
        let spread = (((a - c) / 2.0).powi(2) + b * b).sqrt();
        Self {
            major_m: (mean + spread).max(0.0).sqrt(),
            minor_m: (mean - spread).max(0.0).sqrt(),
            angle: 0.5 * (2.0 * b).atan2(a - c),
        }
    }
}

/// Where a landmark can be calibrated from (SPEC §4: its measurement holds from `min_m` to
/// `max_m` away and up to `max_aspect` off its axis).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CalibrationRegion {
    pub min_m: f64,
    pub max_m: f64,
    pub max_aspect: f64,
}

/// The largest aspect the landmark measurement is trusted at: the vision suite measures up to 60°.
pub const MAX_CALIBRATION_ASPECT_DEG: f64 = 60.0;

impl CalibrationRegion {
    /// The region of a robot profile's camera and landmarks: from where the primary disk
    /// (radius R) first fits the image's height, 2 f_y R / height, out to the detection range,
    /// and up to [`MAX_CALIBRATION_ASPECT_DEG`] off the axis.
    pub fn of_profile(profile: &sparta_drivers::Profile) -> Self {
        let height = profile.camera.height.max(1) as f64;
        Self {
            min_m: 2.0 * profile.camera.fy * profile.landmark.primary_radius / height,
            max_m: profile.landmark_range_m,
            max_aspect: MAX_CALIBRATION_ASPECT_DEG.to_radians(),
        }
    }

    /// The radius of the largest circle round `point` inside the region of `landmark`; 0 when
    /// `point` is outside it.
    pub fn room_round(&self, landmark: &LandmarkPose, point: Point2<f64>) -> f64 {
        let out = point - landmark.position;
        let d = out.norm();
        let normal = Vector2::new(landmark.normal.cos(), landmark.normal.sin());
        let off_axis = (out.x * normal.y - out.y * normal.x).abs().atan2(out.dot(&normal));
        if d < self.min_m || d > self.max_m || off_axis > self.max_aspect {
            return 0.0;
        }
        // The sides of the cone are lines through the landmark at ±max_aspect off its axis.
        let to_side = d * (self.max_aspect - off_axis).min(std::f64::consts::FRAC_PI_2).sin();
        (self.max_m - d).min(d - self.min_m).min(to_side)
    }
}

/// A goal's target zone: the radius the end of the leg falls within with confidence `k` σ, and
/// whether the landmark can be calibrated from all of it (if not, the leg needs an intermediate
/// landmark, §5.8; the zone is then the calibration room, and reaching it is not assured).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TargetZone {
    pub radius_m: f64,
    pub uncertainty_m: f64,
    pub calibratable: bool,
}

/// The target zone round `goal` for an end-of-leg covariance `cov`.
pub fn target_zone(
    cov: &Matrix2<f64>,
    k: f64,
    region: &CalibrationRegion,
    landmark: &LandmarkPose,
    goal: Point2<f64>,
) -> TargetZone {
    let uncertainty_m = k * SigmaEllipse::of(cov).major_m;
    let room = region.room_round(landmark, goal);
    TargetZone { radius_m: uncertainty_m.min(room), uncertainty_m, calibratable: uncertainty_m <= room }
}

#[cfg(test)]
mod tests {
    use std::f64::consts::PI;

    use super::*;

    fn sparta_errors() -> OdometryErrors {
        OdometryErrors::calibrated(0.15, 0.2)
    }

    #[test]
    fn the_covariance_s_trace_is_the_error_model_s_mean_square_error() {
        let e = sparta_errors();
        for l in [0.5, 3.0, 10.0, 17.0] {
            let cov =
                leg_covariance(&e, Point2::origin(), Point2::new(l * 0.6, l * 0.8), Matrix2::zeros(), 0.0);
            assert!((cov.trace() - e.position_mse(l)).abs() < 1e-12 * e.position_mse(l).max(1.0), "{l}");
        }
        // At 10 m the 1 σ position error is the profile's 15 % of distance: 1.5 m.
        let cov = leg_covariance(&e, Point2::origin(), Point2::new(10.0, 0.0), Matrix2::zeros(), 0.0);
        assert!((cov.trace().sqrt() - 1.5).abs() < 1e-12);
    }

    #[test]
    fn along_and_across_the_leg_go_where_the_leg_points() {
        let e = sparta_errors();
        let l = 8.0;
        let east = leg_covariance(&e, Point2::origin(), Point2::new(l, 0.0), Matrix2::zeros(), 0.0);
        let north = leg_covariance(&e, Point2::origin(), Point2::new(0.0, l), Matrix2::zeros(), 0.0);
        let along = e.scale_sd.powi(2) * l * l + e.distance_noise.powi(2) * l;
        assert!((east[(0, 0)] - along).abs() < 1e-12 && (north[(1, 1)] - along).abs() < 1e-12);
        assert!((east[(1, 1)] - north[(0, 0)]).abs() < 1e-12);
        assert!(east[(0, 1)].abs() < 1e-12);
        // Mostly a scale error: the ellipse's major axis lies along the leg.
        assert!((SigmaEllipse::of(&north).angle.abs() - PI / 2.0).abs() < 1e-9);
    }

    #[test]
    fn a_heading_error_at_the_start_widens_the_ellipse_across_the_leg_by_l_sigma() {
        let e =
            OdometryErrors { scale_sd: 0.0, drift_sd_radpm: 0.0, distance_noise: 0.0, heading_noise: 0.0 };
        // 1° of heading error at the start, a 5 m leg: 5 sin 1° ≈ 5 × 0.017453 = 0.087 m across.
        let sd = 1f64.to_radians();
        let cov = leg_covariance(&e, Point2::origin(), Point2::new(5.0, 0.0), Matrix2::zeros(), sd * sd);
        let s = SigmaEllipse::of(&cov);
        assert!((s.major_m - 5.0 * sd).abs() < 1e-12 && s.minor_m.abs() < 1e-9);
        assert!((s.angle.abs() - PI / 2.0).abs() < 1e-9);
    }

    #[test]
    fn the_calibration_room_is_the_nearest_of_range_limits_and_the_cone_s_sides() {
        // A landmark at the origin facing +x; calibratable from 0.7 to 4 m and within 60°.
        let l = LandmarkPose { position: Point2::origin(), normal: 0.0 };
        let r = CalibrationRegion { min_m: 0.7, max_m: 4.0, max_aspect: 60f64.to_radians() };
        // On the axis 2 m out: 2 to the far limit, 1.3 to the near one, 2 sin 60° = 1.732 to a side.
        assert!((r.room_round(&l, Point2::new(2.0, 0.0)) - 1.3).abs() < 1e-12);
        // 3.5 m out: 0.5 m to the far limit.
        assert!((r.room_round(&l, Point2::new(3.5, 0.0)) - 0.5).abs() < 1e-12);
        // 3 m out at 45° off the axis: 3 sin 15° = 0.776 m to the side, 1 m to the far limit.
        let p = Point2::new(3.0 * 45f64.to_radians().cos(), 3.0 * 45f64.to_radians().sin());
        assert!((r.room_round(&l, p) - 3.0 * 15f64.to_radians().sin()).abs() < 1e-12);
        // Behind the face, or beyond the range: nowhere.
        assert_eq!(r.room_round(&l, Point2::new(-1.0, 0.0)), 0.0);
        assert_eq!(r.room_round(&l, Point2::new(4.5, 0.0)), 0.0);
    }

    #[test]
    fn the_sparta_profile_calibrates_from_where_the_disk_fits_to_the_detection_range() {
        let p = sparta_drivers::Profile::sparta();
        let r = CalibrationRegion::of_profile(&p);
        // f_y = 600 px, R = 0.25 m, 480 rows: 2 × 600 × 0.25 / 480 = 0.625 m; out to 4 m, 60°.
        assert!((r.min_m - 2.0 * p.camera.fy * p.landmark.primary_radius / 480.0).abs() < 1e-12);
        assert!(r.min_m > 0.5 && r.min_m < 0.7, "{r:?}");
        assert_eq!(r.max_m, p.landmark_range_m);
        assert!((r.max_aspect - PI / 3.0).abs() < 1e-12);
    }

    #[test]
    fn a_long_leg_outgrows_the_calibration_room_and_says_so() {
        let e = sparta_errors();
        let l = LandmarkPose { position: Point2::new(10.0, 0.0), normal: PI };
        let region = CalibrationRegion { min_m: 0.7, max_m: 4.0, max_aspect: 60f64.to_radians() };
        let goal = Point2::new(8.0, 0.0);
        let short = leg_covariance(&e, Point2::new(5.0, 0.0), goal, Matrix2::zeros(), 0.0);
        let z = target_zone(&short, K_95, &region, &l, goal);
        assert!(z.calibratable && z.radius_m == z.uncertainty_m, "{z:?}");
        let long = leg_covariance(&e, Point2::new(-8.0, 0.0), goal, Matrix2::zeros(), 0.0);
        let z = target_zone(&long, K_95, &region, &l, goal);
        assert!(!z.calibratable && (z.radius_m - 1.3).abs() < 1e-12, "{z:?}");
    }
}
