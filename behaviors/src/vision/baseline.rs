//! The practitioner's baseline for [`super::locate`]: what one would do with OpenCV (threshold,
//! contours, `fitEllipse`) — Otsu's threshold (`THRESH_OTSU`, not a fixed mid-grey), 8-connected
//! dark blobs, a free (rotated) direct least-squares ellipse on each blob's outline, the largest
//! plausible one, and the pose from that ellipse alone (`sparta landmark suite --baseline`).
//!
//! It uses none of the dissertation's constraints: the centre may lie anywhere, the major axis
//! may point anywhere, and neither the strip nor the secondary disk is looked for, so the sign of
//! θ is never known. Two steps go beyond the bare recipe, or even an unoccluded landmark would be
//! lost: the white strip cuts the dark disk into two blobs, so two blobs side by side are also
//! fitted as one (on their convex hull's outline); and an ellipse must fit its outline to 1 px
//! RMS, or a large dark clutter rectangle (which fills its ellipse as well as a disk does) would
//! be taken for the largest landmark.

use image::GrayImage;
use nalgebra::{Matrix2, Matrix3, Point2, Vector2, Vector3};

use super::camera::bearing_of_column;
use super::{Detection, Ellipse, SignFrom};
use sparta_drivers::profile::CameraModel;
use sparta_drivers::world::LandmarkGeometry;

/// Nearest and farthest landmark distance looked for, metres: the semi-major axis must lie
/// between f·R/5 m and f·R/1 m (the range [`super::LocateOptions`] searches by default).
const DISTANCE_RANGE_M: (f64, f64) = (1.0, 5.0);
/// Least share of its fitted ellipse's area a blob must fill (the landmark's dark pixels fill
/// about 0.83 of it: the strip and the secondary disk are white).
const MIN_FILL: f64 = 0.6;
/// Blobs smaller than this many pixels are noise, not looked at.
const MIN_PIXELS: usize = 50;
/// Two blobs are the halves of one disk cut by the strip when their rows overlap by at least
/// this share of the shorter one's height...
const HALVES_MIN_OVERLAP: f64 = 0.75;
/// ... and the columns between them are at most this share of the taller one's height (the
/// strip is a tenth of the diameter, less when seen at an angle).
const HALVES_MAX_GAP: f64 = 0.15;
/// Largest root-mean-square Sampson distance of the fitted outline points from their ellipse,
/// pixels: a disk's thresholded outline fits to about 0.3 px; a rectangle's, or an outline cut
/// straight by an occluder, does not (the area check alone passes both).
const MAX_RMS_PX: f64 = 1.0;
/// Outline points farther than this inside the convex hull of a blob (or pair), pixels, are not
/// fitted: the strip's edges and the notch of the secondary disk.
const HULL_GATE_PX: f64 = 1.5;

/// An ellipse in image pixels with any orientation: the output of [`fit_ellipse`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotatedEllipse {
    pub centre: Point2<f64>,
    /// Semi-major axis, pixels.
    pub major: f64,
    /// Semi-minor axis, pixels.
    pub minor: f64,
    /// Direction of the major axis from the image x axis, radians, in (−π/2, π/2] (image y
    /// grows downwards, so a positive angle turns clockwise on screen).
    pub angle: f64,
}

impl RotatedEllipse {
    pub fn area(&self) -> f64 {
        std::f64::consts::PI * self.major * self.minor
    }

    /// Sampson distance of `p` from the ellipse, pixels (the first-order geometric distance,
    /// positive outside).
    pub fn sampson(&self, p: Point2<f64>) -> f64 {
        let (s, c) = self.angle.sin_cos();
        let d = p - self.centre;
        let (u, v) = ((c * d.x + s * d.y) / self.major, (-s * d.x + c * d.y) / self.minor);
        let grad = Vector2::new(2.0 * u / self.major, 2.0 * v / self.minor).norm();
        (u * u + v * v - 1.0) / grad.max(1e-12)
    }

    /// The axis-aligned [`Ellipse`] of the same centre, its semi-axes assigned by which is nearer
    /// horizontal (the rotation is dropped).
    pub fn axis_aligned(&self) -> Ellipse {
        let (a, b) = if self.angle.abs() <= std::f64::consts::FRAC_PI_4 {
            (self.major, self.minor)
        } else {
            (self.minor, self.major)
        };
        Ellipse { x0: self.centre.x, y0: self.centre.y, a, b }
    }
}

/// The grey level t that splits the histogram into [0, t] and (t, 255] with the largest
/// between-class variance (Otsu 1979; OpenCV's `THRESH_OTSU`).
pub fn otsu_threshold(image: &GrayImage) -> u8 {
    let mut hist = [0u64; 256];
    for p in image.as_raw() {
        hist[*p as usize] += 1;
    }
    let total = image.as_raw().len() as f64;
    let sum_all: f64 = hist.iter().enumerate().map(|(g, &n)| g as f64 * n as f64).sum();
    let (mut below, mut sum_below, mut best) = (0.0, 0.0, (f64::MIN, 0u8));
    for (t, &n) in hist.iter().enumerate() {
        below += n as f64;
        sum_below += t as f64 * n as f64;
        let above = total - below;
        if below == 0.0 || above == 0.0 {
            continue;
        }
        let diff = sum_below / below - (sum_all - sum_below) / above;
        let between = below * above * diff * diff;
        if between > best.0 {
            best = (between, t as u8);
        }
    }
    best.1
}

/// A connected set of dark pixels.
#[derive(Debug, Clone, PartialEq)]
pub struct Blob {
    /// Its pixels, (x, y).
    pub pixels: Vec<(u32, u32)>,
    /// Its bounding box, inclusive: (x_min, y_min) and (x_max, y_max).
    pub min: (u32, u32),
    pub max: (u32, u32),
    /// Whether a pixel lies on the image's edge (the blob may go on outside it).
    pub touches_border: bool,
}

impl Blob {
    fn height(&self) -> u32 {
        self.max.1 - self.min.1 + 1
    }
}

/// The 8-connected blobs of pixels at or below `threshold` (OpenCV's contours see the same
/// connectivity), in raster order of their first pixel.
pub fn dark_blobs(image: &GrayImage, threshold: u8) -> Vec<Blob> {
    let (w, h) = image.dimensions();
    let dark = |x: u32, y: u32| image.get_pixel(x, y).0[0] <= threshold;
    let mut seen = vec![false; (w * h) as usize];
    let mut blobs = vec![];
    let mut stack = vec![];
    for y0 in 0..h {
        for x0 in 0..w {
            if seen[(y0 * w + x0) as usize] || !dark(x0, y0) {
                continue;
            }
            seen[(y0 * w + x0) as usize] = true;
            stack.push((x0, y0));
            let mut blob = Blob { pixels: vec![], min: (x0, y0), max: (x0, y0), touches_border: false };
            while let Some((x, y)) = stack.pop() {
                blob.pixels.push((x, y));
                blob.min = (blob.min.0.min(x), blob.min.1.min(y));
                blob.max = (blob.max.0.max(x), blob.max.1.max(y));
                blob.touches_border |= x == 0 || y == 0 || x == w - 1 || y == h - 1;
                for (dx, dy) in [(-1, -1), (0, -1), (1, -1), (-1, 0), (1, 0), (-1, 1), (0, 1), (1, 1)] {
                    let (nx, ny) = (x as i64 + dx, y as i64 + dy);
                    if nx < 0 || ny < 0 || nx >= w as i64 || ny >= h as i64 {
                        continue;
                    }
                    let (nx, ny) = (nx as u32, ny as u32);
                    let i = (ny * w + nx) as usize;
                    if !seen[i] && dark(nx, ny) {
                        seen[i] = true;
                        stack.push((nx, ny));
                    }
                }
            }
            blobs.push(blob);
        }
    }
    blobs
}

/// The outline of dark pixels: for every side a dark pixel shares with a light one (or with the
/// image's edge), the middle of that side. On a thresholded disk these points lie within half a
/// pixel of the true edge and, unlike the boundary pixels' centres, are not half a pixel inside.
pub fn crack_points<'a>(
    image: &GrayImage,
    threshold: u8,
    pixels: impl IntoIterator<Item = &'a (u32, u32)>,
) -> Vec<Point2<f64>> {
    let (w, h) = image.dimensions();
    let light = |x: i64, y: i64| {
        x < 0
            || y < 0
            || x >= w as i64
            || y >= h as i64
            || image.get_pixel(x as u32, y as u32).0[0] > threshold
    };
    let mut out = vec![];
    for &(x, y) in pixels {
        let (xi, yi) = (x as i64, y as i64);
        for (dx, dy) in [(-1, 0), (1, 0), (0, -1), (0, 1)] {
            if light(xi + dx, yi + dy) {
                out.push(Point2::new(x as f64 + 0.5 * dx as f64, y as f64 + 0.5 * dy as f64));
            }
        }
    }
    out
}

/// The convex hull of `points`, counter-clockwise in (x, y) (Andrew's monotone chain); fewer
/// than three distinct points give what there is.
pub fn convex_hull(points: &[Point2<f64>]) -> Vec<Point2<f64>> {
    let mut p: Vec<Point2<f64>> = points.to_vec();
    p.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    p.dedup();
    if p.len() < 3 {
        return p;
    }
    let cross = |o: &Point2<f64>, a: &Point2<f64>, b: &Point2<f64>| {
        (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x)
    };
    let mut hull: Vec<Point2<f64>> = Vec::with_capacity(2 * p.len());
    for pass in [p.clone(), p.iter().rev().copied().collect()] {
        let start = hull.len();
        for q in pass {
            while hull.len() >= start + 2 && cross(&hull[hull.len() - 2], &hull[hull.len() - 1], &q) <= 0.0 {
                hull.pop();
            }
            hull.push(q);
        }
        hull.pop();
    }
    hull
}

/// The points of `points` within `gate` pixels of the boundary of their convex hull: the outer
/// outline of a blob, without its concavities (the strip between two halves, notches and holes).
pub fn on_hull(points: &[Point2<f64>], gate: f64) -> Vec<Point2<f64>> {
    let hull = convex_hull(points);
    if hull.len() < 3 {
        return points.to_vec();
    }
    // Inside a convex polygon, the distance to its boundary is the least distance to its sides'
    // lines.
    let sides: Vec<(Point2<f64>, Vector2<f64>)> = (0..hull.len())
        .filter_map(|i| {
            let (a, b) = (hull[i], hull[(i + 1) % hull.len()]);
            let d = b - a;
            (d.norm() > 0.0).then(|| (a, Vector2::new(-d.y, d.x) / d.norm()))
        })
        .collect();
    points
        .iter()
        .copied()
        .filter(|p| sides.iter().map(|(a, n)| (p - a).dot(n).abs()).fold(f64::INFINITY, f64::min) <= gate)
        .collect()
}

/// The least-squares ellipse through `points` by Fitzgibbon, Pilu and Fisher's direct fit
/// (the conic minimising the algebraic distance subject to 4AC − B² = 1), solved in the reduced
/// 3 × 3 form of Halíř and Flusser (1998), on coordinates centred and scaled for conditioning.
/// `None` for fewer than six points or a degenerate fit.
pub fn fit_ellipse(points: &[Point2<f64>]) -> Option<RotatedEllipse> {
    if points.len() < 6 {
        return None;
    }
    let n = points.len() as f64;
    let mean = points.iter().fold(Vector2::zeros(), |s, p| s + p.coords) / n;
    let scale = (points.iter().map(|p| (p.coords - mean).norm_squared()).sum::<f64>() / n).sqrt();
    if scale <= 0.0 {
        return None;
    }
    let (mut s1, mut s2, mut s3) = (Matrix3::zeros(), Matrix3::zeros(), Matrix3::zeros());
    for p in points {
        let q = (p.coords - mean) / scale;
        let d1 = Vector3::new(q.x * q.x, q.x * q.y, q.y * q.y);
        let d2 = Vector3::new(q.x, q.y, 1.0);
        s1 += d1 * d1.transpose();
        s2 += d1 * d2.transpose();
        s3 += d2 * d2.transpose();
    }
    let t = -s3.try_inverse()? * s2.transpose();
    let m = s1 + s2 * t;
    // C1⁻¹·M with C1 the constraint 4AC − B² on (A, B, C).
    let m = Matrix3::from_rows(&[m.row(2) / 2.0, -m.row(1), m.row(0) / 2.0]);
    let quadratic = m
        .complex_eigenvalues()
        .iter()
        .filter(|l| l.im.abs() <= 1e-9 * (1.0 + l.re.abs()))
        .filter_map(|l| null_vector(&(m - Matrix3::identity() * l.re)))
        .find(|a| 4.0 * a[0] * a[2] - a[1] * a[1] > 0.0)?;
    let linear = t * quadratic;
    let e = conic_to_ellipse([quadratic[0], quadratic[1], quadratic[2], linear[0], linear[1], linear[2]])?;
    Some(RotatedEllipse {
        centre: Point2::from(e.centre.coords * scale + mean),
        major: e.major * scale,
        minor: e.minor * scale,
        angle: e.angle,
    })
}

/// A unit vector v with m·v ≈ 0 for a rank-2 matrix: the longest cross product of two rows.
fn null_vector(m: &Matrix3<f64>) -> Option<Vector3<f64>> {
    let rows = [m.row(0).transpose(), m.row(1).transpose(), m.row(2).transpose()];
    let v = [rows[0].cross(&rows[1]), rows[0].cross(&rows[2]), rows[1].cross(&rows[2])]
        .into_iter()
        .max_by(|a, b| a.norm_squared().total_cmp(&b.norm_squared()))?;
    (v.norm() > 0.0).then(|| v.normalize())
}

/// The ellipse of the conic Ax² + Bxy + Cy² + Dx + Ey + F = 0, `None` when it is not a real
/// ellipse.
fn conic_to_ellipse([a, b, c, d, e, f]: [f64; 6]) -> Option<RotatedEllipse> {
    let q = Matrix2::new(a, b / 2.0, b / 2.0, c);
    let centre = q.try_inverse()? * Vector2::new(-d / 2.0, -e / 2.0);
    // (p − centre)ᵀ·Q·(p − centre) = −F at the centre's value.
    let rhs = -(f + (d * centre.x + e * centre.y) / 2.0);
    let eig = q.symmetric_eigen();
    let axes = eig.eigenvalues.map(|l| rhs / l);
    if !(axes[0] > 0.0 && axes[1] > 0.0) {
        return None;
    }
    // The major axis belongs to the smaller eigenvalue (the larger rhs/λ).
    let (k_major, k_minor) = if axes[0] >= axes[1] { (0, 1) } else { (1, 0) };
    let dir = eig.eigenvectors.column(k_major);
    let mut angle = dir[1].atan2(dir[0]);
    if angle > std::f64::consts::FRAC_PI_2 {
        angle -= std::f64::consts::PI;
    } else if angle <= -std::f64::consts::FRAC_PI_2 {
        angle += std::f64::consts::PI;
    }
    Some(RotatedEllipse {
        centre: Point2::from(centre),
        major: axes[k_major].sqrt(),
        minor: axes[k_minor].sqrt(),
        angle,
    })
}

/// Root-mean-square Sampson distance of `points` from `e`, pixels.
fn rms(e: &RotatedEllipse, points: &[Point2<f64>]) -> f64 {
    (points.iter().map(|p| e.sampson(*p).powi(2)).sum::<f64>() / points.len().max(1) as f64).sqrt()
}

/// A plausible landmark outline: the fitted ellipse and the blobs it was fitted to.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    pub ellipse: RotatedEllipse,
    /// Indices into the blobs of [`dark_blobs`] (one, or the two halves either side of a strip).
    pub blobs: Vec<usize>,
    /// Dark pixels of those blobs.
    pub pixels: usize,
}

/// The blobs to fit: each blob not touching the image's edge, and each pair of them side by side
/// like the two halves of a disk cut by a vertical strip.
fn groups(blobs: &[Blob]) -> Vec<Vec<usize>> {
    let usable: Vec<usize> = (0..blobs.len())
        .filter(|&i| blobs[i].pixels.len() >= MIN_PIXELS && !blobs[i].touches_border)
        .collect();
    let mut out: Vec<Vec<usize>> = usable.iter().map(|&i| vec![i]).collect();
    for (k, &i) in usable.iter().enumerate() {
        for &j in &usable[k + 1..] {
            let (l, r) = if blobs[i].min.0 <= blobs[j].min.0 {
                (&blobs[i], &blobs[j])
            } else {
                (&blobs[j], &blobs[i])
            };
            let overlap = l.max.1.min(r.max.1) as f64 - l.min.1.max(r.min.1) as f64 + 1.0;
            let gap = r.min.0 as f64 - l.max.0 as f64 - 1.0;
            let (short, tall) = (l.height().min(r.height()) as f64, l.height().max(r.height()) as f64);
            if overlap >= HALVES_MIN_OVERLAP * short && (0.0..=HALVES_MAX_GAP * tall).contains(&gap) {
                out.push(vec![i, j]);
            }
        }
    }
    out
}

/// Every plausible landmark outline in `image`, the largest (in dark pixels) first: Otsu
/// threshold, 8-connected dark blobs (and strip-cut pairs) clear of the image's edge, the direct
/// ellipse fit on their hull outline, kept when the semi-major axis is that of the landmark
/// between 1 and 5 m (f·R/b with f = `camera.fx`), the blobs fill at least 0.6 of the ellipse
/// and the outline fits it to [`MAX_RMS_PX`]. Any orientation and any centre pass.
pub fn candidates(image: &GrayImage, camera: &CameraModel, geometry: &LandmarkGeometry) -> Vec<Candidate> {
    let threshold = otsu_threshold(image);
    let blobs = dark_blobs(image, threshold);
    let f_r = camera.fx * geometry.primary_radius;
    let (min_major, max_major) = (f_r / DISTANCE_RANGE_M.1, f_r / DISTANCE_RANGE_M.0);
    let mut out: Vec<Candidate> = groups(&blobs)
        .into_iter()
        .filter_map(|g| {
            let pixels: usize = g.iter().map(|&i| blobs[i].pixels.len()).sum();
            let outline = crack_points(image, threshold, g.iter().flat_map(|&i| &blobs[i].pixels));
            let outline = on_hull(&outline, HULL_GATE_PX);
            let ellipse = fit_ellipse(&outline)?;
            let plausible = (min_major..=max_major).contains(&ellipse.major)
                && pixels as f64 >= MIN_FILL * ellipse.area()
                && rms(&ellipse, &outline) <= MAX_RMS_PX;
            plausible.then_some(Candidate { ellipse, blobs: g, pixels })
        })
        .collect();
    out.sort_by_key(|c| std::cmp::Reverse(c.pixels));
    out
}

/// The practitioner's answer to [`super::locate`]: the largest of [`candidates`], posed from its
/// ellipse alone — D = f·R/b with b the semi-major axis, |θ| = acos(minor/major) (eq. 5.17; the
/// sign is not observable, so `aspect` ≥ 0 and `sign_from` is [`SignFrom::Unknown`]), the
/// bearing of the ellipse's centre column (eq. 5.1), the strip taken to be at that column.
/// `None` when no blob is plausible.
pub fn locate_baseline(
    image: &GrayImage,
    camera: &CameraModel,
    geometry: &LandmarkGeometry,
) -> Option<Detection> {
    let e = candidates(image, camera, geometry).first()?.ellipse;
    Some(Detection {
        ellipse: e.axis_aligned(),
        strip_x: e.centre.x,
        distance_m: camera.fx * geometry.primary_radius / e.major,
        aspect: (e.minor / e.major).clamp(0.0, 1.0).acos(),
        bearing: bearing_of_column(camera, e.centre.x),
        sign_from: SignFrom::Unknown,
        secondary_seen: false,
        strip_seen: false,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vision::geometry::centre_offset_px;
    use sparta_drivers::sim::vision_scenes::{Case, Kind, Side, camera_model, render_case};

    /// A dark (30) ellipse on a light (200) ground, each pixel the share of its 8 × 8 samples
    /// inside.
    fn dark_ellipse(e: &RotatedEllipse) -> GrayImage {
        GrayImage::from_fn(640, 480, |x, y| {
            let mut inside = 0;
            for i in 0..8 {
                for j in 0..8 {
                    let p = Point2::new(
                        x as f64 + (i as f64 + 0.5) / 8.0 - 0.5,
                        y as f64 + (j as f64 + 0.5) / 8.0 - 0.5,
                    );
                    inside += (e.sampson(p) < 0.0) as u32;
                }
            }
            image::Luma([(200.0 - 170.0 * inside as f64 / 64.0).round() as u8])
        })
    }

    #[test]
    fn the_direct_fit_recovers_a_rotated_dark_ellipse() {
        for (angle, major, minor) in [(0.5, 90.4, 55.2), (-1.2, 160.0, 150.0), (1.5, 45.3, 20.7)] {
            let truth = RotatedEllipse { centre: Point2::new(301.3, 247.6), major, minor, angle };
            let found = candidates(&dark_ellipse(&truth), &camera_model(), &LandmarkGeometry::default());
            let [c] = found.as_slice() else { panic!("{truth:?}: {found:?}") };
            let e = c.ellipse;
            assert!((e.centre - truth.centre).norm() < 0.5, "{e:?} against {truth:?}");
            assert!((e.major - major).abs() < 0.5 && (e.minor - minor).abs() < 0.5, "{e:?}");
            // The major axis's end within half a pixel of where it should be.
            assert!((e.angle - angle).abs() * major < 0.5, "{e:?}");
        }
    }

    #[test]
    fn the_pose_is_the_ellipse_read_by_eq_5_17() {
        let truth =
            RotatedEllipse { centre: Point2::new(400.0, 239.5), major: 80.0, minor: 40.0, angle: 1.5 };
        let camera = camera_model();
        let det =
            locate_baseline(&dark_ellipse(&truth), &camera, &LandmarkGeometry::default()).expect("found");
        assert!((det.distance_m - 800.0 * 0.25 / 80.0).abs() < 0.02, "{det:?}");
        assert!((det.aspect.to_degrees() - 60.0).abs() < 1.0, "{det:?}");
        assert!((det.bearing - bearing_of_column(&camera, 400.0)).abs() < 1e-3, "{det:?}");
        assert_eq!((det.sign_from, det.strip_seen, det.secondary_seen), (SignFrom::Unknown, false, false));
        // Nearly vertical: `b` is the major axis.
        assert!((det.ellipse.b - 80.0).abs() < 0.5 && (det.ellipse.a - 40.0).abs() < 0.5);
    }

    #[test]
    fn a_rendered_landmark_is_fitted_across_its_strip_without_a_sign() {
        let camera = camera_model();
        let geometry = LandmarkGeometry::default();
        for (d, theta) in [(1.6, -45.0), (2.5, 30.0), (4.0, 15.0)] {
            let (image, truth) = render_case(&Case::new(Kind::Landmark, d, theta, 0.0, 0.0, Side::None, 7));
            let found = candidates(&image, &camera, &geometry);
            assert_eq!(found.first().map(|c| c.blobs.len()), Some(2), "D {d} θ {theta}: the two halves");
            let det = locate_baseline(&image, &camera, &geometry).expect("found");
            assert!((det.distance_m / truth.distance_m - 1.0).abs() < 0.02, "D {d} θ {theta}: {det:?}");
            assert!((det.aspect - truth.aspect.abs()).abs().to_degrees() < 3.0, "D {d} θ {theta}: {det:?}");
            // The ellipse's centre is the middle of its width, off the true centre by eq. 5.30.
            let offset = centre_offset_px(camera.fx, d, geometry.primary_radius, theta.to_radians());
            assert!(
                ((det.strip_x - truth.centre_x).abs() - offset.abs()).abs() < 1.0,
                "D {d} θ {theta}: {det:?}"
            );
            assert!(det.aspect >= 0.0 && det.sign_from == SignFrom::Unknown && !det.strip_seen);
        }
    }

    #[test]
    fn a_decoy_disk_passes_and_a_half_hidden_landmark_is_lost() {
        let (camera, geometry) = (camera_model(), LandmarkGeometry::default());
        let run = |case: Case| locate_baseline(&render_case(&case).0, &camera, &geometry);
        assert!(run(Case::new(Kind::DecoyDisk, 2.5, 45.0, 8.0, 0.0, Side::None, 3)).is_some());
        for kind in [Kind::DarkBox, Kind::ClutterOnly] {
            assert_eq!(run(Case::new(kind, 2.5, 45.0, 8.0, 0.0, Side::None, 3)), None, "{kind:?}");
        }
        // The panel is lighter than Otsu's threshold here: the disk's outline is cut straight,
        // and no ellipse fits it.
        let case = Case::new(Kind::Landmark, 3.0, 15.0, 8.0, 0.5, Side::Left, 100_042);
        let (image, truth) = render_case(&case);
        assert!(truth.occluder.is_some_and(|o| o.grey > otsu_threshold(&image)));
        assert_eq!(locate_baseline(&image, &camera, &geometry), None);
    }
}
