//! Occupancy grids: square cells over a rectangle of the world, one value per cell in [0, 1]
//! (0.5 = unknown) or, for HIMM, a certainty count.

use sparta_drivers::geometry::P2;

/// Default cell size, metres (SPEC §2).
pub const DEFAULT_RESOLUTION_M: f64 = 0.05;

/// A grid of cells over the world. Cell (i, j) covers x ∈ [ox + i·r, ox + (i+1)·r),
/// y ∈ [oy + j·r, oy + (j+1)·r); cells are stored row by row (j major).
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    /// World position of the lower-left corner of cell (0, 0).
    pub origin: P2,
    /// Cell side, metres.
    pub resolution: f64,
    pub width: usize,
    pub height: usize,
    pub cells: Vec<f64>,
}

impl Grid {
    /// A `width` × `height` grid with every cell at `fill`.
    pub fn new(origin: P2, resolution: f64, width: usize, height: usize, fill: f64) -> Self {
        Self { origin, resolution, width, height, cells: vec![fill; width * height] }
    }

    /// The smallest grid of `resolution` cells that covers the rectangle `min`–`max`.
    pub fn covering(min: P2, max: P2, resolution: f64, fill: f64) -> Self {
        let w = ((max.x - min.x) / resolution).ceil().max(1.0) as usize;
        let h = ((max.y - min.y) / resolution).ceil().max(1.0) as usize;
        Self::new(min, resolution, w, h, fill)
    }

    /// A grid with the same geometry, every cell at `fill`.
    pub fn like(&self, fill: f64) -> Self {
        Self::new(self.origin, self.resolution, self.width, self.height, fill)
    }

    /// The cell containing world point `p`, if inside the grid.
    pub fn cell_of(&self, p: P2) -> Option<(usize, usize)> {
        let fx = (p.x - self.origin.x) / self.resolution;
        let fy = (p.y - self.origin.y) / self.resolution;
        if fx < 0.0 || fy < 0.0 {
            return None;
        }
        let (i, j) = (fx as usize, fy as usize);
        (i < self.width && j < self.height).then_some((i, j))
    }

    /// The world position of the centre of cell (i, j).
    pub fn center(&self, i: usize, j: usize) -> P2 {
        P2::new(
            self.origin.x + (i as f64 + 0.5) * self.resolution,
            self.origin.y + (j as f64 + 0.5) * self.resolution,
        )
    }

    /// Index of cell (i, j) in `cells`.
    #[inline]
    pub fn index(&self, i: usize, j: usize) -> usize {
        j * self.width + i
    }

    /// The index of the cell `p` lies in; `None` off the grid.
    pub fn index_of(&self, p: P2) -> Option<usize> {
        self.cell_of(p).map(|(i, j)| self.index(i, j))
    }

    /// The value of cell (i, j).
    #[inline]
    pub fn get(&self, i: usize, j: usize) -> f64 {
        self.cells[self.index(i, j)]
    }

    /// Set cell (i, j).
    #[inline]
    pub fn set(&mut self, i: usize, j: usize, v: f64) {
        let k = self.index(i, j);
        self.cells[k] = v;
    }

    /// A robot-centred local window: the `half_cells`-cell neighbourhood of the cell containing
    /// `centre`, as a grid of its own (cells outside this grid read `outside`). Side 2·half + 1.
    pub fn local_window(&self, centre: P2, half_cells: usize, outside: f64) -> Grid {
        let side = 2 * half_cells + 1;
        let ci = ((centre.x - self.origin.x) / self.resolution).floor() as i64;
        let cj = ((centre.y - self.origin.y) / self.resolution).floor() as i64;
        let (i0, j0) = (ci - half_cells as i64, cj - half_cells as i64);
        let origin =
            P2::new(self.origin.x + i0 as f64 * self.resolution, self.origin.y + j0 as f64 * self.resolution);
        let mut out = Grid::new(origin, self.resolution, side, side, outside);
        for dj in 0..side {
            for di in 0..side {
                let (i, j) = (i0 + di as i64, j0 + dj as i64);
                if i >= 0 && j >= 0 && (i as usize) < self.width && (j as usize) < self.height {
                    out.set(di, dj, self.get(i as usize, j as usize));
                }
            }
        }
        out
    }

    /// A grid of `factor`× larger cells over the same corner, each the largest value of the
    /// cells it covers (cells past the edge are left out): the conservative coarse view a planner
    /// uses. `factor` 0 is treated as 1.
    pub fn coarsened_max(&self, factor: usize) -> Grid {
        let f = factor.max(1);
        let (w, h) = (self.width.div_ceil(f), self.height.div_ceil(f));
        let mut out = Grid::new(self.origin, self.resolution * f as f64, w, h, f64::MIN);
        for j in 0..self.height {
            let row = &self.cells[j * self.width..(j + 1) * self.width];
            let out_row = &mut out.cells[(j / f) * w..(j / f + 1) * w];
            for (i, &v) in row.iter().enumerate() {
                let o = &mut out_row[i / f];
                if v > *o {
                    *o = v;
                }
            }
        }
        out
    }

    /// The cells sharing a side with cell (`i`, `j`) that lie on the grid.
    pub fn neighbours4(&self, i: usize, j: usize) -> impl Iterator<Item = (usize, usize)> + '_ {
        [(-1i64, 0i64), (1, 0), (0, -1), (0, 1)].into_iter().filter_map(move |(di, dj)| {
            let (ni, nj) = (i as i64 + di, j as i64 + dj);
            (ni >= 0 && nj >= 0 && (ni as usize) < self.width && (nj as usize) < self.height)
                .then_some((ni as usize, nj as usize))
        })
    }

    /// The range of cells (inclusive-exclusive, clamped to the grid) whose centres may lie within
    /// `radius` of `p`: the window to visit for a sensor of that range.
    pub fn window(&self, p: P2, radius: f64) -> (std::ops::Range<usize>, std::ops::Range<usize>) {
        let lo = |v: f64, o: f64, n: usize| {
            (((v - radius - o) / self.resolution).floor().max(0.0) as usize).min(n)
        };
        let hi = |v: f64, o: f64, n: usize| {
            (((v + radius - o) / self.resolution).ceil().max(0.0) as usize + 1).min(n)
        };
        (
            lo(p.x, self.origin.x, self.width)..hi(p.x, self.origin.x, self.width),
            lo(p.y, self.origin.y, self.height)..hi(p.y, self.origin.y, self.height),
        )
    }

    /// The indices of the cells whose centres lie within `radius` of `p`.
    pub fn cells_within(&self, p: P2, radius: f64) -> impl Iterator<Item = usize> + '_ {
        let (is, js) = self.window(p, radius);
        js.flat_map(move |j| is.clone().map(move |i| (i, j)))
            .filter(move |&(i, j)| (self.center(i, j) - p).norm() <= radius)
            .map(|(i, j)| self.index(i, j))
    }
}

/// An open square floor of `n` × `n` cells of `resolution` metres from the origin, with a wall
/// of occupied cells (1) all round: the planning tests' room.
#[cfg(test)]
pub(crate) fn walled_square(n: usize, resolution: f64) -> Grid {
    let mut g = Grid::new(P2::new(0.0, 0.0), resolution, n, n, 0.0);
    for k in 0..n {
        g.set(k, 0, 1.0);
        g.set(k, n - 1, 1.0);
        g.set(0, k, 1.0);
        g.set(n - 1, k, 1.0);
    }
    g
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coarsening_keeps_the_largest_value() {
        let mut g = Grid::new(P2::new(1.0, 2.0), 0.05, 5, 3, 0.1);
        g.set(4, 2, 0.9);
        g.set(1, 0, 0.7);
        let c = g.coarsened_max(2);
        assert_eq!((c.width, c.height, c.resolution, c.origin), (3, 2, 0.1, P2::new(1.0, 2.0)));
        assert_eq!(c.cells, vec![0.7, 0.1, 0.1, 0.1, 0.1, 0.9]);
        assert_eq!(g.coarsened_max(0), g);
    }

    #[test]
    fn world_and_cells_round_trip() {
        let g = Grid::covering(P2::new(0.0, 0.0), P2::new(10.0, 8.0), 0.05, 0.5);
        assert_eq!((g.width, g.height), (200, 160));
        assert_eq!(g.cell_of(P2::new(0.07, 0.01)), Some((1, 0)));
        assert_eq!(g.cell_of(P2::new(10.0, 1.0)), None);
        assert_eq!(g.cell_of(P2::new(-0.01, 1.0)), None);
        let c = g.center(1, 0);
        assert!((c.x - 0.075).abs() < 1e-12 && (c.y - 0.025).abs() < 1e-12);
    }

    #[test]
    fn local_window_is_centred_on_the_robot_and_pads_outside() {
        let mut g = Grid::covering(P2::new(0.0, 0.0), P2::new(1.0, 1.0), 0.1, 0.5);
        g.set(0, 0, 0.9);
        let w = g.local_window(P2::new(0.05, 0.05), 2, -1.0);
        assert_eq!((w.width, w.height), (5, 5));
        assert_eq!(w.get(2, 2), 0.9, "the robot's cell is the centre");
        assert_eq!(w.get(0, 0), -1.0, "outside the map");
        assert_eq!(w.get(3, 3), 0.5);
        // World positions agree between the window and the map.
        assert_eq!(w.cell_of(P2::new(0.15, 0.05)), Some((3, 2)));
    }

    #[test]
    fn window_covers_the_disc_and_stays_inside() {
        let g = Grid::covering(P2::new(0.0, 0.0), P2::new(10.0, 8.0), 0.05, 0.5);
        let (xs, ys) = g.window(P2::new(0.1, 7.9), 1.0);
        assert_eq!(xs.start, 0);
        assert_eq!(ys.end, 160);
        assert!(xs.end >= 22 && ys.start <= 138);
    }

    #[test]
    fn the_cells_within_a_radius_are_those_whose_centres_are() {
        // 0.1 m cells from the origin; centres at 0.05, 0.15, ... Round (0.2, 0.2) at 0.1 m: the
        // four centres (0.15 | 0.25, 0.15 | 0.25), 0.0707 m off; the next ones out are 0.158 m.
        let g = Grid::covering(P2::new(0.0, 0.0), P2::new(1.0, 1.0), 0.1, 0.0);
        let mut cells: Vec<usize> = g.cells_within(P2::new(0.2, 0.2), 0.1).collect();
        cells.sort_unstable();
        assert_eq!(cells, vec![g.index(1, 1), g.index(2, 1), g.index(1, 2), g.index(2, 2)]);
        // At a corner the window is clamped: only the one centre within 0.1 m of (0, 0).
        assert_eq!(g.cells_within(P2::new(0.0, 0.0), 0.1).collect::<Vec<_>>(), vec![g.index(0, 0)]);
    }
}
