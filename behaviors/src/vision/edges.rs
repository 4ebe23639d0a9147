//! Sobel gradients and the edge pixels they mark: thinned to one pixel across (non-maximum
//! suppression along the gradient), each with a sub-pixel position along its gradient.

use image::GrayImage;

/// Sobel gradients of an image region, row-major: `gx` grows to the right, `gy` downwards
/// (image axes), both the unnormalised 3×3 Sobel sums (a step of height Δ gives 4Δ).
#[derive(Debug, Clone, PartialEq)]
pub struct Gradients {
    /// Image column and row of the region's first element.
    pub x0: u32,
    pub y0: u32,
    pub width: usize,
    pub height: usize,
    pub gx: Vec<f32>,
    pub gy: Vec<f32>,
}

impl Gradients {
    /// Squared magnitude at region coordinates (i, j); 0 outside.
    fn mag2(&self, i: isize, j: isize) -> f32 {
        if i < 0 || j < 0 || i as usize >= self.width || j as usize >= self.height {
            return 0.0;
        }
        let k = j as usize * self.width + i as usize;
        self.gx[k] * self.gx[k] + self.gy[k] * self.gy[k]
    }
}

/// One edge pixel: where it is (to a fraction of a pixel, along its gradient) and its gradient.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EdgePixel {
    /// The pixel, image coordinates.
    pub px: u32,
    pub py: u32,
    /// The edge's sub-pixel position, image coordinates.
    pub x: f32,
    pub y: f32,
    /// The Sobel gradient there (towards brighter).
    pub gx: f32,
    pub gy: f32,
}

/// Sobel gradients of the whole image (the one-pixel border is 0).
pub fn sobel(image: &GrayImage) -> Gradients {
    sobel_region(image, 0, 0, image.width(), image.height())
}

/// Sobel gradients of the region [x0, x1) × [y0, y1) of `image` (clipped to it); pixels on the
/// image's border are 0.
pub fn sobel_region(image: &GrayImage, x0: u32, y0: u32, x1: u32, y1: u32) -> Gradients {
    let (w, h) = image.dimensions();
    let (x1, y1) = (x1.min(w), y1.min(h));
    let (x0, y0) = (x0.min(x1), y0.min(y1));
    let (rw, rh) = ((x1 - x0) as usize, (y1 - y0) as usize);
    let mut gx = vec![0f32; rw * rh];
    let mut gy = vec![0f32; rw * rh];
    let raw = image.as_raw();
    let stride = w as usize;
    // Rows and columns whose 3×3 neighbourhood is inside the image.
    let (i_lo, i_hi) = (x0.max(1) as usize, (x1.min(w.saturating_sub(1))) as usize);
    let (j_lo, j_hi) = (y0.max(1) as usize, (y1.min(h.saturating_sub(1))) as usize);
    for j in j_lo..j_hi {
        let up = &raw[(j - 1) * stride..j * stride];
        let mid = &raw[j * stride..(j + 1) * stride];
        let down = &raw[(j + 1) * stride..(j + 2) * stride];
        let out = (j - y0 as usize) * rw;
        for i in i_lo..i_hi {
            let p = |row: &[u8], k: usize| row[k] as i32;
            let dx = (p(up, i + 1) - p(up, i - 1))
                + 2 * (p(mid, i + 1) - p(mid, i - 1))
                + (p(down, i + 1) - p(down, i - 1));
            let dy = (p(down, i - 1) - p(up, i - 1))
                + 2 * (p(down, i) - p(up, i))
                + (p(down, i + 1) - p(up, i + 1));
            let k = out + i - x0 as usize;
            gx[k] = dx as f32;
            gy[k] = dy as f32;
        }
    }
    Gradients { x0, y0, width: rw, height: rh, gx, gy }
}

/// The edge pixels of `g`: gradient magnitude at least `threshold` and a maximum along the
/// gradient direction (quantised to the nearest of the four pixel directions), with the edge's
/// position refined by a parabola through the magnitudes across it.
pub fn edge_pixels(g: &Gradients, threshold: f32) -> Vec<EdgePixel> {
    let t2 = threshold * threshold;
    let mut out = Vec::new();
    for j in 0..g.height {
        for i in 0..g.width {
            let k = j * g.width + i;
            let (gx, gy) = (g.gx[k], g.gy[k]);
            let m2 = gx * gx + gy * gy;
            if m2 < t2 {
                continue;
            }
            // Nearest of 0°, 45°, 90°, 135° to the gradient direction.
            let (ax, ay) = (gx.abs(), gy.abs());
            let (di, dj): (isize, isize) = if ay <= ax * 0.414_213_56 {
                (1, 0)
            } else if ax <= ay * 0.414_213_56 {
                (0, 1)
            } else if (gx > 0.0) == (gy > 0.0) {
                (1, 1)
            } else {
                (1, -1)
            };
            let (ii, jj) = (i as isize, j as isize);
            let before = g.mag2(ii - di, jj - dj);
            let after = g.mag2(ii + di, jj + dj);
            // Ties broken one way, so a two-pixel-wide ridge keeps one pixel.
            if !(m2 >= before && m2 > after) {
                continue;
            }
            let (m0, m1, m3) = (before.sqrt(), m2.sqrt(), after.sqrt());
            let denom = m0 - 2.0 * m1 + m3;
            let t = if denom < 0.0 { (0.5 * (m0 - m3) / denom).clamp(-0.5, 0.5) } else { 0.0 };
            let (px, py) = (g.x0 + i as u32, g.y0 + j as u32);
            out.push(EdgePixel {
                px,
                py,
                x: px as f32 + t * di as f32,
                y: py as f32 + t * dj as f32,
                gx,
                gy,
            });
        }
    }
    out
}

/// Per pixel of the region, the index into `edges` of its edge pixel (`u32::MAX` for none): the
/// lookup LSSD's windows use.
pub fn edge_index(g: &Gradients, edges: &[EdgePixel]) -> Vec<u32> {
    let mut index = vec![u32::MAX; g.width * g.height];
    for (n, e) in edges.iter().enumerate() {
        let (i, j) = ((e.px - g.x0) as usize, (e.py - g.y0) as usize);
        index[j * g.width + i] = n as u32;
    }
    index
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A vertical step from 20 to 220 between columns `at` and `at + 1`.
    fn step(w: u32, h: u32, at: u32) -> GrayImage {
        GrayImage::from_fn(w, h, |x, _| image::Luma([if x <= at { 20 } else { 220 }]))
    }

    #[test]
    fn sobel_of_a_step_by_hand() {
        let g = sobel(&step(8, 5, 3));
        // At column 3 and 4 (either side of the step) the 3×3 sums see (1 + 2 + 1)·200 = 800.
        let at = |i: usize, j: usize| (g.gx[j * 8 + i], g.gy[j * 8 + i]);
        assert_eq!(at(3, 2), (800.0, 0.0));
        assert_eq!(at(4, 2), (800.0, 0.0));
        assert_eq!(at(2, 2), (0.0, 0.0));
        // The border is left at 0.
        assert_eq!(at(3, 0), (0.0, 0.0));
    }

    #[test]
    fn a_step_is_one_edge_pixel_per_row_half_way_between_the_columns() {
        let g = sobel(&step(8, 6, 3));
        let e = edge_pixels(&g, 100.0);
        assert_eq!(e.len(), 4, "rows 1..=4, one pixel each: {e:?}");
        for p in &e {
            // The magnitudes 0, 800, 800, 0 across: the parabola's vertex is at 3.5 — clamped
            // half-way between the tied pixels.
            assert!((p.x - 3.5).abs() < 1e-6, "{p:?}");
            assert_eq!(p.px, 4);
        }
    }

    #[test]
    fn a_blended_column_moves_the_edge_by_a_fraction() {
        // 20 | 120 | 220: the edge is at the middle column's centre (4.0).
        let img = GrayImage::from_fn(9, 5, |x, _| {
            image::Luma([match x {
                0..=3 => 20,
                4 => 120,
                _ => 220,
            }])
        });
        let e = edge_pixels(&sobel(&img), 100.0);
        assert!(!e.is_empty());
        for p in &e {
            assert!((p.x - 4.0).abs() < 1e-6, "{p:?}");
        }
        // 20 | 70 | 220 (the step a quarter pixel right of column 4's centre): moved right.
        let img = GrayImage::from_fn(9, 5, |x, _| {
            image::Luma([match x {
                0..=3 => 20,
                4 => 70,
                _ => 220,
            }])
        });
        let e = edge_pixels(&sobel(&img), 100.0);
        assert!(e.iter().all(|p| p.x > 4.0 && p.x < 4.5), "{e:?}");
    }

    #[test]
    fn a_region_matches_the_whole_image() {
        let img = GrayImage::from_fn(20, 16, |x, y| image::Luma([((x * 37 + y * 11) % 200) as u8]));
        let all = sobel(&img);
        let part = sobel_region(&img, 5, 4, 12, 10);
        for j in 0..part.height {
            for i in 0..part.width {
                let k_all = (j + 4) * 20 + i + 5;
                assert_eq!(part.gx[j * part.width + i], all.gx[k_all]);
                assert_eq!(part.gy[j * part.width + i], all.gy[k_all]);
            }
        }
        // Clipped, and empty when outside.
        assert_eq!(sobel_region(&img, 18, 0, 40, 3).width, 2);
        assert_eq!(sobel_region(&img, 30, 0, 40, 3).width, 0);
    }
}
