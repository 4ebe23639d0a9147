//! Correcting dead reckoning against the prior map: an extended Kalman filter on the robot's
//! pose that tracks the walls and known obstacles with sonar (Leonard & Durrant-Whyte's
//! map-based localization by tracking geometric beacons, with the simulator's beam model as the
//! measurement model).
//!
//! **Predict.** Odometry moves the estimate; the covariance P grows with the distance driven by
//! the profile's dead-reckoning error e (1 σ position error per metre at L₀ = 10 m, `odometry.rs`
//! in the drivers): along track by e²·L₀ per metre (a random walk that reaches e·L at L = L₀ and
//! overstates the error over shorter drives), across track through a heading variance of
//! e²/L₀ per metre, and by (2 % of the turn)² per turn.
//!
//! **Update.** For each sonar with an echo the prior map predicts the noise-free reading h(x)
//! ([`sparta_drivers::sim::sonar::sonar_true_range`] on a scene of walls and known obstacles).
//! J = ∂h/∂x is taken by central differences for a rigid motion (δx, δy, δθ) about the robot
//! centre. With r = z − h(x) and S = J P Jᵀ + R (R: range noise plus 3 cm of model error), a
//! reading with r² > g² S is rejected — the echo of an unknown or moving obstacle, or of a
//! surface the prior map lacks; otherwise K = P Jᵀ / S, x += K r, P = (I − K J) P, one reading
//! after another.

use nalgebra::{Isometry2, Matrix3, Rotation2, UnitComplex, Vector3};
use sparta_drivers::Echo;
use sparta_drivers::geometry::{P2, V2};
use sparta_drivers::profile::Profile;
use sparta_drivers::sim::Scene;
use sparta_drivers::sim::sonar::sonar_true_range;

use crate::fusion::SonarReading;

/// Finite-difference steps: metres and radians.
const EPS_T: f64 = 0.01;
const EPS_R: f64 = 0.005;
/// L₀ of the drivers' odometry model, metres.
const CALIBRATION_DISTANCE_M: f64 = 10.0;
/// Model error of a predicted range beyond the sensor's own noise, metres.
const MODEL_SD_M: f64 = 0.03;
/// Largest believable ∂range/∂position; a larger one is a beam jumping past a corner.
const MAX_SLOPE: f64 = 3.0;
/// Heading noise per radian turned.
const TURN_SD: f64 = 0.02;

/// The pose filter: covariance of the pose estimate, and the odometry it last saw.
#[derive(Debug, Clone, PartialEq)]
pub struct PoseFilter {
    /// Covariance of (x, y, θ), world frame, θ about the robot centre.
    pub cov: Matrix3<f64>,
    /// Rejection gate g, in standard deviations of the innovation.
    pub gate_sigmas: f64,
    last_odometry: Option<Isometry2<f64>>,
}

/// What one update did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Correction {
    /// The rigid motion to apply to the pose estimate (world frame).
    pub delta: Isometry2<f64>,
    /// Readings that were used.
    pub inliers: usize,
}

impl PoseFilter {
    /// A filter that starts certain of the start pose.
    pub fn new(gate_sigmas: f64) -> Self {
        Self { cov: Matrix3::zeros(), gate_sigmas, last_odometry: None }
    }

    /// Grow the covariance for the motion odometry reports since the last call (`odometry` in
    /// the odometry frame; `heading` the estimate's world heading).
    pub fn predict(&mut self, profile: &Profile, odometry: &Isometry2<f64>, heading: f64) {
        let Some(last) = self.last_odometry.replace(*odometry) else { return };
        let step = last.inverse() * odometry;
        let ds = step.translation.vector.norm();
        let dth = step.rotation.angle().abs();
        let e2 = profile.odometry.error_fraction.powi(2);
        let along = e2 * CALIBRATION_DISTANCE_M * ds;
        let (c, s) = (heading.cos(), heading.sin());
        let q_xy = nalgebra::Matrix2::new(c * c, c * s, c * s, s * s) * along;
        let mut q = Matrix3::zeros();
        q.fixed_view_mut::<2, 2>(0, 0).copy_from(&q_xy);
        q[(2, 2)] = e2 / CALIBRATION_DISTANCE_M * ds + (TURN_SD * dth).powi(2);
        // The heading error carries into position across track: x' = x + ds·(−s, c)·δθ.
        let g = nalgebra::Matrix3::new(1.0, 0.0, -s * ds, 0.0, 1.0, c * ds, 0.0, 0.0, 1.0);
        self.cov = g * self.cov * g.transpose() + q;
    }

    /// Update with one scan's sonar `readings` (taken with the robot centre at `centre`) against
    /// `scene`; `None` when no reading passed the gate.
    pub fn update(
        &mut self,
        scene: &Scene,
        profile: &Profile,
        readings: &[SonarReading],
        centre: P2,
    ) -> Option<Correction> {
        let sonar = &profile.sonar;
        let r_var = sonar.range_noise_sd_m.powi(2) + MODEL_SD_M.powi(2);
        let mut x = Vector3::zeros();
        let mut inliers = 0;
        let predict = |r: &SonarReading, d: Vector3<f64>| {
            let (o, h) = moved(r, centre, d);
            sonar_true_range(scene, o, h, sonar).filter(|v| *v <= sonar.max_range_m)
        };
        for reading in readings {
            let Echo::Range(z) = reading.echo else { continue };
            if z >= sonar.max_range_m {
                continue;
            }
            let Some(h) = predict(reading, x) else { continue };
            let Some(j) = jacobian(|d| predict(reading, x + d)) else { continue };
            // A beam grazing a corner jumps between surfaces within the finite difference: the
            // "slope" is then a step, not information (a range moves ~1 m per metre at most,
            // and ~R per radian).
            if j.x.abs().max(j.y.abs()) > MAX_SLOPE || j.z.abs() > MAX_SLOPE * sonar.max_range_m {
                continue;
            }
            let residual = z - h;
            let pj = self.cov * j;
            let s = j.dot(&pj) + r_var;
            if residual * residual > self.gate_sigmas.powi(2) * s {
                continue;
            }
            let k = pj / s;
            x += k * residual;
            self.cov -= k * pj.transpose();
            inliers += 1;
        }
        // Keep P symmetric against rounding.
        self.cov = (self.cov + self.cov.transpose()) * 0.5;
        (inliers > 0).then(|| Correction { delta: rigid(x, centre), inliers })
    }
}

/// ∂h/∂(δx, δy, δθ) by central differences; `None` if a perturbed prediction has no echo.
fn jacobian(h: impl Fn(Vector3<f64>) -> Option<f64>) -> Option<Vector3<f64>> {
    let mut row = Vector3::zeros();
    for (axis, eps) in [(0, EPS_T), (1, EPS_T), (2, EPS_R)] {
        let mut d = Vector3::zeros();
        d[axis] = eps;
        row[axis] = (h(d)? - h(-d)?) / (2.0 * eps);
    }
    Some(row)
}

/// The rigid motion (dx, dy, dθ) about `centre`: rotate about it, then translate.
fn rigid(d: Vector3<f64>, centre: P2) -> Isometry2<f64> {
    Isometry2::new(V2::new(d.x, d.y), 0.0) * Isometry2::rotation_wrt_point(UnitComplex::new(d.z), centre)
}

/// The reading's sensor moved by the rigid motion (dx, dy, dθ) about `centre`.
fn moved(r: &SonarReading, centre: P2, d: Vector3<f64>) -> (P2, f64) {
    let origin = centre + Rotation2::new(d.z) * (r.origin - centre) + V2::new(d.x, d.y);
    (origin, r.heading + d.z)
}

#[cfg(test)]
mod tests {
    use super::*;
    use sparta_drivers::profile::Profile;

    /// An empty 6 × 4 m room: a pose error shows in the wall ranges.
    fn room() -> (Scene, Profile) {
        let prior = crate::nav::PriorMap {
            min: P2::new(0.0, 0.0),
            max: P2::new(6.0, 4.0),
            obstacles: vec![],
            goal: None,
        };
        (prior.scene(), Profile::sparta())
    }

    /// Readings a robot truly at `truth` takes, placed at the believed pose `belief`.
    fn readings(
        scene: &Scene,
        p: &Profile,
        truth: &Isometry2<f64>,
        belief: &Isometry2<f64>,
    ) -> Vec<SonarReading> {
        (0..p.sonar.count)
            .map(|i| {
                let (o, h) = p.sonar_mount(truth, 0.0, i);
                let echo = match sonar_true_range(scene, o, h, &p.sonar) {
                    Some(d) if d <= p.sonar.max_range_m => Echo::Range(d.max(p.sonar.min_range_m)),
                    _ => Echo::None,
                };
                let (origin, heading) = p.sonar_mount(belief, 0.0, i);
                SonarReading { origin, heading, echo }
            })
            .collect()
    }

    /// Drive the belief through `steps` updates of readings from `truth`, with P held at `sd`.
    fn settle(truth: &Isometry2<f64>, mut belief: Isometry2<f64>, sd: f64) -> (Isometry2<f64>, usize) {
        let (scene, p) = room();
        let mut used = 0;
        for _ in 0..20 {
            let mut f = PoseFilter::new(3.0);
            f.cov = Matrix3::from_diagonal(&Vector3::new(sd * sd, sd * sd, (sd / 10.0).powi(2)));
            let rs = readings(&scene, &p, truth, &belief);
            if let Some(c) = f.update(&scene, &p, &rs, P2::from(belief.translation.vector)) {
                belief = c.delta * belief;
                used = c.inliers;
            }
        }
        (belief, used)
    }

    #[test]
    fn updates_pull_a_wrong_estimate_onto_the_truth() {
        let truth = Isometry2::new(nalgebra::Vector2::new(2.0, 1.5), 0.1);
        let belief = Isometry2::new(nalgebra::Vector2::new(2.2, 1.38), 0.1 + 1.5f64.to_radians());
        let (end, used) = settle(&truth, belief, 0.3);
        let e = (end.translation.vector - truth.translation.vector).norm();
        let h = (end.rotation.angle() - truth.rotation.angle()).abs().to_degrees();
        assert!(e < 0.02 && h < 0.3 && used >= 3, "left {e:.3} m, {h:.2}° off, {used} readings");
    }

    #[test]
    fn a_certain_filter_does_not_move_and_outliers_are_rejected() {
        let (scene, p) = room();
        let truth = Isometry2::new(nalgebra::Vector2::new(3.0, 2.0), 0.4);
        let mut rs = readings(&scene, &p, &truth, &truth);
        // An unknown obstacle 0.5 m in front of two sonars: far from the predicted wall range.
        rs[0].echo = Echo::Range(0.5);
        rs[1].echo = Echo::Range(0.6);
        let mut f = PoseFilter::new(3.0);
        f.cov = Matrix3::from_diagonal(&Vector3::new(0.01, 0.01, 1e-4));
        let c = f.update(&scene, &p, &rs, P2::from(truth.translation.vector)).unwrap();
        assert!(c.delta.translation.vector.norm() < 1e-6 && c.delta.rotation.angle().abs() < 1e-6);
        let echoes = rs.iter().filter(|r| matches!(r.echo, Echo::Range(_))).count();
        assert_eq!(c.inliers, echoes - 2);
        assert!(f.cov.trace() < 0.0201, "information only shrinks P");
    }

    #[test]
    fn prediction_grows_the_covariance_along_the_track() {
        let p = Profile::sparta();
        let mut f = PoseFilter::new(3.0);
        f.predict(&p, &Isometry2::identity(), 0.0);
        assert_eq!(f.cov, Matrix3::zeros(), "the first call only records the odometry");
        f.predict(&p, &Isometry2::new(nalgebra::Vector2::new(1.0, 0.0), 0.0), 0.0);
        // e = 0.15: along track e²·L₀·1 m = 0.225 m²; heading e²/L₀ = 0.00225 rad².
        assert!((f.cov[(0, 0)] - 0.225).abs() < 1e-12 && f.cov[(1, 1)].abs() < 1e-12);
        assert!((f.cov[(2, 2)] - 0.00225).abs() < 1e-12);
    }
}
