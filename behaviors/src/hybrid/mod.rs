//! Hybrid navigation (SPEC §4 "Self-calibration", §5.9 and §5; dissertation ch. 5.5, 5.7, 5.9
//! and 6), as plain functions:
//!
//! - [`calibrate`]: the robot's world pose from one sighting of a landmark whose pose is known
//!   (Def. 5.1), and the sighting a pose predicts (where to point the camera).
//! - [`manoeuvre`]: the docking manoeuvre of §5.9 (iii): turn, move across, turn onto the
//!   landmark's axis.
//! - [`servo`]: the visual servo law (eq. 5.33) with the profile's saturations.
//! - [`zone`]: the dead-reckoning uncertainty at the end of a leg, and the target zone round
//!   its goal (ch. 6).

pub mod calibrate;
pub mod manoeuvre;
pub mod servo;
pub mod zone;

/// `a` wrapped to (−π, π].
pub(crate) fn wrap(a: f64) -> f64 {
    let t = a.rem_euclid(std::f64::consts::TAU);
    if t > std::f64::consts::PI { t - std::f64::consts::TAU } else { t }
}
