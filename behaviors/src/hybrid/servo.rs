//! The visual servo (SPEC §4, eq. 5.33, dissertation §5.7): near the landmark's axis, steer on
//! the tracked disk's bearing and close the distance,
//!
//! ω_{k+1} = K_a (θ_k − θ_T),  v_{k+1} = K_d (D_k − D_T),
//!
//! where the controlled angle θ_k is the landmark's bearing in the image (positive to the left,
//! so a positive ω turns towards it) and θ_T = 0; both saturated at the profile's limits. The
//! speed never reverses: a servo that overshoots stops (the dock distance is approached from
//! afar, and backing blind is not this law's business).
//!
//! Steering on θ_T = 0 drives along the line to the landmark, so an offset from its axis shrinks
//! only in proportion to the distance. [`bearing_target`] adds what sparta does beyond the
//! dissertation: θ_T is where the landmark appears when heading for a point of the axis just
//! past the dock distance (by the calibrated pose estimate), so the servo also closes onto the
//! axis; on the axis it is 0, the dissertation's law.

use sparta_drivers::profile::Servo;

/// One servo step's command.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ServoCommand {
    pub v_mps: f64,
    pub omega_radps: f64,
    /// Whether the distance is within the profile's tolerance of the target: docked.
    pub arrived: bool,
}

/// Eq. 5.33 for a landmark seen at `bearing` (radians) and `distance_m`, to stop at
/// `target_m`.
pub fn command(gains: &Servo, bearing: f64, distance_m: f64, target_m: f64) -> ServoCommand {
    let to_go = distance_m - target_m;
    let arrived = to_go <= gains.tolerance_m;
    let omega = (gains.k_angle * bearing).clamp(-gains.max_turn_radps, gains.max_turn_radps);
    let v = if arrived { 0.0 } else { (gains.k_distance * to_go).clamp(0.0, gains.max_speed_mps) };
    ServoCommand { v_mps: v, omega_radps: omega, arrived }
}

/// θ_T for a robot at `estimate` heading for the point of `landmark`'s axis `aim_m` out from
/// its face: the bearing at which the landmark then appears (positive to the left). 0 on the
/// axis; the sign of the offset's side elsewhere.
pub fn bearing_target(
    landmark: &crate::hybrid::calibrate::LandmarkPose,
    estimate: &nalgebra::Isometry2<f64>,
    aim_m: f64,
) -> f64 {
    let p = nalgebra::Point2::from(estimate.translation.vector);
    let normal = nalgebra::Vector2::new(landmark.normal.cos(), landmark.normal.sin());
    let aim = landmark.position + normal * aim_m;
    let (to_landmark, to_aim) = (landmark.position - p, aim - p);
    super::wrap(to_landmark.y.atan2(to_landmark.x) - to_aim.y.atan2(to_aim.x))
}

#[cfg(test)]
mod tests {
    use sparta_drivers::Profile;

    use crate::hybrid::calibrate::LandmarkPose;

    use super::*;

    fn gains() -> Servo {
        Servo { k_angle: 1.0, k_distance: 0.5, max_speed_mps: 0.15, max_turn_radps: 0.25, tolerance_m: 0.005 }
    }

    #[test]
    fn the_law_is_proportional_inside_its_saturations() {
        // 0.1 m to go, 2° to the left: v = 0.5 × 0.1, ω = 1.0 × 2°.
        let c = command(&gains(), 2f64.to_radians(), 1.1, 1.0);
        assert!((c.v_mps - 0.05).abs() < 1e-12);
        assert!((c.omega_radps - 2f64.to_radians()).abs() < 1e-12);
        assert!(!c.arrived);
    }

    #[test]
    fn far_off_and_far_round_it_saturates() {
        let c = command(&gains(), -0.6, 3.0, 1.0);
        assert_eq!(c.v_mps, 0.15);
        assert_eq!(c.omega_radps, -0.25);
    }

    #[test]
    fn within_the_tolerance_or_past_the_target_it_stops_going_forward_and_says_so() {
        let c = command(&gains(), 0.01, 1.004, 1.0);
        assert!(c.arrived && c.v_mps == 0.0);
        let c = command(&gains(), 0.0, 0.97, 1.0);
        assert!(c.arrived && c.v_mps == 0.0, "never backs: {c:?}");
        assert!((command(&gains(), 0.01, 0.97, 1.0).omega_radps - 0.01).abs() < 1e-12, "still steers");
    }

    #[test]
    fn the_bearing_target_aims_past_the_dock_onto_the_axis() {
        // The landmark at the origin facing +x; aim at the axis 0.8 m out.
        let l = LandmarkPose { position: nalgebra::Point2::origin(), normal: 0.0 };
        let on_axis = nalgebra::Isometry2::new(nalgebra::Vector2::new(2.0, 0.0), std::f64::consts::PI);
        assert!(bearing_target(&l, &on_axis, 0.8).abs() < 1e-12);
        // 0.1 m off the axis (+y), 2 m out: heading for the aim point, 1.2 m ahead along x and
        // 0.1 m across, the landmark appears atan(0.1/1.2) − atan(0.1/2) = 4.764° − 2.862° =
        // 1.901° to the right (negative).
        let off = nalgebra::Isometry2::new(nalgebra::Vector2::new(2.0, 0.1), std::f64::consts::PI);
        let want = (0.1f64 / 2.0).atan() - (0.1f64 / 1.2).atan();
        assert!((bearing_target(&l, &off, 0.8) - want).abs() < 1e-12);
        assert!((want.to_degrees() + 1.901).abs() < 1e-3);
        // The heading does not matter: it is a bearing between two directions.
        let turned = nalgebra::Isometry2::new(nalgebra::Vector2::new(2.0, 0.1), 2.0);
        assert!((bearing_target(&l, &turned, 0.8) - want).abs() < 1e-12);
    }

    #[test]
    fn steering_on_the_bearing_target_closes_onto_the_axis() {
        // As fig. 5.14's case below, but 0.1 m off the axis and steering on θ − θ_T with the aim
        // 0.2 m past the dock: at the dock the offset is far below θ_T = 0's (which keeps 1/1.8
        // of it).
        let gains = Profile::sparta().servo;
        let l = LandmarkPose { position: nalgebra::Point2::origin(), normal: 0.0 };
        let (target, dt) = (1.0, 1.0 / 3.2);
        let (mut x, mut y, mut h) = (1.8f64, 0.1f64, std::f64::consts::PI);
        for _ in 0..200 {
            let distance = x.hypot(y);
            let bearing = super::super::wrap((-y).atan2(-x) - h);
            let aim =
                bearing_target(&l, &nalgebra::Isometry2::new(nalgebra::Vector2::new(x, y), h), target - 0.2);
            let c = command(&gains, bearing - aim, distance, target);
            if c.arrived {
                break;
            }
            for _ in 0..10 {
                h += c.omega_radps * dt / 10.0;
                x += c.v_mps * h.cos() * dt / 10.0;
                y += c.v_mps * h.sin() * dt / 10.0;
            }
        }
        assert!((x.hypot(y) - target).abs() <= gains.tolerance_m + 1e-9);
        assert!(y.abs() < 0.1 / 1.8 / 2.0, "{y} m off the axis");
    }

    #[test]
    fn from_an_8_degree_heading_error_the_loop_converges_on_the_axis_at_the_dock_distance() {
        // The dissertation's fig. 5.14 case, on SPARTA's gains: the robot on the landmark's axis
        // 1.8 m out, its heading 8° off, the law run at 3.2 frames/s on exact measurements, the
        // base following each command for the frame's time (unicycle kinematics).
        let gains = Profile::sparta().servo;
        let (target, dt) = (1.0, 1.0 / 3.2);
        // The landmark at the origin facing +x; the robot at (1.8, 0) facing π + 8°.
        let (mut x, mut y, mut h) = (1.8f64, 0.0f64, std::f64::consts::PI + 8f64.to_radians());
        let mut frames = 0;
        let last = loop {
            let distance = x.hypot(y);
            let bearing = super::super::wrap((-y).atan2(-x) - h);
            let c = command(&gains, bearing, distance, target);
            if c.arrived || frames == 200 {
                break (distance, bearing, frames);
            }
            for _ in 0..10 {
                h += c.omega_radps * dt / 10.0;
                x += c.v_mps * h.cos() * dt / 10.0;
                y += c.v_mps * h.sin() * dt / 10.0;
            }
            frames += 1;
        };
        let (distance, bearing, frames) = last;
        assert!(frames < 200, "converged");
        assert!((distance - target).abs() <= gains.tolerance_m + 1e-9, "{distance}");
        assert!(bearing.abs() < 0.5f64.to_radians(), "{}°", bearing.to_degrees());
        // Steering on the bearing leaves the robot near the axis, not on it: this is what the
        // manoeuvre before the servo, and the fine heading after it, are for.
        assert!(y.abs() < 0.05, "{y} m off the axis");
    }
}
