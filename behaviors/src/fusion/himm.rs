//! Borenstein and Koren's histogramic in-motion mapping (SPEC §2, HIMM, ch. 2.1.2): a certainty
//! count per cell, raised at the cell on the acoustic axis at the reading, lowered on the axis
//! cells before it, with a 3×3 growth mask — no probability model at all.
//!
//! Per fired reading (axis from the transducer along its heading):
//! - every cell the axis crosses before the cell at the reading: `C ← max(0, C − 1)`;
//! - the cell containing the point at the reading: `C ← min(15, C + 3)`, then the growth mask
//!   (B&K's growth-rate operator, applied to that cell only):
//!   `C ← min(15, ⌊C + 0.5 · Σ of its 8 neighbours⌋)` — weights 1 at the centre and 0.5 around,
//!   so a cell next to other occupied cells gains certainty faster than an isolated one;
//! - no echo (or a reading at R_ut): every axis cell out to R_ut is lowered, none raised.
//!
//! For evaluation a count reads as `C / 15` ∈ [0, 1]. HIMM has no "unknown": a cell never seen
//! reads 0, like a cell seen empty.

use sparta_drivers::geometry::{P2, V2};

use super::grid::Grid;
use super::scan::{Scan, SensorModels, SonarReading};
use super::sonar::Return;

/// Raise of the cell at the reading.
pub const HIMM_INCREMENT: f64 = 3.0;
/// Lowering of the axis cells before the reading.
pub const HIMM_DECREMENT: f64 = 1.0;
/// Largest count.
pub const HIMM_MAX: f64 = 15.0;
/// Weight of each of the eight neighbours in the growth mask (the centre weighs 1).
pub const HIMM_GROWTH_NEIGHBOUR_WEIGHT: f64 = 0.5;

/// The cells the segment `from`–`to` crosses, in order from `from`'s cell to `to`'s cell, as
/// grid coordinates that may lie outside `grid` (Amanatides–Woo traversal).
pub fn axis_cells(grid: &Grid, from: P2, to: P2) -> Vec<(i64, i64)> {
    let res = grid.resolution;
    let (fx0, fy0) = ((from.x - grid.origin.x) / res, (from.y - grid.origin.y) / res);
    let (fx1, fy1) = ((to.x - grid.origin.x) / res, (to.y - grid.origin.y) / res);
    let (mut i, mut j) = (fx0.floor() as i64, fy0.floor() as i64);
    let (i_end, j_end) = (fx1.floor() as i64, fy1.floor() as i64);
    let (dx, dy) = (fx1 - fx0, fy1 - fy0);
    let first_crossing = |f: f64, c: i64, d: f64| {
        if d > 0.0 {
            (c as f64 + 1.0 - f) / d
        } else if d < 0.0 {
            (f - c as f64) / -d
        } else {
            f64::INFINITY
        }
    };
    let (mut t_x, mut t_y) = (first_crossing(fx0, i, dx), first_crossing(fy0, j, dy));
    let (step_x, step_y) = (1.0 / dx.abs(), 1.0 / dy.abs());
    let steps = (i_end - i).unsigned_abs() + (j_end - j).unsigned_abs();
    let mut out = Vec::with_capacity(steps as usize + 1);
    out.push((i, j));
    for _ in 0..steps {
        if (t_x < t_y || j == j_end) && i != i_end {
            i += dx.signum() as i64;
            t_x += step_x;
        } else {
            j += dy.signum() as i64;
            t_y += step_y;
        }
        out.push((i, j));
    }
    out
}

/// A HIMM histogram: certainty counts 0–15 in a grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Himm {
    /// The count per cell.
    pub counts: Grid,
}

impl Himm {
    /// All counts 0, shaped like `like`.
    pub fn new(like: &Grid) -> Self {
        Self { counts: like.like(0.0) }
    }

    /// Every fired reading of `scan`, in order ([`Himm::update_reading`]).
    pub fn update(&mut self, scan: &Scan, models: &SensorModels) {
        for reading in &scan.sonar {
            self.update_reading(reading, models);
        }
    }

    /// One reading (module doc): lower the axis cells before the reading, raise the one at it and
    /// apply the growth mask there. `Echo::NotFired` changes nothing.
    pub fn update_reading(&mut self, reading: &SonarReading, models: &SensorModels) {
        let Some(ret) = Return::of(reading.echo, models.sonar_max_range) else { return };
        let axis = V2::new(reading.heading.cos(), reading.heading.sin());
        let (range, hit) = match ret {
            Return::Echo(r) => (r, true),
            Return::NoEcho => (models.sonar_max_range, false),
        };
        let cells = axis_cells(&self.counts, reading.origin, reading.origin + axis * range);
        let before = if hit { cells.len() - 1 } else { cells.len() };
        for &(i, j) in &cells[..before] {
            if let Some(k) = self.index(i, j) {
                self.counts.cells[k] = (self.counts.cells[k] - HIMM_DECREMENT).max(0.0);
            }
        }
        if hit
            && let Some(&(i, j)) = cells.last()
            && let Some(k) = self.index(i, j)
        {
            self.counts.cells[k] = (self.counts.cells[k] + HIMM_INCREMENT).min(HIMM_MAX);
            self.counts.cells[k] = growth_mask(&self.counts, i as usize, j as usize);
        }
    }

    fn index(&self, i: i64, j: i64) -> Option<usize> {
        let (w, h) = (self.counts.width as i64, self.counts.height as i64);
        (0..w).contains(&i).then_some(())?;
        (0..h).contains(&j).then_some(())?;
        Some(self.counts.index(i as usize, j as usize))
    }

    /// The histogram as a map in [0, 1]: `C / 15` per cell.
    pub fn map(&self) -> Grid {
        let mut out = self.counts.clone();
        out.cells.iter_mut().for_each(|c| *c /= HIMM_MAX);
        out
    }
}

/// The growth mask at cell (i, j) of `counts`: `min(15, ⌊C + 0.5 · Σ neighbours⌋)` over the
/// neighbours inside the grid.
pub fn growth_mask(counts: &Grid, i: usize, j: usize) -> f64 {
    let mut neighbours = 0.0;
    for k in j.saturating_sub(1)..(j + 2).min(counts.height) {
        for l in i.saturating_sub(1)..(i + 2).min(counts.width) {
            if (l, k) != (i, j) {
                neighbours += counts.get(l, k);
            }
        }
    }
    (counts.get(i, j) + HIMM_GROWTH_NEIGHBOUR_WEIGHT * neighbours).floor().min(HIMM_MAX)
}

#[cfg(test)]
mod tests {
    use sparta_drivers::Echo;

    use super::*;
    use crate::fusion::sonar::tests::{models, sonar_at_origin};

    /// 1 m × 0.5 m at 0.05 m; the axis along +x runs through row 5 (y ∈ [0, 0.05)).
    fn grid() -> Grid {
        Grid::new(P2::new(0.0, -0.25), 0.05, 20, 10, 0.5)
    }

    fn scan(range: f64) -> Scan {
        let mut s = sonar_at_origin(Echo::Range(range));
        s.origin.y = 0.01;
        Scan { sonar: vec![s], ir: vec![] }
    }

    #[test]
    fn axis_cells_run_from_the_sensor_to_the_reading() {
        let g = grid();
        assert_eq!(
            axis_cells(&g, P2::new(0.01, 0.01), P2::new(0.16, 0.01)),
            vec![(0, 5), (1, 5), (2, 5), (3, 5)]
        );
        let diagonal = axis_cells(&g, P2::new(0.01, 0.01), P2::new(0.11, 0.11));
        assert_eq!(diagonal.first(), Some(&(0, 5)));
        assert_eq!(diagonal.last(), Some(&(2, 7)));
        assert_eq!(diagonal.len(), 5);
        assert!(diagonal.windows(2).all(|w| (w[1].0 - w[0].0).abs() + (w[1].1 - w[0].1).abs() == 1));
    }

    #[test]
    fn reading_raises_its_cell_by_three_and_clamps_at_fifteen() {
        let m = models();
        let mut h = Himm::new(&grid());
        // 0.51 m from x = 0 lands in column 10.
        let s = scan(0.51);
        for expected in [3.0, 6.0, 9.0, 12.0, 15.0, 15.0] {
            h.update(&s, &m);
            assert_eq!(h.counts.get(10, 5), expected);
        }
        assert_eq!(h.map().get(10, 5), 1.0);
        assert_eq!(h.counts.get(9, 5), 0.0);
        assert_eq!(h.counts.get(11, 5), 0.0);
    }

    #[test]
    fn axis_cells_before_the_reading_drop_by_one_down_to_zero() {
        let m = models();
        let mut h = Himm::new(&grid());
        for i in 0..10 {
            h.counts.set(i, 5, 2.0);
        }
        h.counts.set(12, 5, 2.0);
        h.update(&scan(0.51), &m);
        assert!((0..10).all(|i| h.counts.get(i, 5) == 1.0));
        assert_eq!(h.counts.get(12, 5), 2.0, "beyond the reading: untouched");
        h.update(&scan(0.51), &m);
        h.update(&scan(0.51), &m);
        assert!((0..10).all(|i| h.counts.get(i, 5) == 0.0));
        // No echo lowers the whole axis, the cell that was raised included.
        let mut none = Scan { sonar: vec![sonar_at_origin(Echo::None)], ir: vec![] };
        none.sonar[0].origin.y = 0.01;
        h.update(&none, &m);
        assert_eq!(h.counts.get(10, 5), 8.0);
        assert_eq!(h.counts.get(12, 5), 1.0);
    }

    #[test]
    fn growth_mask_adds_half_the_neighbours() {
        let m = models();
        let mut h = Himm::new(&grid());
        // Neighbours of (10, 5): (9, 5) is on the axis before the reading and drops 3 → 2.
        h.counts.set(9, 5, 3.0);
        h.counts.set(11, 6, 4.0);
        h.counts.set(10, 4, 1.0);
        h.update(&scan(0.51), &m);
        // C = 0 + 3, then ⌊3 + 0.5 · (2 + 4 + 1)⌋ = ⌊6.5⌋ = 6.
        assert_eq!(h.counts.get(10, 5), 6.0);
        h.counts.set(11, 4, 15.0);
        h.counts.set(11, 5, 15.0);
        h.update(&scan(0.51), &m);
        assert_eq!(h.counts.get(10, 5), 15.0);
    }

    #[test]
    fn not_fired_changes_nothing() {
        let m = models();
        let mut h = Himm::new(&grid());
        h.counts.set(3, 5, 4.0);
        h.update(&Scan { sonar: vec![sonar_at_origin(Echo::NotFired)], ir: vec![] }, &m);
        assert_eq!(h.counts.get(3, 5), 4.0);
    }
}
