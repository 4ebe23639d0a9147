//! Candidate landmark sites (SPEC §4 "Landmark placement", step 1): the points of interest, and
//! every convex vertex of the known obstacles, offset outward so a landmark there sits in free
//! space just off the obstacle's corner, its face looking out along the corner's bisector.
//!
//! Beyond SPEC: a corridor has no convex corner along its walls, so a leg longer than the
//! detection range would have no site to bridge it (`l_corridor`'s second leg is 5.6 m between
//! corners at a 4 m range); and a disk on a corner's bisector shows its face to neither side of
//! the corner. Face sites fill that in: points along every wall and obstacle face, from
//! [`FACE_END_M`] inside each end and no more than a given spacing apart, just off the face and
//! looking out of it.

use sparta_drivers::geometry::{P2, Polygon, Shape, V2};
use sparta_drivers::world::World;

/// How far outside its corner a vertex site sits, metres.
pub const OFFSET_M: f64 = 0.1;
/// Face sites start this far from a face's ends (a landmark's radius and a little), metres.
pub const FACE_END_M: f64 = 0.3;
/// A circle becomes this many corners (a circumscribed regular polygon).
pub const CIRCLE_CORNERS: usize = 8;
/// A site closer than this to a wall or an obstacle is dropped (it would be inside something
/// once the landmark's own thickness is counted), metres.
const MIN_FREE_M: f64 = 0.05;

/// Where a site came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SiteKind {
    /// The point of interest with this index in the world.
    PointOfInterest(usize),
    /// Corner `corner` of known obstacle `obstacle` (in the world's `obstacles` order).
    Corner { obstacle: usize, corner: usize },
    /// A point along edge `edge` of known obstacle `obstacle`, or of the walls (`None`).
    Face { obstacle: Option<usize>, edge: usize },
}

/// A place a landmark may go.
#[derive(Debug, Clone, PartialEq)]
pub struct Site {
    pub position: P2,
    /// Heading of the face normal (radians): out of the corner, or, at a point of interest, away
    /// from the nearest surface.
    pub normal: f64,
    pub kind: SiteKind,
}

/// The candidate sites of `world`: its points of interest first (site `k` is point of interest
/// `k`), then the convex corners of its known obstacles that lie in free space, then face sites
/// at most `spacing` apart (none with `spacing` = ∞). Unknown and moving obstacles are not on the
/// floor plan and play no part.
pub fn candidate_sites(world: &World, spacing: f64) -> Vec<Site> {
    let mut sites: Vec<Site> = world
        .points_of_interest
        .iter()
        .enumerate()
        .map(|(k, p)| Site {
            position: p.position,
            normal: away_from_nearest_surface(world, p.position),
            kind: SiteKind::PointOfInterest(k),
        })
        .collect();
    for (o, shape) in world.obstacles.iter().enumerate() {
        let outline = shape.to_polygon(CIRCLE_CORNERS);
        for (corner, (at, out)) in convex_corners(&outline).into_iter().enumerate() {
            let position = at + out * OFFSET_M;
            if free(world, position) {
                let normal = out.y.atan2(out.x);
                sites.push(Site { position, normal, kind: SiteKind::Corner { obstacle: o, corner } });
            }
        }
    }
    let walls = world.walls();
    let faces = world
        .obstacles
        .iter()
        .enumerate()
        .map(|(o, shape)| (Some(o), shape.to_polygon(CIRCLE_CORNERS), 1.0))
        .chain(std::iter::once((None, walls, -1.0)));
    for (owner, poly, side) in faces {
        let turn = poly.signed_area2().signum() * side;
        for (edge, (a, b)) in poly.edges().enumerate() {
            let e = b - a;
            let len = e.norm();
            if !(len >= 2.0 * FACE_END_M) {
                continue;
            }
            // Out of the face: right of the edge for a counter-clockwise obstacle.
            let out = V2::new(e.y, -e.x) / len * turn;
            let usable = len - 2.0 * FACE_END_M;
            let gaps = if usable > 0.0 && spacing.is_finite() {
                (usable / spacing).ceil().max(1.0) as usize
            } else {
                1
            };
            if !spacing.is_finite() {
                continue;
            }
            for k in 0..=gaps {
                let along = FACE_END_M + usable * k as f64 / gaps as f64;
                let position = a + e * (along / len) + out * OFFSET_M;
                if free(world, position) {
                    let kind = SiteKind::Face { obstacle: owner, edge };
                    sites.push(Site { position, normal: out.y.atan2(out.x), kind });
                }
            }
        }
    }
    sites
}

/// The convex corners of `poly` (either winding), each with the unit vector out of the polygon
/// along the corner's bisector.
pub fn convex_corners(poly: &Polygon) -> Vec<(P2, V2)> {
    let v = &poly.vertices;
    let n = v.len();
    let turn = poly.signed_area2().signum();
    let mut out = vec![];
    for i in 0..n {
        let (prev, at, next) = (v[(i + n - 1) % n], v[i], v[(i + 1) % n]);
        let (a, b) = (prev - at, next - at);
        if a.norm() < 1e-12 || b.norm() < 1e-12 {
            continue;
        }
        // Convex where the boundary turns the polygon's own way.
        let cross = (at - prev).x * (next - at).y - (at - prev).y * (next - at).x;
        if cross * turn <= 1e-12 {
            continue;
        }
        let inward = a.normalize() + b.normalize();
        if inward.norm() < 1e-12 {
            continue;
        }
        out.push((at, -inward.normalize()));
    }
    out
}

/// Whether `p` is inside the walls and clear of every known obstacle by [`MIN_FREE_M`].
fn free(world: &World, p: P2) -> bool {
    let inside = p.x >= world.min.x + MIN_FREE_M
        && p.y >= world.min.y + MIN_FREE_M
        && p.x <= world.max.x - MIN_FREE_M
        && p.y <= world.max.y - MIN_FREE_M;
    inside && world.obstacles.iter().all(|s| s.distance(p) >= MIN_FREE_M)
}

/// The heading pointing away from the wall or known obstacle nearest to `p`.
fn away_from_nearest_surface(world: &World, p: P2) -> f64 {
    let walls = [
        (p.x - world.min.x, V2::new(1.0, 0.0)),
        (world.max.x - p.x, V2::new(-1.0, 0.0)),
        (p.y - world.min.y, V2::new(0.0, 1.0)),
        (world.max.y - p.y, V2::new(0.0, -1.0)),
    ];
    let mut best =
        walls.into_iter().fold((f64::INFINITY, V2::new(1.0, 0.0)), |b, w| if w.0 < b.0 { w } else { b });
    for s in &world.obstacles {
        let d = s.distance(p);
        if d < best.0 && d > 1e-9 {
            best = (d, (p - nearest_point(s, p)).normalize());
        }
    }
    best.1.y.atan2(best.1.x)
}

/// The point of `shape`'s outline nearest to `p` (outside it).
fn nearest_point(shape: &Shape, p: P2) -> P2 {
    match shape {
        Shape::Circle(c) => c.center + (p - c.center).normalize() * c.radius,
        Shape::Polygon(poly) => poly
            .edges()
            .map(|(a, b)| {
                let e = b - a;
                let t = ((p - a).dot(&e) / e.norm_squared().max(1e-18)).clamp(0.0, 1.0);
                a + e * t
            })
            .min_by(|x, y| (x - p).norm().total_cmp(&(y - p).norm()))
            .unwrap_or(p),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(cw: bool) -> Polygon {
        let mut v = vec![P2::new(0.0, 0.0), P2::new(1.0, 0.0), P2::new(1.0, 1.0), P2::new(0.0, 1.0)];
        if cw {
            v.reverse();
        }
        Polygon { vertices: v }
    }

    #[test]
    fn a_square_has_four_convex_corners_pointing_out_diagonally_in_either_winding() {
        for cw in [false, true] {
            let c = convex_corners(&square(cw));
            assert_eq!(c.len(), 4);
            for (at, out) in c {
                let expect = (at - P2::new(0.5, 0.5)).normalize();
                assert!((out - expect).norm() < 1e-12, "{at} {out}");
            }
        }
    }

    #[test]
    fn faces_get_sites_at_most_the_spacing_apart_facing_out() {
        let mut w = crate::placement::tests::empty_world(10.0, 4.0);
        w.obstacles.push(Shape::Polygon(square(true)));
        let sites = candidate_sites(&w, 3.0);
        let faces: Vec<&Site> = sites.iter().filter(|s| matches!(s.kind, SiteKind::Face { .. })).collect();
        // Each face from 0.3 m inside its ends, at most 3 m apart: the 1 m box's faces get their
        // two ends (0.4 m apart); the 10 m walls 9.4 m in 4 gaps (5 sites); the 4 m walls 3.4 m
        // in 2 gaps (3 sites). The box sits in the room's corner: its south and west faces and
        // the wall sites behind it are not in free space, nor is its corner at the origin.
        let south: Vec<&&Site> = faces.iter().filter(|s| (s.position.y - OFFSET_M).abs() < 1e-9).collect();
        let xs: Vec<f64> = south.iter().map(|s| s.position.x).collect();
        assert_eq!(xs.len(), 4);
        assert!(xs.iter().zip([2.65, 5.0, 7.35, 9.7]).all(|(x, e)| (x - e).abs() < 1e-9), "{xs:?}");
        assert!(south.iter().all(|s| (s.normal - std::f64::consts::FRAC_PI_2).abs() < 1e-9));
        let on_box =
            faces.iter().filter(|s| matches!(s.kind, SiteKind::Face { obstacle: Some(0), .. })).count();
        assert_eq!(on_box, 4);
        assert_eq!(faces.len(), 4 + 4 + 5 + 3 + 2);
        let corners = sites.iter().filter(|s| matches!(s.kind, SiteKind::Corner { .. })).count();
        assert_eq!(corners, 1);
        assert_eq!(candidate_sites(&w, f64::INFINITY).len(), 1);
    }

    #[test]
    fn the_reflex_corner_of_an_l_is_not_a_site() {
        let l = Polygon {
            vertices: vec![
                P2::new(0.0, 0.0),
                P2::new(2.0, 0.0),
                P2::new(2.0, 1.0),
                P2::new(1.0, 1.0),
                P2::new(1.0, 2.0),
                P2::new(0.0, 2.0),
            ],
        };
        let corners: Vec<P2> = convex_corners(&l).into_iter().map(|c| c.0).collect();
        assert_eq!(corners.len(), 5);
        assert!(!corners.contains(&P2::new(1.0, 1.0)));
    }
}
