//! Differential-drive motion with acceleration limits: the commanded (v, ω) is approached at the
//! profile's acceleration, deceleration and angular-acceleration limits, then the pose moves
//! along the exact arc. The simulator moves its base by it, and the walker guard rolls commands
//! out by it (a base at 0.7 m/s told to back off goes on forward for a while).

use nalgebra::{Isometry2, Vector2};

use crate::profile::Drive;

/// The base's actual speeds.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Motion {
    pub v: f64,
    pub omega: f64,
}

/// Move `current` towards `target` by at most `up` (speeding up) or `down` (slowing down).
fn ramp(current: f64, target: f64, up: f64, down: f64) -> f64 {
    let speeding_up = target.abs() > current.abs() && target.signum() == current.signum() || current == 0.0;
    let step = if speeding_up { up } else { down };
    if (target - current).abs() <= step { target } else { current + step * (target - current).signum() }
}

/// Clamp a command to what the base can do: |v| ≤ top speed, |ω| ≤ max turn rate.
pub fn clamp_command(drive: &Drive, v: f64, omega: f64) -> (f64, f64) {
    let v = if v.is_finite() { v.clamp(-drive.top_speed_mps, drive.top_speed_mps) } else { 0.0 };
    let w = if omega.is_finite() { omega.clamp(-drive.max_omega_radps, drive.max_omega_radps) } else { 0.0 };
    (v, w)
}

/// One step of `dt` seconds: ramp the speeds towards the command, then integrate the pose along
/// the arc. Returns the new motion and pose, and the (distance, heading change) travelled.
pub fn step(
    drive: &Drive,
    pose: Isometry2<f64>,
    motion: Motion,
    cmd: (f64, f64),
    dt: f64,
) -> (Motion, Isometry2<f64>, f64, f64) {
    let v = ramp(motion.v, cmd.0, drive.max_accel_mps2 * dt, drive.max_decel_mps2 * dt);
    let omega = ramp(motion.omega, cmd.1, drive.max_alpha_radps2 * dt, drive.max_alpha_radps2 * dt);
    // Average of the speeds at the start and end of the step (trapezoid).
    let ds = 0.5 * (motion.v + v) * dt;
    let dth = 0.5 * (motion.omega + omega) * dt;
    (Motion { v, omega }, advance(pose, ds, dth), ds, dth)
}

/// The pose after moving `ds` along an arc that turns by `dth`.
pub fn advance(pose: Isometry2<f64>, ds: f64, dth: f64) -> Isometry2<f64> {
    let th = pose.rotation.angle();
    // Chord of the arc: length 2R sin(dθ/2) at heading θ + dθ/2 (→ ds as dθ → 0).
    let chord = if dth.abs() < 1e-9 { ds } else { 2.0 * ds / dth * (dth / 2.0).sin() };
    let mid = th + dth / 2.0;
    let t = pose.translation.vector + Vector2::new(chord * mid.cos(), chord * mid.sin());
    Isometry2::new(t, th + dth)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::profile::Profile;

    #[test]
    fn accelerates_at_the_limit_then_cruises() {
        let d = Profile::sparta().drive;
        let mut m = Motion::default();
        let mut pose = Isometry2::identity();
        let mut travelled = 0.0;
        for _ in 0..100 {
            let (m2, p2, ds, _) = step(&d, pose, m, (0.5, 0.0), 0.01);
            m = m2;
            pose = p2;
            travelled += ds;
        }
        // 0.5 m/s at 0.5 m/s² takes 1 s: distance 0.25 m, then it cruises.
        assert!((m.v - 0.5).abs() < 1e-12);
        assert!((travelled - 0.25).abs() < 1e-9, "{travelled}");
        assert!((pose.translation.vector.x - 0.25).abs() < 1e-9);
    }

    #[test]
    fn a_quarter_circle_ends_where_geometry_says() {
        let p = advance(Isometry2::identity(), std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2);
        // Radius 1: from (0,0) heading +x to (1,1) heading +y.
        assert!((p.translation.vector - Vector2::new(1.0, 1.0)).norm() < 1e-12);
        assert!((p.rotation.angle() - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    }

    #[test]
    fn commands_are_clamped_and_nan_is_zero() {
        let d = Profile::sparta().drive;
        assert_eq!(clamp_command(&d, 5.0, f64::NAN), (0.85, 0.0));
    }
}
