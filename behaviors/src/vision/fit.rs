//! Least-squares refinement of a Hough peak: the axis-aligned ellipse that best fits the edge
//! pixels near it (Gauss–Newton on the Sampson distance, Huber-weighted), with its centre free
//! to leave the horizon row by a few pixels (a slightly tilted camera).

use nalgebra::{Matrix4, Vector4};

use super::Ellipse;
use super::edges::EdgePixel;

/// Sampson distance of an image point from the ellipse, pixels: F/|∇F| with
/// F = ((x − x0)/a)² + ((y − y0)/b)² − 1 — the first-order geometric distance, positive
/// outside.
pub fn sampson(e: &Ellipse, x: f64, y: f64) -> f64 {
    let (u, v) = ((x - e.x0) / e.a, (y - e.y0) / e.b);
    let f = u * u + v * v - 1.0;
    let (fx, fy) = (2.0 * u / e.a, 2.0 * v / e.b);
    f / (fx * fx + fy * fy).sqrt().max(1e-9)
}

/// The edge pixels (indices into `edges`) within `gate` pixels of `e` whose gradient points out
/// of it (the disk is dark) within `max_angle` radians of the ellipse's normal.
pub fn inliers(edges: &[EdgePixel], e: &Ellipse, gate: f64, max_angle: f64) -> Vec<usize> {
    let cos_min = max_angle.cos();
    edges
        .iter()
        .enumerate()
        .filter(|(_, p)| {
            let (x, y) = (p.x as f64, p.y as f64);
            if sampson(e, x, y).abs() > gate {
                return false;
            }
            let (nx, ny) = ((x - e.x0) / (e.a * e.a), (y - e.y0) / (e.b * e.b));
            let (gx, gy) = (p.gx as f64, p.gy as f64);
            let dot = nx * gx + ny * gy;
            dot > cos_min * (nx.hypot(ny) * gx.hypot(gy))
        })
        .map(|(i, _)| i)
        .collect()
}

/// Refine `start` on the edge pixels near it: `rounds` rounds of choosing inliers (gates
/// narrowing from `gate` to a pixel) and Gauss–Newton steps. The centre row may move at most
/// `max_tilt` px from `start.y0`. `None` when fewer than `min_inliers` support it or the fit
/// degenerates.
pub fn refine(
    edges: &[EdgePixel],
    start: &Ellipse,
    gate: f64,
    max_tilt: f64,
    min_inliers: usize,
) -> Option<(Ellipse, Vec<usize>)> {
    let mut e = *start;
    let mut used = Vec::new();
    for gate in [gate, (gate * 0.5).max(1.0), 1.0, 1.0] {
        used = inliers(edges, &e, gate, 35f64.to_radians());
        if used.len() < min_inliers {
            return None;
        }
        for _ in 0..4 {
            e = gauss_newton_step(edges, &used, &e, max_tilt <= 0.0)?;
            e.y0 = e.y0.clamp(start.y0 - max_tilt, start.y0 + max_tilt);
        }
    }
    (e.a > 1.0 && e.b > 1.0).then_some((e, used))
}

/// Root-mean-square Sampson distance of the edge pixels `used` from `e`, pixels.
pub fn rms(edges: &[EdgePixel], used: &[usize], e: &Ellipse) -> f64 {
    let sum: f64 = used.iter().map(|&i| sampson(e, edges[i].x as f64, edges[i].y as f64).powi(2)).sum();
    (sum / used.len().max(1) as f64).sqrt()
}

/// [`refine`] on the horizon row and with the centre free to move up to `max_tilt` px off it;
/// the tilted fit is taken only when it fits clearly better (RMS distance down by a fifth),
/// since a short arc (a disk mostly hidden) lets the centre row and b trade for each other.
pub fn refine_tilt_tolerant(
    edges: &[EdgePixel],
    start: &Ellipse,
    gate: f64,
    max_tilt: f64,
    min_inliers: usize,
) -> Option<(Ellipse, Vec<usize>)> {
    let level = refine(edges, start, gate, 0.0, min_inliers);
    if max_tilt <= 0.0 {
        return level;
    }
    let tilted = refine(edges, start, gate, max_tilt, min_inliers);
    match (level, tilted) {
        (Some(l), Some(t)) => {
            let (rl, rt) = (rms(edges, &l.1, &l.0), rms(edges, &t.1, &t.0));
            if rt < 0.8 * rl && t.1.len() + 2 >= l.1.len() { Some(t) } else { Some(l) }
        }
        (l, t) => l.or(t),
    }
}

/// One Huber-weighted Gauss–Newton step on (x0, y0, a, b), or on (x0, a, b) with `fix_y0`.
fn gauss_newton_step(edges: &[EdgePixel], used: &[usize], e: &Ellipse, fix_y0: bool) -> Option<Ellipse> {
    const HUBER: f64 = 0.5;
    let params = |e: &Ellipse| Vector4::new(e.x0, e.y0, e.a, e.b);
    let from = |p: &Vector4<f64>| Ellipse { x0: p[0], y0: p[1], a: p[2], b: p[3] };
    let p0 = params(e);
    let mut jtj = Matrix4::<f64>::zeros();
    let mut jtr = Vector4::<f64>::zeros();
    let h = 1e-4;
    for &i in used {
        let (x, y) = (edges[i].x as f64, edges[i].y as f64);
        let r = sampson(e, x, y);
        let mut j = Vector4::zeros();
        for k in 0..4 {
            let mut p = p0;
            p[k] += h;
            j[k] = (sampson(&from(&p), x, y) - r) / h;
        }
        if fix_y0 {
            j[1] = 0.0;
        }
        let w = if r.abs() <= HUBER { 1.0 } else { HUBER / r.abs() };
        jtj += j * j.transpose() * w;
        jtr += j * (r * w);
    }
    if fix_y0 {
        jtj[(1, 1)] = 1.0;
    }
    let step = jtj.try_inverse()? * jtr;
    let p = p0 - step;
    p.iter().all(|v| v.is_finite()).then(|| from(&p))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn points_on(e: &Ellipse, n: usize, from: f64, to: f64) -> Vec<EdgePixel> {
        (0..n)
            .map(|k| {
                let t = from + (to - from) * k as f64 / (n - 1) as f64;
                let (x, y) = (e.x0 + e.a * t.cos(), e.y0 + e.b * t.sin());
                // Gradient along the outward normal.
                let (gx, gy) = (t.cos() / e.a * 1000.0, t.sin() / e.b * 1000.0);
                EdgePixel {
                    px: x as u32,
                    py: y as u32,
                    x: x as f32,
                    y: y as f32,
                    gx: gx as f32,
                    gy: gy as f32,
                }
            })
            .collect()
    }

    #[test]
    fn sampson_distance_by_hand() {
        let e = Ellipse { x0: 0.0, y0: 0.0, a: 10.0, b: 20.0 };
        // On the x axis 1 px outside: F = 1.21 − 1 = 0.21, ∇F = 2·1.1/10 = 0.22: 0.9545 px.
        assert!((sampson(&e, 11.0, 0.0) - 0.21 / 0.22).abs() < 1e-12);
        assert_eq!(sampson(&e, 0.0, 20.0), 0.0);
        assert!(sampson(&e, 0.0, 19.0) < 0.0);
    }

    #[test]
    fn refinement_recovers_an_ellipse_from_a_partial_arc_and_a_tilt() {
        let truth = Ellipse { x0: 200.3, y0: 241.7, a: 55.2, b: 80.9 };
        // The top third only, plus clutter far away.
        let mut pts = points_on(&truth, 120, -2.6, -0.5);
        pts.extend(points_on(&Ellipse { x0: 400.0, ..truth }, 50, 0.0, 6.0));
        let start = Ellipse { x0: 202.0, y0: 239.5, a: 57.0, b: 79.0 };
        let (e, used) = refine(&pts, &start, 4.0, 4.0, 20).unwrap();
        assert_eq!(used.len(), 120);
        assert!((e.x0 - truth.x0).abs() < 1e-3 && (e.y0 - truth.y0).abs() < 1e-3, "{e:?}");
        assert!((e.a - truth.a).abs() < 1e-3 && (e.b - truth.b).abs() < 1e-3, "{e:?}");
    }

    #[test]
    fn the_wrong_polarity_is_not_an_inlier() {
        let e = Ellipse { x0: 0.0, y0: 0.0, a: 10.0, b: 20.0 };
        let mut pts = points_on(&e, 10, 0.0, 6.0);
        for p in &mut pts {
            p.gx = -p.gx;
            p.gy = -p.gy;
        }
        assert!(inliers(&pts, &e, 2.0, 0.6).is_empty());
        assert!(refine(&pts, &e, 2.0, 4.0, 5).is_none());
    }
}
