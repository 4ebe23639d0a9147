//! Minimum-order connected subgraphs: the exact group Steiner tree with unit node weights
//! (Dreyfus–Wagner over subsets of groups), and the Kou–Markowsky–Berman 2-approximation in
//! Mehlhorn's form.

use std::cmp::Reverse;
use std::collections::{BinaryHeap, VecDeque};

/// Most groups (terminals) the exact method takes: its time grows as 3^k · n.
pub const EXACT_MAX_GROUPS: usize = 12;

const INF: u32 = u32::MAX / 4;

/// How a table entry was reached, to rebuild the set.
#[derive(Clone, Copy)]
enum Via {
    None,
    /// The path from the vertex to the nearest member of the (single) group.
    Base,
    /// Two subsets merged at the vertex.
    Merge(usize),
    /// Grown by one edge from this vertex.
    Grow(usize),
}

/// The smallest connected vertex set of `adj` (adjacency lists) that holds at least one vertex
/// of every group — exact, by Dreyfus–Wagner's recursion over subsets of the groups: `best[S][v]`
/// is the fewest vertices of a connected set holding `v` and meeting every group in `S`; merge two
/// halves at `v` (sharing `v`), then grow along edges. `None` when no connected set meets them all
/// (groups in different components), or for more than [`EXACT_MAX_GROUPS`] groups (check first).
/// Time O(3^k n + 2^k (n + e) log n) for k groups, n vertices, e edges.
pub fn group_steiner_exact(adj: &[Vec<usize>], groups: &[Vec<usize>]) -> Option<Vec<usize>> {
    let (n, k) = (adj.len(), groups.len());
    if k == 0 || k > EXACT_MAX_GROUPS || n == 0 {
        return None;
    }
    let full = (1usize << k) - 1;
    let mut best = vec![INF; (full + 1) * n];
    let mut via = vec![Via::None; (full + 1) * n];
    // Per group: hop distance to its nearest member and the next vertex towards it.
    let mut toward: Vec<Vec<usize>> = Vec::with_capacity(k);
    for (i, g) in groups.iter().enumerate() {
        let (dist, next) = bfs(adj, g);
        for v in 0..n {
            if dist[v] < INF {
                best[(1 << i) * n + v] = dist[v] + 1;
                via[(1 << i) * n + v] = Via::Base;
            }
        }
        toward.push(next);
    }
    for s in 1..=full {
        let row = s * n;
        if s.count_ones() > 1 {
            // Merge: proper subsets holding the lowest group, so each split is tried once.
            let low = s & s.wrapping_neg();
            let mut a = (s - 1) & s;
            while a > 0 {
                if a & low != 0 {
                    let b = s ^ a;
                    for v in 0..n {
                        let (x, y) = (best[a * n + v], best[b * n + v]);
                        if x < INF && y < INF && x + y - 1 < best[row + v] {
                            best[row + v] = x + y - 1;
                            via[row + v] = Via::Merge(a);
                        }
                    }
                }
                a = (a - 1) & s;
            }
        }
        // Grow: one more vertex per edge (Dijkstra with unit weights from every start value).
        let mut heap: BinaryHeap<Reverse<(u32, usize)>> =
            (0..n).filter(|&v| best[row + v] < INF).map(|v| Reverse((best[row + v], v))).collect();
        while let Some(Reverse((d, v))) = heap.pop() {
            if d > best[row + v] {
                continue;
            }
            for &u in &adj[v] {
                if d + 1 < best[row + u] {
                    best[row + u] = d + 1;
                    via[row + u] = Via::Grow(v);
                    heap.push(Reverse((d + 1, u)));
                }
            }
        }
    }
    let root = (0..n).min_by_key(|&v| (best[full * n + v], v))?;
    if best[full * n + root] >= INF {
        return None;
    }
    let mut set = vec![false; n];
    let mut stack = vec![(full, root)];
    while let Some((s, v)) = stack.pop() {
        set[v] = true;
        match via[s * n + v] {
            Via::None => {}
            Via::Base => {
                let g = s.trailing_zeros() as usize;
                let mut at = v;
                while !groups[g].contains(&at) {
                    at = toward[g][at];
                    set[at] = true;
                }
            }
            Via::Merge(a) => {
                stack.push((a, v));
                stack.push((s ^ a, v));
            }
            Via::Grow(u) => stack.push((s, u)),
        }
    }
    Some((0..n).filter(|&v| set[v]).collect())
}

/// Hop distances from the nearest of `sources`, and for each vertex the next one on a shortest
/// way there (itself at a source).
pub fn bfs(adj: &[Vec<usize>], sources: &[usize]) -> (Vec<u32>, Vec<usize>) {
    let n = adj.len();
    let mut dist = vec![INF; n];
    let mut next: Vec<usize> = (0..n).collect();
    let mut queue = VecDeque::new();
    for &s in sources {
        if s < n && dist[s] == INF {
            dist[s] = 0;
            queue.push_back(s);
        }
    }
    while let Some(v) = queue.pop_front() {
        for &u in &adj[v] {
            if dist[u] == INF {
                dist[u] = dist[v] + 1;
                next[u] = v;
                queue.push_back(u);
            }
        }
    }
    (dist, next)
}

/// The vertices of a Steiner tree joining `terminals` in the hop metric of `adj`, by Mehlhorn's
/// version of Kou–Markowsky–Berman: the minimum spanning tree of the terminals over the shortest
/// paths that cross between their Voronoi regions (one breadth-first search), expanded to those
/// paths, then spanned and pruned of leaves that are not terminals. At most 2(1 − 1/ℓ) times the
/// optimum's edges, ℓ the optimum's leaves; time O(e log e). (petgraph's `steiner_tree` gives
/// the same bound through the full metric closure, O(k n²) — too slow for the 300-corner plan's
/// 1158 sites.) `None` if the terminals are not all in one component.
pub fn steiner_kmb(adj: &[Vec<usize>], terminals: &[usize]) -> Option<Vec<usize>> {
    let n = adj.len();
    let mut t: Vec<usize> = terminals.iter().copied().filter(|&v| v < n).collect();
    t.sort_unstable();
    t.dedup();
    if t.len() <= 1 {
        return Some(t);
    }
    // Voronoi regions of the terminals.
    let (dist, parent) = bfs(adj, &t);
    let mut region = vec![usize::MAX; n];
    for &s in &t {
        region[s] = s;
    }
    let mut order: Vec<usize> = (0..n).filter(|&v| dist[v] < INF).collect();
    order.sort_by_key(|&v| dist[v]);
    for &v in &order {
        if region[v] == usize::MAX {
            region[v] = region[parent[v]];
        }
    }
    // Bridges between regions, shortest first; Kruskal over the terminals.
    let mut bridges: Vec<(u32, usize, usize)> = vec![];
    for v in 0..n {
        for &u in adj[v].iter().filter(|&&u| u > v) {
            if region[v] != usize::MAX && region[u] != usize::MAX && region[v] != region[u] {
                bridges.push((dist[v] + dist[u] + 1, v, u));
            }
        }
    }
    bridges.sort_unstable();
    let mut sets = petgraph::unionfind::UnionFind::<usize>::new(n);
    let mut keep = vec![false; n];
    let mut joined = 1;
    for (_, v, u) in bridges {
        if joined == t.len() {
            break;
        }
        if sets.union(region[v], region[u]) {
            joined += 1;
            for mut x in [v, u] {
                keep[x] = true;
                while region[x] != x {
                    x = parent[x];
                    keep[x] = true;
                }
            }
        }
    }
    if joined < t.len() {
        return None;
    }
    // Span what was kept and prune leaves that are not terminals.
    let kept: Vec<usize> = (0..n).filter(|&v| keep[v]).collect();
    let (_, tree_parent) = bfs_within(adj, &keep, t[0]);
    let mut degree = vec![0usize; n];
    for &v in &kept {
        if v != t[0] {
            degree[v] += 1;
            degree[tree_parent[v]] += 1;
        }
    }
    let is_terminal = |v: usize| t.binary_search(&v).is_ok();
    let mut leaves: Vec<usize> =
        kept.iter().copied().filter(|&v| degree[v] == 1 && !is_terminal(v)).collect();
    while let Some(v) = leaves.pop() {
        keep[v] = false;
        degree[v] = 0;
        let p = tree_parent[v];
        degree[p] -= 1;
        if degree[p] == 1 && !is_terminal(p) && keep[p] {
            leaves.push(p);
        }
    }
    Some((0..n).filter(|&v| keep[v]).collect())
}

/// Breadth first from `root` through the vertices marked in `within`: hop distances and each
/// reached vertex's parent (the root its own).
fn bfs_within(adj: &[Vec<usize>], within: &[bool], root: usize) -> (Vec<u32>, Vec<usize>) {
    let n = adj.len();
    let mut dist = vec![INF; n];
    let mut parent: Vec<usize> = (0..n).collect();
    let mut queue = VecDeque::from([root]);
    dist[root] = 0;
    while let Some(v) = queue.pop_front() {
        for &u in &adj[v] {
            if within[u] && dist[u] == INF {
                dist[u] = dist[v] + 1;
                parent[u] = v;
                queue.push_back(u);
            }
        }
    }
    (dist, parent)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn path(n: usize) -> Vec<Vec<usize>> {
        (0..n)
            .map(|i| {
                let mut v = vec![];
                if i > 0 {
                    v.push(i - 1);
                }
                if i + 1 < n {
                    v.push(i + 1);
                }
                v
            })
            .collect()
    }

    #[test]
    fn on_a_path_the_exact_tree_is_the_stretch_between_the_ends() {
        let adj = path(7);
        let set = group_steiner_exact(&adj, &[vec![1], vec![4]]).unwrap();
        assert_eq!(set, vec![1, 2, 3, 4]);
        // Groups: any member will do — the nearest ones are taken.
        let set = group_steiner_exact(&adj, &[vec![0, 3], vec![4, 6]]).unwrap();
        assert_eq!(set.len(), 2);
    }

    #[test]
    fn the_dissertation_figure_5_16_needs_six_vertices() {
        // V = {s, t, a, b, c, d, e, f, g}, E as printed; the sample answer s-a-c-e-g-t.
        let names = ["s", "t", "a", "b", "c", "d", "e", "f", "g"];
        let id = |n: &str| names.iter().position(|x| *x == n).unwrap();
        let edges = ["sa", "ab", "ac", "bc", "bd", "cf", "ce", "df", "de", "ef", "eg", "gt"];
        let mut adj = vec![vec![]; names.len()];
        for e in edges {
            let (a, b) = (id(&e[..1]), id(&e[1..]));
            adj[a].push(b);
            adj[b].push(a);
        }
        let set = group_steiner_exact(&adj, &[vec![id("s")], vec![id("t")]]).unwrap();
        let mut got: Vec<&str> = set.iter().map(|&v| names[v]).collect();
        got.sort_unstable();
        assert_eq!(got, vec!["a", "c", "e", "g", "s", "t"]);
        assert_eq!(steiner_kmb(&adj, &[id("s"), id("t")]).unwrap().len(), 6);
    }

    #[test]
    fn kmb_on_a_grid_is_within_twice_the_optimum_and_joins_the_terminals() {
        // A 6 × 6 grid graph and its four corners: the optimum runs along three sides.
        let w = 6;
        let mut adj = vec![vec![]; w * w];
        for y in 0..w {
            for x in 0..w {
                let v = y * w + x;
                if x + 1 < w {
                    adj[v].push(v + 1);
                    adj[v + 1].push(v);
                }
                if y + 1 < w {
                    adj[v].push(v + w);
                    adj[v + w].push(v);
                }
            }
        }
        let corners = [0, w - 1, w * (w - 1), w * w - 1];
        let kmb = steiner_kmb(&adj, &corners).unwrap();
        let groups: Vec<Vec<usize>> = corners.iter().map(|&c| vec![c]).collect();
        let exact = group_steiner_exact(&adj, &groups).unwrap();
        assert_eq!(exact.len(), 16, "three sides of the square");
        assert!(kmb.len() - 1 <= 2 * (exact.len() - 1));
        assert!(corners.iter().all(|c| kmb.contains(c)));
        assert_eq!(crate::placement::cuts::pieces(&adj, &kmb).len(), 1);
    }

    #[test]
    fn groups_in_different_components_have_no_tree() {
        let adj = vec![vec![1], vec![0], vec![3], vec![2]];
        assert!(group_steiner_exact(&adj, &[vec![0], vec![3]]).is_none());
        assert!(steiner_kmb(&adj, &[0, 3]).is_none());
    }
}
