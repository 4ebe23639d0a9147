//! Plane geometry for the simulator and the world model: shapes, rays, distances.
//!
//! Positions are `Point2<f64>` in metres in the world frame; directions are unit `Vector2`s.

use nalgebra::{Point2, Vector2};

/// A position in the world frame, metres.
pub type P2 = Point2<f64>;
/// A displacement or direction, metres.
pub type V2 = Vector2<f64>;

/// A simple polygon (no self-intersection), either winding.
#[derive(Debug, Clone, PartialEq)]
pub struct Polygon {
    pub vertices: Vec<P2>,
}

/// A disc.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Circle {
    pub center: P2,
    pub radius: f64,
}

/// An obstacle outline.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    Polygon(Polygon),
    Circle(Circle),
}

/// Where a ray meets a shape.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    /// Distance from the ray origin, metres.
    pub distance: f64,
    /// Outward unit normal of the surface at the hit.
    pub normal: V2,
}

impl Polygon {
    /// The axis-aligned rectangle from corner `min` to corner `max`, counter-clockwise from
    /// `min`.
    pub fn rectangle(min: P2, max: P2) -> Self {
        Polygon { vertices: vec![min, P2::new(max.x, min.y), max, P2::new(min.x, max.y)] }
    }

    /// The polygon's edges as (start, end) pairs, closing back to the first vertex.
    pub fn edges(&self) -> impl Iterator<Item = (P2, P2)> + '_ {
        let n = self.vertices.len();
        (0..n).map(move |i| (self.vertices[i], self.vertices[(i + 1) % n]))
    }

    /// Twice the signed area (positive for counter-clockwise).
    pub fn signed_area2(&self) -> f64 {
        self.edges().map(|(a, b)| a.x * b.y - b.x * a.y).sum()
    }

    /// Whether no two non-adjacent edges touch and no edge has zero length.
    pub fn is_simple(&self) -> bool {
        let n = self.vertices.len();
        if n < 3 || self.signed_area2().abs() < 1e-12 {
            return false;
        }
        let edges: Vec<(P2, P2)> = self.edges().collect();
        for i in 0..n {
            if (edges[i].1 - edges[i].0).norm() < 1e-12 {
                return false;
            }
            for j in i + 1..n {
                let adjacent = j == i + 1 || (i == 0 && j == n - 1);
                if !adjacent && segments_intersect(edges[i].0, edges[i].1, edges[j].0, edges[j].1) {
                    return false;
                }
            }
        }
        true
    }

    /// Whether `p` lies inside (even-odd rule; points on the boundary count as inside).
    pub fn contains(&self, p: P2) -> bool {
        if self.edges().any(|(a, b)| distance_to_segment(p, a, b) < 1e-12) {
            return true;
        }
        let mut inside = false;
        for (a, b) in self.edges() {
            if (a.y > p.y) != (b.y > p.y) {
                let x = a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y);
                if x > p.x {
                    inside = !inside;
                }
            }
        }
        inside
    }
}

impl Shape {
    /// The first point where the ray from `origin` along unit `dir` meets the outline, if any.
    /// A ray starting inside a shape hits its boundary from within.
    pub fn ray(&self, origin: P2, dir: V2) -> Option<Hit> {
        match self {
            Shape::Circle(c) => ray_circle(origin, dir, c),
            Shape::Polygon(poly) => {
                let mut best: Option<Hit> = None;
                let ccw = poly.signed_area2() > 0.0;
                for (a, b) in poly.edges() {
                    if let Some(t) = ray_segment(origin, dir, a, b)
                        && best.is_none_or(|h| t < h.distance)
                    {
                        let e = b - a;
                        // Outward normal: right of the edge for counter-clockwise polygons.
                        let n = if ccw { V2::new(e.y, -e.x) } else { V2::new(-e.y, e.x) };
                        best = Some(Hit { distance: t, normal: n.normalize() });
                    }
                }
                best
            }
        }
    }

    /// Distance from `p` to the shape (0 inside).
    pub fn distance(&self, p: P2) -> f64 {
        match self {
            Shape::Circle(c) => ((p - c.center).norm() - c.radius).max(0.0),
            Shape::Polygon(poly) => {
                if poly.contains(p) {
                    0.0
                } else {
                    poly.edges().map(|(a, b)| distance_to_segment(p, a, b)).fold(f64::INFINITY, f64::min)
                }
            }
        }
    }

    /// Whether `p` is inside or on the shape.
    pub fn contains(&self, p: P2) -> bool {
        match self {
            Shape::Circle(c) => (p - c.center).norm() <= c.radius,
            Shape::Polygon(poly) => poly.contains(p),
        }
    }

    /// The shape moved by `v`.
    pub fn translated(&self, v: V2) -> Shape {
        match self {
            Shape::Circle(c) => Shape::Circle(Circle { center: c.center + v, radius: c.radius }),
            Shape::Polygon(p) => {
                Shape::Polygon(Polygon { vertices: p.vertices.iter().map(|q| q + v).collect() })
            }
        }
    }

    /// A reference point: the circle's centre or the polygon's vertex mean.
    pub fn anchor(&self) -> P2 {
        match self {
            Shape::Circle(c) => c.center,
            Shape::Polygon(p) => {
                let n = p.vertices.len().max(1) as f64;
                let sum = p.vertices.iter().fold(V2::zeros(), |acc, q| acc + q.coords);
                P2::from(sum / n)
            }
        }
    }

    /// The shape as a polygon: circles become regular `n`-gons circumscribing the circle.
    pub fn to_polygon(&self, n: usize) -> Polygon {
        match self {
            Shape::Polygon(p) => p.clone(),
            Shape::Circle(c) => {
                let n = n.max(3);
                let r = c.radius / (std::f64::consts::PI / n as f64).cos();
                Polygon {
                    vertices: (0..n)
                        .map(|i| {
                            let a = 2.0 * std::f64::consts::PI * i as f64 / n as f64;
                            c.center + V2::new(r * a.cos(), r * a.sin())
                        })
                        .collect(),
                }
            }
        }
    }
}

/// Distance along unit `dir` from `origin` to the circle's boundary (the far side when inside).
fn ray_circle(origin: P2, dir: V2, c: &Circle) -> Option<Hit> {
    let oc = origin - c.center;
    let b = oc.dot(&dir);
    let cc = oc.norm_squared() - c.radius * c.radius;
    let disc = b * b - cc;
    if disc < 0.0 {
        return None;
    }
    let s = disc.sqrt();
    let t = if -b - s >= 0.0 { -b - s } else { -b + s };
    if t < 0.0 {
        return None;
    }
    let p = origin + dir * t;
    Some(Hit { distance: t, normal: (p - c.center) / c.radius })
}

/// Distance along unit `dir` from `origin` to segment `ab`, if the ray meets it.
pub fn ray_segment(origin: P2, dir: V2, a: P2, b: P2) -> Option<f64> {
    let e = b - a;
    let denom = cross(dir, e);
    if denom.abs() < 1e-15 {
        return None;
    }
    let w = a - origin;
    let t = cross(w, e) / denom;
    let u = cross(w, dir) / denom;
    (t >= 0.0 && (-1e-12..=1.0 + 1e-12).contains(&u)).then_some(t)
}

/// The z component of the cross product.
pub fn cross(a: V2, b: V2) -> f64 {
    a.x * b.y - a.y * b.x
}

/// Distance from `p` to segment `ab`.
pub fn distance_to_segment(p: P2, a: P2, b: P2) -> f64 {
    let e = b - a;
    let len2 = e.norm_squared();
    if len2 == 0.0 {
        return (p - a).norm();
    }
    let t = ((p - a).dot(&e) / len2).clamp(0.0, 1.0);
    (p - (a + e * t)).norm()
}

/// Whether segments `ab` and `cd` share a point.
pub fn segments_intersect(a: P2, b: P2, c: P2, d: P2) -> bool {
    let d1 = cross(b - a, c - a);
    let d2 = cross(b - a, d - a);
    let d3 = cross(d - c, a - c);
    let d4 = cross(d - c, b - c);
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    let on = |p: P2, q: P2, r: P2| distance_to_segment(r, p, q) < 1e-12;
    on(a, b, c) || on(a, b, d) || on(c, d, a) || on(c, d, b)
}

/// Wrap an angle to (−π, π].
pub fn wrap_angle(a: f64) -> f64 {
    let two_pi = 2.0 * std::f64::consts::PI;
    let mut x = (a + std::f64::consts::PI).rem_euclid(two_pi) - std::f64::consts::PI;
    if x <= -std::f64::consts::PI {
        x += two_pi;
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square() -> Shape {
        Shape::Polygon(Polygon {
            vertices: vec![P2::new(0.0, 0.0), P2::new(1.0, 0.0), P2::new(1.0, 1.0), P2::new(0.0, 1.0)],
        })
    }

    #[test]
    fn ray_meets_a_square_face_with_its_outward_normal() {
        let h = square().ray(P2::new(-2.0, 0.5), V2::new(1.0, 0.0)).unwrap();
        assert!((h.distance - 2.0).abs() < 1e-12);
        assert!((h.normal - V2::new(-1.0, 0.0)).norm() < 1e-12);
    }

    #[test]
    fn ray_meets_a_circle_at_hand_computed_distance() {
        let c = Shape::Circle(Circle { center: P2::new(5.0, 0.0), radius: 1.0 });
        let h = c.ray(P2::origin(), V2::new(1.0, 0.0)).unwrap();
        assert!((h.distance - 4.0).abs() < 1e-12);
        // 30° off axis: distance = 5 cos30 − sqrt(1 − (5 sin30)²) has no solution (5 sin30 = 2.5 > 1).
        let a = 30f64.to_radians();
        assert!(c.ray(P2::origin(), V2::new(a.cos(), a.sin())).is_none());
    }

    #[test]
    fn simple_and_self_intersecting_polygons() {
        let Shape::Polygon(sq) = square() else { unreachable!() };
        assert!(sq.is_simple());
        let bow = Polygon {
            vertices: vec![P2::new(0.0, 0.0), P2::new(1.0, 1.0), P2::new(1.0, 0.0), P2::new(0.0, 1.0)],
        };
        assert!(!bow.is_simple());
    }

    #[test]
    fn distance_and_containment() {
        let s = square();
        assert_eq!(s.distance(P2::new(0.5, 0.5)), 0.0);
        assert!((s.distance(P2::new(2.0, 0.5)) - 1.0).abs() < 1e-12);
        assert!(s.contains(P2::new(1.0, 0.5)));
        assert!(!s.contains(P2::new(1.1, 0.5)));
    }

    #[test]
    fn wrap_angle_stays_in_range() {
        assert!((wrap_angle(3.0 * std::f64::consts::PI) - std::f64::consts::PI).abs() < 1e-12);
        assert!((wrap_angle(-0.5) + 0.5).abs() < 1e-12);
    }
}
