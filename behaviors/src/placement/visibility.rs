//! The visibility graph (SPEC §4 "Landmark placement", step 2) over the candidate sites: an edge
//! where the segment between two sites is clear of every known obstacle's interior and no longer
//! than the landmark detection range, and — beyond SPEC — where a landmark on a corner or a face
//! would show its face to the other end: the line leaves it within `max_aspect` of its normal (a
//! disk seen edge-on or from behind cannot be measured). A landmark at a point of interest stands
//! free and may face either way.
//!
//! Construction: the direct check of every pair of sites — distance first, then the facing test,
//! then the segment against every obstacle (a bounding-box test, then its edges) — O(n² + p m) for
//! n sites, p pairs within range and m obstacle edges. On `sparta bench`'s 300-corner rack
//! warehouse (1158 sites, 300 edges) sites, graph and the approx method together take about
//! 12 ms (`place_approx_ms`). The n² pair loop is what stops being fine, somewhere past 10⁴ sites
//! (10⁸ distance tests); a grid of buckets by range, or a rotational sweep, would replace it.

use petgraph::graph::{NodeIndex, UnGraph};
use sparta_drivers::geometry::{P2, Polygon, Shape, distance_to_segment, segments_intersect};
use sparta_drivers::world::World;

use super::sites::{Site, SiteKind};

/// When two sites see each other.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sighting {
    /// Landmark detection range, metres.
    pub range: f64,
    /// Largest aspect angle (between a landmark's normal and the line to the viewer), radians.
    pub max_aspect: f64,
}

impl Sighting {
    /// Whether `from` shows its face along the direction to `to`.
    fn faces(&self, from: &Site, to: &Site) -> bool {
        if matches!(from.kind, SiteKind::PointOfInterest(_)) {
            return true;
        }
        let d = to.position - from.position;
        let n = sparta_drivers::geometry::V2::new(from.normal.cos(), from.normal.sin());
        d.dot(&n) > d.norm() * self.max_aspect.cos() + 1e-12
    }
}

/// An obstacle prepared for line-of-sight tests.
enum Blocker {
    Polygon { poly: Polygon, lo: P2, hi: P2 },
    Circle { center: P2, radius: f64 },
}

/// Line-of-sight tests against a world's known obstacles.
pub struct Sight {
    blockers: Vec<Blocker>,
}

impl Sight {
    pub fn new(world: &World) -> Self {
        let blockers = world
            .obstacles
            .iter()
            .map(|s| match s {
                Shape::Circle(c) => Blocker::Circle { center: c.center, radius: c.radius },
                Shape::Polygon(p) => {
                    let lo = p.vertices.iter().fold(P2::new(f64::INFINITY, f64::INFINITY), |a, v| {
                        P2::new(a.x.min(v.x), a.y.min(v.y))
                    });
                    let hi = p.vertices.iter().fold(P2::new(f64::NEG_INFINITY, f64::NEG_INFINITY), |a, v| {
                        P2::new(a.x.max(v.x), a.y.max(v.y))
                    });
                    Blocker::Polygon { poly: p.clone(), lo, hi }
                }
            })
            .collect();
        Self { blockers }
    }

    /// Whether the segment `ab` keeps out of every obstacle. Touching an outline counts as
    /// blocked: a sight line grazing a corner is not one to rely on.
    pub fn clear(&self, a: P2, b: P2) -> bool {
        self.blockers.iter().all(|o| match o {
            Blocker::Circle { center, radius } => distance_to_segment(*center, a, b) > *radius,
            Blocker::Polygon { poly, lo, hi } => {
                let outside_box =
                    a.x.max(b.x) < lo.x || a.x.min(b.x) > hi.x || a.y.max(b.y) < lo.y || a.y.min(b.y) > hi.y;
                outside_box
                    || (!poly.edges().any(|(c, d)| segments_intersect(a, b, c, d))
                        && !poly.contains(nalgebra::center(&a, &b)))
            }
        })
    }
}

/// The visibility graph: node `i` is site `i`; an edge's weight is its length, metres.
pub fn visibility_graph(world: &World, sites: &[Site], sighting: Sighting) -> UnGraph<(), f64> {
    let sight = Sight::new(world);
    let mut g = UnGraph::with_capacity(sites.len(), 4 * sites.len());
    for _ in sites {
        g.add_node(());
    }
    for i in 0..sites.len() {
        for j in i + 1..sites.len() {
            let (a, b) = (sites[i].position, sites[j].position);
            let d = (b - a).norm();
            let facing = sighting.faces(&sites[i], &sites[j]) && sighting.faces(&sites[j], &sites[i]);
            if d <= sighting.range && facing && sight.clear(a, b) {
                g.add_edge(NodeIndex::new(i), NodeIndex::new(j), d);
            }
        }
    }
    g
}

#[cfg(test)]
mod tests {
    use super::*;
    use sparta_drivers::geometry::Circle;

    fn world(obstacles: Vec<Shape>) -> World {
        let mut w = crate::placement::tests::empty_world(10.0, 10.0);
        w.obstacles = obstacles;
        w
    }

    #[test]
    fn a_box_blocks_the_line_through_it_and_not_the_line_beside_it() {
        let boxed = Shape::Polygon(Polygon {
            vertices: vec![P2::new(4.0, 4.0), P2::new(6.0, 4.0), P2::new(6.0, 6.0), P2::new(4.0, 6.0)],
        });
        let s = Sight::new(&world(vec![boxed]));
        assert!(!s.clear(P2::new(1.0, 5.0), P2::new(9.0, 5.0)));
        assert!(s.clear(P2::new(1.0, 6.5), P2::new(9.0, 6.5)));
        // Grazing the corner exactly counts as blocked.
        assert!(!s.clear(P2::new(2.0, 2.0), P2::new(4.0, 4.0)));
        // A diagonal between two corners runs through the inside.
        assert!(!s.clear(P2::new(4.0, 4.0), P2::new(6.0, 6.0)));
    }

    #[test]
    fn a_circle_blocks_within_its_radius() {
        let s = Sight::new(&world(vec![Shape::Circle(Circle { center: P2::new(5.0, 5.0), radius: 0.5 })]));
        assert!(!s.clear(P2::new(1.0, 5.4), P2::new(9.0, 5.4)));
        assert!(s.clear(P2::new(1.0, 5.6), P2::new(9.0, 5.6)));
    }

    #[test]
    fn edges_need_sight_and_range() {
        let w = world(vec![]);
        let site = |x: f64, y: f64| Site {
            position: P2::new(x, y),
            normal: 0.0,
            kind: crate::placement::SiteKind::PointOfInterest(0),
        };
        let wide = Sighting { range: 4.0, max_aspect: std::f64::consts::FRAC_PI_2 };
        let g = visibility_graph(&w, &[site(1.0, 1.0), site(4.0, 1.0), site(8.5, 1.0)], wide);
        assert_eq!(g.edge_count(), 1);
        assert_eq!(*g.edge_weights().next().unwrap(), 3.0);
        // A wall landmark facing north (+y) at (5, 0.1): seen from (5, 3) head-on, from (8, 1)
        // at 73° — within 90°, not within 60° — and never from behind.
        let wall = Site {
            position: P2::new(5.0, 0.1),
            normal: std::f64::consts::FRAC_PI_2,
            kind: crate::placement::SiteKind::Face { obstacle: None, edge: 0 },
        };
        let sites = [wall, site(5.0, 3.0), site(8.0, 1.0)];
        assert_eq!(visibility_graph(&w, &sites, wide).edge_count(), 3);
        let narrow = Sighting { max_aspect: 60f64.to_radians(), ..wide };
        assert_eq!(visibility_graph(&w, &sites, narrow).edge_count(), 2);
    }
}
