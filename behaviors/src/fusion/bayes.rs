//! Bayesian accumulation of occupancy evidence (SPEC §2, eq. 2.7, Moravec's certainty grid) in
//! log-odds with clamping, and the `bayes` method: Elfes's sensor model fed reading by reading
//! into that rule.
//!
//! Eq. 2.7 for independent sources A and B is, in log-odds `l(p) = ln(p / (1 − p))`,
//! `l(o | A ∧ B) = l(o | A) + l(o | B) − l(o)`. The prior p(o) is 0.5, the grid's "unknown", so
//! its term vanishes and a source saying 0.5 changes nothing. Two clamps make the map forget:
//! each source's evidence is bounded (its probability clamped to [p_min, 1 − p_min]) and the sum
//! is bounded (|l| ≤ limit), so a cell a moving obstacle has left clears again after a bounded
//! number of scans instead of staying occupied for as many scans as saw it.

use super::elfes::{ElfesBeam, ElfesModel};
use super::grid::Grid;
use super::scan::Scan;
use super::sonar::Footprint;

/// Default bound of the accumulated log-odds: |l| ≤ 4, p ∈ [0.018, 0.982].
pub const DEFAULT_LOG_ODDS_LIMIT: f64 = 4.0;
/// Default clamp of one source's probability: [0.1, 0.9], at most ln 9 ≈ 2.2 of evidence, so a
/// cell at either bound crosses 0.5 after two contrary scans.
pub const DEFAULT_EVIDENCE_FLOOR: f64 = 0.1;

/// A grid of log-odds accumulated by eq. 2.7.
#[derive(Debug, Clone, PartialEq)]
pub struct LogOddsMap {
    /// The log-odds per cell, in a grid of the map's geometry (0 = unknown).
    log_odds: Grid,
    limit: f64,
    floor: f64,
    max_evidence: f64,
    /// `lattice[k]` is the evidence of p = k / [`LATTICE`]: per-scan maps smoothed by a 3×3 mask
    /// of values in {0, ½, 1} take only such values, and a lookup is far cheaper than `ln`.
    lattice: [f64; LATTICE + 1],
}

/// Denominator of the evidence lattice: 72 = lcm(8, 12, 18) covers the means of 4, 6 and 9 cells
/// of half-units.
const LATTICE: usize = 72;

impl LogOddsMap {
    /// Fade every cell's evidence towards unknown by `factor` (0–1: 1 keeps it, 0 forgets it):
    /// old evidence of a world that changes (a person's trail) gives way unless it is seen again.
    pub fn fade(&mut self, factor: f64) {
        let f = factor.clamp(0.0, 1.0);
        for l in &mut self.log_odds.cells {
            *l *= f;
        }
    }

    /// An all-unknown map shaped like `like`, with the default clamps.
    pub fn new(like: &Grid) -> Self {
        Self::with_limits(like, DEFAULT_LOG_ODDS_LIMIT, DEFAULT_EVIDENCE_FLOOR)
    }

    /// An all-unknown map with log-odds bounded by ±`limit` and each source's probability
    /// clamped to [`floor`, 1 − `floor`] (0 < floor < 0.5).
    pub fn with_limits(like: &Grid, limit: f64, floor: f64) -> Self {
        let floor = floor.clamp(f64::MIN_POSITIVE, 0.5);
        let mut map = Self {
            log_odds: like.like(0.0),
            limit: limit.abs(),
            floor,
            max_evidence: ((1.0 - floor) / floor).ln(),
            lattice: [0.0; LATTICE + 1],
        };
        for k in 0..=LATTICE {
            map.lattice[k] = map.evidence(k as f64 / LATTICE as f64);
        }
        map
    }

    /// One source's evidence for occupancy, `l(p)` with p clamped to [floor, 1 − floor].
    #[inline]
    fn evidence(&self, p: f64) -> f64 {
        if p <= self.floor {
            -self.max_evidence
        } else if p >= 1.0 - self.floor {
            self.max_evidence
        } else {
            (p / (1.0 - p)).ln()
        }
    }

    /// Eq. 2.7 at cell index `k` with one source saying `p`: `l ← clamp(l + l(p), ±limit)`,
    /// `p` first clamped to [floor, 1 − floor]. A source at exactly 0.5 leaves the cell as it is.
    #[inline]
    pub fn update_cell(&mut self, k: usize, p: f64) {
        if p == 0.5 || p.is_nan() {
            return;
        }
        // Most cells of a per-scan map are 0 or 1: the clamps first, then the lattice, then `ln`.
        let evidence = if p <= self.floor {
            -self.max_evidence
        } else if p >= 1.0 - self.floor {
            self.max_evidence
        } else {
            let on_lattice = p * LATTICE as f64;
            let n = on_lattice as usize;
            if n <= LATTICE && n as f64 == on_lattice { self.lattice[n] } else { self.evidence(p) }
        };
        let l = &mut self.log_odds.cells[k];
        *l = (*l + evidence).clamp(-self.limit, self.limit);
    }

    /// Eq. 2.7 with a per-scan map as one source: every cell updated by its value (cells at
    /// exactly 0.5 unchanged). `per_scan` must have this map's geometry.
    pub fn update(&mut self, per_scan: &Grid) {
        assert_eq!(per_scan.cells.len(), self.log_odds.cells.len(), "per-scan map of another geometry");
        for (k, &p) in per_scan.cells.iter().enumerate() {
            self.update_cell(k, p);
        }
    }

    /// [`LogOddsMap::update`] over the cells of `footprint` only (the rest of `per_scan` must be
    /// 0.5): the same result, at the cost of the cells a scan touched.
    pub fn update_footprint(&mut self, per_scan: &Grid, footprint: &Footprint) {
        let width = per_scan.width;
        for (j, cols) in footprint.rows() {
            for i in cols {
                let k = j * width + i;
                self.update_cell(k, per_scan.cells[k]);
            }
        }
    }

    /// The accumulated log-odds, a grid of this map's geometry.
    pub fn log_odds(&self) -> &Grid {
        &self.log_odds
    }

    /// The occupancy probability of every cell, `1 / (1 + e^−l)`.
    pub fn probabilities(&self) -> Grid {
        let mut out = self.log_odds.like(0.5);
        for (o, &l) in out.cells.iter_mut().zip(&self.log_odds.cells) {
            *o = 1.0 / (1.0 + (-l).exp());
        }
        out
    }
}

/// Elfes's (p_E, p_O) of one reading as the occupancy probability of one source for eq. 2.7:
/// `0.5 · (1 + p_O − p_E)`. Within one reading the empty and occupied bands are disjoint, so
/// this is `0.5 − 0.5·p_E` before the arc, `0.5 + 0.5·p_O` on it and 0.5 elsewhere.
#[inline]
pub fn elfes_probability(p_empty: f64, p_occupied: f64) -> f64 {
    0.5 * (1.0 + p_occupied - p_empty)
}

/// The `bayes` method's update (Moravec's Bayesian certainty grid): every fired reading of
/// `scan` is one independent source, its probability [`elfes_probability`] of Elfes's model
/// (eq. 2.1–2.6), accumulated into `acc` by eq. 2.7 over the cells of its beam.
pub fn bayes_update(acc: &mut LogOddsMap, scan: &Scan, model: &ElfesModel) {
    let (origin, res, width) = (acc.log_odds.origin, acc.log_odds.resolution, acc.log_odds.width);
    for beam in scan.sonar.iter().filter_map(|r| ElfesBeam::new(r, model)) {
        for (j, cols) in beam.sector.spans(&acc.log_odds) {
            let dy = origin.y + (j as f64 + 0.5) * res - beam.sector.apex.y;
            for i in cols {
                let dx = origin.x + (i as f64 + 0.5) * res - beam.sector.apex.x;
                let (pe, po) = beam.at_offset(dx, dy);
                acc.update_cell(j * width + i, elfes_probability(pe, po));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use sparta_drivers::Echo;
    use sparta_drivers::geometry::P2;

    use super::*;
    use crate::fusion::sonar::tests::{models, sonar_at_origin};

    fn one_cell(p: f64) -> Grid {
        Grid::new(P2::new(0.0, 0.0), 1.0, 1, 1, p)
    }

    fn prob(m: &LogOddsMap) -> f64 {
        m.probabilities().cells[0]
    }

    #[test]
    fn unknown_evidence_changes_nothing() {
        let mut m = LogOddsMap::new(&one_cell(0.5));
        m.update(&one_cell(0.5));
        assert_eq!(m.log_odds().cells[0], 0.0);
        m.update(&one_cell(0.7));
        let l = m.log_odds().cells[0];
        m.update(&one_cell(0.5));
        assert_eq!(m.log_odds().cells[0], l);
    }

    #[test]
    fn evidence_adds_in_log_odds() {
        // 0.7 twice: odds (7/3)² → p = 49/58.
        let mut m = LogOddsMap::new(&one_cell(0.5));
        m.update(&one_cell(0.7));
        m.update(&one_cell(0.7));
        assert!((prob(&m) - 49.0 / 58.0).abs() < 1e-12);
        // An opposite source of the same strength cancels one.
        m.update(&one_cell(0.3));
        assert!((prob(&m) - 0.7).abs() < 1e-12);
    }

    #[test]
    fn an_occupied_cell_clears_when_the_obstacle_leaves() {
        let mut m = LogOddsMap::new(&one_cell(0.5));
        for _ in 0..3 {
            m.update(&one_cell(1.0));
        }
        // Clamped at +4 after ln 9 + ln 9 > 4.
        assert_eq!(m.log_odds().cells[0], DEFAULT_LOG_ODDS_LIMIT);
        m.update(&one_cell(0.0));
        assert!(prob(&m) > 0.5, "one contrary scan is not enough");
        m.update(&one_cell(0.0));
        assert!(prob(&m) < 0.5, "two contrary scans clear it: {}", prob(&m));
        for _ in 0..20 {
            m.update(&one_cell(0.0));
        }
        assert_eq!(m.log_odds().cells[0], -DEFAULT_LOG_ODDS_LIMIT);
        assert!((prob(&m) - 1.0 / (1.0 + 4f64.exp())).abs() < 1e-15);
    }

    #[test]
    fn lattice_evidence_equals_the_logarithm() {
        let m = LogOddsMap::new(&one_cell(0.5));
        for count in [4.0, 6.0, 9.0] {
            for n in 0..=(2.0 * count) as usize {
                let p = n as f64 / (2.0 * count);
                let mut a = m.clone();
                a.update_cell(0, p);
                assert!((a.log_odds().cells[0] - m.evidence(p)).abs() < 1e-15, "p = {p}");
            }
        }
    }

    #[test]
    fn footprint_update_equals_the_full_update() {
        let g = Grid::new(P2::new(0.0, 0.0), 1.0, 4, 3, 0.5);
        let mut per_scan = g.like(0.5);
        per_scan.set(1, 1, 0.9);
        per_scan.set(2, 1, 0.2);
        let mut fp = Footprint::new(3);
        fp.add(1, 1..3);
        let (mut a, mut b) = (LogOddsMap::new(&g), LogOddsMap::new(&g));
        a.update(&per_scan);
        b.update_footprint(&per_scan, &fp);
        assert_eq!(a, b);
    }

    #[test]
    fn bayes_method_takes_each_reading_as_a_source() {
        let grid = Grid::new(P2::new(0.0, -0.5), 0.05, 60, 20, 0.5);
        let model = ElfesModel::from_models(&models());
        let mut acc = LogOddsMap::new(&grid);
        let s = sonar_at_origin(Echo::Range(2.0));
        bayes_update(&mut acc, &Scan { sonar: vec![s, s], ir: vec![] }, &model);
        let p = acc.probabilities();
        let at = |x: f64, y: f64| {
            let (i, j) = grid.cell_of(P2::new(x, y)).unwrap();
            p.get(i, j)
        };
        // Cell centred at (2.025, 0.025): p_O ≈ 0.75, each reading says ≈ 0.875.
        let (pe, po) = ElfesBeam::new(&s, &model).unwrap().at(P2::new(2.025, 0.025));
        let q = elfes_probability(pe, po).min(0.9);
        let expected = 1.0 / (1.0 + ((1.0 - q) / q).powi(2));
        assert!((at(2.01, 0.01) - expected).abs() < 1e-12);
        assert!(at(1.0, 0.01) < 0.05);
        assert_eq!(at(1.0, 0.45), 0.5);
    }
}
