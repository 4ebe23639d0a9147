//! The planning cost map: occupied cells from the fused map and the prior map, inflated by the
//! robot's radius, with a cost that falls off with clearance so paths keep their distance.

use std::collections::VecDeque;

use sparta_drivers::geometry::{P2, V2};

use crate::fusion::Grid;

/// Cells at or above this occupancy are obstacles for planning.
pub const OCCUPIED: f64 = 0.65;

/// A cost map: per cell, the distance to the nearest obstacle cell (metres, approximate
/// 8-connected chamfer) and whether the robot's centre may be there.
#[derive(Debug, Clone)]
pub struct CostMap {
    pub grid: Grid,
    /// Distance from each cell centre to the nearest obstacle cell centre, metres.
    pub clearance: Vec<f64>,
    /// The robot's radius plus margin: cells closer than this to an obstacle are forbidden.
    pub inflation: f64,
    /// Extra cost of entering each cell (a mover's lane, [`CostMap::avoid_lane`]); 0 elsewhere.
    pub penalty: Vec<f64>,
}

impl CostMap {
    /// Build from an occupancy map (values ≥ [`OCCUPIED`] are obstacles) merged with `prior`
    /// (same geometry, 1 = known obstacle), inflated by `inflation` metres.
    pub fn new(map: &Grid, prior: Option<&Grid>, inflation: f64) -> Self {
        let occupied: Vec<bool> = map
            .cells
            .iter()
            .enumerate()
            .map(|(k, &v)| v >= OCCUPIED || prior.is_some_and(|p| p.cells.get(k).is_some_and(|&q| q >= 0.5)))
            .collect();
        let clearance = chamfer(map.width, map.height, map.resolution, &occupied);
        let penalty = vec![0.0; clearance.len()];
        Self { grid: map.like(0.0), clearance, inflation, penalty }
    }

    /// Make the lane of something walking along `dir` (a unit vector) through `at` costly to
    /// follow: within `reach` metres of `at` along the line, each cell within `half_width` of it
    /// costs up to `weight` more, most on the line, nothing at the edge. Crossing the lane stays
    /// cheap; walking down it (where the walker comes back, or turns round) does not.
    pub fn avoid_lane(&mut self, at: P2, dir: V2, half_width: f64, reach: f64, weight: f64) {
        let g = &self.grid;
        let (is, js) = g.window(at, reach + half_width);
        for j in js {
            for i in is.clone() {
                let r = g.center(i, j) - at;
                let along = r.dot(&dir);
                let across = (r - dir * along).norm();
                if along.abs() <= reach && across < half_width {
                    let k = g.index(i, j);
                    self.penalty[k] = self.penalty[k].max(weight * (1.0 - across / half_width));
                }
            }
        }
    }

    /// Keep `extra` metres more away from the point `p` (an obstacle that moves: in the time the
    /// robot needs to react it may come that much closer): every cell's clearance becomes at most
    /// its distance to `p` less `extra`.
    pub fn keep_away(&mut self, p: P2, extra: f64) {
        let g = &self.grid;
        let (is, js) = g.window(p, self.inflation + extra + g.resolution);
        for j in js {
            for i in is.clone() {
                let k = g.index(i, j);
                let d = (g.center(i, j) - p).norm() - extra;
                if d < self.clearance[k] {
                    self.clearance[k] = d.max(0.0);
                }
            }
        }
    }

    /// Whether the robot's centre may stand in cell `k`.
    #[inline]
    pub fn free(&self, k: usize) -> bool {
        self.clearance[k] >= self.inflation
    }

    /// The cost of entering cell `k` (∞ when forbidden): 1 plus a term that grows as clearance
    /// shrinks towards the inflation radius (scale 0.3 m), so paths prefer open space, plus the
    /// cell's lane penalty.
    #[inline]
    pub fn cost(&self, k: usize) -> f64 {
        let c = self.clearance[k];
        if c < self.inflation {
            f64::INFINITY
        } else {
            1.0 + 4.0 * (-(c - self.inflation) / 0.3).exp() + self.penalty[k]
        }
    }
}

/// Two-pass chamfer distance (weights 1 and √2 cells) to the nearest `occupied` cell, metres.
/// Without any obstacle every distance is infinite.
fn chamfer(w: usize, h: usize, res: f64, occupied: &[bool]) -> Vec<f64> {
    let mut d: Vec<f64> = occupied.iter().map(|&o| if o { 0.0 } else { f64::INFINITY }).collect();
    let diag = std::f64::consts::SQRT_2;
    // Forward pass, then backward.
    for j in 0..h {
        for i in 0..w {
            let k = j * w + i;
            let mut best = d[k];
            if i > 0 {
                best = best.min(d[k - 1] + 1.0);
            }
            if j > 0 {
                best = best.min(d[k - w] + 1.0);
                if i > 0 {
                    best = best.min(d[k - w - 1] + diag);
                }
                if i + 1 < w {
                    best = best.min(d[k - w + 1] + diag);
                }
            }
            d[k] = best;
        }
    }
    for j in (0..h).rev() {
        for i in (0..w).rev() {
            let k = j * w + i;
            let mut best = d[k];
            if i + 1 < w {
                best = best.min(d[k + 1] + 1.0);
            }
            if j + 1 < h {
                best = best.min(d[k + w] + 1.0);
                if i + 1 < w {
                    best = best.min(d[k + w + 1] + diag);
                }
                if i > 0 {
                    best = best.min(d[k + w - 1] + diag);
                }
            }
            d[k] = best;
        }
    }
    d.iter().map(|x| x * res).collect()
}

/// The free cell nearest to `p` (breadth-first), for a start or goal that lies in inflation.
pub fn nearest_free(cost: &CostMap, p: P2) -> Option<(usize, usize)> {
    let g = &cost.grid;
    let (i0, j0) = g.cell_of(p)?;
    let mut seen = vec![false; g.cells.len()];
    let mut queue = VecDeque::from([(i0, j0)]);
    seen[g.index(i0, j0)] = true;
    while let Some((i, j)) = queue.pop_front() {
        if cost.free(g.index(i, j)) {
            return Some((i, j));
        }
        for (ni, nj) in g.neighbours4(i, j) {
            let k = g.index(ni, nj);
            if !seen[k] {
                seen[k] = true;
                queue.push_back((ni, nj));
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clearance_is_the_distance_to_the_nearest_obstacle() {
        let mut g = Grid::new(P2::new(0.0, 0.0), 0.1, 10, 1, 0.0);
        g.set(0, 0, 1.0);
        let c = CostMap::new(&g, None, 0.25);
        assert!((c.clearance[5] - 0.5).abs() < 1e-12);
        assert!(!c.free(2) && c.free(3), "inflation 0.25 m forbids cells within 2.5 cells");
        assert!(c.cost(9) < c.cost(3));
    }

    #[test]
    fn a_mover_is_given_a_wider_berth() {
        let g = Grid::new(P2::new(0.0, 0.0), 0.1, 30, 30, 0.0);
        let mut c = CostMap::new(&g, None, 0.5);
        assert!(c.free(g.index(15, 21)));
        c.keep_away(P2::new(1.55, 1.55), 0.4);
        // 0.6 m from the mover: beyond 0.5 of inflation, within 0.5 + 0.4.
        assert!(!c.free(g.index(15, 21)) && c.free(g.index(15, 25)));
        assert!((c.clearance[g.index(15, 25)] - 0.6).abs() < 1e-9);
    }

    #[test]
    fn a_lane_costs_most_on_its_line_and_nothing_beyond_its_reach() {
        let g = Grid::new(P2::new(0.0, 0.0), 0.1, 40, 40, 0.0);
        let mut c = CostMap::new(&g, None, 0.3);
        // A walker at (2.05, 2.05) going north: the lane is x ∈ (1.05, 3.05), y within 1.5 m.
        c.avoid_lane(P2::new(2.05, 2.05), V2::new(0.0, 1.0), 1.0, 1.5, 3.0);
        assert!((c.penalty[g.index(20, 20)] - 3.0).abs() < 1e-9, "on the line: the full weight");
        assert!((c.penalty[g.index(25, 30)] - 1.5).abs() < 1e-9, "0.5 m off: half (1 m ahead, within reach)");
        assert_eq!(c.penalty[g.index(31, 20)], 0.0, "1.1 m off: outside the lane");
        assert_eq!(c.penalty[g.index(20, 37)], 0.0, "1.7 m ahead: beyond the reach");
        assert!((c.cost(g.index(20, 20)) - c.cost(g.index(31, 20)) - 3.0).abs() < 1e-9);
    }

    #[test]
    fn prior_obstacles_count_and_nearest_free_escapes_inflation() {
        let g = Grid::new(P2::new(0.0, 0.0), 0.1, 10, 10, 0.0);
        let mut prior = g.like(0.0);
        prior.set(5, 5, 1.0);
        let c = CostMap::new(&g, Some(&prior), 0.2);
        assert!(!c.free(g.index(5, 6)));
        let (i, j) = nearest_free(&c, P2::new(0.55, 0.55)).unwrap();
        assert!(c.free(g.index(i, j)));
        let d = ((i as f64 - 5.0).powi(2) + (j as f64 - 5.0).powi(2)).sqrt();
        assert!((2.0..=3.0).contains(&d), "{i},{j}");
    }
}
