//! Correcting dead reckoning against the prior map: an extended Kalman filter on the robot's
//! pose that tracks the walls and known obstacles with sonar (Leonard & Durrant-Whyte's
//! map-based localization by tracking geometric beacons, with the simulator's beam model as the
//! measurement model), and that also learns the odometry's own systematic errors.
//!
//! **State.** The error of the estimate (truth − estimate) in x, y, θ (world frame, θ about the
//! robot centre), in the odometry's distance scale error k (it reads (1 + k) × the distance
//! driven) and in its heading drift b (radians per metre) — the drivers' odometry error model
//! (`odometry.rs`). Learning k and b is what keeps the pose uncertainty honest: most of
//! SPARTA's 15 % per metre is a per-run scale error: a random walk in position calibrated at
//! 10 m overstates the error over a metre 2.4 × (a y-only range then drags x along through any
//! x–y correlation), and forgets between walls what the last wall showed about the scale.
//!
//! **Predict.** Each odometry step (Δŝ, Δθ̂) is corrected to Δs = Δŝ/(1 + k̂), Δθ = Δθ̂ − b̂ Δs
//! (the returned motion moves the estimate by the difference). The error propagates by
//! F = ∂(error′)/∂(error) — a heading error carries into position across track (Δs·(−sin θ,
//! cos θ)), a scale error along it (−Δs/(1 + k̂)·(cos θ, sin θ)), a drift error into heading
//! (−Δs) — and grows by the random terms of the model, σ_s² w along track and σ_θ² w in
//! heading, w = |Δs| + a|Δθ| the wheel travel (a = half the wheel base).
//!
//! **Update.** For each sonar with an echo the prior map predicts the noise-free reading h(x)
//! ([`sparta_drivers::sim::sonar::sonar_true_range`] on a scene of walls and known obstacles).
//! J = ∂h/∂x is taken by central differences for a rigid motion (δx, δy, δθ) about the robot
//! centre (h does not depend on k or b). A beam whose range moves faster than
//! [`MAX_SLOPE`] per metre of translation is straddling an edge — the difference is a step
//! between two surfaces, not a slope — and is not used. With r = z − h(x) and S = J P Jᵀ + R
//! (R: range noise plus 3 cm of model error), a reading with r² > g² S is rejected — the echo of
//! an unknown or moving obstacle, or of a surface the prior map lacks; otherwise K = P Jᵀ / S,
//! x += K r, P = (I − K J) P, one reading after another.

use nalgebra::{Isometry2, Rotation2, SMatrix, SVector, UnitComplex, Vector3};
use sparta_drivers::Echo;
use sparta_drivers::geometry::{P2, V2};
use sparta_drivers::profile::Profile;
use sparta_drivers::sim::Scene;
use sparta_drivers::sim::odometry::OdometryErrors;
use sparta_drivers::sim::sonar::sonar_true_range;

use crate::fusion::SonarReading;

/// The filter's state: x, y, θ, k, b.
type State = SVector<f64, 5>;
/// Its covariance.
pub type Covariance = SMatrix<f64, 5, 5>;

/// Finite-difference steps: metres and radians.
const EPS_T: f64 = 0.01;
const EPS_R: f64 = 0.005;
/// Model error of a predicted range beyond the sensor's own noise, metres.
const MODEL_SD_M: f64 = 0.03;
/// Largest believable |∂range/∂position|. A rigid translation changes the range to a point by
/// at most 1 per metre, so more is a beam jumping past an edge — or the edge of the cone meeting
/// a wall more than 48° obliquely (1/cos 48° = 1.5), where a real sonar's echo is no more
/// reliable.
pub const MAX_SLOPE: f64 = 1.5;
/// Largest believable ∂range/∂heading, metres per radian: ~R at the sonar's range.
const MAX_TURN_SLOPE_FACTOR: f64 = 3.0;
/// How fast k and b may change (tyre load, floor), 1 σ per √metre driven.
const SCALE_WALK: f64 = 1e-3;
const DRIFT_WALK: f64 = 1e-4;

/// The pose filter: the estimate's error covariance, the learnt odometry errors, and the
/// odometry it last saw.
#[derive(Debug, Clone, PartialEq)]
pub struct PoseFilter {
    /// Covariance of the error in (x, y, θ, k, b), world frame, θ about the robot centre.
    pub cov: Covariance,
    /// Rejection gate g, in standard deviations of the innovation.
    pub gate_sigmas: f64,
    /// k̂: the odometry's distance scale error as learnt so far.
    pub scale_error: f64,
    /// b̂: its heading drift as learnt so far, radians per metre.
    pub drift_radpm: f64,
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
    /// A filter certain of the start pose, with `profile`'s odometry errors as the prior on k
    /// and b.
    pub fn new(profile: &Profile, gate_sigmas: f64) -> Self {
        let e = errors(profile);
        let mut cov = Covariance::zeros();
        cov[(3, 3)] = e.scale_sd.powi(2);
        cov[(4, 4)] = e.drift_sd_radpm.powi(2);
        Self { cov, gate_sigmas, scale_error: 0.0, drift_radpm: 0.0, last_odometry: None }
    }

    /// The 1 σ position uncertainty, metres: √(P_xx + P_yy).
    pub fn position_sd(&self) -> f64 {
        (self.cov[(0, 0)] + self.cov[(1, 1)]).max(0.0).sqrt()
    }

    /// Widen the position uncertainty to at least `sd` metres (1 σ, as [`Self::position_sd`]):
    /// what the estimate gains on x and y alike, its correlations kept. For an estimate the
    /// sensors contradict, so that the gate lets in the readings that put it right.
    pub fn widen_position(&mut self, sd: f64) {
        let short = sd * sd - (self.cov[(0, 0)] + self.cov[(1, 1)]);
        if short > 0.0 {
            self.cov[(0, 0)] += 0.5 * short;
            self.cov[(1, 1)] += 0.5 * short;
        }
    }

    /// Account for the motion odometry reports since the last call (`odometry` in the odometry
    /// frame; `pose` the estimate after it): grow the covariance, and return the rigid motion
    /// (world frame) that corrects the estimate for the learnt scale error and drift.
    pub fn predict(
        &mut self,
        profile: &Profile,
        odometry: &Isometry2<f64>,
        pose: &Isometry2<f64>,
    ) -> Isometry2<f64> {
        let Some(last) = self.last_odometry.replace(*odometry) else { return Isometry2::identity() };
        let step = last.inverse() * odometry;
        let ds_read = step.translation.vector.norm().copysign(step.translation.x);
        let dth_read = step.rotation.angle();
        let ds = ds_read / (1.0 + self.scale_error);
        let dth = dth_read - self.drift_radpm * ds;
        // The heading along the step (midpoint rule, as the dead reckoning integrates it).
        let heading = pose.rotation.angle() - 0.5 * dth_read;
        let (c, s) = (heading.cos(), heading.sin());
        let e = errors(profile);
        let travel = ds.abs() + 0.5 * profile.drive.wheel_base_m * dth.abs();
        let mut f = Covariance::identity();
        f[(0, 2)] = -s * ds;
        f[(1, 2)] = c * ds;
        f[(0, 3)] = -c * ds / (1.0 + self.scale_error);
        f[(1, 3)] = -s * ds / (1.0 + self.scale_error);
        f[(2, 4)] = -ds;
        let mut q = Covariance::zeros();
        let along = e.distance_noise.powi(2) * travel;
        q[(0, 0)] = c * c * along;
        q[(0, 1)] = c * s * along;
        q[(1, 0)] = c * s * along;
        q[(1, 1)] = s * s * along;
        q[(2, 2)] = e.heading_noise.powi(2) * travel;
        q[(3, 3)] = SCALE_WALK.powi(2) * ds.abs();
        q[(4, 4)] = DRIFT_WALK.powi(2) * ds.abs();
        self.cov = f * self.cov * f.transpose() + q;
        let centre = P2::from(pose.translation.vector);
        rigid(Vector3::new((ds - ds_read) * c, (ds - ds_read) * s, dth - dth_read), centre)
    }

    /// Update with one scan's sonar `readings` (taken with the robot centre at `centre`) against
    /// `scene`; `None` when no reading passed the gate. Also corrects k̂ and b̂.
    pub fn update(
        &mut self,
        scene: &Scene,
        profile: &Profile,
        readings: &[SonarReading],
        centre: P2,
    ) -> Option<Correction> {
        let sonar = &profile.sonar;
        let r_var = sonar.range_noise_sd_m.powi(2) + MODEL_SD_M.powi(2);
        let mut x = State::zeros();
        let mut inliers = 0;
        let pose_of = |x: &State| Vector3::new(x[0], x[1], x[2]);
        let predict = |r: &SonarReading, d: Vector3<f64>| {
            let (o, h) = moved(r, centre, d);
            sonar_true_range(scene, o, h, sonar).filter(|v| *v <= sonar.max_range_m)
        };
        for reading in readings {
            let Echo::Range(z) = reading.echo else { continue };
            if z >= sonar.max_range_m {
                continue;
            }
            let Some(h) = predict(reading, pose_of(&x)) else { continue };
            let Some(j) = jacobian(|d| predict(reading, pose_of(&x) + d)) else { continue };
            if j.x.hypot(j.y) > MAX_SLOPE || j.z.abs() > MAX_TURN_SLOPE_FACTOR * sonar.max_range_m {
                continue;
            }
            let j = State::new(j.x, j.y, j.z, 0.0, 0.0);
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
        self.scale_error += x[3];
        self.drift_radpm += x[4];
        (inliers > 0).then(|| Correction { delta: rigid(pose_of(&x), centre), inliers })
    }
}

/// The odometry error model of `profile` (`odometry.*`).
fn errors(profile: &Profile) -> OdometryErrors {
    OdometryErrors::calibrated(profile.odometry.error_fraction, profile.odometry.random_share)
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
    use sparta_drivers::geometry::{Polygon, Shape};
    use sparta_drivers::profile::Profile;

    /// An empty 6 × 4 m room: a pose error shows in the wall ranges.
    fn room() -> (Scene, Profile) {
        let prior = crate::nav::PriorMap {
            min: P2::new(0.0, 0.0),
            max: P2::new(6.0, 4.0),
            obstacles: vec![],
            landmarks: vec![],
            mission: None,
            legs: vec![],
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

    /// A filter whose pose covariance is diag(`xy`, `xy`, `heading`).
    fn filter_with(p: &Profile, xy: f64, heading: f64) -> PoseFilter {
        let mut f = PoseFilter::new(p, 3.0);
        f.cov[(0, 0)] = xy;
        f.cov[(1, 1)] = xy;
        f.cov[(2, 2)] = heading;
        f
    }

    /// Drive the belief through `steps` updates of readings from `truth`, with P held at `sd`.
    fn settle(truth: &Isometry2<f64>, mut belief: Isometry2<f64>, sd: f64) -> (Isometry2<f64>, usize) {
        let (scene, p) = room();
        let mut used = 0;
        for _ in 0..20 {
            let mut f = filter_with(&p, sd * sd, (sd / 10.0).powi(2));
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
    fn a_filter_three_sigma_off_recovers_only_with_a_gate_wider_than_that() {
        // Believed 0.3 m east of the truth with σ = 0.1 m per axis: each reading's innovation is
        // about 3σ of its own on the beams that look east or west, so a 2.5σ gate rejects those
        // (only the north and south walls, which say nothing about x, match) and the error stays
        // — what a stretch of odometry noise beyond the model does on the 15–18 % worlds —
        // while the leaf's 3.5σ default lets the east and west walls pull it back.
        let (scene, p) = room();
        let truth = Isometry2::new(nalgebra::Vector2::new(3.0, 2.0), 0.0);
        let belief = Isometry2::new(nalgebra::Vector2::new(3.3, 2.0), 0.0);
        let rs = readings(&scene, &p, &truth, &belief);
        let run = |gate: f64| {
            let mut f = filter_with(&p, 0.01, 1e-4);
            f.gate_sigmas = gate;
            f.update(&scene, &p, &rs, P2::new(3.3, 2.0)).map_or(3.3, |c| (c.delta * belief).translation.x)
        };
        let (narrow, wide) = (run(2.5), run(3.5));
        assert!((narrow - 3.3).abs() < 0.01, "2.5σ: stays at x = {narrow:.3}");
        assert!((wide - 3.0).abs() < 0.05, "3.5σ: pulled back to x = {wide:.3}");
    }

    #[test]
    fn a_certain_filter_does_not_move_and_outliers_are_rejected() {
        let (scene, p) = room();
        let truth = Isometry2::new(nalgebra::Vector2::new(3.0, 2.0), 0.4);
        let mut rs = readings(&scene, &p, &truth, &truth);
        // An unknown obstacle 0.5 m in front of two sonars: far from the predicted wall range.
        rs[0].echo = Echo::Range(0.5);
        rs[1].echo = Echo::Range(0.6);
        let mut f = filter_with(&p, 0.01, 1e-4);
        let c = f.update(&scene, &p, &rs, P2::from(truth.translation.vector)).unwrap();
        assert!(c.delta.translation.vector.norm() < 1e-6 && c.delta.rotation.angle().abs() < 1e-6);
        let echoes = rs.iter().filter(|r| matches!(r.echo, Echo::Range(_))).count();
        assert_eq!(c.inliers, echoes - 2);
        assert!(f.cov.fixed_view::<3, 3>(0, 0).trace() < 0.0201, "information only shrinks P");
    }

    #[test]
    fn prediction_grows_the_covariance_by_the_odometry_error_model() {
        let p = Profile::sparta();
        let mut f = PoseFilter::new(&p, 3.0);
        let start = Isometry2::identity();
        assert_eq!(f.predict(&p, &start, &start), Isometry2::identity(), "the first call only records");
        let metre = Isometry2::new(nalgebra::Vector2::new(1.0, 0.0), 0.0);
        let motion = f.predict(&p, &metre, &metre);
        assert_eq!(motion, Isometry2::identity(), "nothing learnt yet: odometry as it reads");
        // e = 0.15, ρ = 0.2 (odometry.rs, "Calibration"): after 1 m along x the scale error gives
        // σ_k² = 0.95·0.8·e² = 0.0171 and the distance noise σ_s² = 0.5·0.2·e²·10 = 0.0225 m²;
        // the heading σ_b² = 4·0.05·0.8·e²/100 = 0.000036 plus σ_θ² = 3·0.5·0.2·e²/10 = 0.000675.
        let e2 = 0.15f64 * 0.15;
        assert!((f.cov[(0, 0)] - (0.76 * e2 + e2)).abs() < 1e-12, "{}", f.cov[(0, 0)]);
        assert!(f.cov[(1, 1)].abs() < 1e-12, "no heading error yet, so none across track");
        assert!((f.cov[(2, 2)] - (0.0016 * e2 + 0.03 * e2)).abs() < 1e-12, "{}", f.cov[(2, 2)]);
        assert!((f.cov[(0, 3)] + 0.76 * e2).abs() < 1e-12, "position and scale error correlate");
    }

    #[test]
    fn a_learnt_scale_error_shortens_the_dead_reckoned_step() {
        let p = Profile::sparta();
        let mut f = PoseFilter::new(&p, 3.0);
        f.scale_error = 0.1;
        let heading = Isometry2::new(nalgebra::Vector2::zeros(), std::f64::consts::FRAC_PI_2);
        f.predict(&p, &heading, &heading);
        let up = heading * Isometry2::translation(1.1, 0.0);
        let motion = f.predict(&p, &up, &up);
        // Read 1.1 m with k̂ = 0.1: truly 1 m, so the estimate moves back 0.1 m along +y.
        assert!((motion.translation.vector - nalgebra::Vector2::new(0.0, -0.1)).norm() < 1e-12);
        assert!(motion.rotation.angle().abs() < 1e-12);
    }

    #[test]
    fn driving_at_a_wall_learns_the_scale_error() {
        let (scene, p) = room();
        let mut f = PoseFilter::new(&p, 3.0);
        // Odometry reads 10 % long; the robot drives 3.6 m east, facing the east wall.
        let mut truth = Isometry2::new(nalgebra::Vector2::new(0.8, 2.0), 0.0);
        let mut odometry = truth;
        let mut correction = Isometry2::identity();
        f.predict(&p, &odometry, &odometry);
        for _ in 0..18 {
            truth *= Isometry2::translation(0.2, 0.0);
            odometry *= Isometry2::translation(0.22, 0.0);
            correction = f.predict(&p, &odometry, &(correction * odometry)) * correction;
            let belief = correction * odometry;
            let rs = readings(&scene, &p, &truth, &belief);
            if let Some(c) = f.update(&scene, &p, &rs, P2::from(belief.translation.vector)) {
                correction = c.delta * correction;
            }
        }
        let belief = correction * odometry;
        let e = (belief.translation.vector - truth.translation.vector).norm();
        // The model puts much of each step's misfit down to wheel slip (σ_s = 0.15 m/√m), so
        // 3.6 m teaches k only part of the way.
        let sd_k = f.cov[(3, 3)].sqrt();
        assert!((f.scale_error - 0.1).abs() < 0.04, "learnt k = {:.4}", f.scale_error);
        assert!(e < 0.01, "left {e:.3} m off");
        assert!(sd_k < 0.7 * 0.0171f64.sqrt(), "and knows it better than at the start: σ_k = {sd_k:.4}");
    }

    #[test]
    fn a_beam_straddling_an_edge_is_not_used() {
        // The 6 × 4 m room with a box (x 3.0–3.4, y 3.2–4.0); sonar 3 looks out at 135°.
        let p = Profile::sparta();
        let box_ = Polygon {
            vertices: vec![P2::new(3.0, 3.2), P2::new(3.4, 3.2), P2::new(3.4, 4.0), P2::new(3.0, 4.0)],
        };
        let scene = crate::nav::PriorMap {
            min: P2::new(0.0, 0.0),
            max: P2::new(6.0, 4.0),
            obstacles: vec![Shape::Polygon(box_)],
            landmarks: vec![],
            mission: None,
            legs: vec![],
        }
        .scene();
        let used = |x: f64| {
            let pose = Isometry2::new(nalgebra::Vector2::new(x, 2.0), 0.0);
            let (origin, heading) = p.sonar_mount(&pose, 0.0, 3);
            let echo = Echo::Range(sonar_true_range(&scene, origin, heading, &p.sonar).unwrap());
            let mut f = filter_with(&p, 0.01, 1e-4);
            f.update(&scene, &p, &[SonarReading { origin, heading, echo }], P2::new(x, 2.0))
                .map_or(0, |c| c.inliers)
        };
        // At x = 3.81 m the cone's edge passes the box's corner (3.4, 3.2): 1 cm either way the
        // predicted range is 1.26 m (the box) or 2.20 m (the north wall), a "slope" of 47.
        assert_eq!(used(3.81), 0);
        // Clear of the corner the same beam sees the north wall, and is used.
        assert_eq!(used(2.5), 1);
    }
    #[test]
    fn widening_raises_the_position_uncertainty_to_what_is_asked_and_never_lowers_it() {
        let p = Profile::sparta();
        let mut f = filter_with(&p, 0.01, 1e-4);
        f.cov[(0, 1)] = 0.004;
        f.cov[(1, 0)] = 0.004;
        // σ = √(0.01 + 0.01) = 0.141 m; to 1 m: each axis gains (1 − 0.02) / 2 = 0.49.
        f.widen_position(1.0);
        assert!((f.cov[(0, 0)] - 0.5).abs() < 1e-12 && (f.cov[(1, 1)] - 0.5).abs() < 1e-12);
        assert!((f.position_sd() - 1.0).abs() < 1e-12);
        // The correlations, the heading and the odometry errors are left as they were.
        assert_eq!((f.cov[(0, 1)], f.cov[(2, 2)]), (0.004, 1e-4));
        assert_eq!(f.cov[(3, 3)], PoseFilter::new(&p, 3.0).cov[(3, 3)]);
        // Asked for less than it has: nothing changes.
        let before = f.cov;
        f.widen_position(0.5);
        assert_eq!(f.cov, before);
    }
}
