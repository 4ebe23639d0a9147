//! The Modified Elliptical Hough Transform (Table 5.1, with the algebra of SPEC §4): ellipses
//! with a vertical and a horizontal axis, centred on the horizon row, found by letting each edge
//! pixel vote, with its tangent, for the centres and semi-axes it could lie on.
//!
//! With y measured upwards from the horizon, an ellipse centred (x0, 0) with semi-axes a
//! (horizontal) and b (vertical) through the edge pixel (x, y) with tangent slope s satisfies
//! (eq. 5.13–5.15) x0 − x = s·y·ρ with ρ = a²/b², and then
//! a² = (x0 − x)² + ρ y², b² = (x0 − x)²/ρ + y² (the printed a² = (x − x0)² + y(x0 − x)/s and
//! b² = a² s y/(x0 − x), rearranged). Candidate centres lie between x and x + s·y (ρ ≤ 1, the
//! ordered interval of Table 5.1); a little beyond 1 is allowed for the widening of an off-axis
//! view. Each edge pixel therefore votes along a curve in H[x0][a][b], one vote per x0 bin, and
//! only on the side its gradient allows: the disk is dark, so the gradient (towards brighter)
//! points away from the centre.

use super::Ellipse;
use super::edges::EdgePixel;
use super::lssd::Tangent;

/// The extent and resolution of the Hough array.
#[derive(Debug, Clone, PartialEq)]
pub struct HoughSpace {
    /// Image width, pixels (the range of x0).
    pub width: usize,
    /// The horizon row.
    pub horizon: f64,
    /// Legitimate semi-axes, pixels (from the distance range of the mission).
    pub a_range: (f64, f64),
    pub b_range: (f64, f64),
    /// Legitimate ρ = a²/b².
    pub rho_range: (f64, f64),
    /// Bin size in x0, a and b, pixels.
    pub bin: f64,
    /// Edge pixels nearer the horizon than this are not voted (their tangent is nearly vertical
    /// and s·y is ill-conditioned), pixels.
    pub min_height: f64,
}

impl HoughSpace {
    /// The space for a landmark of radius `radius` m between `distance_range` m, up to
    /// `max_aspect` rad, seen with focal lengths `fx`, `fy` px: b from fy·R/D (a little more for
    /// the near rim), a from fx·R·cos θ/D.
    pub fn for_landmark(
        width: usize,
        horizon: f64,
        fx: f64,
        fy: f64,
        radius: f64,
        distance_range: (f64, f64),
        max_aspect: f64,
    ) -> Self {
        let (near, far) = distance_range;
        let b_range = (fy * radius / far * 0.95, fy * radius / near * 1.12);
        let cos = max_aspect.cos().max(0.05);
        let a_range = (fx * radius * cos / far * 0.9, fx * radius / near * 1.12);
        let rho_range = ((cos * 0.85).powi(2), 1.12);
        Self { width, horizon, a_range, b_range, rho_range, bin: 2.0, min_height: 3.0 }
    }

    fn dims(&self) -> (usize, usize, usize) {
        let n = |r: (f64, f64)| ((r.1 - r.0) / self.bin).floor() as usize + 1;
        ((self.width as f64 / self.bin).ceil() as usize, n(self.a_range), n(self.b_range))
    }
}

/// The Hough array H[x0][a][b], and the space it covers.
#[derive(Debug, Clone)]
pub struct Accumulator {
    pub space: HoughSpace,
    /// Bins along x0, a and b.
    pub nx: usize,
    pub na: usize,
    pub nb: usize,
    /// Votes, index `(ix * na + ia) * nb + ib`.
    pub votes: Vec<u16>,
}

impl Accumulator {
    fn index(&self, ix: usize, ia: usize, ib: usize) -> usize {
        (ix * self.na + ia) * self.nb + ib
    }

    /// Votes in a bin.
    pub fn get(&self, ix: usize, ia: usize, ib: usize) -> u16 {
        self.votes[self.index(ix, ia, ib)]
    }

    /// The ellipse at the centre of a bin.
    pub fn ellipse(&self, ix: usize, ia: usize, ib: usize) -> Ellipse {
        let s = &self.space;
        Ellipse {
            x0: (ix as f64 + 0.5) * s.bin - 0.5,
            y0: s.horizon,
            a: s.a_range.0 + ia as f64 * s.bin,
            b: s.b_range.0 + ib as f64 * s.bin,
        }
    }

    /// Votes in the 3×3×3 bins around one (the vote spreading that absorbs slope noise, done
    /// at read-out).
    pub fn smoothed(&self, ix: usize, ia: usize, ib: usize) -> u32 {
        let mut sum = 0u32;
        for x in ix.saturating_sub(1)..=(ix + 1).min(self.nx - 1) {
            for a in ia.saturating_sub(1)..=(ia + 1).min(self.na - 1) {
                for b in ib.saturating_sub(1)..=(ib + 1).min(self.nb - 1) {
                    sum += self.get(x, a, b) as u32;
                }
            }
        }
        sum
    }
}

/// Every edge pixel with a tangent votes into the Hough array (Table 5.1).
pub fn vote(space: &HoughSpace, edges: &[EdgePixel], tangents: &[Option<Tangent>]) -> Accumulator {
    let (nx, na, nb) = space.dims();
    let mut acc = Accumulator { space: space.clone(), nx, na, nb, votes: vec![0; nx * na * nb] };
    let (rho_lo, rho_hi) = space.rho_range;
    let (a_lo, b_lo) = (space.a_range.0, space.b_range.0);
    let (a_hi2, b_hi2) = (space.a_range.1.powi(2), space.b_range.1.powi(2));
    let (a_lo2, b_lo2) = (a_lo * a_lo, b_lo * b_lo);
    let inv_bin = 1.0 / space.bin;
    for (e, t) in edges.iter().zip(tangents) {
        let Some(t) = t else { continue };
        let y = space.horizon - e.y as f64;
        if y.abs() < space.min_height || y * y > b_hi2 {
            continue;
        }
        // Tangent and gradient with y upwards.
        if t.dx.abs() < 1e-9 {
            continue;
        }
        let s = -t.dy / t.dx;
        let (gx, gy) = (e.gx as f64, -(e.gy as f64));
        let sy = s * y;
        let x = e.x as f64;
        // Dark inside: the gradient points from the centre (x0, 0) out through (x, y), i.e.
        // (x − x0)·gx + y·gy > 0 with x0 − x = ρ·s·y (checked at the middle of the range).
        let mid = -0.5 * (rho_lo + rho_hi) * sy;
        if mid * gx + y * gy <= 0.0 {
            continue;
        }
        let steps = ((sy.abs().max(y.abs())) * (rho_hi - rho_lo)).ceil().clamp(1.0, 600.0) as usize;
        let mut last = usize::MAX;
        for k in 0..=steps {
            let rho = rho_lo + (rho_hi - rho_lo) * k as f64 / steps as f64;
            let d = rho * sy;
            let a2 = d * d + rho * y * y;
            let b2 = d * d / rho + y * y;
            if a2 < a_lo2 || a2 > a_hi2 || b2 < b_lo2 || b2 > b_hi2 {
                continue;
            }
            let x0 = x + d;
            if x0 < -0.5 || x0 >= space.width as f64 - 0.5 {
                continue;
            }
            let ix = ((x0 + 0.5) * inv_bin) as usize;
            let ia = ((a2.sqrt() - a_lo) * inv_bin + 0.5) as usize;
            let ib = ((b2.sqrt() - b_lo) * inv_bin + 0.5) as usize;
            if ix >= nx || ia >= na || ib >= nb {
                continue;
            }
            let i = acc.index(ix, ia, ib);
            // One vote per bin per pixel.
            if i != last {
                acc.votes[i] = acc.votes[i].saturating_add(1);
                last = i;
            }
        }
    }
    acc
}

/// A Hough peak: the ellipse of its bin and its smoothed votes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Peak {
    pub ellipse: Ellipse,
    pub votes: u32,
    pub bin: (usize, usize, usize),
}

/// Up to `count` peaks, strongest first, none within half a width of a stronger one's centre at
/// a similar size; bins under `min_votes` are not considered.
pub fn peaks(acc: &Accumulator, count: usize, min_votes: u16) -> Vec<Peak> {
    let max = acc.votes.iter().copied().max().unwrap_or(0);
    let floor = min_votes.max(max / 4).max(1);
    let mut candidates: Vec<Peak> = Vec::new();
    for ix in 0..acc.nx {
        for ia in 0..acc.na {
            for ib in 0..acc.nb {
                if acc.get(ix, ia, ib) >= floor {
                    candidates.push(Peak {
                        ellipse: acc.ellipse(ix, ia, ib),
                        votes: acc.smoothed(ix, ia, ib),
                        bin: (ix, ia, ib),
                    });
                }
            }
        }
    }
    candidates.sort_by_key(|q| std::cmp::Reverse(q.votes));
    let mut out: Vec<Peak> = Vec::new();
    for c in candidates {
        if out.len() >= count {
            break;
        }
        let near = out.iter().any(|p| {
            (p.ellipse.x0 - c.ellipse.x0).abs() < 0.5 * p.ellipse.a.max(c.ellipse.a)
                && (p.ellipse.b - c.ellipse.b).abs() < 0.25 * p.ellipse.b
        });
        if !near {
            out.push(c);
        }
    }
    out
}

/// The (x0, b) slice of the array through a peak's a bin (fig. 5.9), row-major with x0 along a
/// row: (nx, nb, votes).
pub fn slice_through(acc: &Accumulator, peak: &Peak) -> (usize, usize, Vec<u16>) {
    let ia = peak.bin.1;
    let mut out = Vec::with_capacity(acc.nx * acc.nb);
    for ib in 0..acc.nb {
        for ix in 0..acc.nx {
            out.push(acc.get(ix, ia, ib));
        }
    }
    (acc.nx, acc.nb, out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vision::{edges, lssd};

    /// A dark, anti-aliased (4×4 supersampled) ellipse on white.
    fn ellipse_image(w: u32, h: u32, e: Ellipse) -> image::GrayImage {
        image::GrayImage::from_fn(w, h, |x, y| {
            let mut inside = 0;
            for sy in 0..4 {
                for sx in 0..4 {
                    let (px, py) = (x as f64 + (sx as f64 - 1.5) / 4.0, y as f64 + (sy as f64 - 1.5) / 4.0);
                    if ((px - e.x0) / e.a).powi(2) + ((py - e.y0) / e.b).powi(2) < 1.0 {
                        inside += 1;
                    }
                }
            }
            image::Luma([(230.0 - 210.0 * inside as f64 / 16.0).round() as u8])
        })
    }

    fn find(img: &image::GrayImage, horizon: f64) -> Vec<Peak> {
        let g = edges::sobel(img);
        let e = edges::edge_pixels(&g, 150.0);
        let index = edges::edge_index(&g, &e);
        let t = lssd::tangents(&g, &e, &index);
        let space = HoughSpace {
            width: img.width() as usize,
            horizon,
            a_range: (20.0, 120.0),
            b_range: (30.0, 120.0),
            rho_range: (0.1, 1.12),
            bin: 2.0,
            min_height: 3.0,
        };
        peaks(&vote(&space, &e, &t), 3, 10)
    }

    #[test]
    fn the_peak_is_the_ellipse() {
        let truth = Ellipse { x0: 151.3, y0: 100.0, a: 47.0, b: 71.0 };
        let img = ellipse_image(300, 200, truth);
        let p = find(&img, 100.0);
        assert!(!p.is_empty());
        let e = p[0].ellipse;
        // Within a bin (2 px) and a half of the truth.
        assert!(
            (e.x0 - truth.x0).abs() <= 3.0 && (e.a - truth.a).abs() <= 3.0 && (e.b - truth.b).abs() <= 3.0,
            "{e:?}"
        );
    }

    #[test]
    fn half_an_ellipse_is_enough() {
        // The left half hidden behind a grey panel: the right half's pixels still agree.
        let truth = Ellipse { x0: 150.0, y0: 100.0, a: 60.0, b: 75.0 };
        let mut img = ellipse_image(300, 200, truth);
        for (x, _, p) in img.enumerate_pixels_mut() {
            if x < 150 {
                p.0[0] = 120;
            }
        }
        let e = find(&img, 100.0)[0].ellipse;
        assert!(
            (e.x0 - truth.x0).abs() <= 3.0 && (e.a - truth.a).abs() <= 3.0 && (e.b - truth.b).abs() <= 3.0,
            "{e:?}"
        );
    }

    #[test]
    fn a_bright_disk_gets_no_votes() {
        // Polarity: a white ellipse on black is not a landmark's disk.
        let truth = Ellipse { x0: 150.0, y0: 100.0, a: 50.0, b: 70.0 };
        let mut img = ellipse_image(300, 200, truth);
        for p in img.iter_mut() {
            *p = 250 - *p;
        }
        let p = find(&img, 100.0);
        assert!(p.iter().all(|p| p.votes < 40), "{p:?}");
    }
}
