//! Choosing the sensor configuration level from the ODF each cycle: the printed ΔG rule
//! (Table 4.1) and a band rule with hysteresis (the text's partition of [0, 1] into levels).
//!
//! Reading of §4.4: "the range of ODF value (i.e. [0, 1]) is partitioned and assigned to each of
//! the sensor configurations", yet Table 4.1 only tests ΔG against Λ⁺/Λ⁻ and the partition
//! never appears in it. The ΔG rule resists a G that bounces by less than the thresholds, but it
//! also ignores a G that drifts slowly (no single step reaches Λ⁺) and it does not know which
//! level a given G belongs to. The band rule uses the partition and makes the anti-oscillation
//! explicit: a level change needs G past the band edge by a margin.

/// Table 4.1: with ΔG_i = G_i − G_{i−1}, go one level up if ΔG ≥ Λ⁺ (`up`), one level down if
/// ΔG ≤ Λ⁻ (`down`, a signed threshold, normally ≤ 0), else keep the level.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DeltaRule {
    /// Λ⁺.
    pub up: f64,
    /// Λ⁻ (signed: ΔG ≤ Λ⁻ steps down).
    pub down: f64,
}

impl DeltaRule {
    /// The next level, of `levels` levels (0 = sparsest), from `level` and the last two ODF
    /// values: one step per cycle, clamped to 0..levels (0 when there are no levels).
    pub fn next(&self, level: usize, levels: usize, g_prev: f64, g: f64) -> usize {
        let Some(top) = levels.checked_sub(1) else { return 0 };
        let level = level.min(top);
        let dg = g - g_prev;
        if dg >= self.up {
            (level + 1).min(top)
        } else if dg <= self.down {
            level.saturating_sub(1)
        } else {
            level
        }
    }
}

/// The band rule: `edges` (ascending, in [0, 1]) partition G into `edges.len() + 1` bands, band k
/// being [edges[k−1], edges[k]) and picking level k. From the current level the rule moves up to
/// band k only once G ≥ edges[k−1] + `hysteresis`, and down only once G < edges[k] − `hysteresis`,
/// so a G hovering within the margin of an edge never flips the level. It may jump several levels
/// in one cycle when G does.
#[derive(Debug, Clone, PartialEq)]
pub struct BandRule {
    pub edges: Vec<f64>,
    pub hysteresis: f64,
}

impl BandRule {
    /// Number of levels the rule chooses among.
    pub fn levels(&self) -> usize {
        self.edges.len() + 1
    }

    /// The band of `g`, ignoring hysteresis.
    pub fn band(&self, g: f64) -> usize {
        self.edges.iter().take_while(|&&e| g >= e).count()
    }

    /// The next level from `level` and the current ODF value `g`.
    pub fn next(&self, level: usize, g: f64) -> usize {
        let h = self.hysteresis.max(0.0);
        let mut l = level.min(self.edges.len());
        let start = l;
        while l < self.edges.len() && g >= self.edges[l] + h {
            l += 1;
        }
        if l != start {
            return l;
        }
        while l > 0 && g < self.edges[l - 1] - h {
            l -= 1;
        }
        l
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DELTA: DeltaRule = DeltaRule { up: 0.001, down: -0.001 };

    fn band() -> BandRule {
        BandRule { edges: vec![0.3, 0.6], hysteresis: 0.02 }
    }

    #[test]
    fn delta_rule_steps_one_level_and_clamps() {
        let r = DeltaRule { up: 0.25, down: -0.25 };
        assert_eq!(r.next(0, 3, 0.25, 0.5), 1, "ΔG = Λ⁺ steps up");
        assert_eq!(r.next(1, 3, 0.25, 0.49), 1, "below Λ⁺ keeps");
        assert_eq!(r.next(1, 3, 0.5, 0.25), 0, "ΔG = Λ⁻ steps down");
        assert_eq!(r.next(1, 3, 0.5, 0.26), 1, "above Λ⁻ keeps");
        assert_eq!(r.next(2, 3, 0.0, 0.9), 2, "clamped at the top");
        assert_eq!(r.next(0, 3, 0.9, 0.0), 0, "clamped at the bottom");
        assert_eq!(r.next(7, 3, 0.5, 0.5), 2, "an out-of-range level is clamped");
        assert_eq!(r.next(1, 0, 0.0, 0.9), 0, "no levels");
    }

    #[test]
    fn band_rule_picks_the_band_of_g() {
        let r = band();
        assert_eq!((r.levels(), r.band(0.1), r.band(0.3), r.band(0.7)), (3, 0, 1, 2));
        assert_eq!(r.next(0, 0.35), 1);
        assert_eq!(r.next(0, 0.9), 2, "jumps two bands at once");
        assert_eq!(r.next(2, 0.05), 0);
        assert_eq!(r.next(1, 0.45), 1);
    }

    /// G hovering on the 0.3 edge, starting below it.
    fn hover() -> Vec<f64> {
        (0..20).map(|k| if k % 2 == 0 { 0.299 } else { 0.301 }).collect()
    }

    #[test]
    fn band_rule_does_not_flip_flop_on_an_edge() {
        let r = band();
        let (mut level, mut changes) = (0, 0);
        for g in hover() {
            let next = r.next(level, g);
            changes += usize::from(next != level);
            level = next;
        }
        assert_eq!((level, changes), (0, 0));
        // Already in band 1 the same hovering keeps band 1.
        assert!(hover().into_iter().all(|g| r.next(1, g) == 1));
    }

    #[test]
    fn delta_rule_with_small_thresholds_flip_flops_on_an_edge() {
        let (mut level, mut changes, mut prev) = (0, 0, 0.299);
        for g in hover().into_iter().skip(1) {
            let next = DELTA.next(level, 3, prev, g);
            changes += usize::from(next != level);
            (level, prev) = (next, g);
        }
        assert_eq!(changes, 19, "every step of ±0.002 switches");
    }

    #[test]
    fn band_rule_follows_a_slow_drift_that_the_delta_rule_misses() {
        let (r, delta) = (band(), DeltaRule { up: 0.01, down: -0.01 });
        let (mut lb, mut ld, mut prev) = (0, 0, 0.0);
        for k in 1..=1000 {
            let g = k as f64 * 0.001;
            (lb, ld, prev) = (r.next(lb, g), delta.next(ld, 3, prev, g), g);
        }
        assert_eq!((lb, ld), (2, 0));
    }

    #[test]
    fn band_rule_crossing_clearly_switches_both_ways() {
        let r = band();
        assert_eq!(r.next(0, 0.319), 0, "inside the margin");
        assert_eq!(r.next(0, 0.32), 1, "past the margin");
        assert_eq!(r.next(1, 0.281), 1);
        assert_eq!(r.next(1, 0.279), 0);
        assert_eq!(r.next(1, 0.62), 2);
        assert_eq!(r.next(2, 0.57), 1);
    }
}
