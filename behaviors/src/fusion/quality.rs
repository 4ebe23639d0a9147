//! How well a map matches the world (SPEC §2, dissertation §3.4): the binary map M (Def. 3.2),
//! the world's binary grid W, the SSD error surface Ξ (Def. 3.3, eq. 3.4), the match index I
//! (Def. 3.4, eq. 3.5) with Propositions 3.1–3.3, the threshold selection of §3.4 (k views,
//! average the I(δ) curves, take the δ of the maximum), an honest held-out variant of it, and
//! two threshold-free scores against W (ROC AUC and the Brier score).
//!
//! # The reading of eq. 3.4
//!
//! The printed factor "1/2" is "1/n²" (SPEC; the proofs of Prop. 3.1–3.3 use 1/n²), and only
//! window cells inside R_msi are counted, normalised by their number. With N_ij the n × n window
//! centred on (i, j), clipped to the grid (cells (k, l) with |k − i| ≤ ⌊n/2⌋, |l − j| ≤ ⌊n/2⌋):
//!
//! ε_ij = (1 / |N_ij ∩ R|) · Σ_{(k,l) ∈ N_ij ∩ R} (M_kl − W_kl)²,   (i, j) ∈ R.
//!
//! For a window that lies wholly inside R, |N_ij ∩ R| = n² and the factor is exactly the 1/n²
//! of the proofs; near the border of R (or of the grid) the factor is 1 over the number of
//! window cells that are counted, so ε_ij is always the mismatched fraction of its window and
//! lies in [0, 1]. M and W matter only on R. n must be odd (the printed sum runs over
//! k = i − n/2 … i + n/2, which for even n would be n + 1 cells wide).
//!
//! Consequences, all tested below:
//! - I is a weighted mismatch rate: I = 1 − (1/|R|) Σ_{c ∈ R} ω_c (M_c − W_c)², with
//!   ω_c = Σ_{(i,j) ∈ N_c ∩ R} 1/|N_ij ∩ R| > 0 and Σ_c ω_c = |R| ([`cell_weights`]). ω_c = 1
//!   when every cell within Chebyshev distance 2⌊n/2⌋ of c is in R (always for n = 1).
//! - Prop. 3.1 (M = W on R ⇒ I = 1) holds for every n.
//! - Prop. 3.2 (M = 1 − W on R ⇒ I = 0) holds for every n: every ε_ij = 1.
//!   Under the literal reading — factor 1/n² with no normalisation — it holds only for n = 1 or
//!   when all n² cells of every window are counted and mismatched, i.e. M = 1 − W on the
//!   ⌊n/2⌋-dilation of R and that dilation lies inside the grid (the proof's "ε = n²·(1/n²)").
//!   If the window cells outside R are dropped but the factor stays 1/n², border windows give
//!   ε < 1 and I > 0 for every n > 1, since a finite region always has border cells.
//! - Prop. 3.3, one more cell of M made to agree with W (the cell in R): I rises by exactly
//!   ω_c/|R| > 0 — strictly, for every n. The "if and only if" form (compare two arbitrary maps
//!   by their numbers of matched cells) holds for n = 1 and, for n > 1, whenever the cells where
//!   the two maps differ have equal weights (e.g. all deep inside R); near the border of R it can
//!   fail, because the printed proof's step (ii) takes every weight to be 1 (see the test
//!   `prop_3_3_iff_can_fail_near_the_border_for_n_3`).

use sparta_drivers::World;
use sparta_drivers::geometry::{P2, Shape};

use super::grid::Grid;

/// Ties in [`best_threshold`]: averaged indices within this of the maximum count as equal (the
/// same value reached through a different sum can differ in its last bits).
pub const TIE_TOLERANCE: f64 = 1e-12;

/// W, the world's binary grid on the geometry of `like` (eq. 3.4: 1 occupied, 0 empty): 1 for
/// the cells whose centre lies in a static obstacle, known or unknown (a point on an outline
/// counts as inside, as in [`Shape::contains`]), or outside the world's bounds (the walls and
/// beyond; a centre on the bounds counts as inside), else 0.
///
/// Moving obstacles are left out: a map is integrated over many SID cycles while they move, so
/// no single position of theirs is "the" truth to score against. [`ground_truth_at`] adds them
/// at one instant for callers who want that.
pub fn ground_truth(world: &World, like: &Grid) -> Grid {
    occupancy(world, like, &[])
}

/// [`ground_truth`] plus the moving obstacles where they are at time `t`, seconds.
pub fn ground_truth_at(world: &World, like: &Grid, t: f64) -> Grid {
    let moving: Vec<Shape> = world.moving_obstacles.iter().map(|m| m.shape_at(t)).collect();
    occupancy(world, like, &moving)
}

fn occupancy(world: &World, like: &Grid, extra: &[Shape]) -> Grid {
    let mut out = like.like(0.0);
    for j in 0..like.height {
        for i in 0..like.width {
            let c = like.center(i, j);
            let inside = world.min.x <= c.x && c.x <= world.max.x && world.min.y <= c.y && c.y <= world.max.y;
            if !inside || world.static_obstacles().chain(extra).any(|s| s.contains(c)) {
                out.set(i, j, 1.0);
            }
        }
    }
    out
}

/// The map M = [f ≥ δ] (Def. 3.2): 1 where the occupancy `map` is at least `delta`, else 0
/// (a NaN cell becomes 0).
pub fn binary_map(map: &Grid, delta: f64) -> Grid {
    let mut out = map.clone();
    for v in &mut out.cells {
        *v = if *v >= delta { 1.0 } else { 0.0 };
    }
    out
}

/// R_msi, the region covered by multi-sensor integration (§3.4): a set of cells of one grid
/// geometry. Build it as a disc around a view position ([`Region::disc`]), from a predicate
/// ([`Region::from_fn`]), and narrow it, e.g. to the cells the sensors observed
/// ([`Region::retain`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Region {
    width: usize,
    height: usize,
    mask: Vec<bool>,
    /// Cell indices ([`Grid::index`]) in ascending order.
    cells: Vec<usize>,
}

impl Region {
    /// The cells (i, j) of `grid` for which `keep(i, j)` holds.
    pub fn from_fn(grid: &Grid, mut keep: impl FnMut(usize, usize) -> bool) -> Self {
        let mut mask = vec![false; grid.width * grid.height];
        let mut cells = vec![];
        for j in 0..grid.height {
            for i in 0..grid.width {
                if keep(i, j) {
                    let k = grid.index(i, j);
                    mask[k] = true;
                    cells.push(k);
                }
            }
        }
        Self { width: grid.width, height: grid.height, mask, cells }
    }

    /// Every cell of `grid`.
    pub fn all(grid: &Grid) -> Self {
        Self::from_fn(grid, |_, _| true)
    }

    /// The cells of `grid` whose centre lies within `radius` (inclusive) of `centre`, e.g. the
    /// sonar range R_ut around a view position. Cells outside the grid do not exist, so a disc
    /// near the edge is cut off there.
    pub fn disc(grid: &Grid, centre: P2, radius: f64) -> Self {
        Self::from_fn(grid, |i, j| (grid.center(i, j) - centre).norm() <= radius)
    }

    /// This region without the cells for which `keep(i, j)` is false.
    pub fn retain(mut self, mut keep: impl FnMut(usize, usize) -> bool) -> Self {
        let width = self.width;
        let mask = &mut self.mask;
        self.cells.retain(|&k| {
            let kept = keep(k % width, k / width);
            mask[k] = kept;
            kept
        });
        self
    }

    /// area(R_msi): the number of cells.
    pub fn len(&self) -> usize {
        self.cells.len()
    }

    pub fn is_empty(&self) -> bool {
        self.cells.is_empty()
    }

    /// Whether cell (i, j) is in the region.
    pub fn contains(&self, i: usize, j: usize) -> bool {
        i < self.width && j < self.height && self.mask[j * self.width + i]
    }

    /// The cells' indices into [`Grid::cells`], ascending.
    pub fn indices(&self) -> &[usize] {
        &self.cells
    }

    /// The cells as (i, j), in index order.
    pub fn cells(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        self.cells.iter().map(|&k| (k % self.width, k / self.width))
    }

    /// Whether the region was made for a grid of `grid`'s size.
    pub fn fits(&self, grid: &Grid) -> bool {
        grid.width == self.width && grid.height == self.height
    }

    /// The cells of N_ij ∩ R (the window of size n around (i, j), clipped to the grid) as
    /// indices, visited in order.
    fn window(&self, i: usize, j: usize, half: usize, mut visit: impl FnMut(usize)) {
        for l in j.saturating_sub(half)..(j + half + 1).min(self.height) {
            for k in i.saturating_sub(half)..(i + half + 1).min(self.width) {
                let idx = l * self.width + k;
                if self.mask[idx] {
                    visit(idx);
                }
            }
        }
    }
}

fn check(m: &Grid, w: &Grid, region: &Region) {
    assert!(
        m.width == w.width && m.height == w.height,
        "map and world grids differ in size: {}×{} vs {}×{}",
        m.width,
        m.height,
        w.width,
        w.height
    );
    assert!(region.fits(m), "the region was made for a {}×{} grid", region.width, region.height);
}

fn check_n(n: usize) {
    assert!(n % 2 == 1, "the SSD window size n must be odd, got {n}");
}

/// The SSD error surface Ξ = {ε_ij | (i, j) ∈ R} (Def. 3.3, eq. 3.4) with an n × n window, as
/// (cell index, ε) in the region's order. ε_ij = (1/|N_ij ∩ R|) Σ_{N_ij ∩ R} (M − W)²: only
/// window cells inside R_msi count, normalised by their number, which is n² — the factor 1/n²
/// of the proofs — when the window lies inside R (module docs).
///
/// # Panics
/// If n is even, or the grids and the region differ in size.
pub fn ssd_surface(m: &Grid, w: &Grid, region: &Region, n: usize) -> Vec<(usize, f64)> {
    check(m, w, region);
    check_n(n);
    let half = n / 2;
    region
        .cells()
        .zip(region.indices())
        .map(|((i, j), &k)| {
            let (mut sum, mut count) = (0.0, 0usize);
            region.window(i, j, half, |idx| {
                let d = m.cells[idx] - w.cells[idx];
                sum += d * d;
                count += 1;
            });
            // count ≥ 1: (i, j) itself is in its window and in R.
            (k, sum / count as f64)
        })
        .collect()
}

/// [`ssd_surface`] as a grid for display (fig. 3.7): ε on the region, `outside` elsewhere.
pub fn ssd_grid(m: &Grid, w: &Grid, region: &Region, n: usize, outside: f64) -> Grid {
    let mut out = m.like(outside);
    for (k, e) in ssd_surface(m, w, region, n) {
        out.cells[k] = e;
    }
    out
}

/// The match index I(M, R_msi) = 1 − (1/area(R_msi)) Σ_{(i,j) ∈ R} ε_ij (Def. 3.4, eq. 3.5):
/// 1 for a perfect map (Prop. 3.1), 0 for the complement of the world (Prop. 3.2), strictly
/// increasing as cells of M are made to agree with W (Prop. 3.3). NaN for an empty region.
///
/// # Panics
/// As [`ssd_surface`].
pub fn match_index(m: &Grid, w: &Grid, region: &Region, n: usize) -> f64 {
    let surface = ssd_surface(m, w, region, n);
    if surface.is_empty() {
        return f64::NAN;
    }
    1.0 - surface.iter().map(|&(_, e)| e).sum::<f64>() / surface.len() as f64
}

/// The weight ω_c of each cell's mismatch in the match index, as (cell index, ω) in the
/// region's order: I = 1 − (1/|R|) Σ_c ω_c (M_c − W_c)², ω_c = Σ_{(i,j) ∈ N_c ∩ R} 1/|N_ij ∩ R|.
/// The weights are positive and sum to |R|; ω_c = 1 when all cells within Chebyshev distance
/// 2⌊n/2⌋ of c are in R. This is what Prop. 3.3 turns on (module docs).
///
/// # Panics
/// If n is even.
pub fn cell_weights(region: &Region, n: usize) -> Vec<(usize, f64)> {
    check_n(n);
    let half = n / 2;
    let mut inv_count = vec![0.0; region.mask.len()];
    for ((i, j), &k) in region.cells().zip(region.indices()) {
        let mut count = 0usize;
        region.window(i, j, half, |_| count += 1);
        inv_count[k] = 1.0 / count as f64;
    }
    region
        .cells()
        .zip(region.indices())
        .map(|((i, j), &k)| {
            // The windows are symmetric: c ∈ N_ij ⇔ (i, j) ∈ N_c.
            let mut weight = 0.0;
            region.window(i, j, half, |idx| weight += inv_count[idx]);
            (k, weight)
        })
        .collect()
}

/// The match index as a function of the threshold (§3.4 step 2, fig. 3.8): (δ, I(M_δ, R))
/// for each δ in `thresholds`, M_δ = [`binary_map`]`(map, δ)`.
pub fn index_curve(map: &Grid, w: &Grid, region: &Region, n: usize, thresholds: &[f64]) -> Vec<(f64, f64)> {
    thresholds.iter().map(|&delta| (delta, match_index(&binary_map(map, delta), w, region, n))).collect()
}

/// The pointwise mean of the k views' I(δ) curves (§3.4 step 3). Empty for no curves.
///
/// # Panics
/// If the curves do not share the same thresholds in the same order.
pub fn average_curves(curves: &[Vec<(f64, f64)>]) -> Vec<(f64, f64)> {
    let Some(first) = curves.first() else {
        return vec![];
    };
    for (v, c) in curves.iter().enumerate() {
        assert!(
            c.len() == first.len() && c.iter().zip(first).all(|(a, b)| a.0 == b.0),
            "curve {v} is not sampled at the same thresholds as curve 0"
        );
    }
    let k = curves.len() as f64;
    first
        .iter()
        .enumerate()
        .map(|(t, &(delta, _))| (delta, curves.iter().map(|c| c[t].1).sum::<f64>() / k))
        .collect()
}

/// The δ of the maximal (averaged) match index, and that index (§3.4 step 3). Points whose index
/// is within [`TIE_TOLERANCE`] of the maximum tie, and ties go to the smallest δ: the lowest
/// threshold that does as well marks the most cells occupied, the safe side for navigation.
/// NaN indices are ignored; (NaN, NaN) when no point has an index.
pub fn best_threshold(curve: &[(f64, f64)]) -> (f64, f64) {
    let Some(max) = curve.iter().map(|p| p.1).filter(|v| !v.is_nan()).reduce(f64::max) else {
        return (f64::NAN, f64::NAN);
    };
    curve
        .iter()
        .filter(|p| p.1 >= max - TIE_TOLERANCE)
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .copied()
        .unwrap_or((f64::NAN, f64::NAN))
}

/// 0.05, 0.10, …, 0.95: the thresholds to sweep.
pub fn default_thresholds() -> Vec<f64> {
    (1..=19).map(|k| k as f64 / 20.0).collect()
}

/// An honest threshold choice: δ chosen on some views, judged on the others.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeldOut {
    /// δ of the maximal average index over the fit views.
    pub threshold: f64,
    /// That maximal average index (optimistic: chosen and scored on the same views).
    pub fit_index: f64,
    /// The mean index at `threshold` over the views not used to choose it (NaN if none).
    pub held_out_index: f64,
}

/// §3.4's selection ([`average_curves`], [`best_threshold`]) on the views `fit_views` only,
/// with the chosen δ reported on the remaining views. Repeated fit views count once; no fit view
/// gives a NaN threshold.
///
/// # Panics
/// If a fit view is out of range or the curves differ in their thresholds.
pub fn held_out(curves_per_view: &[Vec<(f64, f64)>], fit_views: &[usize]) -> HeldOut {
    let k = curves_per_view.len();
    for &v in fit_views {
        assert!(v < k, "fit view {v} out of range: {k} views");
    }
    average_curves(curves_per_view); // the same thresholds everywhere
    let fit: Vec<Vec<(f64, f64)>> =
        (0..k).filter(|v| fit_views.contains(v)).map(|v| curves_per_view[v].clone()).collect();
    let (threshold, fit_index) = best_threshold(&average_curves(&fit));
    let rest: Vec<f64> = (0..k)
        .filter(|v| !fit_views.contains(v))
        .map(|v| curves_per_view[v].iter().find(|p| p.0 == threshold).map_or(f64::NAN, |p| p.1))
        .collect();
    let held_out_index =
        if rest.is_empty() { f64::NAN } else { rest.iter().sum::<f64>() / rest.len() as f64 };
    HeldOut { threshold, fit_index, held_out_index }
}

/// [`held_out`] for each view in turn, fitting on all the others (leave-one-out).
pub fn leave_one_out(curves_per_view: &[Vec<(f64, f64)>]) -> Vec<HeldOut> {
    let k = curves_per_view.len();
    (0..k)
        .map(|v| {
            let fit: Vec<usize> = (0..k).filter(|&u| u != v).collect();
            held_out(curves_per_view, &fit)
        })
        .collect()
}

/// The area under the ROC curve of the occupancy `map` as a score for W over R: the probability
/// that an occupied cell (W ≥ 0.5) scores higher than an empty one, ties counted ½
/// (Mann–Whitney U / (P·N)). Threshold-free: 1 for a map that ranks every occupied cell above
/// every empty one, 0.5 for a constant map, 0 for an inverted one. None when R holds only one
/// class. A NaN cell is ranked as the prior 0.5.
///
/// # Panics
/// If the grids and the region differ in size.
pub fn roc_auc(map: &Grid, w: &Grid, region: &Region) -> Option<f64> {
    check(map, w, region);
    let mut scored: Vec<(f64, bool)> = region
        .indices()
        .iter()
        .map(|&k| {
            let f = map.cells[k];
            // + 0.0 folds −0 into +0 so that the two form one group below.
            (if f.is_nan() { 0.5 } else { f + 0.0 }, w.cells[k] >= 0.5)
        })
        .collect();
    let pos = scored.iter().filter(|s| s.1).count();
    let neg = scored.len() - pos;
    if pos == 0 || neg == 0 {
        return None;
    }
    scored.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (mut u, mut neg_below, mut g) = (0.0, 0usize, 0);
    while g < scored.len() {
        let (mut p, mut q, mut e) = (0usize, 0usize, g);
        while e < scored.len() && scored[e].0 == scored[g].0 {
            if scored[e].1 {
                p += 1
            } else {
                q += 1
            }
            e += 1;
        }
        u += p as f64 * neg_below as f64 + 0.5 * p as f64 * q as f64;
        neg_below += q;
        g = e;
    }
    Some(u / (pos as f64 * neg as f64))
}

/// The Brier score of the occupancy `map` against W over R: mean (f − W)². 0 for a perfect map,
/// 1 for an inverted binary one, 0.25 for the uninformed 0.5 everywhere. NaN for an empty
/// region.
///
/// # Panics
/// If the grids and the region differ in size.
pub fn brier(map: &Grid, w: &Grid, region: &Region) -> f64 {
    check(map, w, region);
    if region.is_empty() {
        return f64::NAN;
    }
    let sum: f64 = region
        .indices()
        .iter()
        .map(|&k| {
            let d = map.cells[k] - w.cells[k];
            d * d
        })
        .sum();
    sum / region.len() as f64
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::collection::vec;
    use proptest::prelude::*;
    use sparta_drivers::geometry::{Circle, Polygon};
    use sparta_drivers::world::{Landmark, LandmarkGeometry, MovingObstacle, RobotPlacement};

    const EPS: f64 = 1e-12;

    /// A grid with 1 m cells from rows of 0/1 values, row j = 0 FIRST (so the text reads
    /// upside down compared with the world: j grows downwards on the page).
    fn grid(rows: &[&[u8]]) -> Grid {
        let (w, h) = (rows[0].len(), rows.len());
        let mut g = Grid::new(P2::new(0.0, 0.0), 1.0, w, h, 0.0);
        for (j, row) in rows.iter().enumerate() {
            assert_eq!(row.len(), w);
            for (i, &v) in row.iter().enumerate() {
                g.set(i, j, v as f64);
            }
        }
        g
    }

    fn eps_at(surface: &[(usize, f64)], g: &Grid, i: usize, j: usize) -> f64 {
        surface.iter().find(|p| p.0 == g.index(i, j)).expect("cell in the region").1
    }

    /// The 5×5 example. Rows j = 0..4 top to bottom, columns i = 0..4 left to right.
    fn five() -> (Grid, Grid) {
        #[rustfmt::skip]
        let w = grid(&[
            &[0, 0, 0, 0, 0],
            &[0, 1, 1, 0, 0],
            &[0, 1, 1, 0, 0],
            &[0, 0, 0, 0, 1],
            &[0, 0, 0, 0, 1],
        ]);
        #[rustfmt::skip]
        let m = grid(&[
            &[0, 0, 1, 0, 0],
            &[0, 1, 0, 0, 0],
            &[0, 1, 1, 0, 0],
            &[1, 0, 0, 0, 0],
            &[0, 0, 0, 0, 1],
        ]);
        // (M − W)², the mismatches:
        //   j=0: 0 0 1 0 0      cells (2,0), (2,1), (0,3), (4,3)
        //   j=1: 0 0 1 0 0
        //   j=2: 0 0 0 0 0
        //   j=3: 1 0 0 0 1
        //   j=4: 0 0 0 0 0
        (m, w)
    }

    #[test]
    fn ssd_by_hand_on_a_5x5_example_with_n_3() {
        let (m, w) = five();
        let r = Region::all(&m);
        let s = ssd_surface(&m, &w, &r, 3);
        assert_eq!(s.len(), 25);
        // Corner (4,4): window i ∈ {3,4}, j ∈ {3,4} (4 cells); mismatches (4,3) → 1/4.
        assert!((eps_at(&s, &m, 4, 4) - 1.0 / 4.0).abs() < EPS);
        // Corner (0,0): window i, j ∈ {0,1}: no mismatch → 0.
        assert_eq!(eps_at(&s, &m, 0, 0), 0.0);
        // Edge (2,0): window i ∈ {1,2,3}, j ∈ {0,1} (6 cells); mismatches (2,0), (2,1) → 2/6.
        assert!((eps_at(&s, &m, 2, 0) - 2.0 / 6.0).abs() < EPS);
        // Centre (2,2): full window i, j ∈ {1,2,3} (9 cells, the 1/n² of the proofs);
        // mismatch (2,1) only → 1/9.
        assert!((eps_at(&s, &m, 2, 2) - 1.0 / 9.0).abs() < EPS);
        // Edge (0,3): window i ∈ {0,1}, j ∈ {2,3,4} (6 cells); mismatch (0,3) → 1/6.
        assert!((eps_at(&s, &m, 0, 3) - 1.0 / 6.0).abs() < EPS);

        // The same maps with R = the columns i ≥ 1: (0,3) is outside R and never counted.
        let r = Region::from_fn(&m, |i, _| i >= 1);
        let s = ssd_surface(&m, &w, &r, 3);
        assert_eq!(s.len(), 20);
        // (1,3): window ∩ R = i ∈ {1,2}, j ∈ {2,3,4} (6 cells), no mismatch there → 0. (The
        // literal 1/n² over the whole window would give 1/9 from (0,3).)
        assert_eq!(eps_at(&s, &m, 1, 3), 0.0);
        // (1,1): window ∩ R = i ∈ {1,2}, j ∈ {0,1,2} (6 cells); mismatches (2,0), (2,1) → 2/6.
        assert!((eps_at(&s, &m, 1, 1) - 2.0 / 6.0).abs() < EPS);
        // (2,2) is unaffected: its window lies inside R → 1/9.
        assert!((eps_at(&s, &m, 2, 2) - 1.0 / 9.0).abs() < EPS);
        // n = 1 is the mismatch itself.
        let s1 = ssd_surface(&m, &w, &r, 1);
        assert_eq!(eps_at(&s1, &m, 4, 3), 1.0);
        assert_eq!(eps_at(&s1, &m, 3, 3), 0.0);
    }

    #[test]
    fn ssd_grid_puts_epsilon_on_the_region() {
        let (m, w) = five();
        let r = Region::from_fn(&m, |i, _| i >= 1);
        let g = ssd_grid(&m, &w, &r, 3, -1.0);
        assert_eq!(g.get(0, 3), -1.0);
        assert!((g.get(2, 2) - 1.0 / 9.0).abs() < EPS);
    }

    #[test]
    fn match_index_by_hand() {
        let w = grid(&[&[0, 0, 0], &[0, 1, 0], &[0, 0, 1]]);
        // n = 1, two of nine cells wrong: I = 1 − 2/9 = 7/9.
        let m = grid(&[&[1, 0, 0], &[0, 1, 0], &[0, 0, 0]]);
        let r = Region::all(&w);
        assert!((match_index(&m, &w, &r, 1) - 7.0 / 9.0).abs() < EPS);

        // n = 3, one wrong corner (0,0) of a 3×3 grid. Windows containing (0,0) and their sizes:
        // (0,0) 4 cells, (1,0) and (0,1) 6 cells, (1,1) 9 cells; each holds one mismatch, so
        // Σε = 1/4 + 1/6 + 1/6 + 1/9 = 25/36 and I = 1 − (25/36)/9 = 299/324.
        let m = grid(&[&[1, 0, 0], &[0, 1, 0], &[0, 0, 1]]);
        assert!((match_index(&m, &w, &r, 3) - 299.0 / 324.0).abs() < EPS);

        // Only R matters: with R = {(1,1)} and n = 3 the single window holds one R cell.
        let r = Region::from_fn(&w, |i, j| (i, j) == (1, 1));
        assert_eq!(match_index(&m, &w, &r, 3), 1.0);
        // An empty region has no index.
        assert!(match_index(&m, &w, &Region::from_fn(&w, |_, _| false), 3).is_nan());
    }

    #[test]
    fn cell_weights_by_hand_on_3x3() {
        // Corner: 1/4 + 1/6 + 1/6 + 1/9 = 25/36. Edge (1,0): windows of (0,0), (2,0) (1/4 each),
        // (1,0), (0,1), (2,1) (1/6 each), (1,1) (1/9) → 10/9. Centre: 4/4 + 4/6 + 1/9 = 16/9.
        // Σ = 4·25/36 + 4·10/9 + 16/9 = 9 = |R|.
        let g = Grid::new(P2::new(0.0, 0.0), 1.0, 3, 3, 0.0);
        let wts = cell_weights(&Region::all(&g), 3);
        let at = |i, j| wts.iter().find(|p| p.0 == g.index(i, j)).unwrap().1;
        assert!((at(0, 0) - 25.0 / 36.0).abs() < EPS);
        assert!((at(2, 2) - 25.0 / 36.0).abs() < EPS);
        assert!((at(1, 0) - 10.0 / 9.0).abs() < EPS);
        assert!((at(1, 1) - 16.0 / 9.0).abs() < EPS);
        assert!((wts.iter().map(|p| p.1).sum::<f64>() - 9.0).abs() < EPS);
    }

    #[test]
    fn cell_weights_are_one_deep_inside_the_region() {
        let g = Grid::new(P2::new(0.0, 0.0), 1.0, 30, 30, 0.0);
        let r = Region::disc(&g, P2::new(15.0, 15.0), 12.0);
        for n in [1, 3, 5] {
            let two_half = 2 * (n / 2) as isize;
            for ((i, j), (_, wt)) in r.cells().zip(cell_weights(&r, n)) {
                let deep = (-two_half..=two_half).all(|di| {
                    (-two_half..=two_half).all(|dj| {
                        let (k, l) = (i as isize + di, j as isize + dj);
                        k >= 0 && l >= 0 && r.contains(k as usize, l as usize)
                    })
                });
                if deep {
                    assert!((wt - 1.0).abs() < EPS, "n = {n}, cell ({i}, {j}): {wt}");
                }
            }
        }
    }

    #[test]
    fn prop_3_3_iff_can_fail_near_the_border_for_n_3() {
        // 3×3, R = all, n = 3. M1 is wrong only at the centre (8 cells match):
        // I = 1 − ω_centre/9 = 1 − 16/81 = 130/162. M2 is wrong at two corners (7 cells match):
        // I = 1 − 2·(25/36)/9 = 137/162. Fewer matched cells, higher index: the "only if"
        // direction of Prop. 3.3 needs equal weights, which the border breaks.
        let w = Grid::new(P2::new(0.0, 0.0), 1.0, 3, 3, 0.0);
        let r = Region::all(&w);
        let mut m1 = w.clone();
        m1.set(1, 1, 1.0);
        let mut m2 = w.clone();
        m2.set(0, 0, 1.0);
        m2.set(2, 2, 1.0);
        let (i1, i2) = (match_index(&m1, &w, &r, 3), match_index(&m2, &w, &r, 3));
        assert!((i1 - 130.0 / 162.0).abs() < EPS);
        assert!((i2 - 137.0 / 162.0).abs() < EPS);
        assert!(i2 > i1);
        // With n = 1 the order follows the matched counts.
        assert!(match_index(&m1, &w, &r, 1) > match_index(&m2, &w, &r, 1));
    }

    #[test]
    #[should_panic(expected = "must be odd")]
    fn even_windows_are_refused() {
        let g = Grid::new(P2::new(0.0, 0.0), 1.0, 3, 3, 0.0);
        match_index(&g, &g, &Region::all(&g), 2);
    }

    #[test]
    fn binary_map_thresholds_inclusively() {
        let mut f = Grid::new(P2::new(0.0, 0.0), 1.0, 4, 1, 0.0);
        f.cells = vec![0.2, 0.5, 0.7, f64::NAN];
        assert_eq!(binary_map(&f, 0.5).cells, vec![0.0, 1.0, 1.0, 0.0]);
        assert_eq!(binary_map(&f, 0.0).cells, vec![1.0, 1.0, 1.0, 0.0]);
        assert_eq!(binary_map(&f, 0.9).cells, vec![0.0; 4]);
        assert_eq!(binary_map(&f, 0.5).origin, f.origin);
    }

    #[test]
    fn disc_regions_by_hand() {
        let g = Grid::new(P2::new(0.0, 0.0), 1.0, 5, 5, 0.0);
        // Centres at distance exactly 1 count: the plus sign.
        let r = Region::disc(&g, P2::new(2.5, 2.5), 1.0);
        let mut cells: Vec<_> = r.cells().collect();
        cells.sort();
        assert_eq!(cells, vec![(1, 2), (2, 1), (2, 2), (2, 3), (3, 2)]);
        assert_eq!(Region::disc(&g, P2::new(2.5, 2.5), 1.5).len(), 9);
        // Cut off by the grid.
        let r = Region::disc(&g, P2::new(0.5, 0.5), 1.0);
        assert_eq!(r.len(), 3);
        assert!(r.contains(0, 0) && r.contains(1, 0) && r.contains(0, 1) && !r.contains(1, 1));
        assert!(!r.contains(7, 0));
        // Narrowing, e.g. to observed cells.
        let r = r.retain(|i, _| i == 0);
        assert_eq!(r.cells().collect::<Vec<_>>(), vec![(0, 0), (0, 1)]);
        assert!(!r.contains(1, 0));
        assert!(Region::disc(&g, P2::new(50.0, 50.0), 3.0).is_empty());
    }

    fn small_world() -> World {
        let square = Polygon {
            vertices: vec![P2::new(0.25, 0.25), P2::new(0.5, 0.25), P2::new(0.5, 0.5), P2::new(0.25, 0.5)],
        };
        let landmark = Landmark {
            id: "L".into(),
            position: P2::new(0.5, 0.9),
            normal: -std::f64::consts::FRAC_PI_2,
            geometry: LandmarkGeometry::default(),
        };
        World {
            name: "small".into(),
            min: P2::new(0.0, 0.0),
            max: P2::new(1.0, 1.0),
            obstacles: vec![Shape::Polygon(square)],
            unknown_obstacles: vec![Shape::Circle(Circle { center: P2::new(0.875, 0.875), radius: 0.1 })],
            moving_obstacles: vec![MovingObstacle {
                shape: Shape::Circle(Circle { center: P2::new(0.625, 0.125), radius: 0.1 }),
                waypoints: vec![P2::new(0.625, 0.125), P2::new(0.625, 0.625)],
                speed: 0.25,
                phase_s: 0.0,
            }],
            landmarks: vec![landmark.clone()],
            points_of_interest: vec![],
            robot: RobotPlacement {
                profile: "sparta".into(),
                // behaviors does not depend on nalgebra; any pose will do here.
                start: landmark.docking_pose(0.5),
                odometry_error: None,
            },
            mission: None,
        }
    }

    #[test]
    fn ground_truth_of_a_small_world_by_hand() {
        // 6×6 cells of 0.25 m from (−0.25, −0.25): centres at −0.125, 0.125, …, 1.125. Rows
        // and columns 0 and 5 lie outside the 1 m × 1 m bounds (walls); the known square
        // [0.25, 0.5]² holds the centre (0.375, 0.375) = cell (2, 2); the unknown circle holds
        // (0.875, 0.875) = cell (4, 4); the moving circle at (0.625, 0.125) = cell (3, 1) is left
        // out. Rows j = 0..5 top to bottom:
        #[rustfmt::skip]
        let expected: [[u8; 6]; 6] = [
            [1, 1, 1, 1, 1, 1],
            [1, 0, 0, 0, 0, 1],
            [1, 0, 1, 0, 0, 1],
            [1, 0, 0, 0, 0, 1],
            [1, 0, 0, 0, 1, 1],
            [1, 1, 1, 1, 1, 1],
        ];
        let like = Grid::new(P2::new(-0.25, -0.25), 0.25, 6, 6, 0.5);
        let world = small_world();
        let w = ground_truth(&world, &like);
        assert_eq!((w.width, w.height, w.origin, w.resolution), (6, 6, like.origin, 0.25));
        for (j, row) in expected.iter().enumerate() {
            for (i, &v) in row.iter().enumerate() {
                assert_eq!(w.get(i, j), v as f64, "cell ({i}, {j})");
            }
        }
        // At t = 0 the moving obstacle is at its first waypoint, cell (3, 1); at t = 2 s it has
        // moved 0.5 m up to (0.625, 0.625), cell (3, 3).
        let w0 = ground_truth_at(&world, &like, 0.0);
        assert_eq!(w0.get(3, 1), 1.0);
        assert_eq!(w0.cells.iter().sum::<f64>(), w.cells.iter().sum::<f64>() + 1.0);
        let w2 = ground_truth_at(&world, &like, 2.0);
        assert_eq!((w2.get(3, 1), w2.get(3, 3)), (0.0, 1.0));
    }

    #[test]
    fn default_thresholds_are_round() {
        let t = default_thresholds();
        assert_eq!(t.len(), 19);
        assert_eq!((t[0], t[2], t[18]), (0.05, 0.15, 0.95));
        assert!(t.windows(2).all(|p| p[0] < p[1]));
    }

    #[test]
    fn index_curve_applies_each_threshold() {
        let w = grid(&[&[0, 0, 1, 1]]);
        let mut f = w.clone();
        f.cells = vec![0.1, 0.4, 0.6, 0.9];
        let r = Region::all(&w);
        let c = index_curve(&f, &w, &r, 1, &[0.05, 0.5, 0.95]);
        // δ = 0.05: all occupied, 2 wrong; δ = 0.5: perfect; δ = 0.95: all empty, 2 wrong.
        assert_eq!(c, vec![(0.05, 0.5), (0.5, 1.0), (0.95, 0.5)]);
    }

    #[test]
    fn average_curves_is_pointwise() {
        let a = vec![(0.1, 0.2), (0.2, 0.8)];
        let b = vec![(0.1, 0.4), (0.2, 0.6)];
        let avg = average_curves(&[a, b]);
        assert!((avg[0].1 - 0.3).abs() < EPS && (avg[1].1 - 0.7).abs() < EPS);
        assert_eq!((avg[0].0, avg[1].0), (0.1, 0.2));
        assert!(average_curves(&[]).is_empty());
    }

    #[test]
    #[should_panic(expected = "same thresholds")]
    fn average_curves_refuses_different_thresholds() {
        average_curves(&[vec![(0.1, 0.2)], vec![(0.2, 0.2)]]);
    }

    #[test]
    fn best_threshold_picks_the_maximum_and_ties_go_low() {
        assert_eq!(best_threshold(&[(0.1, 0.5), (0.2, 0.9), (0.3, 0.7)]), (0.2, 0.9));
        // Ties, listed out of order: the smallest δ wins.
        assert_eq!(best_threshold(&[(0.6, 0.9), (0.2, 0.5), (0.4, 0.9), (0.8, 0.9)]), (0.4, 0.9));
        // Equal up to rounding is a tie.
        let a = 0.1 + 0.2;
        assert_eq!(best_threshold(&[(0.5, a), (0.3, 0.3)]), (0.3, 0.3));
        // NaN points are ignored; nothing to choose from gives NaN.
        assert_eq!(best_threshold(&[(0.1, f64::NAN), (0.2, 0.4)]), (0.2, 0.4));
        assert!(best_threshold(&[]).0.is_nan());
        assert!(best_threshold(&[(0.1, f64::NAN)]).1.is_nan());
    }

    #[test]
    fn held_out_chooses_on_the_fit_views_only() {
        let t = [0.3, 0.5, 0.7];
        let curve = |v: [f64; 3]| t.iter().copied().zip(v).collect::<Vec<_>>();
        let views = vec![
            curve([0.9, 0.8, 0.1]),  // peaks at 0.3
            curve([0.8, 0.7, 0.2]),  // peaks at 0.3
            curve([0.1, 0.2, 0.95]), // peaks at 0.7
        ];
        let h = held_out(&views, &[0, 1]);
        assert_eq!(h.threshold, 0.3);
        assert!((h.fit_index - 0.85).abs() < EPS);
        assert!((h.held_out_index - 0.1).abs() < EPS);
        // Fitted on view 2 alone, the choice moves to 0.7: it depends only on the fit views.
        let h = held_out(&views, &[2]);
        assert_eq!(h.threshold, 0.7);
        assert!((h.fit_index - 0.95).abs() < EPS);
        assert!((h.held_out_index - 0.15).abs() < EPS);
        // Changing a held-out curve changes nothing about the choice.
        let mut changed = views.clone();
        changed[2] = curve([0.0, 0.0, 1.0]);
        assert_eq!(held_out(&changed, &[0, 1]).threshold, 0.3);
        // Fitting on everything leaves nothing held out.
        let all = held_out(&views, &[0, 1, 2, 1]);
        assert_eq!(all.threshold, 0.3);
        assert!(all.held_out_index.is_nan());
        // Leave-one-out. Without view 0: averages 0.45, 0.45, 0.575 → 0.7, judged on view 0 (0.1).
        // Without view 1: 0.5, 0.5, 0.525 → 0.7, view 1 gives 0.2. Without view 2: as above.
        let loo = leave_one_out(&views);
        let want = [(0.7, 0.575, 0.1), (0.7, 0.525, 0.2), (0.3, 0.85, 0.1)];
        assert_eq!(loo.len(), 3);
        for (got, (t, f, h)) in loo.iter().zip(want) {
            assert_eq!(got.threshold, t);
            assert!((got.fit_index - f).abs() < EPS && (got.held_out_index - h).abs() < EPS, "{got:?}");
        }
    }

    #[test]
    fn roc_auc_cases() {
        let w = grid(&[&[0, 0, 1, 1, 0, 1]]);
        let r = Region::all(&w);
        let mut f = w.clone();
        f.cells = vec![0.1, 0.3, 0.6, 0.9, 0.4, 0.55];
        assert_eq!(roc_auc(&f, &w, &r), Some(1.0));
        assert_eq!(roc_auc(&w, &w, &r), Some(1.0));
        assert_eq!(roc_auc(&w.like(0.5), &w, &r), Some(0.5));
        let inverted = Grid { cells: f.cells.iter().map(|v| 1.0 - v).collect(), ..f.clone() };
        assert_eq!(roc_auc(&inverted, &w, &r), Some(0.0));
        // By hand with a tie: occupied scores {0.8, 0.5}, empty {0.5, 0.2}. Pairs: 0.8>0.5,
        // 0.8>0.2, 0.5=0.5 (½), 0.5>0.2 → 3.5/4.
        let w = grid(&[&[1, 1, 0, 0]]);
        let mut f = w.clone();
        f.cells = vec![0.8, 0.5, 0.5, 0.2];
        assert_eq!(roc_auc(&f, &w, &Region::all(&w)), Some(0.875));
        // One class in R: no AUC.
        assert_eq!(roc_auc(&f, &w, &Region::from_fn(&w, |i, _| i < 2)), None);
    }

    #[test]
    fn brier_cases() {
        let w = grid(&[&[0, 1, 1, 0]]);
        let r = Region::all(&w);
        assert_eq!(brier(&w, &w, &r), 0.0);
        let inverted = Grid { cells: w.cells.iter().map(|v| 1.0 - v).collect(), ..w.clone() };
        assert_eq!(brier(&inverted, &w, &r), 1.0);
        assert_eq!(brier(&w.like(0.5), &w, &r), 0.25);
        assert!(brier(&w, &w, &Region::from_fn(&w, |_, _| false)).is_nan());
    }

    // ---- Properties ----

    /// A random case: binary M and W on a 1 m grid of up to 8×8, a non-empty region (a random
    /// mask or a disc, plus cell `k0`), an odd n.
    #[derive(Debug, Clone)]
    struct Case {
        m: Grid,
        w: Grid,
        region: Region,
        k0: usize,
        n: usize,
    }

    fn case() -> impl Strategy<Value = Case> {
        (1usize..=8, 1usize..=8)
            .prop_flat_map(|(wd, ht)| {
                let len = wd * ht;
                (
                    Just((wd, ht)),
                    vec(any::<bool>(), len),
                    vec(any::<bool>(), len),
                    vec(any::<bool>(), len),
                    0..len,
                    prop_oneof![Just(1usize), Just(3), Just(5)],
                    any::<bool>(),
                    (0.0..8.0f64, 0.0..8.0f64, 0.0..5.0f64),
                )
            })
            .prop_map(|((wd, ht), m, w, mask, k0, n, disc, (cx, cy, radius))| {
                let make = |bits: &[bool]| {
                    let mut g = Grid::new(P2::new(0.0, 0.0), 1.0, wd, ht, 0.0);
                    g.cells = bits.iter().map(|&b| b as u8 as f64).collect();
                    g
                };
                let (m, w) = (make(&m), make(&w));
                let region = Region::from_fn(&m, |i, j| {
                    let k = m.index(i, j);
                    k == k0
                        || if disc { (m.center(i, j) - P2::new(cx, cy)).norm() <= radius } else { mask[k] }
                });
                Case { m, w, region, k0, n }
            })
    }

    #[derive(Clone, Copy, PartialEq)]
    enum Reading {
        /// This module's: window cells in R, normalised by their number.
        Normalised,
        /// Factor 1/n², window cells in R only.
        LiteralInR,
        /// Factor 1/n², every window cell in the grid (M and W read outside R too).
        LiteralAll,
    }

    /// eq. 3.4 and 3.5 written out independently, under the three readings.
    fn reference_index(m: &Grid, w: &Grid, r: &Region, n: usize, reading: Reading) -> f64 {
        let half = (n / 2) as isize;
        let mut total = 0.0;
        for (i, j) in r.cells() {
            let (mut sum, mut count) = (0.0, 0.0);
            for l in 0..m.height {
                for k in 0..m.width {
                    let near =
                        (k as isize - i as isize).abs() <= half && (l as isize - j as isize).abs() <= half;
                    if near && (reading == Reading::LiteralAll || r.contains(k, l)) {
                        sum += (m.get(k, l) - w.get(k, l)).powi(2);
                        count += 1.0;
                    }
                }
            }
            total += if reading == Reading::Normalised { sum / count } else { sum / (n * n) as f64 };
        }
        1.0 - total / r.len() as f64
    }

    fn agree_on_region(m: &mut Grid, w: &Grid, r: &Region, complement: bool) {
        for &k in r.indices() {
            m.cells[k] = if complement { 1.0 - w.cells[k] } else { w.cells[k] };
        }
    }

    fn matched(m: &Grid, w: &Grid, r: &Region) -> usize {
        r.indices().iter().filter(|&&k| m.cells[k] == w.cells[k]).count()
    }

    proptest! {
        #[test]
        fn the_surface_matches_the_written_out_formula(c in case()) {
            let got = match_index(&c.m, &c.w, &c.region, c.n);
            let want = reference_index(&c.m, &c.w, &c.region, c.n, Reading::Normalised);
            prop_assert!((got - want).abs() < 1e-9, "{got} vs {want}");
            for (_, e) in ssd_surface(&c.m, &c.w, &c.region, c.n) {
                prop_assert!((0.0..=1.0).contains(&e));
            }
        }

        #[test]
        fn the_index_is_a_weighted_mismatch_rate(c in case()) {
            let wts = cell_weights(&c.region, c.n);
            let len = c.region.len() as f64;
            prop_assert!((wts.iter().map(|p| p.1).sum::<f64>() - len).abs() < 1e-9);
            prop_assert!(wts.iter().all(|p| p.1 > 0.0));
            let weighted: f64 = wts.iter().map(|&(k, wt)| wt * (c.m.cells[k] - c.w.cells[k]).powi(2)).sum();
            let got = match_index(&c.m, &c.w, &c.region, c.n);
            prop_assert!((got - (1.0 - weighted / len)).abs() < 1e-9);
        }

        /// Prop. 3.1: M = W on R ⇒ I = 1, for every n, whatever M is outside R.
        #[test]
        fn prop_3_1_perfect_map(c in case()) {
            let mut m = c.m.clone();
            agree_on_region(&mut m, &c.w, &c.region, false);
            prop_assert_eq!(match_index(&m, &c.w, &c.region, c.n), 1.0);
        }

        /// Prop. 3.2: M = 1 − W on R ⇒ I = 0, for every n under the normalised reading.
        #[test]
        fn prop_3_2_complement_map(c in case()) {
            let mut m = c.m.clone();
            agree_on_region(&mut m, &c.w, &c.region, true);
            prop_assert_eq!(match_index(&m, &c.w, &c.region, c.n), 0.0);
            prop_assert_eq!(match_index(&m, &c.w, &c.region, 1), 0.0);
        }

        /// Prop. 3.2 under the literal 1/n² readings: it needs every window cell counted and
        /// wrong — M = 1 − W on the whole window (the ⌊n/2⌋-dilation of R) and windows inside
        /// the grid. Dropping the window cells outside R leaves I > 0 for n > 1.
        #[test]
        fn prop_3_2_under_the_literal_readings(c in case()) {
            let half = c.n / 2;
            let (wd, ht) = (c.m.width, c.m.height);
            // R = the region's cells whose whole window lies inside the grid.
            let r = c.region.clone().retain(|i, j| i >= half && j >= half && i + half < wd && j + half < ht);
            prop_assume!(!r.is_empty());
            let mut m = c.m.clone();
            agree_on_region(&mut m, &c.w, &Region::all(&c.m), true);
            prop_assert!(reference_index(&m, &c.w, &r, c.n, Reading::LiteralAll).abs() < 1e-12);
            // With M = 1 − W on R only and M = W elsewhere, the literal readings miss it when n > 1.
            let mut m = c.w.clone();
            agree_on_region(&mut m, &c.w, &r, true);
            if c.n > 1 {
                prop_assert!(reference_index(&m, &c.w, &r, c.n, Reading::LiteralInR) > 0.0);
                prop_assert!(reference_index(&m, &c.w, &r, c.n, Reading::LiteralAll) > 0.0);
            }
            prop_assert_eq!(match_index(&m, &c.w, &r, c.n), 0.0);
        }

        /// Prop. 3.3: one more cell of M agreeing with W strictly raises I, by ω_c/|R|, for every
        /// n (which includes n = 3 with the cell's window inside R); a cell outside R changes
        /// nothing.
        #[test]
        fn prop_3_3_one_more_matched_cell(c in case(), outside in any::<prop::sample::Index>()) {
            let k = c.k0;
            let mut before = c.m.clone();
            before.cells[k] = 1.0 - c.w.cells[k];
            let mut after = before.clone();
            after.cells[k] = c.w.cells[k];
            let ib = match_index(&before, &c.w, &c.region, c.n);
            let ia = match_index(&after, &c.w, &c.region, c.n);
            prop_assert!(ia > ib, "{ia} ≤ {ib}");
            let wt = cell_weights(&c.region, c.n).into_iter().find(|p| p.0 == k).unwrap().1;
            prop_assert!((ia - ib - wt / c.region.len() as f64).abs() < 1e-9);

            let off: Vec<usize> =
                (0..c.m.cells.len()).filter(|&q| !c.region.indices().contains(&q)).collect();
            if !off.is_empty() {
                let q = off[outside.index(off.len())];
                let mut flipped = before.clone();
                flipped.cells[q] = 1.0 - flipped.cells[q];
                prop_assert_eq!(match_index(&flipped, &c.w, &c.region, c.n), ib);
            }
        }

        /// Prop. 3.3 for n = 3 on a changed cell whose window lies inside R: the increase is
        /// at least 1/(n²|R|) (the centre's own ε drops by 1/n²).
        #[test]
        fn prop_3_3_window_inside_region_n_3(c in case()) {
            let (wd, ht) = (c.m.width, c.m.height);
            prop_assume!(wd >= 3 && ht >= 3);
            // The changed cell, moved off the grid's border, and R grown to hold its window.
            let (i, j) = ((c.k0 % wd).clamp(1, wd - 2), (c.k0 / wd).clamp(1, ht - 2));
            let region = Region::from_fn(&c.m, |a, b| {
                c.region.contains(a, b) || (a.abs_diff(i) <= 1 && b.abs_diff(j) <= 1)
            });
            let k = c.m.index(i, j);
            let mut before = c.m.clone();
            before.cells[k] = 1.0 - c.w.cells[k];
            let mut after = before.clone();
            after.cells[k] = c.w.cells[k];
            let gain = match_index(&after, &c.w, &region, 3) - match_index(&before, &c.w, &region, 3);
            prop_assert!(gain >= 1.0 / (9.0 * region.len() as f64) - 1e-12, "gain {gain}");
        }

        /// Prop. 3.3 in its "if and only if" form holds for n = 1.
        #[test]
        fn prop_3_3_iff_for_n_1(c in case(), other in vec(any::<bool>(), 64)) {
            let mut m2 = c.m.clone();
            for (v, b) in m2.cells.iter_mut().zip(other) {
                *v = b as u8 as f64;
            }
            let (i1, i2) = (match_index(&c.m, &c.w, &c.region, 1), match_index(&m2, &c.w, &c.region, 1));
            let (a1, a2) = (matched(&c.m, &c.w, &c.region), matched(&m2, &c.w, &c.region));
            prop_assert_eq!(i1 > i2, a1 > a2);
            prop_assert_eq!(i1 == i2, a1 == a2);
        }

        /// The AUC against the O(P·N) definition.
        #[test]
        fn roc_auc_matches_pairwise_counting(c in case(), scores in vec(0u8..5, 64)) {
            let mut f = c.m.clone();
            for (v, s) in f.cells.iter_mut().zip(scores) {
                *v = s as f64 / 4.0;
            }
            let cells = c.region.indices();
            let (mut u, mut pairs) = (0.0, 0.0);
            for &a in cells.iter().filter(|&&k| c.w.cells[k] == 1.0) {
                for &b in cells.iter().filter(|&&k| c.w.cells[k] == 0.0) {
                    pairs += 1.0;
                    u += match f.cells[a].partial_cmp(&f.cells[b]) {
                        Some(std::cmp::Ordering::Greater) => 1.0,
                        Some(std::cmp::Ordering::Equal) => 0.5,
                        _ => 0.0,
                    };
                }
            }
            let got = roc_auc(&f, &c.w, &c.region);
            if pairs == 0.0 {
                prop_assert_eq!(got, None);
            } else {
                prop_assert!((got.unwrap() - u / pairs).abs() < 1e-12);
                let mut perfect = c.w.clone();
                agree_on_region(&mut perfect, &c.w, &c.region, false);
                prop_assert_eq!(roc_auc(&perfect, &c.w, &c.region), Some(1.0));
                agree_on_region(&mut perfect, &c.w, &c.region, true);
                prop_assert_eq!(roc_auc(&perfect, &c.w, &c.region), Some(0.0));
                prop_assert_eq!(brier(&perfect, &c.w, &c.region), 1.0);
                prop_assert_eq!(roc_auc(&c.w.like(0.3), &c.w, &c.region), Some(0.5));
            }
        }
    }
}
