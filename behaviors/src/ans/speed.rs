//! Speed bounds from the SID cycle: the dissertation's bound (Prop. 4.1, eq. 4.3/4.8/4.13) and a
//! braking-aware one (SPEC §3).

/// γ_s = min(R_s, ‖m − o‖), metres (eq. 4.13): the obstacle-free range, never negative. Pass
/// `f64::INFINITY` when no obstacle is known.
pub fn gamma_s(r_s: f64, nearest_obstacle_distance: f64) -> f64 {
    r_s.min(nearest_obstacle_distance).max(0.0)
}

/// The dissertation's bound (Prop. 4.1, eq. 4.3/4.13): v_max = γ_s / μ − V_obs, clamped to
/// [0, `v_top`]. It ignores braking: it only asks that the robot, moving one cycle, does not reach
/// an obstacle that itself moves at V_obs. A cycle length μ that is not positive gives 0.
pub fn seed_speed(gamma_s: f64, mu: f64, v_obs: f64, v_top: f64) -> f64 {
    if !(mu > 0.0) {
        return 0.0;
    }
    clamp_speed(gamma_s / mu - v_obs, v_top)
}

/// A braking-aware bound: the fastest v such that the robot, reacting after one cycle μ and then
/// braking at `a_max`, stops within γ_s of an obstacle closing at V_obs all the while:
/// v μ + v²/(2 a) + V_obs (μ + v/a) ≤ γ_s, i.e.
/// v = −(a μ + V_obs) + √((a μ + V_obs)² + 2 a (γ_s − V_obs μ)), clamped to [0, `v_top`].
///
/// When γ_s − V_obs μ < 0 the obstacle may arrive within one cycle whatever the robot does; the
/// root is then negative (or the square root's argument is), and the bound is 0. It is never
/// above [`seed_speed`] and tends to it as `a_max` → ∞ (an infinite `a_max` gives it exactly). A
/// non-positive `a_max` or μ gives 0. Computed as 2a(γ_s − V_obs μ) / (b + √(b² + 2a(γ_s − V_obs μ)))
/// with b = a μ + V_obs, which does not cancel for large a.
pub fn braking_speed(gamma_s: f64, mu: f64, v_obs: f64, a_max: f64, v_top: f64) -> f64 {
    if !(mu > 0.0) || !(a_max > 0.0) {
        return 0.0;
    }
    if a_max == f64::INFINITY {
        return seed_speed(gamma_s, mu, v_obs, v_top);
    }
    let slack = gamma_s - v_obs * mu;
    if !(slack > 0.0) {
        return 0.0;
    }
    let b = a_max * mu + v_obs;
    let c = 2.0 * a_max * slack;
    clamp_speed(c / (b + (b * b + c).sqrt()), v_top)
}

/// `v` clamped to [0, `v_top`]; NaN gives 0.
fn clamp_speed(v: f64, v_top: f64) -> f64 {
    if v > 0.0 { v.min(v_top.max(0.0)) } else { 0.0 }
}

/// Which speed bound a run uses (SPEC §3: a run says which one).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SpeedLaw {
    /// [`seed_speed`]: the dissertation's Prop. 4.1.
    Seed,
    /// [`braking_speed`]: stop within γ_s at `a_max`.
    Braking,
}

impl SpeedLaw {
    /// Both laws, in listing order.
    pub const ALL: [SpeedLaw; 2] = [SpeedLaw::Seed, SpeedLaw::Braking];

    /// The law's name in files and reports.
    pub fn as_str(self) -> &'static str {
        match self {
            SpeedLaw::Seed => "seed",
            SpeedLaw::Braking => "braking",
        }
    }

    /// The law named `name` ([`SpeedLaw::as_str`]).
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|l| l.as_str() == name)
    }

    /// The speed bound under this law (`a_max` is ignored by [`SpeedLaw::Seed`]).
    pub fn speed(self, gamma_s: f64, mu: f64, v_obs: f64, a_max: f64, v_top: f64) -> f64 {
        match self {
            SpeedLaw::Seed => seed_speed(gamma_s, mu, v_obs, v_top),
            SpeedLaw::Braking => braking_speed(gamma_s, mu, v_obs, a_max, v_top),
        }
    }
}

impl std::fmt::Display for SpeedLaw {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-12
    }

    #[test]
    fn gamma_s_is_the_nearer_of_range_and_obstacle() {
        assert_eq!(gamma_s(1.5, 0.7), 0.7);
        assert_eq!(gamma_s(1.5, f64::INFINITY), 1.5);
        assert_eq!(gamma_s(1.5, -0.1), 0.0);
    }

    #[test]
    fn seed_speed_by_hand() {
        // γ_s = 0.2 m, μ = 0.1556 s (level 1), V_obs = 0.5: 0.2/0.1556 − 0.5 = 0.78535…
        assert!(close(seed_speed(0.2, 0.1556, 0.5, 0.85), 0.2 / 0.1556 - 0.5));
        // 1.5 / 0.09 − 0.5 = 16.2 → v_top.
        assert_eq!(seed_speed(1.5, 0.09, 0.5, 0.85), 0.85);
        // 0.04 / 0.1 − 0.5 < 0 → 0.
        assert_eq!(seed_speed(0.04, 0.1, 0.5, 0.85), 0.0);
        assert_eq!(seed_speed(1.0, 0.0, 0.5, 0.85), 0.0);
    }

    #[test]
    fn braking_speed_by_hand() {
        // γ_s = 0.5, μ = 0.1, V_obs = 0.5, a = 1: b = 0.6, slack = 0.45, c = 0.9:
        // −0.6 + √(0.36 + 0.9) = −0.6 + √1.26 = 0.52249…
        let v = braking_speed(0.5, 0.1, 0.5, 1.0, 0.85);
        assert!(close(v, -0.6 + 1.26f64.sqrt()), "{v}");
        // It satisfies v μ + v²/2a + V_obs (μ + v/a) = γ_s.
        assert!(close(v * 0.1 + v * v / 2.0 + 0.5 * (0.1 + v), 0.5));
        // The obstacle arrives within a cycle (V_obs μ = 0.05 > γ_s = 0.04): 0.
        assert_eq!(braking_speed(0.04, 0.1, 0.5, 1.0, 0.85), 0.0);
        assert_eq!(braking_speed(0.5, 0.1, 0.5, 0.0, 0.85), 0.0);
        assert_eq!(braking_speed(50.0, 0.1, 0.5, 1.0, 0.85), 0.85);
    }

    #[test]
    fn braking_tends_to_seed_as_deceleration_grows() {
        let seed = seed_speed(0.2, 0.2556, 0.5, 10.0);
        let gap = |a: f64| seed - braking_speed(0.2, 0.2556, 0.5, a, 10.0);
        assert!(gap(1.0) > gap(10.0) && gap(10.0) > gap(1e3) && gap(1e3) > 0.0);
        assert!(gap(1e9) < 1e-6);
        assert_eq!(gap(f64::INFINITY), 0.0);
    }

    #[test]
    fn speed_law_names_round_trip() {
        for law in SpeedLaw::ALL {
            assert_eq!(SpeedLaw::from_name(law.as_str()), Some(law));
        }
        assert_eq!(SpeedLaw::Braking.to_string(), "braking");
        assert_eq!(SpeedLaw::Seed.speed(0.2, 0.1556, 0.5, 1.0, 0.85), seed_speed(0.2, 0.1556, 0.5, 0.85));
    }

    proptest! {
        #[test]
        fn braking_never_exceeds_seed(
            g in 0.0f64..5.0, mu in 0.001f64..1.0, v_obs in 0.0f64..2.0, a in 0.01f64..100.0,
            v_top in 0.0f64..5.0,
        ) {
            let (s, b) = (seed_speed(g, mu, v_obs, v_top), braking_speed(g, mu, v_obs, a, v_top));
            prop_assert!(b <= s + 1e-12, "braking {b} > seed {s}");
            prop_assert!((0.0..=v_top).contains(&b));
        }
    }
}
