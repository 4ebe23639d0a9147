//! Landmark placement on visibility graphs (SPEC §4 "Landmark placement", dissertation §5.8).
//!
//! The sites are the points of interest, the known obstacles' convex corners and points along
//! long faces ([`sites`]); two
//! sites see each other when the segment between them is clear and no longer than the landmark
//! detection range ([`visibility`]). A placement is a set L of sites such that
//! - every point of interest sees a landmark (it is one, or is adjacent to one) — Rule 3;
//! - every landmark sees another (|L| ≥ 2) and the landmarks' own graph is connected, so a robot
//!   can track from any landmark to any other — Rule 2;
//! - L is as small as the method manages — Rule 1.
//!
//! Three methods ([`Method`]):
//! - `seed`, the dissertation's steps as printed: the minimum-order connected subgraph G′ holding
//!   every point of interest (a unit-weight Steiner tree, exact for up to
//!   [`steiner::EXACT_MAX_GROUPS`] points, else KMB), taken with all of G's edges among its
//!   vertices, then recursive minimum vertex cuts. The printed recursion leaves open what a piece
//!   without a cut (a complete graph) gives, and does not ensure Rule 2. Our reading: a complete
//!   piece of n vertices gives n − 1 landmarks (its vertex connectivity), keeping a point of
//!   interest as the one left; every vertex left alone has all its G′ neighbours among the cuts,
//!   so it sees a landmark; then the landmarks are joined by the fewest G′ vertices, nearest piece
//!   first, and a lone landmark gets its nearest neighbour.
//! - `exact`: the stated objective solved directly — the smallest connected set meeting every
//!   point of interest's closed neighbourhood, a group Steiner tree with unit node weights, exact
//!   by Dreyfus–Wagner over the points of interest (at most [`steiner::EXACT_MAX_GROUPS`]).
//! - `approx`: polynomial for large plans. A greedy cover of the points of interest by
//!   neighbourhoods (at most H_k times the fewest, H_k = 1 + 1/2 + … + 1/k), joined by a KMB
//!   Steiner tree (Mehlhorn's form), then pruned of every vertex nothing needs; also the KMB tree
//!   of the points of interest themselves, pruned the same way; the smaller of the two.
//!   Guarantee: at most (2 + 4 H_k) times the optimum — the optimum plus, per cover vertex, the
//!   two vertices to reach it is a connected superset of the cover, and KMB is within 2 of the
//!   best tree.

pub mod cuts;
pub mod sites;
pub mod steiner;
pub mod visibility;

use petgraph::graph::UnGraph;
use petgraph::visit::EdgeRef;
use sparta_drivers::geometry::P2;
use sparta_drivers::world::World;

pub use sites::{Site, SiteKind, candidate_sites};
pub use visibility::{Sighting, visibility_graph};

/// How to choose the landmarks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    Seed,
    Exact,
    Approx,
}

impl Method {
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "seed" => Some(Self::Seed),
            "exact" => Some(Self::Exact),
            "approx" => Some(Self::Approx),
            _ => None,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Self::Seed => "seed",
            Self::Exact => "exact",
            Self::Approx => "approx",
        }
    }
}

/// Why no placement was found.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum PlaceError {
    /// The plan has no point of interest to serve.
    NoPointsOfInterest,
    /// Points of interest `a` and `b` (indices) cannot be joined by landmarks in sight of each
    /// other within range.
    Apart { a: usize, b: usize },
    /// The only point of interest (index) sees no other site, so no second landmark can see the
    /// first.
    Alone { poi: usize },
    /// Too many points of interest for the exact method.
    TooLarge { points: usize, limit: usize },
}

/// The abstract problem: a graph on sites and which of them are points of interest.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    /// Adjacency lists, each sorted.
    pub adj: Vec<Vec<usize>>,
    /// The points of interest (sites), in order.
    pub terminals: Vec<usize>,
}

impl Layout {
    /// From an undirected graph on the sites.
    pub fn from_graph<E>(g: &UnGraph<(), E>, terminals: Vec<usize>) -> Self {
        let mut adj = vec![vec![]; g.node_count()];
        for e in g.edge_references() {
            let (a, b) = (e.source().index(), e.target().index());
            if a != b {
                adj[a].push(b);
                adj[b].push(a);
            }
        }
        for a in &mut adj {
            a.sort_unstable();
            a.dedup();
        }
        Self { adj, terminals }
    }

    /// Whether `v` is a landmark or next to one of `set` (a membership mask).
    fn sees(&self, set: &[bool], v: usize) -> bool {
        set[v] || self.adj[v].iter().any(|&u| set[u])
    }

    fn mask(&self, set: &[usize]) -> Vec<bool> {
        let mut m = vec![false; self.adj.len()];
        for &v in set {
            m[v] = true;
        }
        m
    }

    /// What is wrong with `landmarks` as a placement (empty when it is valid).
    pub fn problems(&self, landmarks: &[usize]) -> Vec<String> {
        let mut out = vec![];
        let mask = self.mask(landmarks);
        if landmarks.len() < 2 {
            out.push(format!("{} landmark(s): every landmark needs another in sight", landmarks.len()));
        }
        for &t in &self.terminals {
            if !self.sees(&mask, t) {
                out.push(format!("point of interest at site {t} sees no landmark"));
            }
        }
        for &l in landmarks {
            if !self.adj[l].iter().any(|&u| mask[u]) && landmarks.len() >= 2 {
                out.push(format!("landmark at site {l} sees no other landmark"));
            }
        }
        if cuts::pieces(&self.adj, landmarks).len() > 1 {
            out.push("the landmarks' visibility graph is not connected".into());
        }
        out
    }

    /// Everything that makes a placement impossible, before any method runs.
    fn feasible(&self) -> Result<(), PlaceError> {
        let Some(&first) = self.terminals.first() else { return Err(PlaceError::NoPointsOfInterest) };
        let (dist, _) = steiner::bfs(&self.adj, &[first]);
        if let Some(b) = self.terminals.iter().position(|&t| dist[t] == u32::MAX / 4) {
            return Err(PlaceError::Apart { a: 0, b });
        }
        if self.terminals.iter().all(|&t| t == first) && self.adj[first].is_empty() {
            return Err(PlaceError::Alone { poi: 0 });
        }
        Ok(())
    }

    /// Choose landmarks by `method`; `length(a, b)` ranks neighbours when one must be added.
    pub fn place(
        &self,
        method: Method,
        length: &dyn Fn(usize, usize) -> f64,
    ) -> Result<Vec<usize>, PlaceError> {
        self.feasible()?;
        let mut set = match method {
            Method::Seed => self.seed()?,
            Method::Exact => self.exact()?,
            Method::Approx => self.approx()?,
        };
        self.at_least_two(&mut set, length);
        set.sort_unstable();
        set.dedup();
        Ok(set)
    }

    /// Rule 2 for a single landmark: add its nearest neighbour (any will do for the count; if it
    /// has none, another single site serving every point of interest is tried).
    fn at_least_two(&self, set: &mut Vec<usize>, length: &dyn Fn(usize, usize) -> f64) {
        if set.len() != 1 {
            return;
        }
        let serves_all = |v: usize| self.terminals.iter().all(|&t| t == v || self.adj[v].contains(&t));
        let one = std::iter::once(set[0])
            .chain((0..self.adj.len()).filter(|&v| serves_all(v)))
            .find(|&v| !self.adj[v].is_empty());
        if let Some(v) = one {
            let near = self.adj[v].iter().copied().min_by(|&a, &b| length(v, a).total_cmp(&length(v, b)));
            *set = vec![v, near.unwrap_or(v)];
        }
    }

    fn steiner_order(&self) -> Result<Vec<usize>, PlaceError> {
        let groups: Vec<Vec<usize>> = self.terminals.iter().map(|&t| vec![t]).collect();
        let tree = if groups.len() <= steiner::EXACT_MAX_GROUPS {
            steiner::group_steiner_exact(&self.adj, &groups)
        } else {
            steiner::steiner_kmb(&self.adj, &self.terminals)
        };
        tree.ok_or(PlaceError::Apart { a: 0, b: 1 })
    }

    /// The dissertation's steps 3–4 with the reading documented at the top of this module.
    fn seed(&self) -> Result<Vec<usize>, PlaceError> {
        let tree = self.steiner_order()?;
        let mut landmarks = vec![];
        let mut todo = vec![tree.clone()];
        while let Some(part) = todo.pop() {
            if part.len() <= 1 {
                continue;
            }
            let cut = match cuts::min_vertex_cut(&self.adj, &part) {
                Some(c) => c,
                None => {
                    // Complete: all but one; a point of interest stays if there is one.
                    let keep = part.iter().copied().find(|v| self.terminals.contains(v)).unwrap_or(part[0]);
                    part.iter().copied().filter(|&v| v != keep).collect()
                }
            };
            let rest: Vec<usize> = part.iter().copied().filter(|v| !cut.contains(v)).collect();
            landmarks.extend(cut);
            todo.extend(cuts::pieces(&self.adj, &rest));
        }
        if landmarks.is_empty() {
            landmarks = tree.clone();
        }
        self.join_within(&mut landmarks, &tree);
        Ok(landmarks)
    }

    /// Join the pieces of `set` with the fewest vertices of `within` (connected), nearest piece
    /// first.
    fn join_within(&self, set: &mut Vec<usize>, within: &[usize]) {
        let mut allowed = vec![false; self.adj.len()];
        for &v in within {
            allowed[v] = true;
        }
        loop {
            let parts = cuts::pieces(&self.adj, set);
            if parts.len() <= 1 {
                return;
            }
            let mut owner = vec![usize::MAX; self.adj.len()];
            for (k, p) in parts.iter().enumerate() {
                for &v in p {
                    owner[v] = k;
                }
            }
            // Breadth first from piece 0 through allowed vertices to the nearest other piece.
            let mut prev = vec![usize::MAX; self.adj.len()];
            let mut queue: std::collections::VecDeque<usize> = parts[0].iter().copied().collect();
            for &v in &parts[0] {
                prev[v] = v;
            }
            let mut reached = None;
            'search: while let Some(v) = queue.pop_front() {
                for &u in &self.adj[v] {
                    if prev[u] != usize::MAX || !(allowed[u] || owner[u] != usize::MAX) {
                        continue;
                    }
                    prev[u] = v;
                    if owner[u] != usize::MAX && owner[u] != 0 {
                        reached = Some(u);
                        break 'search;
                    }
                    queue.push_back(u);
                }
            }
            let Some(mut at) = reached else { return };
            while owner[at] != 0 {
                if owner[at] == usize::MAX {
                    set.push(at);
                }
                at = prev[at];
            }
        }
    }

    /// The smallest connected set meeting every point of interest's closed neighbourhood.
    fn exact(&self) -> Result<Vec<usize>, PlaceError> {
        let k = self.terminals.len();
        if k > steiner::EXACT_MAX_GROUPS {
            return Err(PlaceError::TooLarge { points: k, limit: steiner::EXACT_MAX_GROUPS });
        }
        let groups: Vec<Vec<usize>> = self
            .terminals
            .iter()
            .map(|&t| std::iter::once(t).chain(self.adj[t].iter().copied()).collect())
            .collect();
        steiner::group_steiner_exact(&self.adj, &groups).ok_or(PlaceError::Apart { a: 0, b: 1 })
    }

    /// Greedy cover, KMB join, prune (the guarantee is in the module documentation).
    fn approx(&self) -> Result<Vec<usize>, PlaceError> {
        let n = self.adj.len();
        let mut uncovered: Vec<usize> = self.terminals.clone();
        uncovered.sort_unstable();
        uncovered.dedup();
        let mut cover = vec![];
        while !uncovered.is_empty() {
            let gain = |v: usize| {
                uncovered.iter().filter(|&&t| t == v || self.adj[v].binary_search(&t).is_ok()).count()
            };
            let v = (0..n).max_by_key(|&v| (gain(v), std::cmp::Reverse(v))).unwrap_or(0);
            if gain(v) == 0 {
                return Err(PlaceError::Apart { a: 0, b: 1 });
            }
            uncovered.retain(|&t| !(t == v || self.adj[v].binary_search(&t).is_ok()));
            cover.push(v);
        }
        // Join the cover; join the points of interest themselves too, and keep the smaller
        // after pruning (the bound holds for the first, so for the smaller).
        let mut best: Option<Vec<usize>> = None;
        for terminals in [&cover, &self.terminals] {
            let Some(tree) = steiner::steiner_kmb(&self.adj, terminals) else { continue };
            let pruned = self.prune(tree);
            if best.as_ref().is_none_or(|b| pruned.len() < b.len()) {
                best = Some(pruned);
            }
        }
        best.ok_or(PlaceError::Apart { a: 0, b: 1 })
    }

    /// Drop, one at a time, every vertex whose loss keeps each point of interest served and the
    /// rest connected, while two remain.
    fn prune(&self, mut set: Vec<usize>) -> Vec<usize> {
        let mut changed = true;
        while changed && set.len() > 2 {
            changed = false;
            for k in 0..set.len() {
                let trial: Vec<usize> =
                    set.iter().copied().enumerate().filter(|&(j, _)| j != k).map(|(_, v)| v).collect();
                let mask = self.mask(&trial);
                if self.terminals.iter().all(|&t| self.sees(&mask, t))
                    && cuts::pieces(&self.adj, &trial).len() == 1
                {
                    set = trial;
                    changed = true;
                    break;
                }
            }
        }
        set
    }
}

/// The harmonic number H_k = 1 + 1/2 + … + 1/k.
pub fn harmonic(k: usize) -> f64 {
    (1..=k).map(|i| 1.0 / i as f64).sum()
}

/// The approx method's guarantee for `k` points of interest: at most this times the optimum.
pub fn approx_ratio(k: usize) -> f64 {
    2.0 + 4.0 * harmonic(k)
}

/// A world's placement problem: its sites, their visibility graph and the layout on it.
pub struct Instance {
    pub sites: Vec<Site>,
    pub graph: UnGraph<(), f64>,
    pub layout: Layout,
    /// What the graph was built with.
    pub sighting: Sighting,
}

/// One chosen landmark and what it sees (step 5).
#[derive(Debug, Clone, PartialEq)]
pub struct LandmarkRecord {
    /// The site it stands on.
    pub site: usize,
    /// The other landmarks it sees: (their index in the placement, distance m, world bearing rad),
    /// nearest first.
    pub neighbors: Vec<(usize, f64, f64)>,
}

impl Instance {
    /// Sites of `world` (face sites half the range apart), and which see each other.
    pub fn new(world: &World, sighting: Sighting) -> Self {
        Self::with_spacing(world, sighting, sighting.range / 2.0)
    }

    /// As [`Instance::new`] with face sites `spacing` apart (∞: SPEC's corners only).
    pub fn with_spacing(world: &World, sighting: Sighting, spacing: f64) -> Self {
        let sites = candidate_sites(world, spacing);
        let graph = visibility_graph(world, &sites, sighting);
        let terminals = (0..world.points_of_interest.len()).collect();
        let layout = Layout::from_graph(&graph, terminals);
        Self { sites, graph, layout, sighting }
    }

    /// The heading a landmark at site `l` faces in the placement `landmarks`: its site's normal,
    /// or, standing free at a point of interest, towards the middle of what it must be seen from
    /// (its landmark neighbours and the points of interest it serves).
    pub fn facing(&self, landmarks: &[usize], l: usize) -> f64 {
        let site = &self.sites[l];
        if !matches!(site.kind, SiteKind::PointOfInterest(_)) {
            return site.normal;
        }
        let seen_from = self.layout.adj[l]
            .iter()
            .filter(|&&m| landmarks.contains(&m) || self.layout.terminals.contains(&m))
            .fold(sparta_drivers::geometry::V2::zeros(), |acc, &m| {
                acc + (self.sites[m].position - site.position).normalize()
            });
        if seen_from.norm() < 1e-9 { site.normal } else { seen_from.y.atan2(seen_from.x) }
    }

    pub fn place(&self, method: Method) -> Result<Vec<usize>, PlaceError> {
        let length = |a: usize, b: usize| (self.sites[a].position - self.sites[b].position).norm();
        self.layout.place(method, &length)
    }

    /// Step 5: for each landmark its neighbours among the landmarks, nearest first.
    pub fn records(&self, landmarks: &[usize]) -> Vec<LandmarkRecord> {
        landmarks
            .iter()
            .map(|&l| {
                let at: P2 = self.sites[l].position;
                let mut neighbors: Vec<(usize, f64, f64)> = landmarks
                    .iter()
                    .enumerate()
                    .filter(|&(_, &m)| m != l && self.layout.adj[l].binary_search(&m).is_ok())
                    .map(|(k, &m)| {
                        let d = self.sites[m].position - at;
                        (k, d.norm(), d.y.atan2(d.x))
                    })
                    .collect();
                neighbors.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
                LandmarkRecord { site: l, neighbors }
            })
            .collect()
    }

    /// The points of interest (indices) a landmark serves: it stands there or is in sight.
    pub fn covered(&self, landmarks: &[usize]) -> Vec<usize> {
        let mask = self.layout.mask(landmarks);
        (0..self.layout.terminals.len())
            .filter(|&k| self.layout.sees(&mask, self.layout.terminals[k]))
            .collect()
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use nalgebra::Isometry2;
    use proptest::prelude::*;
    use sparta_drivers::world::PointOfInterest;

    pub(crate) fn empty_world(w: f64, h: f64) -> World {
        World::room("t", w, h, Isometry2::identity())
    }

    fn layout(n: usize, edges: &[(usize, usize)], terminals: Vec<usize>) -> Layout {
        let mut g = UnGraph::<(), ()>::with_capacity(n, edges.len());
        for _ in 0..n {
            g.add_node(());
        }
        for &(a, b) in edges {
            g.add_edge(petgraph::graph::NodeIndex::new(a), petgraph::graph::NodeIndex::new(b), ());
        }
        Layout::from_graph(&g, terminals)
    }

    const UNIT: &dyn Fn(usize, usize) -> f64 = &|a, b| (a as f64 - b as f64).abs();

    /// The fewest landmarks by trying every set in order of size.
    fn brute_force(l: &Layout) -> Option<usize> {
        let n = l.adj.len();
        (2..=n).find(|&size| {
            (0u32..1 << n).filter(|m| m.count_ones() as usize == size).any(|m| {
                let set: Vec<usize> = (0..n).filter(|&v| m >> v & 1 == 1).collect();
                l.problems(&set).is_empty()
            })
        })
    }

    #[test]
    fn figure_5_16_by_every_method() {
        // V = {s, t, a, b, c, d, e, f, g}; s and t are the points of interest.
        let names = ["s", "t", "a", "b", "c", "d", "e", "f", "g"];
        let id = |n: &str| names.iter().position(|x| *x == n).unwrap();
        let edges: Vec<(usize, usize)> =
            ["sa", "ab", "ac", "bc", "bd", "cf", "ce", "df", "de", "ef", "eg", "gt"]
                .iter()
                .map(|e| (id(&e[..1]), id(&e[1..])))
                .collect();
        let l = layout(9, &edges, vec![id("s"), id("t")]);
        // G′ = s-a-c-e-g-t. Seed cuts it at c (balanced), then a and g: {a, c, g}, joined by e.
        let seed = l.place(Method::Seed, UNIT).unwrap();
        let named = |set: &[usize]| {
            let mut v: Vec<&str> = set.iter().map(|&i| names[i]).collect();
            v.sort_unstable();
            v
        };
        assert!(l.problems(&seed).is_empty(), "{:?}", l.problems(&seed));
        assert_eq!(seed.len(), 4, "{:?}", named(&seed));
        // Exact: a sees s, g sees t, and a-c-e-g joins them: 4 as well.
        let exact = l.place(Method::Exact, UNIT).unwrap();
        assert_eq!(exact.len(), 4, "{:?}", named(&exact));
        assert!(l.problems(&exact).is_empty());
        let approx = l.place(Method::Approx, UNIT).unwrap();
        assert!(l.problems(&approx).is_empty());
        assert_eq!(brute_force(&l), Some(4));
    }

    #[test]
    fn one_point_of_interest_gets_two_landmarks() {
        let l = layout(3, &[(0, 1), (1, 2)], vec![0]);
        for m in [Method::Seed, Method::Exact, Method::Approx] {
            let set = l.place(m, UNIT).unwrap();
            assert_eq!(set.len(), 2, "{m:?}");
            assert!(l.problems(&set).is_empty(), "{m:?}");
        }
    }

    #[test]
    fn impossible_plans_say_why() {
        assert_eq!(
            layout(2, &[(0, 1)], vec![]).place(Method::Exact, UNIT),
            Err(PlaceError::NoPointsOfInterest)
        );
        assert_eq!(
            layout(4, &[(0, 1), (2, 3)], vec![0, 3]).place(Method::Seed, UNIT),
            Err(PlaceError::Apart { a: 0, b: 1 })
        );
        assert_eq!(layout(2, &[], vec![0]).place(Method::Approx, UNIT), Err(PlaceError::Alone { poi: 0 }));
        let many = layout(14, &[], (0..14).collect());
        let star: Vec<(usize, usize)> = (1..14).map(|v| (0, v)).collect();
        let many_star = layout(14, &star, (1..14).collect());
        assert!(matches!(many.place(Method::Exact, UNIT), Err(PlaceError::Apart { .. })));
        assert_eq!(many_star.place(Method::Exact, UNIT), Err(PlaceError::TooLarge { points: 13, limit: 12 }));
        assert_eq!(many_star.place(Method::Approx, UNIT).unwrap().len(), 2);
    }

    fn random_layout() -> impl Strategy<Value = Layout> {
        (4usize..=11)
            .prop_flat_map(|n| {
                let pairs: Vec<(usize, usize)> =
                    (0..n).flat_map(|a| (a + 1..n).map(move |b| (a, b))).collect();
                let m = pairs.len();
                (
                    Just(n),
                    Just(pairs),
                    proptest::collection::vec(proptest::bool::weighted(0.35), m),
                    1usize..=4,
                )
            })
            .prop_filter_map("points of interest must be joinable", |(n, pairs, keep, k)| {
                let edges: Vec<(usize, usize)> =
                    pairs.iter().zip(&keep).filter(|(_, k)| **k).map(|(e, _)| *e).collect();
                let l = layout(n, &edges, (0..k.min(n)).collect());
                l.feasible().ok().map(|_| l)
            })
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 80, ..ProptestConfig::default() })]

        /// On random small instances: exact is the brute-force optimum, every method's answer is
        /// valid, seed never beats exact, approx keeps within its ratio.
        #[test]
        fn exact_is_optimal_and_the_others_valid_and_bounded(l in random_layout()) {
            let best = brute_force(&l).expect("a feasible layout has a placement");
            let exact = l.place(Method::Exact, UNIT).unwrap();
            prop_assert!(l.problems(&exact).is_empty(), "{:?}", l.problems(&exact));
            prop_assert_eq!(exact.len(), best);
            let seed = l.place(Method::Seed, UNIT).unwrap();
            prop_assert!(l.problems(&seed).is_empty(), "seed {:?}: {:?}", seed, l.problems(&seed));
            prop_assert!(seed.len() >= exact.len());
            let approx = l.place(Method::Approx, UNIT).unwrap();
            prop_assert!(l.problems(&approx).is_empty(), "approx {:?}: {:?}", approx, l.problems(&approx));
            prop_assert!(approx.len() as f64 <= approx_ratio(l.terminals.len()) * best as f64);
        }
    }

    #[test]
    fn records_list_neighbours_nearest_first_with_bearings() {
        let mut w = empty_world(10.0, 10.0);
        for (k, (x, y)) in [(1.0, 1.0), (4.0, 1.0), (1.0, 3.0)].into_iter().enumerate() {
            w.points_of_interest.push(PointOfInterest { id: format!("p{k}"), position: P2::new(x, y) });
        }
        let inst = Instance::with_spacing(&w, Sighting { range: 4.0, max_aspect: 1.5 }, f64::INFINITY);
        let all = [0, 1, 2];
        let r = inst.records(&all);
        assert_eq!(r[0].neighbors.iter().map(|n| n.0).collect::<Vec<_>>(), vec![2, 1]);
        assert!((r[0].neighbors[0].1 - 2.0).abs() < 1e-12);
        assert!((r[0].neighbors[0].2 - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert!((r[0].neighbors[1].2).abs() < 1e-12);
        // p1 and p2 are √13 ≈ 3.61 m apart: in range.
        assert_eq!(r[1].neighbors.len(), 2);
        assert_eq!(inst.covered(&[0, 1]), vec![0, 1, 2]);
    }
}
