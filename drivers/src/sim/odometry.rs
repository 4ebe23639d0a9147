//! Wheel odometry with realistic drift (SPEC §5: 15–20 % of distance travelled on SPARTA), and
//! the dead reckoning that integrates it into a pose estimate.
//!
//! # Error model
//!
//! [`OdometryModel::step`] turns the true motion of one step, (Δs, Δθ), into what the encoders
//! report, (Δŝ, Δθ̂):
//!
//! ```text
//! Δŝ = (1 + k) Δs           + n_s,   n_s ~ N(0, σ_s² w)
//! Δθ̂ = Δθ + b Δs            + n_θ,   n_θ ~ N(0, σ_θ² w)
//! w  = |Δs| + a |Δθ|        (wheel travel of the step; a = half the wheel base)
//! ```
//!
//! - **Systematic**, drawn once per run (per seed): a distance scale error k ~ N(0, σ_k²)
//!   (wheel diameter, tyre wear) and a heading drift b ~ N(0, σ_b²) radians per metre (unequal
//!   wheel diameters turn a straight drive into an arc; the drift reverses with Δs).
//! - **Random**, fresh every step: slip noise whose variance grows linearly with the wheel travel
//!   w, so it does not depend on how finely the motion is cut into steps. A turn on the spot
//!   rolls each wheel a·|Δθ|, so it accumulates noise too.
//!
//! # Calibration
//!
//! The world's `odometry_error` e is the 1 σ dead-reckoning position error as a fraction of the
//! distance travelled (FORMATS.md): the RMS position error after a straight drive of
//! L₀ = [`CALIBRATION_DISTANCE_M`] = 10 m is e·L₀. For a straight drive of length L the error
//! terms are independent and, to first order in the heading error,
//!
//! ```text
//! along track:  k L  (var σ_k² L²)        Σ n_s       (var σ_s² L)
//! cross track:  b L²/2 (var σ_b² L⁴/4)    ∫ θ_noise ds (var σ_θ² L³/3, a random walk in heading)
//! E|err|²(L) = σ_k² L² + σ_b² L⁴/4 + σ_s² L + σ_θ² L³/3
//! ```
//!
//! The variance at L₀, V = e² L₀², splits into a random share ρ (the profile's
//! `odometry.random_share`) and a systematic share 1 − ρ; each share splits again between the
//! along-track and cross-track terms by [`DRIFT_SHARE`] and [`RANDOM_HEADING_SHARE`]:
//!
//! ```text
//! σ_k² = (1 − h_b)(1 − ρ) e²              σ_b² = 4 h_b (1 − ρ) e² / L₀²
//! σ_s² = (1 − h_θ) ρ e² L₀                σ_θ² = 3 h_θ ρ e² / L₀
//! ```
//!
//! The systematic scale term grows exactly in proportion to distance; the other terms grow
//! faster or slower, so the error per metre is e only at 10 m and drifts slowly around it
//! (with ρ = 0.2: 1.01 e at 5 m, 1.08 e at 20 m; see [`OdometryErrors::position_mse`]). The
//! heading drift share is kept small so that the dissertation's "error per metre travelled"
//! description holds over the distances a mission drives. The mean error is zero; the heading
//! error after L metres has variance σ_b² L² + σ_θ² L.

use nalgebra::{Isometry2, Vector2};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::geometry::wrap_angle;
use crate::hal::OdometryReading;
use crate::profile::Profile;

/// L₀: the straight-drive distance at which the RMS position error equals e·L₀, metres.
pub const CALIBRATION_DISTANCE_M: f64 = 10.0;

/// h_b: the share of the systematic variance at L₀ that comes from heading drift (the rest is
/// the distance scale error).
pub const DRIFT_SHARE: f64 = 0.05;

/// h_θ: the share of the random variance at L₀ that comes from heading noise (the rest is
/// distance noise).
pub const RANDOM_HEADING_SHARE: f64 = 0.5;

/// a: default turn arm, half of the built-in profile's 0.5 m wheel base, metres.
pub const DEFAULT_TURN_ARM_M: f64 = 0.25;

/// The standard deviations of the error model (module doc).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OdometryErrors {
    /// σ_k: 1 σ of the per-run distance scale error, dimensionless.
    pub scale_sd: f64,
    /// σ_b: 1 σ of the per-run heading drift, radians per metre driven.
    pub drift_sd_radpm: f64,
    /// σ_s: distance noise, Var(n_s) = σ_s² w; metres per √metre of wheel travel.
    pub distance_noise: f64,
    /// σ_θ: heading noise, Var(n_θ) = σ_θ² w; radians per √metre of wheel travel.
    pub heading_noise: f64,
}

impl OdometryErrors {
    /// The model calibrated to a 1 σ position error of `error_fraction` × distance at 10 m, with
    /// `random_share` of that variance random (module doc, "Calibration").
    ///
    /// # Panics
    /// If `error_fraction` is negative or not finite, or `random_share` is outside [0, 1]
    /// (`Profile::problems` and the world checks refuse such values first).
    pub fn calibrated(error_fraction: f64, random_share: f64) -> Self {
        assert!(
            error_fraction.is_finite() && error_fraction >= 0.0,
            "odometry error fraction must be ≥ 0, got {error_fraction}"
        );
        assert!(
            (0.0..=1.0).contains(&random_share),
            "odometry random share must be in [0, 1], got {random_share}"
        );
        let l0 = CALIBRATION_DISTANCE_M;
        let e2 = error_fraction * error_fraction;
        let sys = (1.0 - random_share) * e2;
        let rnd = random_share * e2;
        Self {
            scale_sd: ((1.0 - DRIFT_SHARE) * sys).sqrt(),
            drift_sd_radpm: (4.0 * DRIFT_SHARE * sys).sqrt() / l0,
            distance_noise: ((1.0 - RANDOM_HEADING_SHARE) * rnd * l0).sqrt(),
            heading_noise: (3.0 * RANDOM_HEADING_SHARE * rnd / l0).sqrt(),
        }
    }

    /// Expected squared position error after a straight drive of `distance_m` (first order in
    /// the heading error): σ_k² L² + σ_b² L⁴/4 + σ_s² L + σ_θ² L³/3.
    pub fn position_mse(&self, distance_m: f64) -> f64 {
        let l = distance_m.abs();
        self.systematic_mse(l) + self.random_mse(l)
    }

    /// The systematic part of [`Self::position_mse`]: σ_k² L² + σ_b² L⁴/4.
    pub fn systematic_mse(&self, distance_m: f64) -> f64 {
        let l = distance_m.abs();
        self.scale_sd.powi(2) * l * l + self.drift_sd_radpm.powi(2) * l.powi(4) / 4.0
    }

    /// The random part of [`Self::position_mse`]: σ_s² L + σ_θ² L³/3.
    pub fn random_mse(&self, distance_m: f64) -> f64 {
        let l = distance_m.abs();
        self.distance_noise.powi(2) * l + self.heading_noise.powi(2) * l.powi(3) / 3.0
    }

    /// Variance of the heading error after a straight drive of `distance_m`: σ_b² L² + σ_θ² L.
    pub fn heading_variance(&self, distance_m: f64) -> f64 {
        let l = distance_m.abs();
        self.drift_sd_radpm.powi(2) * l * l + self.heading_noise.powi(2) * l
    }
}

/// One run's wheel odometry: the systematic errors drawn from the seed at construction, the
/// random errors drawn step by step from the same seeded stream (module doc).
#[derive(Debug, Clone)]
pub struct OdometryModel {
    errors: OdometryErrors,
    turn_arm_m: f64,
    scale_error: f64,
    drift_radpm: f64,
    rng: ChaCha8Rng,
}

impl OdometryModel {
    /// A run with 1 σ position error `error_fraction` × distance (at 10 m), `random_share` of the
    /// variance random, and every draw from `seed`. The turn arm is [`DEFAULT_TURN_ARM_M`].
    ///
    /// # Panics
    /// As [`OdometryErrors::calibrated`].
    pub fn new(error_fraction: f64, random_share: f64, seed: u64) -> Self {
        Self::with_errors(OdometryErrors::calibrated(error_fraction, random_share), seed)
    }

    /// A run of `profile`'s odometry (`odometry.*`), its turn arm half the wheel base.
    pub fn from_profile(profile: &Profile, seed: u64) -> Self {
        Self::new(profile.odometry.error_fraction, profile.odometry.random_share, seed)
            .with_turn_arm(profile.drive.wheel_base_m / 2.0)
    }

    /// A run of explicitly given error standard deviations.
    pub fn with_errors(errors: OdometryErrors, seed: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let scale_error = errors.scale_sd * gauss(&mut rng);
        let drift_radpm = errors.drift_sd_radpm * gauss(&mut rng);
        Self { errors, turn_arm_m: DEFAULT_TURN_ARM_M, scale_error, drift_radpm, rng }
    }

    /// The same run with turn arm a = `metres`: how far each wheel rolls per radian turned.
    pub fn with_turn_arm(mut self, metres: f64) -> Self {
        self.turn_arm_m = metres.abs();
        self
    }

    /// The model's standard deviations.
    pub fn errors(&self) -> &OdometryErrors {
        &self.errors
    }

    /// This run's distance scale error k.
    pub fn scale_error(&self) -> f64 {
        self.scale_error
    }

    /// This run's heading drift b, radians per metre.
    pub fn heading_drift_radpm(&self) -> f64 {
        self.drift_radpm
    }

    /// The step as wheel encoders count it: (Δs, Δθ) with this run's systematic errors only,
    /// ((1 + k) Δs, Δθ + b Δs). Encoders count wheel turns; the random slip of [`Self::step`]
    /// is white at every scale, so counts that carried it would make any speed measured from
    /// them noise (tens of cm/s over 50 ms at 15 % error), where a real encoder reads zero.
    pub fn systematic(&self, true_ds: f64, true_dtheta: f64) -> (f64, f64) {
        ((1.0 + self.scale_error) * true_ds, true_dtheta + self.drift_radpm * true_ds)
    }

    /// What the wheels report, (Δŝ, Δθ̂), for a true step of `true_ds` metres forward and
    /// `true_dtheta` radians turned (module doc).
    pub fn step(&mut self, true_ds: f64, true_dtheta: f64) -> (f64, f64) {
        let travel = true_ds.abs() + self.turn_arm_m * true_dtheta.abs();
        let root = travel.sqrt();
        let n_s = self.errors.distance_noise * root * gauss(&mut self.rng);
        let n_theta = self.errors.heading_noise * root * gauss(&mut self.rng);
        ((1.0 + self.scale_error) * true_ds + n_s, true_dtheta + self.drift_radpm * true_ds + n_theta)
    }
}

fn gauss(rng: &mut ChaCha8Rng) -> f64 {
    <StandardNormal as Distribution<f64>>::sample(&StandardNormal, rng)
}

/// Dead reckoning of a differential drive: integrates measured increments (Δs, Δθ) from a start
/// pose by the midpoint rule, x += Δs cos(θ + Δθ/2), y += Δs sin(θ + Δθ/2), θ += Δθ — exact for
/// a step along a circular arc to second order.
#[derive(Debug, Clone, PartialEq)]
pub struct DeadReckoning {
    x: f64,
    y: f64,
    /// Heading, not wrapped, so that a long run keeps full precision.
    theta: f64,
    distance_m: f64,
}

impl DeadReckoning {
    /// Start at `pose_world_robot`.
    pub fn new(pose_world_robot: Isometry2<f64>) -> Self {
        let t = pose_world_robot.translation.vector;
        Self { x: t.x, y: t.y, theta: pose_world_robot.rotation.angle(), distance_m: 0.0 }
    }

    /// Add one measured step: `ds` metres forward, `dtheta` radians turned.
    pub fn integrate(&mut self, ds: f64, dtheta: f64) {
        let mid = self.theta + dtheta / 2.0;
        self.x += ds * mid.cos();
        self.y += ds * mid.sin();
        self.theta += dtheta;
        // Signed: per-step encoder noise is white, so summing |ds| would inflate the distance
        // (the noise of a 4 mm step is about as large as the step).
        self.distance_m += ds;
    }

    /// The estimated pose in the world frame.
    pub fn pose(&self) -> Isometry2<f64> {
        Isometry2::new(Vector2::new(self.x, self.y), wrap_angle(self.theta))
    }

    /// The estimated heading, radians, wrapped to (−π, π].
    pub fn heading(&self) -> f64 {
        wrap_angle(self.theta)
    }

    /// Distance travelled by the base centre, Σ |Δs|, metres.
    pub fn distance_m(&self) -> f64 {
        self.distance_m
    }

    /// The estimate as the drive base reports it, with the measured speeds of the last step.
    pub fn reading(&self, v_mps: f64, omega_radps: f64) -> OdometryReading {
        OdometryReading { pose: self.pose(), distance_m: self.distance_m, v_mps, omega_radps }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const STEP_M: f64 = 0.01;
    const RUNS: u64 = 500;

    /// Position and heading errors of the dead-reckoned end pose after a straight drive of
    /// `distance_m` in 1 cm steps, one entry per seed.
    fn straight_drives(e: f64, rho: f64, distance_m: f64) -> Vec<(f64, f64)> {
        let start = Isometry2::new(Vector2::new(1.0, 2.0), 0.5);
        let steps = (distance_m / STEP_M).round() as usize;
        let truth = {
            let mut t = DeadReckoning::new(start);
            (0..steps).for_each(|_| t.integrate(STEP_M, 0.0));
            t
        };
        (0..RUNS)
            .map(|seed| {
                let mut model = OdometryModel::new(e, rho, seed);
                let mut dr = DeadReckoning::new(start);
                for _ in 0..steps {
                    let (ds, dth) = model.step(STEP_M, 0.0);
                    dr.integrate(ds, dth);
                }
                let dp = dr.pose().translation.vector - truth.pose().translation.vector;
                (dp.norm(), wrap_angle(dr.heading() - truth.heading()))
            })
            .collect()
    }

    fn rms(xs: impl Iterator<Item = f64>) -> f64 {
        let v: Vec<f64> = xs.collect();
        (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt()
    }

    #[test]
    fn rms_position_error_per_metre_is_the_error_fraction() {
        // Run with `--nocapture` to see the table the report quotes.
        println!("runs = {RUNS}, ρ = 0.2, 1 cm steps");
        for e in [0.05, 0.15] {
            for distance in [5.0, 10.0, 20.0] {
                let runs = straight_drives(e, 0.2, distance);
                let measured = rms(runs.iter().map(|r| r.0)) / distance;
                let model = OdometryErrors::calibrated(e, 0.2).position_mse(distance).sqrt() / distance;
                println!("e = {e:.2}  L = {distance:>4} m  RMS/L = {measured:.4}  model {model:.4}");
                assert!((measured / e - 1.0).abs() < 0.2, "e = {e}, L = {distance}: RMS/L = {measured}");
                // The first-order formula predicts the simulation too.
                assert!((measured / model - 1.0).abs() < 0.1, "e = {e}, L = {distance}: model {model}");
            }
        }
    }

    #[test]
    fn calibration_holds_at_10_m_whatever_the_random_share() {
        for rho in [0.0, 0.5, 1.0] {
            let measured = rms(straight_drives(0.15, rho, 10.0).iter().map(|r| r.0)) / 10.0;
            assert!((measured / 0.15 - 1.0).abs() < 0.2, "ρ = {rho}: RMS/L = {measured}");
        }
        let exact = OdometryErrors::calibrated(0.15, 0.3);
        assert!((exact.position_mse(10.0).sqrt() - 1.5).abs() < 1e-12);
        assert!((exact.random_mse(10.0) / exact.position_mse(10.0) - 0.3).abs() < 1e-12);
    }

    #[test]
    fn the_random_share_of_the_variance_is_rho() {
        // Replay each run's systematic errors alone; what is left is the random part.
        let (e, rho, distance) = (0.15, 0.2, 10.0);
        let steps = (distance / STEP_M).round() as usize;
        let (mut all, mut random) = (0.0, 0.0);
        for seed in 0..RUNS {
            let mut model = OdometryModel::new(e, rho, seed);
            let (k, b) = (model.scale_error(), model.heading_drift_radpm());
            let mut noisy = DeadReckoning::new(Isometry2::identity());
            let mut systematic = DeadReckoning::new(Isometry2::identity());
            for _ in 0..steps {
                let (ds, dth) = model.step(STEP_M, 0.0);
                noisy.integrate(ds, dth);
                systematic.integrate((1.0 + k) * STEP_M, b * STEP_M);
            }
            let p = |d: &DeadReckoning| d.pose().translation.vector;
            all += (p(&noisy) - Vector2::new(distance, 0.0)).norm_squared();
            random += (p(&noisy) - p(&systematic)).norm_squared();
        }
        let share = random / all;
        println!("random share of the variance at 10 m: {share:.3} (ρ = {rho})");
        assert!((share / rho - 1.0).abs() < 0.2, "random share {share}");
    }

    #[test]
    fn heading_error_has_zero_mean_and_the_model_variance() {
        for e in [0.05, 0.15] {
            for distance in [5.0, 10.0, 20.0] {
                let runs = straight_drives(e, 0.2, distance);
                let sd = OdometryErrors::calibrated(e, 0.2).heading_variance(distance).sqrt();
                let mean = runs.iter().map(|r| r.1).sum::<f64>() / runs.len() as f64;
                let measured_sd = rms(runs.iter().map(|r| r.1));
                println!(
                    "e = {e:.2}  L = {distance:>4} m  heading mean {mean:+.4}  sd {measured_sd:.4}  model {sd:.4} rad"
                );
                // 4 standard errors of the mean.
                assert!(mean.abs() < 4.0 * sd / (RUNS as f64).sqrt(), "e = {e}, L = {distance}: mean {mean}");
                assert!(
                    (measured_sd / sd - 1.0).abs() < 0.2,
                    "e = {e}, L = {distance}: sd {measured_sd} vs {sd}"
                );
            }
        }
    }

    #[test]
    fn zero_error_gives_exact_odometry() {
        let mut model = OdometryModel::new(0.0, 0.2, 42);
        let start = Isometry2::new(Vector2::new(-1.0, 3.0), 2.0);
        let (mut truth, mut est) = (DeadReckoning::new(start), DeadReckoning::new(start));
        // Straight, arc, turn on the spot, reverse.
        let path = [(0.05, 0.0); 50].into_iter().chain([(0.02, 0.03); 40]).chain([(0.0, -0.1); 20]);
        for (ds, dth) in path.chain([(-0.03, 0.0); 10]) {
            let (mds, mdth) = model.step(ds, dth);
            assert_eq!((mds, mdth), (ds, dth));
            truth.integrate(ds, dth);
            est.integrate(mds, mdth);
        }
        assert_eq!(est, truth);
    }

    #[test]
    fn a_seed_fixes_the_run_and_turns_on_the_spot_accumulate_noise() {
        let steps = |seed| {
            let mut m = OdometryModel::new(0.15, 0.2, seed);
            (0..100).map(|_| m.step(0.0, 0.05)).collect::<Vec<_>>()
        };
        assert_eq!(steps(9), steps(9));
        assert_ne!(steps(9), steps(10));
        // No forward motion: no scale or drift error, but the wheels rolled, so heading noise.
        assert!(steps(9).iter().all(|&(ds, _)| ds.abs() < 0.05));
        assert!(steps(9).iter().any(|&(_, dth)| dth != 0.05));
    }

    #[test]
    fn dead_reckoning_follows_an_arc_with_the_midpoint_rule() {
        // A quarter circle of radius 1 in 1000 steps ends at (1, 1) heading 90°.
        let mut dr = DeadReckoning::new(Isometry2::identity());
        let n = 1000;
        let dth = std::f64::consts::FRAC_PI_2 / n as f64;
        (0..n).for_each(|_| dr.integrate(dth, dth));
        let p = dr.pose();
        assert!((p.translation.vector - Vector2::new(1.0, 1.0)).norm() < 1e-6);
        assert!((dr.heading() - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert!((dr.distance_m() - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert_eq!(dr.reading(0.3, 0.1).pose, p);
    }
}
