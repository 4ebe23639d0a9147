//! Minimum vertex cuts (SPEC §4 "Landmark placement", step 4), by max-flow on the node-split
//! graph (petgraph's Dinic): every vertex becomes an in–out pair joined by a unit arc, every edge
//! two unbounded arcs; the fewest vertices separating s from t is the max flow from s_out to t_in.

use petgraph::graph::{DiGraph, NodeIndex};
use petgraph::visit::EdgeRef;

/// A capacity no cut can use.
const UNBOUNDED: u32 = u32::MAX / 4;

/// A minimum vertex cut of the subgraph of `adj` induced by `part` (connected, not complete):
/// the fewest vertices whose removal disconnects it. Among equally small cuts found, the one
/// leaving the smallest largest piece. Even's scheme: pairs (vᵢ, u) for the first κ + 1 vertices
/// vᵢ and every u not adjacent to them. `None` for a complete subgraph (no vertex cut).
pub fn min_vertex_cut(adj: &[Vec<usize>], part: &[usize]) -> Option<Vec<usize>> {
    let m = part.len();
    let local = |v: usize| part.iter().position(|&p| p == v);
    let mut ladj: Vec<Vec<usize>> = vec![vec![]; m];
    for (i, &v) in part.iter().enumerate() {
        for &u in &adj[v] {
            if let Some(j) = local(u) {
                ladj[i].push(j);
            }
        }
    }
    let mut best: Option<(usize, usize, Vec<usize>)> = None;
    let mut i = 0;
    while i < m && i <= best.as_ref().map_or(m, |b| b.0) {
        for j in i + 1..m {
            if ladj[i].contains(&j) {
                continue;
            }
            let cut = separating_cut(&ladj, i, j);
            let largest = largest_piece(&ladj, &cut);
            let better = best.as_ref().is_none_or(|(size, big, _)| (cut.len(), largest) < (*size, *big));
            if better {
                best = Some((cut.len(), largest, cut));
            }
        }
        i += 1;
    }
    best.map(|(_, _, cut)| {
        let mut c: Vec<usize> = cut.into_iter().map(|j| part[j]).collect();
        c.sort_unstable();
        c
    })
}

/// The fewest vertices separating non-adjacent `s` and `t` in `adj`.
fn separating_cut(adj: &[Vec<usize>], s: usize, t: usize) -> Vec<usize> {
    let n = adj.len();
    let mut g = DiGraph::<(), u32>::with_capacity(2 * n, n + 4 * n);
    for _ in 0..2 * n {
        g.add_node(());
    }
    let (vin, vout) = (|v: usize| NodeIndex::new(2 * v), |v: usize| NodeIndex::new(2 * v + 1));
    for (v, next) in adj.iter().enumerate() {
        let cap = if v == s || v == t { UNBOUNDED } else { 1 };
        g.add_edge(vin(v), vout(v), cap);
        for &u in next {
            g.add_edge(vout(v), vin(u), UNBOUNDED);
        }
    }
    let (_, flows) = petgraph::algo::dinics(&g, vout(s), vin(t));
    // What the source still reaches in the residual graph.
    let mut seen = vec![false; 2 * n];
    let mut stack = vec![vout(s)];
    seen[vout(s).index()] = true;
    while let Some(x) = stack.pop() {
        let forward = g.edges(x).filter(|e| flows[e.id().index()] < *e.weight()).map(|e| e.target());
        let backward = g
            .edges_directed(x, petgraph::Direction::Incoming)
            .filter(|e| flows[e.id().index()] > 0)
            .map(|e| e.source());
        let next: Vec<NodeIndex> = forward.chain(backward).collect();
        for y in next {
            if !seen[y.index()] {
                seen[y.index()] = true;
                stack.push(y);
            }
        }
    }
    (0..n).filter(|&v| seen[vin(v).index()] && !seen[vout(v).index()]).collect()
}

/// The size of the largest connected piece of `adj` once `removed` is taken out.
fn largest_piece(adj: &[Vec<usize>], removed: &[usize]) -> usize {
    pieces(adj, &(0..adj.len()).filter(|v| !removed.contains(v)).collect::<Vec<_>>())
        .iter()
        .map(Vec::len)
        .max()
        .unwrap_or(0)
}

/// The connected pieces of the subgraph of `adj` induced by `part`, each sorted, in order of
/// their first vertex in `part`.
pub fn pieces(adj: &[Vec<usize>], part: &[usize]) -> Vec<Vec<usize>> {
    let mut inside = vec![false; adj.len()];
    for &v in part {
        inside[v] = true;
    }
    let mut seen = vec![false; adj.len()];
    let mut out = vec![];
    for &v in part {
        if seen[v] {
            continue;
        }
        let mut piece = vec![v];
        seen[v] = true;
        let mut k = 0;
        while k < piece.len() {
            for &u in &adj[piece[k]] {
                if inside[u] && !seen[u] {
                    seen[u] = true;
                    piece.push(u);
                }
            }
            k += 1;
        }
        piece.sort_unstable();
        out.push(piece);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn graph(n: usize, edges: &[(usize, usize)]) -> Vec<Vec<usize>> {
        let mut adj = vec![vec![]; n];
        for &(a, b) in edges {
            adj[a].push(b);
            adj[b].push(a);
        }
        adj
    }

    #[test]
    fn a_path_is_cut_in_its_middle() {
        let adj = graph(5, &[(0, 1), (1, 2), (2, 3), (3, 4)]);
        assert_eq!(min_vertex_cut(&adj, &[0, 1, 2, 3, 4]), Some(vec![2]));
    }

    #[test]
    fn a_cycle_needs_two_opposite_vertices() {
        let adj = graph(6, &[(0, 1), (1, 2), (2, 3), (3, 4), (4, 5), (5, 0)]);
        let cut = min_vertex_cut(&adj, &[0, 1, 2, 3, 4, 5]).unwrap();
        assert_eq!(cut.len(), 2);
        let rest: Vec<usize> = (0..6).filter(|v| !cut.contains(v)).collect();
        assert_eq!(pieces(&adj, &rest).len(), 2);
    }

    #[test]
    fn a_complete_graph_has_no_cut_and_a_sub_part_is_cut_within_itself() {
        let adj = graph(4, &[(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)]);
        assert_eq!(min_vertex_cut(&adj, &[0, 1, 2, 3]), None);
        // Two triangles sharing vertex 2, seen as part of a bigger graph.
        let adj = graph(6, &[(0, 1), (0, 2), (1, 2), (2, 3), (2, 4), (3, 4), (4, 5)]);
        assert_eq!(min_vertex_cut(&adj, &[0, 1, 2, 3, 4]), Some(vec![2]));
        assert_eq!(pieces(&adj, &[0, 1, 3, 4]), vec![vec![0, 1], vec![3, 4]]);
    }
}
