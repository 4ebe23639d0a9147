//! The visual servo's circle tracker (SPEC §4 "Visual servo", dissertation §5.7): near the
//! landmark's axis the primary disk projects to a circle, found again in every frame by a circle
//! Hough transform inside a window around the last detection, then refined by a geometric fit.

use std::f64::consts::TAU;

use image::GrayImage;
use nalgebra::{Matrix3, Vector3};
use sparta_drivers::profile::CameraModel;

use super::camera::bearing_of_column;
use super::edges::{EdgePixel, edge_pixels, sobel_region};

/// A circle in image pixels: centre (`x`, `y`), radius `r` (image axes: x right, y down, pixel
/// centres at integer coordinates).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Circle {
    pub x: f64,
    pub y: f64,
    pub r: f64,
}

/// How [`track_circle`] searches around the last detection. The defaults suit the servo's
/// 3.2 frames/s at the speeds of §5.7 and the landmark's black-on-white contrast.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackOptions {
    /// How far the centre may move between two frames, pixels (default 12: the camera turning
    /// about 0.9° at f = 800). The window is the largest circle searched for plus this margin,
    /// and the Hough centres lie within it of the last centre.
    pub max_motion_px: f64,
    /// Largest relative change of the radius between two frames, k: radii r·(1 − k) to
    /// r·(1 + k) are searched (default 0.15; the servo approaching at 0.1 m/s from 1 m changes
    /// it by about 3 % a frame).
    pub radius_tolerance: f64,
    /// Smallest Sobel magnitude of an edge pixel (default 100, a step of 25 grey levels: the
    /// disk's rim is a step of about 215, pixel noise of σ = 4 gives components of σ ≈ 14).
    pub edge_threshold: f32,
    /// Largest distance of an inlier edge pixel from the circle, pixels (default 2).
    pub inlier_px: f64,
    /// Fewest inliers, as a multiple of the circumference 2πr in pixels (default 0.4).
    ///
    /// The thinned edges of a circle hold about 1.1 pixels per pixel of its circumference (one
    /// per step along the faster-changing axis, some doubled near the diagonals): an unoccluded
    /// landmark, its rim cut by the strip, scores 1.07–1.09 at 1–3 m. 0.4 keeps the track while
    /// more than half of the rim is hidden by an obstacle or cut off by the image border (close
    /// to docking), yet no arc of wall texture or straight edge covers 40 % of a circle with the
    /// right polarity. Below it the answer is `None`, so the servo stops rather than steering at
    /// clutter.
    pub min_support: f64,
}

impl Default for TrackOptions {
    fn default() -> Self {
        Self {
            max_motion_px: 12.0,
            radius_tolerance: 0.15,
            edge_threshold: 100.0,
            inlier_px: 2.0,
            min_support: 0.4,
        }
    }
}

/// An inlier's gradient must point within this angle (cos 30°) of the outward radial direction.
const RADIAL_COS: f64 = 0.866;

/// Gauss–Newton iterations of the geometric fit at most; it stops earlier once a step moves the
/// circle by less than [`CONVERGED_PX`].
const REFINE_ITERATIONS: usize = 8;
const CONVERGED_PX: f64 = 1e-3;

/// Find the dark circle of radius about `last.r` near `last` in `image` (§5.7): the primary disk
/// of the landmark, black on its white board. `None` when the window holds no such circle with
/// [`TrackOptions::min_support`] (the landmark is lost, hidden or never was there).
///
/// 1. The window: `last`'s centre ± (r·(1 + k) + max motion + inlier tolerance + 2), clipped to the
///    image; Sobel gradients and thinned edge pixels there only.
/// 2. A circle Hough transform: each edge pixel votes for the centres at distance r along its
///    gradient towards the darker side (the Sobel gradient points towards brighter; the disk is
///    the dark side of its rim), for every radius r in r_last·(1 ± k), into a 1-pixel
///    (cx, cy, r) accumulator over centres within the maximum motion of the last centre. The
///    edges of the white strip and the white secondary disk have the disk's black on their
///    outer side, so they vote away from the centre and add nothing to the peak.
/// 3. The peak of the accumulator summed over 3 × 3 × 3 bins (absorbing gradient-direction
///    noise), refined by a geometric least-squares fit (Gauss–Newton on Σ(|p − c| − r)²) over the
///    edge pixels within [`TrackOptions::inlier_px`] of the circle whose gradient points outwards
///    (within 30° of radial), re-selected at every step.
pub fn track_circle(image: &GrayImage, last: &Circle, options: &TrackOptions) -> Option<Circle> {
    track(image, last, options).map(|(circle, _)| circle)
}

/// Bearing of the disk whose rim is `circle`, radians from the optical axis, positive to the left
/// (the servo's controlled angle, §5.7): the mean of the bearings of the circle's leftmost and
/// rightmost points. Seen from its axis a disk's horizontal diameter subtends φ ± atan(R/D), so
/// the mean is exactly the centre's bearing φ, whereas the circle centre's column carries the
/// perspective stretch away from the optical axis (0.28° at φ = 10°, D = 1.5 m).
pub fn bearing_of_circle(camera: &CameraModel, circle: &Circle) -> f64 {
    0.5 * (bearing_of_column(camera, circle.x - circle.r) + bearing_of_column(camera, circle.x + circle.r))
}

/// [`track_circle`], with the inlier edge pixels of the final fit.
fn track(image: &GrayImage, last: &Circle, options: &TrackOptions) -> Option<(Circle, Vec<EdgePixel>)> {
    let k = options.radius_tolerance.clamp(0.0, 0.9);
    let motion = options.max_motion_px.max(0.0);
    if !(last.x.is_finite() && last.y.is_finite() && last.r.is_finite() && last.r > 0.0 && motion.is_finite())
    {
        return None;
    }
    let (r_lo, r_hi) = ((last.r * (1.0 - k)).max(2.0), last.r * (1.0 + k));
    let half = r_hi + motion + options.inlier_px.max(0.0) + 2.0;
    let (w, h) = image.dimensions();
    let clip = |v: f64, n: u32| v.clamp(0.0, n as f64) as u32;
    let (x0, x1) = (clip((last.x - half).floor(), w), clip((last.x + half).ceil() + 1.0, w));
    let (y0, y1) = (clip((last.y - half).floor(), h), clip((last.y + half).ceil() + 1.0, h));
    if x1 <= x0 || y1 <= y0 {
        return None;
    }
    let edges = edge_pixels(&sobel_region(image, x0, y0, x1, y1), options.edge_threshold);
    let peak = Accumulator::vote(&edges, last, motion, r_lo, r_hi).peak()?;
    refine(&edges, peak, options)
}

/// The (cx, cy, r) Hough array: 1-pixel bins, centres `ox ..= ox + nx − 1` by
/// `oy ..= oy + ny − 1`, radii `r0 + k`.
struct Accumulator {
    ox: f64,
    oy: f64,
    r0: f64,
    nx: usize,
    ny: usize,
    nr: usize,
    votes: Vec<u32>,
}

impl Accumulator {
    /// Every edge pixel's votes towards its darker side, for centres within `motion` of `last`.
    fn vote(edges: &[EdgePixel], last: &Circle, motion: f64, r_lo: f64, r_hi: f64) -> Self {
        let m = motion.ceil() as usize;
        let (nx, ny, nr) = (2 * m + 1, 2 * m + 1, (r_hi - r_lo).floor() as usize + 1);
        let (ox, oy) = (last.x.round() - m as f64, last.y.round() - m as f64);
        let mut votes = vec![0u32; nx * ny * nr];
        for e in edges {
            let g = (e.gx as f64).hypot(e.gy as f64);
            let (dx, dy) = (-e.gx as f64 / g, -e.gy as f64 / g);
            let (ex, ey) = (e.x as f64 - ox, e.y as f64 - oy);
            // Only the radii whose centre falls in the array.
            let (ka, kb) = (span(ex, dx, nx), span(ey, dy, ny));
            let first = (ka.0.max(kb.0) - r_lo).ceil().max(0.0) as usize;
            let last = (ka.1.min(kb.1) - r_lo).floor().min(nr as f64 - 1.0);
            if last < first as f64 {
                continue;
            }
            for kr in first..=last as usize {
                let r = r_lo + kr as f64;
                if let (Some(i), Some(j)) = (bin(ex + r * dx, nx), bin(ey + r * dy, ny)) {
                    votes[(kr * ny + j) * nx + i] += 1;
                }
            }
        }
        Self { ox, oy, r0: r_lo, nx, ny, nr, votes }
    }

    /// The bin with the most votes summed over its 3 × 3 × 3 neighbourhood; `None` without votes.
    fn peak(&self) -> Option<Circle> {
        let dims = [self.nx, self.ny, self.nr];
        let mut smooth = self.votes.clone();
        let mut stride = 1;
        for n in dims {
            smooth = box3(&smooth, stride, n);
            stride *= n;
        }
        let (best, &count) = smooth.iter().enumerate().max_by_key(|&(i, &v)| (v, std::cmp::Reverse(i)))?;
        (count > 0).then(|| {
            let (i, j, kr) = (best % self.nx, (best / self.nx) % self.ny, best / (self.nx * self.ny));
            Circle { x: self.ox + i as f64, y: self.oy + j as f64, r: self.r0 + kr as f64 }
        })
    }
}

/// The 1-pixel bin (bins centred on 0, 1, …, n − 1) of coordinate `v`, if any.
fn bin(v: f64, n: usize) -> Option<usize> {
    let u = v + 0.5;
    (u >= 0.0 && u < n as f64).then_some(u as usize)
}

/// The distances t (as an interval) at which `e + t·d` lies within bins 0 ..= n − 1 of one axis.
fn span(e: f64, d: f64, n: usize) -> (f64, f64) {
    let (lo, hi) = (-0.5 - e, n as f64 - 0.5 - e);
    if d.abs() < 1e-12 {
        return if lo <= 0.0 && hi > 0.0 { (f64::NEG_INFINITY, f64::INFINITY) } else { (1.0, 0.0) };
    }
    let (a, b) = (lo / d, hi / d);
    (a.min(b), a.max(b))
}

/// Sum of each element and its neighbours along one axis (`stride` apart, `n` long).
fn box3(v: &[u32], stride: usize, n: usize) -> Vec<u32> {
    let mut out = v.to_vec();
    // Each block of `stride · n` elements is one line along the axis for every other index.
    for (o, b) in out.chunks_mut(stride * n).zip(v.chunks(stride * n)) {
        let len = b.len();
        o[stride..].iter_mut().zip(&b[..len - stride]).for_each(|(x, y)| *x += y);
        o[..len - stride].iter_mut().zip(&b[stride..]).for_each(|(x, y)| *x += y);
    }
    out
}

/// The edge pixels within `tolerance` of `c` whose gradient points outwards: the rim of a dark
/// disk.
fn inliers(edges: &[EdgePixel], c: &Circle, tolerance: f64) -> Vec<EdgePixel> {
    edges
        .iter()
        .filter(|e| {
            let (dx, dy) = (e.x as f64 - c.x, e.y as f64 - c.y);
            let d = dx.hypot(dy);
            let g = (e.gx as f64).hypot(e.gy as f64);
            (d - c.r).abs() <= tolerance && dx * e.gx as f64 + dy * e.gy as f64 >= RADIAL_COS * d * g
        })
        .copied()
        .collect()
}

/// Gauss–Newton on the geometric distances from `start`, re-selecting inliers at every step;
/// `None` when they fall below the minimum support or the fit degenerates.
fn refine(edges: &[EdgePixel], start: Circle, options: &TrackOptions) -> Option<(Circle, Vec<EdgePixel>)> {
    let mut c = start;
    for iteration in 0..=REFINE_ITERATIONS {
        let inl = inliers(edges, &c, options.inlier_px);
        if (inl.len() as f64) < options.min_support * TAU * c.r {
            return None;
        }
        if iteration == REFINE_ITERATIONS {
            return Some((c, inl));
        }
        let (mut jtj, mut jtr) = (Matrix3::<f64>::zeros(), Vector3::<f64>::zeros());
        for e in &inl {
            let (dx, dy) = (e.x as f64 - c.x, e.y as f64 - c.y);
            let d = dx.hypot(dy).max(1e-9);
            let jac = Vector3::new(-dx / d, -dy / d, -1.0);
            jtj += jac * jac.transpose();
            jtr += jac * (d - c.r);
        }
        let step = jtj.cholesky()?.solve(&(-jtr));
        c = Circle { x: c.x + step.x, y: c.y + step.y, r: c.r + step.z };
        if !(c.r > 0.0 && c.x.is_finite() && c.y.is_finite()) {
            return None;
        }
        if step.norm() < CONVERGED_PX {
            let inl = inliers(edges, &c, options.inlier_px);
            return ((inl.len() as f64) >= options.min_support * TAU * c.r).then_some((c, inl));
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use std::f64::consts::PI;

    use nalgebra::Isometry2;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use sparta_drivers::geometry::{P2, Polygon, Shape};
    use sparta_drivers::sim::camera::{Label, Style, render, render_labeled};
    use sparta_drivers::sim::scene::Scene;
    use sparta_drivers::world::{Landmark, LandmarkGeometry};

    use super::*;
    use crate::vision::camera::project;

    use sparta_drivers::sim::vision_scenes::camera_model as cam;

    fn room() -> Scene {
        room_with(vec![])
    }

    fn room_with(shapes: Vec<Shape>) -> Scene {
        Scene::from_parts(Polygon::rectangle(P2::new(0.0, 0.0), P2::new(10.0, 8.0)), shapes)
    }

    /// A landmark 0.1 m in front of the wall at x = 10, facing into the room (−x).
    fn landmark() -> Landmark {
        Landmark {
            id: "L".into(),
            position: P2::new(9.9, 4.0),
            normal: PI,
            geometry: LandmarkGeometry::default(),
        }
    }

    /// The camera on the landmark's axis at distance `d`, turned `turn` radians to the left of
    /// the landmark (so the landmark's bearing is −turn).
    fn on_axis(d: f64, turn: f64) -> Isometry2<f64> {
        let l = landmark();
        Isometry2::new((l.position + l.normal_vector() * d).coords, l.normal + PI + turn)
    }

    fn noisy(pose: Isometry2<f64>, seed: u64) -> GrayImage {
        render(&room(), &[landmark()], pose, &cam(), Some(&mut ChaCha8Rng::seed_from_u64(seed)))
    }

    /// The exact image of the rim of a disk of radius `r` at distance `d` and bearing `bearing`,
    /// seen from its axis: its bounding box's centre and half-sizes (a horizontal, b vertical),
    /// from 20 000 projected rim points.
    fn rim_ellipse(d: f64, r: f64, bearing: f64) -> (f64, f64, f64, f64) {
        let c = cam();
        let (mut lo, mut hi) = ((f64::MAX, f64::MAX), (f64::MIN, f64::MIN));
        for n in 0..20_000 {
            let t = n as f64 * TAU / 20_000.0;
            // The rim: centre + r (cos t · u + sin t · up), u horizontal across the line of sight.
            let forward = d * bearing.cos() - r * t.cos() * bearing.sin();
            let left = d * bearing.sin() + r * t.cos() * bearing.cos();
            let (x, y) = project(&c, forward, left, r * t.sin()).expect("in front");
            lo = (lo.0.min(x), lo.1.min(y));
            hi = (hi.0.max(x), hi.1.max(y));
        }
        ((lo.0 + hi.0) / 2.0, (lo.1 + hi.1) / 2.0, (hi.0 - lo.0) / 2.0, (hi.1 - lo.1) / 2.0)
    }

    /// A disk of grey `inside` on `outside`, anti-aliased by 8 × 8 samples per pixel.
    fn drawn_disk(w: u32, h: u32, c: Circle, inside: u8, outside: u8) -> GrayImage {
        GrayImage::from_fn(w, h, |x, y| {
            let mut n = 0;
            for sy in 0..8 {
                for sx in 0..8 {
                    let (px, py) =
                        (x as f64 + (sx as f64 + 0.5) / 8.0 - 0.5, y as f64 + (sy as f64 + 0.5) / 8.0 - 0.5);
                    n += u32::from((px - c.x).hypot(py - c.y) <= c.r);
                }
            }
            let v = (n as f64 * inside as f64 + (64 - n) as f64 * outside as f64) / 64.0;
            image::Luma([v.round() as u8])
        })
    }

    #[test]
    fn box3_sums_each_bin_and_its_two_neighbours_along_one_axis() {
        // A 3 (x) × 2 (y) array, row-major.
        let v = [1, 0, 0, 0, 0, 2];
        assert_eq!(box3(&v, 1, 3), vec![1, 1, 0, 0, 2, 2]);
        assert_eq!(box3(&v, 3, 2), vec![1, 0, 2, 1, 0, 2]);
        assert_eq!(box3(&v, 6, 1), v.to_vec());
    }

    #[test]
    fn a_drawn_dark_disk_is_found_to_a_tenth_of_a_pixel() {
        let truth = Circle { x: 100.3, y: 80.7, r: 40.2 };
        let image = drawn_disk(200, 160, truth, 20, 235);
        let start = Circle { x: 104.0, y: 77.0, r: 44.0 };
        let got = track_circle(&image, &start, &TrackOptions::default()).expect("the disk");
        eprintln!("drawn disk: {got:?}, truth {truth:?}");
        assert!((got.x - truth.x).abs() < 0.1 && (got.y - truth.y).abs() < 0.1, "{got:?}");
        assert!((got.r - truth.r).abs() < 0.1, "{got:?}");
    }

    #[test]
    fn a_white_disk_on_black_has_the_wrong_polarity() {
        let truth = Circle { x: 100.3, y: 80.7, r: 40.2 };
        let image = drawn_disk(200, 160, truth, 235, 20);
        assert_eq!(track_circle(&image, &truth, &TrackOptions::default()), None);
    }

    #[test]
    fn a_frontal_landmark_on_the_axis_is_recovered_from_an_offset_start() {
        let (c, big_r) = (cam(), LandmarkGeometry::default().primary_radius);
        for (n, d) in [1.0, 1.25, 1.5, 1.75, 2.0].into_iter().enumerate() {
            let image = noisy(on_axis(d, 0.0), n as u64);
            let r = c.fx * big_r / d;
            for (dx, dy, scale) in [(5.0, -4.0, 1.1), (-4.0, 3.0, 0.9)] {
                let start = Circle { x: c.cx + dx, y: c.cy + dy, r: r * scale };
                let got = track_circle(&image, &start, &TrackOptions::default()).expect("the landmark");
                let (ex, ey, er) = (got.x - c.cx, got.y - c.cy, got.r - r);
                eprintln!(
                    "D = {d} m: centre error ({ex:+.3}, {ey:+.3}) px, radius error {er:+.3} px of {r:.1}"
                );
                assert!(ex.hypot(ey) < 0.5 && er.abs() < 1.0, "D = {d}: {got:?}, want r = {r}");
            }
        }
    }

    #[test]
    fn off_axis_bearings_follow_the_exact_projection() {
        let (c, big_r, d) = (cam(), LandmarkGeometry::default().primary_radius, 1.5);
        for (n, turn_deg) in [-10.0f64, -5.0, 5.0, 10.0].into_iter().enumerate() {
            let turn = turn_deg.to_radians();
            let image = noisy(on_axis(d, turn), 10 + n as u64);
            let (ux, uy, a, b) = rim_ellipse(d, big_r, -turn);
            let start = Circle { x: ux - 4.0, y: uy + 3.0, r: 0.9 * a };
            let got = track_circle(&image, &start, &TrackOptions::default()).expect("the landmark");
            let bearing_err = (bearing_of_circle(&c, &got) + turn).to_degrees();
            let naive_err = (bearing_of_column(&c, got.x) + turn).to_degrees();
            eprintln!(
                "turn {turn_deg}°: centre error ({:+.3}, {:+.3}) px, r {:.2} in [{b:.2}, {a:.2}], \
                 bearing error {bearing_err:+.4}° (centre column: {naive_err:+.3}°)",
                got.x - ux,
                got.y - uy,
                got.r
            );
            assert!((got.x - ux).hypot(got.y - uy) < 0.5, "turn {turn_deg}°: {got:?}, want ({ux}, {uy})");
            assert!(got.r > b - 1.0 && got.r < a + 1.0, "turn {turn_deg}°: {got:?}, a = {a}, b = {b}");
            assert!(bearing_err.abs() < 0.03, "turn {turn_deg}°: bearing error {bearing_err}°");
        }
    }

    #[test]
    fn the_tracker_follows_a_turning_approaching_camera() {
        let big_r = LandmarkGeometry::default().primary_radius;
        let frames = 25;
        let (mut last, mut worst_centre, mut worst_r, mut worst_shift) = (None, 0f64, 0f64, 0f64);
        let mut previous: Option<(f64, f64)> = None;
        for k in 0..frames {
            // From 2 m to 1 m while the camera sways ±4° (up to 10 px a frame).
            let d = 2.0 - k as f64 / (frames - 1) as f64;
            let turn = 4f64.to_radians() * (0.18 * k as f64).sin();
            let (ux, uy, a, b) = rim_ellipse(d, big_r, -turn);
            let start = last.unwrap_or(Circle { x: ux + 3.0, y: uy - 3.0, r: 1.1 * a });
            let got = track_circle(&noisy(on_axis(d, turn), 100 + k), &start, &TrackOptions::default())
                .unwrap_or_else(|| {
                    panic!("lost at frame {k} (D = {d:.2} m, turn {:.2}°)", turn.to_degrees())
                });
            if let Some(p) = previous {
                worst_shift = worst_shift.max((ux - p.0).hypot(uy - p.1));
            }
            previous = Some((ux, uy));
            worst_centre = worst_centre.max((got.x - ux).hypot(got.y - uy));
            worst_r = worst_r.max((got.r - b).min(0.0).abs().max((got.r - a).max(0.0)));
            assert!((got.x - ux).hypot(got.y - uy) < 0.5, "frame {k}: {got:?}, want ({ux}, {uy})");
            assert!(got.r > b - 1.0 && got.r < a + 1.0, "frame {k}: {got:?}, a = {a}, b = {b}");
            last = Some(got);
        }
        eprintln!(
            "sequence: worst centre error {worst_centre:.3} px, radius outside [b, a] by \
             {worst_r:.3} px, largest shift {worst_shift:.1} px/frame"
        );
        assert!(worst_shift > 8.0, "the sequence should move the landmark ~10 px a frame");
    }

    #[test]
    fn half_of_the_rim_hidden_is_tracked_seventy_percent_is_lost() {
        let (c, big_r, d) = (cam(), LandmarkGeometry::default().primary_radius, 1.5);
        let r = c.fx * big_r / d;
        // A box 0.5 m in front of the camera hiding the landmark left of the column
        // cx + s·r (its near corner at lateral offset −s·R·0.5/D).
        let hidden_left_of = |s: f64| {
            let y = 4.0 - s * big_r * 0.5 / d;
            let v = |x, y| P2::new(x, y);
            let block =
                Shape::Polygon(Polygon { vertices: vec![v(8.9, y), v(9.1, y), v(9.1, 6.0), v(8.9, 6.0)] });
            let mut rng = ChaCha8Rng::seed_from_u64(9);
            render(&room_with(vec![block]), &[landmark()], on_axis(d, 0.0), &c, Some(&mut rng))
        };
        let start = Circle { x: c.cx + 4.0, y: c.cy - 3.0, r: 1.05 * r };
        let o = TrackOptions::default();
        let got = track_circle(&hidden_left_of(0.0), &start, &o).expect("half the rim");
        eprintln!(
            "half hidden: centre error ({:+.3}, {:+.3}) px, radius error {:+.3} px",
            got.x - c.cx,
            got.y - c.cy,
            got.r - r
        );
        assert!((got.x - c.cx).hypot(got.y - c.cy) < 0.5 && (got.r - r).abs() < 1.0, "{got:?}");
        // 30 % of the rim left (acos(0.6)/π): 0.32 · 2πr edge pixels, below the minimum support.
        assert_eq!(track_circle(&hidden_left_of(0.6), &start, &o), None);
    }

    #[test]
    fn a_blank_wall_loses_the_track() {
        let c = cam();
        // Facing the wall at x = 0 from 2 m: no landmark, and the ceiling and floor lines are
        // outside the image.
        let pose = Isometry2::new(P2::new(2.0, 4.0).coords, PI);
        let image = render(&room(), &[landmark()], pose, &c, Some(&mut ChaCha8Rng::seed_from_u64(5)));
        let last = Circle { x: c.cx, y: c.cy, r: 133.3 };
        assert_eq!(track_circle(&image, &last, &TrackOptions::default()), None);
    }

    #[test]
    fn a_window_outside_the_image_or_a_bad_circle_is_none() {
        let image = noisy(on_axis(1.5, 0.0), 1);
        let o = TrackOptions::default();
        assert_eq!(track_circle(&image, &Circle { x: -500.0, y: 240.0, r: 50.0 }, &o), None);
        assert_eq!(track_circle(&image, &Circle { x: 320.0, y: 240.0, r: f64::NAN }, &o), None);
        assert_eq!(track_circle(&image, &Circle { x: 320.0, y: 240.0, r: 0.0 }, &o), None);
    }

    #[test]
    fn the_secondary_disk_has_the_wrong_polarity() {
        // The white secondary disk, started on exactly: its rim votes away from its centre and the
        // primary rim is outside the window.
        let (c, g, d) = (cam(), LandmarkGeometry::default(), 1.5);
        let image = noisy(on_axis(d, 0.0), 2);
        let secondary = Circle { x: c.cx, y: c.cy, r: c.fx * g.secondary_radius / (d - g.secondary_offset) };
        assert_eq!(track_circle(&image, &secondary, &TrackOptions::default()), None);
    }

    #[test]
    fn inliers_are_the_rim_against_the_board_not_the_strip_or_the_secondary_disk() {
        let (c, d) = (cam(), 1.25);
        let (image, labels) = render_labeled(&room(), &[landmark()], on_axis(d, 0.0), &c, &Style::default());
        let r = c.fx * 0.25 / d;
        let (circle, inliers) =
            track(&image, &Circle { x: c.cx + 3.0, y: c.cy, r: 1.05 * r }, &TrackOptions::default())
                .expect("the landmark");
        let share = inliers.len() as f64 / (TAU * circle.r);
        eprintln!("{} inliers, {share:.2} of 2πr", inliers.len());
        assert!(share > 0.75, "{share}");
        for e in &inliers {
            let near = |want: fn(Label) -> bool| {
                (e.py.saturating_sub(2)..=e.py + 2)
                    .any(|y| (e.px.saturating_sub(2)..=e.px + 2).any(|x| want(labels.get(x, y))))
            };
            assert!(near(|l| l == Label::Board(0)) && near(|l| l == Label::Disk(0)), "{e:?}");
            assert!(!near(|l| l == Label::Secondary(0)), "{e:?}");
        }
        // The window holds plenty of edge pixels of the strip and the secondary disk (inside the
        // disk) that the polarity rule had to keep out of the vote.
        let inner_edges = edge_pixels(&sobel_region(&image, 0, 0, 640, 480), 100.0)
            .into_iter()
            .filter(|e| (e.x as f64 - c.cx).hypot(e.y as f64 - c.cy) < 0.9 * r)
            .count();
        assert!(inner_edges > 200, "{inner_edges}");
    }
}
