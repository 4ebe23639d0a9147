//! The tangent at an edge pixel by LSSD line fitting (eq. 5.7–5.12): the line through the pixel
//! that minimises the sum of squared distances to the edge pixels of its 5×5 window.

use super::edges::{EdgePixel, Gradients};

/// A tangent direction: a unit vector (`dx`, `dy`) in image axes (y downwards), defined up to
/// sign. The slope s = dy/dx is infinite for a vertical tangent, so the direction is what is
/// kept.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tangent {
    pub dx: f64,
    pub dy: f64,
}

impl Tangent {
    /// The slope s = dy/dx (image axes); `None` for a vertical tangent.
    pub fn slope(&self) -> Option<f64> {
        (self.dx.abs() > 1e-12).then(|| self.dy / self.dx)
    }
}

/// The LSSD slope from the window sums α = Σ xᵢyᵢ and β = Σ (xᵢ² − yᵢ²) (eq. 5.11): the root of
/// α s² + β s − α = 0 that is a minimum of the squared distance, i.e. where the test
/// δ(s) = −2α s³ − 3β s² + 6α s + β (eq. 5.12) is positive. α = 0 is handled explicitly: the
/// points lie along x (β > 0, s = 0) or along y (β < 0, vertical); α = β = 0 says nothing.
pub fn lssd_tangent(alpha: f64, beta: f64) -> Option<Tangent> {
    if alpha.abs() < 1e-12 {
        return match beta {
            b if b > 1e-12 => Some(Tangent { dx: 1.0, dy: 0.0 }),
            b if b < -1e-12 => Some(Tangent { dx: 0.0, dy: 1.0 }),
            _ => None,
        };
    }
    let root = (beta * beta + 4.0 * alpha * alpha).sqrt();
    let delta = |s: f64| -2.0 * alpha * s.powi(3) - 3.0 * beta * s * s + 6.0 * alpha * s + beta;
    let s1 = (-beta + root) / (2.0 * alpha);
    let s2 = (-beta - root) / (2.0 * alpha);
    let s = if delta(s1) > 0.0 { s1 } else { s2 };
    let n = (1.0 + s * s).sqrt();
    Some(Tangent { dx: 1.0 / n, dy: s / n })
}

/// The LSSD tangent of every edge pixel from the edge pixels of its 5×5 window (positions
/// relative to its own), `None` where the window holds no other edge pixel or no line.
/// `index` is [`super::edges::edge_index`] of the same region.
pub fn tangents(g: &Gradients, edges: &[EdgePixel], index: &[u32]) -> Vec<Option<Tangent>> {
    edges
        .iter()
        .map(|e| {
            let (ci, cj) = ((e.px - g.x0) as isize, (e.py - g.y0) as isize);
            let (mut alpha, mut beta, mut n) = (0.0, 0.0, 0);
            for dj in -2..=2isize {
                for di in -2..=2isize {
                    let (i, j) = (ci + di, cj + dj);
                    if (di == 0 && dj == 0)
                        || i < 0
                        || j < 0
                        || i as usize >= g.width
                        || j as usize >= g.height
                    {
                        continue;
                    }
                    let k = index[j as usize * g.width + i as usize];
                    if k == u32::MAX {
                        continue;
                    }
                    let o = &edges[k as usize];
                    let (x, y) = ((o.x - e.x) as f64, (o.y - e.y) as f64);
                    alpha += x * y;
                    beta += x * x - y * y;
                    n += 1;
                }
            }
            if n == 0 { None } else { lssd_tangent(alpha, beta) }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn slope_of(points: &[(f64, f64)]) -> Option<Tangent> {
        let alpha = points.iter().map(|p| p.0 * p.1).sum();
        let beta = points.iter().map(|p| p.0 * p.0 - p.1 * p.1).sum();
        lssd_tangent(alpha, beta)
    }

    #[test]
    fn points_on_a_line_give_its_slope() {
        // y = 0.5 x: α = Σ 0.5 x² , β = Σ 0.75 x²; the roots of 0.5 s² + 0.75 s − 0.5 = 0 are 0.5
        // and −2; δ picks 0.5.
        let t = slope_of(&[(-2.0, -1.0), (-1.0, -0.5), (1.0, 0.5), (2.0, 1.0)]).unwrap();
        assert!((t.slope().unwrap() - 0.5).abs() < 1e-12, "{t:?}");
        // The perpendicular (−2) is the maximum: the other root.
        let t = slope_of(&[(-1.0, 2.0), (1.0, -2.0), (0.5, -1.0)]).unwrap();
        assert!((t.slope().unwrap() + 2.0).abs() < 1e-12, "{t:?}");
    }

    #[test]
    fn horizontal_and_vertical_tangents_are_handled() {
        let h = slope_of(&[(-2.0, 0.0), (-1.0, 0.0), (1.0, 0.0), (2.0, 0.0)]).unwrap();
        assert_eq!(h.slope(), Some(0.0));
        let v = slope_of(&[(0.0, -2.0), (0.0, -1.0), (0.0, 1.0), (0.0, 2.0)]).unwrap();
        assert_eq!(v.slope(), None);
        assert_eq!((v.dx, v.dy), (0.0, 1.0));
        assert_eq!(lssd_tangent(0.0, 0.0), None);
    }

    #[test]
    fn a_noisy_line_is_fitted_in_total_least_squares() {
        // Points scattered either side of y = x, each with its mirror image: β = 0, α > 0, so
        // s = ±1 and δ picks 1.
        let t = slope_of(&[(-2.0, -1.8), (-1.8, -2.0), (1.0, 1.2), (1.2, 1.0)]).unwrap();
        assert!((t.slope().unwrap() - 1.0).abs() < 1e-12, "{t:?}");
    }

    #[test]
    fn tangents_along_a_circle_are_perpendicular_to_the_radius() {
        use image::{GrayImage, Luma};
        let (cx, cy, r) = (40.0f64, 40.0f64, 25.0f64);
        let img = GrayImage::from_fn(81, 81, |x, y| {
            let d = ((x as f64 - cx).powi(2) + (y as f64 - cy).powi(2)).sqrt();
            Luma([if d < r { 20 } else { 220 }])
        });
        let g = super::super::edges::sobel(&img);
        let edges = super::super::edges::edge_pixels(&g, 200.0);
        let index = super::super::edges::edge_index(&g, &edges);
        let tangents = tangents(&g, &edges, &index);
        let mut worst = 0.0f64;
        for (e, t) in edges.iter().zip(&tangents) {
            let t = t.unwrap();
            let (rx, ry) = (e.x as f64 - cx, e.y as f64 - cy);
            let cos = (t.dx * rx + t.dy * ry).abs() / (rx.hypot(ry));
            worst = worst.max(cos.asin().to_degrees().abs());
        }
        // A hard-edged (aliased) circle: within a few degrees of the true tangent.
        assert!(worst < 12.0, "worst tangent error {worst}°");
    }
}
