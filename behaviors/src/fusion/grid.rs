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
}

#[cfg(test)]
mod tests {
    use super::*;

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
    fn window_covers_the_disc_and_stays_inside() {
        let g = Grid::covering(P2::new(0.0, 0.0), P2::new(10.0, 8.0), 0.05, 0.5);
        let (xs, ys) = g.window(P2::new(0.1, 7.9), 1.0);
        assert_eq!(xs.start, 0);
        assert_eq!(ys.end, 160);
        assert!(xs.end >= 22 && ys.start <= 138);
    }
}
