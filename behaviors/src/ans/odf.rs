//! Obstacle density functions over an occupancy grid: the ODF (eq. 4.9/4.10), the heading-weighted
//! WODF (Def. 4.4, eq. 4.11) and the density of the critical region (Def. 4.3).
//!
//! Reading of the text (dissertation §4.3): the discrete form (Def. 4.2) sums over *cells*, and the
//! robot position m enters as a cell too. Here m is the centre of the cell containing the robot
//! (the cell may lie outside the grid), and the region A is every cell whose centre lies within R_s
//! of that centre; cells outside the grid are not part of A (they are not in the workspace map),
//! and an empty A gives G = 0. Snapping m to its cell keeps A and the weights fixed while the robot
//! crosses a cell, so G does not jitter with sub-cell motion, and it is what lets [`WodfKernel`]
//! precompute the disc once. The cell at m has no direction from m; it gets weight 1 (it is where
//! the robot is, the most critical cell of all).
//!
//! Def. 4.3 reads "the sector of that circle bounded by the two radii which are perpendicular to
//! h": the half disc in front of the robot, angle ∠((i, j) − m, h) ≤ 90° (the text: "any obstacle
//! outside the ±90° envelope of the current heading is not critical"). The two bounding radii
//! belong to it. The WODF does not restrict A to it: eq. 4.11 keeps the whole disc and weights
//! the critical region more (w ≥ cos 45° inside, < cos 45° outside). [`critical_odf`] is the plain
//! ODF over the critical region alone, for comparison.

use sparta_drivers::geometry::P2;

use crate::fusion::grid::Grid;

/// The cell (possibly outside the grid) containing `m`, as signed indices.
fn cell_index(grid: &Grid, m: P2) -> (i64, i64) {
    (
        ((m.x - grid.origin.x) / grid.resolution).floor() as i64,
        ((m.y - grid.origin.y) / grid.resolution).floor() as i64,
    )
}

/// Whether the offset (di, dj) cells lies in the disc of radius `r_s` metres.
#[inline]
fn in_disc(di: i64, dj: i64, resolution: f64, r_s: f64) -> bool {
    r_s >= 0.0 && ((di * di + dj * dj) as f64) * resolution * resolution <= r_s * r_s
}

/// Visit every grid cell of the disc A of radius `r_s` around the cell of `m`, with its offset
/// (di, dj) in cells from that cell and its value.
fn for_each_in_disc(grid: &Grid, m: P2, r_s: f64, mut f: impl FnMut(i64, i64, f64)) {
    if !(r_s >= 0.0) {
        return;
    }
    let (ci, cj) = cell_index(grid, m);
    let n = (r_s / grid.resolution).floor() as i64;
    for dj in -n..=n {
        let j = cj + dj;
        if j < 0 || j >= grid.height as i64 {
            continue;
        }
        for di in -n..=n {
            let i = ci + di;
            if i < 0 || i >= grid.width as i64 || !in_disc(di, dj, grid.resolution, r_s) {
                continue;
            }
            f(di, dj, grid.get(i as usize, j as usize));
        }
    }
}

/// The discrete obstacle density G(m) (Def. 4.2, eq. 4.10; the discrete eq. 4.9): the mean of
/// `grid` over the cells whose centre is within `r_s` of the centre of m's cell. Cells outside the
/// grid are excluded; an empty disc gives 0.
pub fn odf(grid: &Grid, m: P2, r_s: f64) -> f64 {
    let (mut sum, mut count) = (0.0, 0usize);
    for_each_in_disc(grid, m, r_s, |_, _, g| {
        sum += g;
        count += 1;
    });
    if count == 0 { 0.0 } else { sum / count as f64 }
}

/// The weighted obstacle density G(m, h) (Def. 4.4, eq. 4.11): Σ w·g / Σ w over the disc of
/// [`odf`], with w_ij = cos(∠((i, j) − m, h) / 2), the angle in [0, π] between the direction to the
/// cell and the heading `heading` (radians, world frame): 1 straight ahead, cos 45° abeam, 0
/// straight behind. The cell at m weighs 1. Returns 0 when the disc is empty or all its weight
/// is 0.
///
/// This is the formula as printed, with one `acos` and one `cos` per cell; [`WodfKernel::wodf`]
/// gives the same value without trigonometry and is the one to use every cycle.
pub fn wodf(grid: &Grid, m: P2, heading: f64, r_s: f64) -> f64 {
    let (hx, hy) = (heading.cos(), heading.sin());
    let (mut sum_w, mut sum_wg) = (0.0, 0.0);
    for_each_in_disc(grid, m, r_s, |di, dj, g| {
        let w = if di == 0 && dj == 0 {
            1.0
        } else {
            let (dx, dy) = (di as f64, dj as f64);
            let cos = ((dx * hx + dy * hy) / dx.hypot(dy)).clamp(-1.0, 1.0);
            (cos.acos() / 2.0).cos()
        };
        sum_w += w;
        sum_wg += w * g;
    });
    if sum_w > 0.0 { sum_wg / sum_w } else { 0.0 }
}

/// The mean of `grid` over the critical region (Def. 4.3): the cells of the [`odf`] disc at most
/// 90° from the heading (radians, world frame), the cell at m included. Empty region → 0.
pub fn critical_odf(grid: &Grid, m: P2, heading: f64, r_s: f64) -> f64 {
    let (hx, hy) = (heading.cos(), heading.sin());
    let (mut sum, mut count) = (0.0, 0usize);
    for_each_in_disc(grid, m, r_s, |di, dj, g| {
        // The bounding radii (dot = 0) belong to the sector; allow for rounding of cos/sin.
        if di as f64 * hx + dj as f64 * hy >= -1e-12 {
            sum += g;
            count += 1;
        }
    });
    if count == 0 { 0.0 } else { sum / count as f64 }
}

/// γ_s as the obstacle-free range (eq. 4.13): how far a disc robot of `radius` at `m` can move
/// along `heading` before it touches a cell whose value is at least `occupied`, capped at `r_s`.
/// Only cells ahead of m (the critical region of Def. 4.3) and within `radius` of the line of
/// travel count: an obstacle abeam or behind does not shorten the range. A cell at forward
/// offset x and lateral offset y is touched after x − √(radius² − y²) (0 if it already overlaps
/// the robot).
pub fn free_range(grid: &Grid, m: P2, heading: f64, r_s: f64, radius: f64, occupied: f64) -> f64 {
    let (hx, hy) = (heading.cos(), heading.sin());
    let mut best = r_s.max(0.0);
    for_each_in_disc(grid, m, r_s + radius, |di, dj, g| {
        if g < occupied {
            return;
        }
        let (dx, dy) = (di as f64 * grid.resolution, dj as f64 * grid.resolution);
        let (ahead, side) = (dx * hx + dy * hy, -dx * hy + dy * hx);
        if ahead > 0.0 && side.abs() < radius {
            best = best.min((ahead - (radius * radius - side * side).sqrt()).max(0.0));
        }
    });
    best
}

/// One row of the precomputed disc: offsets `di_lo..=di_hi` at row offset `dj`, their unit
/// directions starting at `start` in [`WodfKernel::units`].
#[derive(Debug, Clone, PartialEq)]
struct Row {
    dj: i64,
    di_lo: i64,
    start: usize,
    len: usize,
}

/// The disc of [`wodf`] precomputed for one (R_s, cell size): per row the span of offsets in the
/// disc, and per offset the unit direction d/|d| from m (the zero vector at m itself). The heading
/// then costs one dot product and one square root per cell: cos θ = u·h and
/// w = cos(θ/2) = √((1 + cos θ)/2), exact for θ ∈ [0, π]; at m, u = 0 gives cos θ = 0, so it is
/// special-cased to w = 1.
#[derive(Debug, Clone, PartialEq)]
pub struct WodfKernel {
    r_s: f64,
    resolution: f64,
    rows: Vec<Row>,
    /// Unit directions (x, y) of every offset, row by row.
    units: Vec<(f64, f64)>,
}

impl WodfKernel {
    /// The kernel for a disc of radius `r_s` metres on cells of side `resolution` metres.
    pub fn new(r_s: f64, resolution: f64) -> Self {
        let mut kernel = Self { r_s, resolution, rows: Vec::new(), units: Vec::new() };
        if !(r_s >= 0.0) || !(resolution > 0.0) {
            return kernel;
        }
        let n = (r_s / resolution).floor() as i64;
        for dj in -n..=n {
            let span: Vec<i64> = (-n..=n).filter(|&di| in_disc(di, dj, resolution, r_s)).collect();
            let (Some(&di_lo), Some(&di_hi)) = (span.first(), span.last()) else { continue };
            let start = kernel.units.len();
            for di in di_lo..=di_hi {
                let (dx, dy) = (di as f64, dj as f64);
                let len = dx.hypot(dy);
                kernel.units.push(if len > 0.0 { (dx / len, dy / len) } else { (0.0, 0.0) });
            }
            kernel.rows.push(Row { dj, di_lo, start, len: (di_hi - di_lo + 1) as usize });
        }
        kernel
    }

    /// Whether this kernel was built for `r_s` and `resolution` (else build a new one).
    pub fn matches(&self, r_s: f64, resolution: f64) -> bool {
        self.r_s == r_s && self.resolution == resolution
    }

    /// The kernel in `slot`, rebuilt first if it is missing or was built for another key.
    pub fn cached(slot: &mut Option<WodfKernel>, r_s: f64, resolution: f64) -> &WodfKernel {
        if !slot.as_ref().is_some_and(|k| k.matches(r_s, resolution)) {
            *slot = Some(WodfKernel::new(r_s, resolution));
        }
        slot.as_ref().expect("just filled")
    }

    /// R_s, metres.
    pub fn r_s(&self) -> f64 {
        self.r_s
    }

    /// Number of offsets in the disc (cells of A when it lies wholly inside the grid).
    pub fn len(&self) -> usize {
        self.units.len()
    }

    /// Whether the disc has no cells (R_s < 0 or not a number).
    pub fn is_empty(&self) -> bool {
        self.units.is_empty()
    }

    /// Visit, per row of the disc clipped to the grid, the row's grid values and unit directions,
    /// and whether the row holds m's own cell (at column `centre` of the slices).
    fn for_each_row(&self, grid: &Grid, m: P2, mut f: impl FnMut(&[f64], &[(f64, f64)], Option<usize>)) {
        assert!(
            grid.resolution == self.resolution,
            "WodfKernel built for {} m cells, grid has {} m cells",
            self.resolution,
            grid.resolution
        );
        let (ci, cj) = cell_index(grid, m);
        let (w, h) = (grid.width as i64, grid.height as i64);
        for row in &self.rows {
            let j = cj + row.dj;
            if j < 0 || j >= h {
                continue;
            }
            let lo = (ci + row.di_lo).max(0);
            let hi = (ci + row.di_lo + row.len as i64).min(w);
            if lo >= hi {
                continue;
            }
            let skip = (lo - (ci + row.di_lo)) as usize;
            let n = (hi - lo) as usize;
            let base = grid.index(lo as usize, j as usize);
            let centre = (row.dj == 0 && (lo..hi).contains(&ci)).then(|| (ci - lo) as usize);
            f(&grid.cells[base..base + n], &self.units[row.start + skip..row.start + skip + n], centre);
        }
    }

    /// [`wodf`] (eq. 4.11) for this kernel's R_s, without trigonometry per cell. Panics if the
    /// grid's cell size differs from the kernel's.
    pub fn wodf(&self, grid: &Grid, m: P2, heading: f64) -> f64 {
        let (hx, hy) = (heading.cos(), heading.sin());
        let (mut sum_w, mut sum_wg) = (0.0, 0.0);
        self.for_each_row(grid, m, |cells, units, centre| {
            let (mut sw, mut swg) = (0.0, 0.0);
            for (&g, &(ux, uy)) in cells.iter().zip(units) {
                // max(0) guards against u·h rounding just below −1 straight behind.
                let w = (0.5 + 0.5 * (ux * hx + uy * hy)).max(0.0).sqrt();
                sw += w;
                swg += w * g;
            }
            if let Some(c) = centre {
                // The formula gave √½ at m (u = 0); the text's weight there is 1.
                let fix = 1.0 - std::f64::consts::FRAC_1_SQRT_2;
                sw += fix;
                swg += fix * cells[c];
            }
            sum_w += sw;
            sum_wg += swg;
        });
        if sum_w > 0.0 { sum_wg / sum_w } else { 0.0 }
    }

    /// [`odf`] (eq. 4.10) for this kernel's R_s. Panics if the cell sizes differ.
    pub fn odf(&self, grid: &Grid, m: P2) -> f64 {
        let (mut sum, mut count) = (0.0, 0usize);
        self.for_each_row(grid, m, |cells, _, _| {
            sum += cells.iter().sum::<f64>();
            count += cells.len();
        });
        if count == 0 { 0.0 } else { sum / count as f64 }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use std::f64::consts::{FRAC_1_SQRT_2, FRAC_PI_2, PI};

    /// A 5 × 5 grid of 1 m cells, origin (0, 0), all free; the robot at the centre of cell (2, 2).
    fn small() -> (Grid, P2) {
        (Grid::new(P2::new(0.0, 0.0), 1.0, 5, 5, 0.0), P2::new(2.5, 2.5))
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-12
    }

    #[test]
    fn the_free_range_counts_only_what_the_robot_would_sweep() {
        // 0.1 m cells, a robot of radius 0.3 m at the centre of cell (20, 20) heading +x.
        let mut g = Grid::new(P2::new(0.0, 0.0), 0.1, 41, 41, 0.0);
        let m = g.center(20, 20);
        let range = |g: &Grid, h: f64| free_range(g, m, h, 1.5, 0.3, 0.65);
        assert_eq!(range(&g, 0.0), 1.5, "clear: R_s");
        g.set(12, 20, 1.0); // 0.8 m behind
        g.set(20, 24, 1.0); // 0.4 m abeam, outside the swept band
        assert_eq!(range(&g, 0.0), 1.5);
        g.set(30, 22, 1.0); // 1.0 m ahead, 0.2 m aside: touched after 1.0 − √(0.09 − 0.04)
        assert!((range(&g, 0.0) - (1.0 - 0.05f64.sqrt())).abs() < 1e-9);
        g.set(25, 20, 0.7); // 0.5 m dead ahead: after 0.2 m
        assert!((range(&g, 0.0) - 0.2).abs() < 1e-9);
        assert!((range(&g, PI) - 0.5).abs() < 1e-9, "the cell behind, heading back");
    }

    #[test]
    fn odf_is_the_mean_over_the_disc() {
        let (mut g, m) = small();
        // R_s = 1: the plus of 5 cells. One occupied (1.0) and one half (0.5): (1 + 0.5) / 5.
        g.set(3, 2, 1.0);
        g.set(2, 1, 0.5);
        g.set(3, 3, 1.0); // diagonal, √2 > 1: outside
        assert!(close(odf(&g, m, 1.0), 0.3));
        // R_s = 1.5 takes the 3 × 3 block: (1 + 0.5 + 1) / 9.
        assert!(close(odf(&g, m, 1.5), 2.5 / 9.0));
        // Anywhere inside the cell is the same m.
        assert!(close(odf(&g, P2::new(2.9, 2.1), 1.0), 0.3));
    }

    #[test]
    fn odf_excludes_cells_outside_the_grid_and_empty_disc_is_zero() {
        let (mut g, _) = small();
        g.set(0, 0, 1.0);
        // At the corner cell, R_s = 1: cells (0,0), (1,0), (0,1) are in the grid: 1/3.
        assert!(close(odf(&g, P2::new(0.5, 0.5), 1.0), 1.0 / 3.0));
        assert_eq!(odf(&g, P2::new(50.0, 50.0), 1.0), 0.0);
        assert_eq!(odf(&g, P2::new(2.5, 2.5), -1.0), 0.0);
        assert_eq!(wodf(&g, P2::new(50.0, 50.0), 0.0, 1.0), 0.0);
    }

    #[test]
    fn wodf_weighs_ahead_one_and_behind_zero() {
        let (mut ahead, m) = small();
        ahead.set(3, 2, 1.0); // +x, heading 0
        let mut behind = ahead.like(0.0);
        behind.set(1, 2, 1.0);
        // R_s = 1, heading +x: weights 1 (m), 1 (ahead), cos 45° (±y twice), 0 (behind).
        let sum_w = 2.0 + 2.0 * FRAC_1_SQRT_2;
        assert!(close(wodf(&ahead, m, 0.0, 1.0), 1.0 / sum_w));
        assert!(close(wodf(&behind, m, 0.0, 1.0), 0.0));
        let kernel = WodfKernel::new(1.0, 1.0);
        assert!(close(kernel.wodf(&ahead, m, 0.0), 1.0 / sum_w));
        assert!(close(kernel.wodf(&behind, m, 0.0), 0.0));
    }

    #[test]
    fn wodf_weighs_a_cell_abeam_cos_45() {
        let (mut g, m) = small();
        g.set(2, 3, 1.0); // +y, 90° from heading 0
        let sum_w = 2.0 + 2.0 * FRAC_1_SQRT_2;
        assert!(close(wodf(&g, m, 0.0, 1.0), FRAC_1_SQRT_2 / sum_w));
        // Turn to face it: now weight 1.
        assert!(close(wodf(&g, m, FRAC_PI_2, 1.0), 1.0 / sum_w));
        // Face away: weight 0.
        assert!(close(WodfKernel::new(1.0, 1.0).wodf(&g, m, -FRAC_PI_2), 0.0));
    }

    #[test]
    fn wodf_cell_at_m_weighs_one() {
        let (mut g, m) = small();
        g.set(2, 2, 1.0);
        let kernel = WodfKernel::new(1.0, 1.0);
        // Axis headings: the four neighbours weigh 1, √½, √½, 0 whichever way.
        for heading in [0.0, FRAC_PI_2, PI, -FRAC_PI_2] {
            assert!(close(wodf(&g, m, heading, 1.0), 1.0 / (2.0 + 2.0 * FRAC_1_SQRT_2)));
            assert!(close(kernel.wodf(&g, m, heading), 1.0 / (2.0 + 2.0 * FRAC_1_SQRT_2)));
        }
        // R_s = 0: A is m's cell alone.
        assert!(close(wodf(&g, m, 0.3, 0.0), 1.0));
    }

    #[test]
    fn critical_odf_is_the_front_half_disc() {
        let (mut g, m) = small();
        g.set(3, 2, 1.0);
        g.set(1, 2, 1.0);
        // Heading +x, R_s = 1: critical region = m, +x, +y, −y (bounding radii included): 1/4.
        assert!(close(critical_odf(&g, m, 0.0, 1.0), 0.25));
        // Heading +y: m, +y, +x, −x: both occupied cells lie on the bounding radii: 2/4.
        assert!(close(critical_odf(&g, m, FRAC_PI_2, 1.0), 0.5));
    }

    #[test]
    fn kernel_reports_its_key_and_caches() {
        let mut slot = None;
        let k = WodfKernel::cached(&mut slot, 1.5, 0.05);
        assert!(k.matches(1.5, 0.05) && !k.matches(1.5, 0.1));
        // Same count as the naive disc: π (30)² ≈ 2827.
        assert!((2780..2880).contains(&k.len()), "{}", k.len());
        assert!(WodfKernel::new(-1.0, 0.05).is_empty());
        let k = WodfKernel::cached(&mut slot, 1.0, 0.05);
        assert!(close(k.r_s(), 1.0));
    }

    proptest! {
        #[test]
        fn kernel_equals_the_naive_formula(
            seed in proptest::collection::vec(0.0f64..1.0, 40 * 30),
            mx in -0.5f64..2.5, my in -0.5f64..2.0,
            heading in -7.0f64..7.0,
            r_s in 0.0f64..1.2,
        ) {
            let mut g = Grid::new(P2::new(0.0, 0.0), 0.05, 40, 30, 0.0);
            g.cells.copy_from_slice(&seed);
            let m = P2::new(mx, my);
            let k = WodfKernel::new(r_s, 0.05);
            let (naive, fast) = (wodf(&g, m, heading, r_s), k.wodf(&g, m, heading));
            prop_assert!((naive - fast).abs() < 1e-9, "naive {naive} kernel {fast}");
            prop_assert!((odf(&g, m, r_s) - k.odf(&g, m)).abs() < 1e-9);
            prop_assert!((0.0..=1.0).contains(&fast));
        }
    }
}
