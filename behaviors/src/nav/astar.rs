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

/// Drop intermediate points while the straight segment between the kept ones stays free and
/// crosses no more lane penalty than the cells it replaces (a shortcut must not cut back into a
/// mover's lane the search went round).
fn shorten(cost: &CostMap, pts: &[P2]) -> Vec<P2> {
    if pts.len() <= 2 {
        return pts.to_vec();
    }
    let res = cost.grid.resolution;
    let pen = |p: P2| cost.grid.index_of(p).map_or(0.0, |k| cost.penalty[k]);
    // Lane penalty met along the path up to each point, in cell-penalty units.
    let mut met = vec![0.0; pts.len()];
    for m in 1..pts.len() {
        met[m] = met[m - 1] + pen(pts[m]) * (pts[m] - pts[m - 1]).norm() / res;
    }
    let mut out = vec![pts[0]];
    let mut anchor = 0;
    let mut k = 2;
    while k < pts.len() {
        let (a, b) = (pts[anchor], pts[k]);
        if !clear(cost, a, b) || lane_penalty(cost, a, b) > met[k] - met[anchor] + 1e-6 {
            out.push(pts[k - 1]);
            anchor = k - 1;
        }
        k += 1;
    }
    out.push(pts[pts.len() - 1]);
    out
}

/// The lane penalty met along the segment `a`–`b`, in cell-penalty units (as [`shorten`] counts
/// it along the path).
fn lane_penalty(cost: &CostMap, a: P2, b: P2) -> f64 {
    along_segment(cost, a, b, |k| k.map_or(0.0, |k| cost.penalty[k]))
}

/// What following the polyline `path` costs on `cost` (cell costs times the distance in cells,
/// as the search counts them), ∞ when it passes a forbidden cell.
pub fn path_cost(cost: &CostMap, path: &[P2]) -> f64 {
    path.windows(2)
        .map(|w| along_segment(cost, w[0], w[1], |k| k.map_or(f64::INFINITY, |k| cost.cost(k))))
        .sum()
}

/// The sum of `per_cell` over the half-cell samples of `a`–`b` after the first, each weighted by
/// the distance between samples in cells.
fn along_segment(cost: &CostMap, a: P2, b: P2, per_cell: impl Fn(Option<usize>) -> f64) -> f64 {
    let per = (b - a).norm() / steps(cost, a, b) as f64 / cost.grid.resolution;
    samples(cost, a, b).skip(1).map(|k| per_cell(k) * per).sum()
}

/// Whether every cell the segment `a`–`b` passes (sampled at half a cell) is free.
pub fn clear(cost: &CostMap, a: P2, b: P2) -> bool {
    samples(cost, a, b).all(|k| k.is_some_and(|k| cost.free(k)))
}

/// How many half-cell steps (at least one) [`samples`] takes along `a`–`b`.
fn steps(cost: &CostMap, a: P2, b: P2) -> usize {
    ((b - a).norm() / (0.5 * cost.grid.resolution)).ceil().max(1.0) as usize
}

/// The cells (`None` off the map) at half-cell steps along `a`–`b`.
fn samples(cost: &CostMap, a: P2, b: P2) -> impl Iterator<Item = Option<usize>> + '_ {
    let g = &cost.grid;
    let steps = steps(cost, a, b);
    (0..=steps).map(move |s| g.index_of(a + (b - a) * (s as f64 / steps as f64)))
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
    fn the_path_keeps_out_of_a_lane_where_it_can() {
        // Open 4 m × 4 m; a walker's lane runs north along x = 2 over the whole map, 1.5 m wide
        // each side. From (2, 0.5) to (2, 3.5) straight up the lane is 3 m; the path goes out to
        // its edge (x ≤ 0.6 or ≥ 3.4 has no penalty left) rather than down the middle.
        let mut c = CostMap::new(&Grid::new(P2::new(0.0, 0.0), 0.1, 40, 40, 0.0), None, 0.3);
        c.avoid_lane(P2::new(2.0, 2.0), sparta_drivers::geometry::V2::new(0.0, 1.0), 1.5, 3.0, 3.0);
        let p = plan(&c, P2::new(2.05, 0.55), P2::new(2.05, 3.45)).unwrap();
        let off = p.iter().map(|q| (q.x - 2.0).abs()).fold(0.0, f64::max);
        assert!(off >= 1.0, "{p:?}");
        // Without the lane: the straight line.
        let plain = CostMap::new(&Grid::new(P2::new(0.0, 0.0), 0.1, 40, 40, 0.0), None, 0.3);
        assert_eq!(plan(&plain, P2::new(2.05, 0.55), P2::new(2.05, 3.45)).unwrap().len(), 2);
    }

    #[test]
    fn a_path_costs_what_the_search_counts_and_a_blocked_one_is_infinite() {
        let c = wall_map();
        // 1 m along x = 0.55, 1.45 m from the wall: 10 cells at 1 + 4·e^(−(1.45 − 0.3)/0.3)
        // ≈ 1.09 each (the cells 1.55 m off cost a little less).
        let open = path_cost(&c, &[P2::new(0.55, 0.55), P2::new(0.55, 1.55)]);
        assert!((10.6..10.9).contains(&open), "{open}");
        assert!(path_cost(&c, &[P2::new(1.0, 1.0), P2::new(3.0, 1.0)]).is_infinite(), "through the wall");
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
