//! A* on the cost map (8-connected, octile heuristic), with the path shortened by line of sight.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use sparta_drivers::geometry::P2;

use super::costmap::{CostMap, nearest_free};

#[derive(Clone, Copy, PartialEq)]
struct Open {
    f: f64,
    k: usize,
}

impl Eq for Open {}

impl Ord for Open {
    fn cmp(&self, other: &Self) -> Ordering {
        // Min-heap on f; ties broken by index for determinism.
        other.f.total_cmp(&self.f).then_with(|| other.k.cmp(&self.k))
    }
}

impl PartialOrd for Open {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// The cheapest path from `start` to `goal` as world points (cell centres, then shortened where
/// the straight segment stays in free cells), or `None` when the goal cannot be reached. A start
/// or goal inside the inflation moves to the nearest free cell first.
pub fn plan(cost: &CostMap, start: P2, goal: P2) -> Option<Vec<P2>> {
    let g = &cost.grid;
    let (si, sj) = nearest_free(cost, start)?;
    let (gi, gj) = nearest_free(cost, goal)?;
    let (s, t) = (g.index(si, sj), g.index(gi, gj));
    let n = g.cells.len();
    let mut dist = vec![f64::INFINITY; n];
    let mut came = vec![usize::MAX; n];
    let mut heap = BinaryHeap::new();
    let h = |k: usize| {
        let (i, j) = ((k % g.width) as f64, (k / g.width) as f64);
        let (dx, dy) = ((i - gi as f64).abs(), (j - gj as f64).abs());
        // Octile distance, in cells; the cheapest step costs 1 per cell.
        dx.max(dy) + (std::f64::consts::SQRT_2 - 1.0) * dx.min(dy)
    };
    dist[s] = 0.0;
    heap.push(Open { f: h(s), k: s });
    while let Some(Open { k, f }) = heap.pop() {
        if k == t {
            break;
        }
        if f > dist[k] + h(k) + 1e-9 {
            continue;
        }
        let (i, j) = (k % g.width, k / g.width);
        for (di, dj, step) in [
            (-1i64, 0i64, 1.0),
            (1, 0, 1.0),
            (0, -1, 1.0),
            (0, 1, 1.0),
            (-1, -1, std::f64::consts::SQRT_2),
            (1, -1, std::f64::consts::SQRT_2),
            (-1, 1, std::f64::consts::SQRT_2),
            (1, 1, std::f64::consts::SQRT_2),
        ] {
            let (ni, nj) = (i as i64 + di, j as i64 + dj);
            if ni < 0 || nj < 0 || ni as usize >= g.width || nj as usize >= g.height {
                continue;
            }
            let nk = g.index(ni as usize, nj as usize);
            let c = cost.cost(nk);
            if !c.is_finite() {
                continue;
            }
            let nd = dist[k] + step * c;
            if nd < dist[nk] {
                dist[nk] = nd;
                came[nk] = k;
                heap.push(Open { f: nd + h(nk), k: nk });
            }
        }
    }
    if !dist[t].is_finite() {
        return None;
    }
    let mut cells = vec![t];
    while *cells.last()? != s {
        cells.push(came[*cells.last()?]);
    }
    cells.reverse();
    let points: Vec<P2> = cells.iter().map(|&k| g.center(k % g.width, k / g.width)).collect();
    Some(shorten(cost, &points))
}

/// Drop intermediate points while the straight segment between the kept ones stays free.
fn shorten(cost: &CostMap, pts: &[P2]) -> Vec<P2> {
    if pts.len() <= 2 {
        return pts.to_vec();
    }
    let mut out = vec![pts[0]];
    let mut anchor = 0;
    let mut k = 2;
    while k < pts.len() {
        if !clear(cost, pts[anchor], pts[k]) {
            out.push(pts[k - 1]);
            anchor = k - 1;
        }
        k += 1;
    }
    out.push(pts[pts.len() - 1]);
    out
}

/// Whether every cell the segment `a`–`b` passes (sampled at half a cell) is free.
pub fn clear(cost: &CostMap, a: P2, b: P2) -> bool {
    let g = &cost.grid;
    let steps = ((b - a).norm() / (0.5 * g.resolution)).ceil().max(1.0) as usize;
    (0..=steps).all(|s| {
        let p = a + (b - a) * (s as f64 / steps as f64);
        g.cell_of(p).is_some_and(|(i, j)| cost.free(g.index(i, j)))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fusion::Grid;

    fn wall_map() -> CostMap {
        // 4 × 4 m, a wall at x = 2 from y = 0 to y = 3 (gap at the top).
        let mut g = Grid::new(P2::new(0.0, 0.0), 0.1, 40, 40, 0.0);
        for j in 0..30 {
            g.set(20, j, 1.0);
        }
        CostMap::new(&g, None, 0.3)
    }

    #[test]
    fn a_straight_path_in_open_space_is_two_points() {
        let c = CostMap::new(&Grid::new(P2::new(0.0, 0.0), 0.1, 40, 40, 0.0), None, 0.3);
        let p = plan(&c, P2::new(0.55, 0.55), P2::new(3.45, 0.55)).unwrap();
        assert_eq!(p.len(), 2);
        assert!((p[1] - P2::new(3.45, 0.55)).norm() < 0.1);
    }

    #[test]
    fn the_path_goes_round_the_wall_and_keeps_its_distance() {
        let c = wall_map();
        let p = plan(&c, P2::new(1.0, 1.0), P2::new(3.0, 1.0)).unwrap();
        // It must climb above the wall's end (y = 3) plus the inflation.
        let top = p.iter().map(|q| q.y).fold(f64::MIN, f64::max);
        assert!(top >= 3.2, "{p:?}");
        for w in p.windows(2) {
            assert!(clear(&c, w[0], w[1]), "segment {w:?} cuts the inflation");
        }
    }

    #[test]
    fn an_enclosed_goal_is_unreachable() {
        let mut g = Grid::new(P2::new(0.0, 0.0), 0.1, 40, 40, 0.0);
        for i in 0..40 {
            g.set(i, 20, 1.0);
        }
        let c = CostMap::new(&g, None, 0.3);
        assert!(plan(&c, P2::new(1.0, 1.0), P2::new(1.0, 3.5)).is_none());
    }
}
