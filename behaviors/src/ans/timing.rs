//! SID cycle length μ of a sensor configuration Φ (§4.1, eq. 4.2/4.12), and the ladder of
//! configuration levels the switching rules move along (Table 4.1).

use std::f64::consts::PI;

use sparta_drivers::profile::Profile;

/// A sensor configuration vector Φ (§4.1: φ_i = 1 when sensor i is used; SPEC §3 notes that
/// Def. 3.5 prints the opposite meaning). Bit i of a mask is φ for sonar / infrared detector i;
/// bits at or beyond the profile's sensor count are ignored.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SensorConfig {
    pub sonar_mask: u32,
    pub ir_mask: u32,
    pub camera: bool,
}

impl SensorConfig {
    /// Every sonar and infrared detector of `profile`, no camera.
    pub fn all_ranging(profile: &Profile) -> Self {
        Self { sonar_mask: mask_of(profile.sonar.count), ir_mask: mask_of(profile.ir.count), camera: false }
    }

    /// Number of sonars used, of `profile`'s ring.
    pub fn sonars(&self, profile: &Profile) -> u32 {
        (self.sonar_mask & mask_of(profile.sonar.count)).count_ones()
    }

    /// Number of infrared detectors used, of `profile`'s ring.
    pub fn irs(&self, profile: &Profile) -> u32 {
        (self.ir_mask & mask_of(profile.ir.count)).count_ones()
    }
}

/// The mask with the low `count` bits set (all 32 beyond).
fn mask_of(count: usize) -> u32 {
    if count >= 32 { u32::MAX } else { (1u32 << count) - 1 }
}

/// The SID cycle length μ = Σ φ_i (α_i + τ_i + λ_i) + Δ + κ, seconds (eq. 4.2, and eq. 4.12 with
/// Φ = Φ(G)), single processor: every sensor used adds its acquisition, processing and
/// integration time from `profile`; Δ is `timing.decision_s`, κ `timing.odf_s`.
pub fn cycle_time(profile: &Profile, config: &SensorConfig) -> f64 {
    let sensing = config.sonars(profile) as f64 * profile.sonar.timing.total()
        + config.irs(profile) as f64 * profile.ir.timing.total()
        + if config.camera { profile.camera.timing.total() } else { 0.0 };
    sensing + profile.timing.decision_s + profile.timing.odf_s
}

/// One level of sensor configuration: level 0 is the sparsest (shortest cycle, fastest), higher
/// levels sense more.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Level {
    pub name: String,
    pub config: SensorConfig,
}

/// Mask of the sensors at `angle(i)`, i < `count`, within `half_width` of the robot's front
/// (turntable at zero).
fn front_mask(count: usize, angle: impl Fn(usize) -> f64, half_width: f64) -> u32 {
    (0..count.min(32))
        .filter(|&i| {
            let a = (angle(i) + PI).rem_euclid(2.0 * PI) - PI;
            a.abs() <= half_width + 1e-9
        })
        .fold(0, |m, i| m | (1 << i))
}

/// The default ladder (the dissertation gives no concrete levels; these are sparta's):
/// - 0 `front-sonar`: the sonars within ±45° of the front (3 of SPARTA's 8: −45°, 0°, 45°);
/// - 1 `half-ring`: the sonars within ±90° (5 of 8) and the infrared detectors within ±45° (3);
/// - 2 `full-ring`: every sonar and every infrared detector.
///
/// The camera is in none: vision runs on demand for landmarks (ch. 6), not every cycle. Sensor
/// directions come from the profile (turntable at zero, front = 0°).
pub fn default_levels(profile: &Profile) -> Vec<Level> {
    let sonar = |w| front_mask(profile.sonar.count, |i| profile.sonar_angle(i), w);
    let ir = |w| front_mask(profile.ir.count, |i| profile.ir_angle(i), w);
    vec![
        Level {
            name: "front-sonar".into(),
            config: SensorConfig { sonar_mask: sonar(PI / 4.0), ir_mask: 0, camera: false },
        },
        Level {
            name: "half-ring".into(),
            config: SensorConfig { sonar_mask: sonar(PI / 2.0), ir_mask: ir(PI / 4.0), camera: false },
        },
        Level { name: "full-ring".into(), config: SensorConfig::all_ranging(profile) },
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-12
    }

    #[test]
    fn cycle_time_by_hand_from_the_sparta_profile() {
        let p = Profile::sparta();
        // Sonar α+τ+λ = 0.025 + 0.001 + 0.002 = 0.028 s; IR 0.002 + 0.0002 + 0.001 = 0.0032 s;
        // Δ + κ = 0.005 + 0.001 = 0.006 s.
        let two_sonars_one_ir = SensorConfig { sonar_mask: 0b101, ir_mask: 0b1000, camera: false };
        assert!(close(cycle_time(&p, &two_sonars_one_ir), 2.0 * 0.028 + 0.0032 + 0.006));
        assert!(close(cycle_time(&p, &SensorConfig::default()), 0.006));
        // Camera frame: 0.1 + 0.1 + 0.005.
        let camera = SensorConfig { camera: true, ..SensorConfig::default() };
        assert!(close(cycle_time(&p, &camera), 0.205 + 0.006));
        // Bits beyond the 8 sensors are ignored.
        let high = SensorConfig { sonar_mask: 0xFFFF_FF00, ir_mask: 0, camera: false };
        assert!(close(cycle_time(&p, &high), 0.006));
    }

    #[test]
    fn default_levels_on_sparta() {
        let p = Profile::sparta();
        let levels = default_levels(&p);
        let masks: Vec<_> = levels.iter().map(|l| (l.config.sonar_mask, l.config.ir_mask)).collect();
        // Sonar i at 45°·i: front 3 = {7, 0, 1}, front 5 = {6, 7, 0, 1, 2}.
        assert_eq!(masks, vec![(0b1000_0011, 0), (0b1100_0111, 0b1000_0011), (0xFF, 0xFF)]);
        let mu: Vec<_> = levels.iter().map(|l| cycle_time(&p, &l.config)).collect();
        assert!(close(mu[0], 3.0 * 0.028 + 0.006)); // 0.090 s
        assert!(close(mu[1], 5.0 * 0.028 + 3.0 * 0.0032 + 0.006)); // 0.1556 s
        assert!(close(mu[2], 8.0 * 0.028 + 8.0 * 0.0032 + 0.006)); // 0.2556 s
        assert!(levels.iter().all(|l| !l.config.camera));
    }
}
