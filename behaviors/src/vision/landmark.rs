//! From an ellipse to a landmark (SPEC §4, §5.4–5.6): verify that a dark ellipse is the primary
//! disk — dark inside a white board, the white strip through it, the proportions right — and
//! measure the pose exactly: the strip marks the true centre (bearing φ = atan(d′/f)), its
//! length gives the distance (D = 2fR/h_strip, free of the ellipse height's bias), the width
//! seen from the line of sight gives |θ| (eq. 5.20–5.21), the secondary disk's side of the strip
//! gives the sign, and its parallax against the strip gives θ where acos is ill-conditioned.

use image::GrayImage;

use super::camera::{bearing_of_column, rotate_column};
use super::geometry::{aspect_from_parallax, aspect_from_width, centre_offset_px};
use super::{Detection, Ellipse, SignFrom};
use sparta_drivers::profile::CameraModel;
use sparta_drivers::world::LandmarkGeometry;

/// Why an ellipse is not taken for a landmark.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rejection {
    /// Not dark inside a bright surround.
    NotDark,
    /// No white strip through it.
    NoStrip,
    /// The strip, the width and the height do not fit one disk.
    Proportions,
}

/// Grey levels of the disk and of its board.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Levels {
    pub dark: f64,
    pub bright: f64,
}

impl Levels {
    fn at(&self, fraction: f64) -> f64 {
        self.dark + fraction * (self.bright - self.dark)
    }
}

/// The strip as measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Strip {
    /// Image column of its centre line.
    pub x: f64,
    /// Its width, pixels.
    pub width: f64,
}

/// The secondary disk as measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Secondary {
    /// Image column of the middle of its projection.
    pub x: f64,
}

fn pixel(image: &GrayImage, x: i64, y: i64) -> Option<f64> {
    (x >= 0 && y >= 0 && (x as u32) < image.width() && (y as u32) < image.height())
        .then(|| image.get_pixel(x as u32, y as u32).0[0] as f64)
}

/// Dark and bright levels: the darker quarter inside the ellipse (away from the strip and the
/// centre) and the brighter half of a ring just outside it. `None` unless the inside is clearly
/// darker.
pub fn levels(image: &GrayImage, e: &Ellipse) -> Option<Levels> {
    let mut inside = Vec::new();
    let mut outside = Vec::new();
    for k in 0..72 {
        let t = k as f64 * std::f64::consts::TAU / 72.0;
        let (c, s) = (t.cos(), t.sin());
        // Skip the strip's and the secondary disk's directions.
        if c.abs() > 0.25 && s.abs() > 0.3 {
            for r in [0.55, 0.7, 0.82] {
                let v =
                    pixel(image, (e.x0 + r * e.a * c).round() as i64, (e.y0 + r * e.b * s).round() as i64);
                inside.extend(v);
            }
        }
        for r in [1.15, 1.25] {
            outside.extend(pixel(
                image,
                (e.x0 + r * e.a * c).round() as i64,
                (e.y0 + r * e.b * s).round() as i64,
            ));
        }
    }
    if inside.len() < 10 || outside.len() < 20 {
        return None;
    }
    inside.sort_by(f64::total_cmp);
    outside.sort_by(f64::total_cmp);
    let dark = inside[inside.len() / 4];
    let bright = outside[outside.len() * 3 / 4];
    // At least a fifth of the inside samples dark: the disk shows past any occluder.
    let dark_share =
        inside.iter().filter(|&&v| v < dark + 0.25 * (bright - dark)).count() as f64 / inside.len() as f64;
    (bright - dark > 80.0 && dark_share >= 0.2).then_some(Levels { dark, bright })
}

/// The strip: in rows 0.3–0.85 b above and below the centre, a bright run across the disk's
/// chord with the disk's black on both sides; its centre (grey-weighted, sub-pixel) and width.
/// Rows where one side of the run is not black (an occluder's edge cuts the strip) give only
/// their black-side edge, used when no row shows the strip whole.
pub fn find_strip(image: &GrayImage, e: &Ellipse, lv: &Levels) -> Option<Strip> {
    let bright_at = lv.at(0.6);
    let black_at = lv.at(0.3);
    let max_width = 0.32 * e.a + 2.0;
    let mut whole: Vec<(f64, f64)> = Vec::new(); // (centre, width)
    let mut clipped: Vec<(f64, bool)> = Vec::new(); // (edge, edge is the run's left)
    let rows = (0.85 * e.b - 0.3 * e.b).max(1.0) as usize;
    for k in 0..=rows {
        for side in [-1.0, 1.0] {
            let dy = (0.3 * e.b + k as f64) * side;
            let y = (e.y0 + dy).round() as i64;
            let half = e.a * (1.0 - (dy / e.b).powi(2)).max(0.0).sqrt() * 0.85;
            let (xa, xb) = ((e.x0 - half).round() as i64, (e.x0 + half).round() as i64);
            let row: Vec<f64> = (xa..=xb).map(|x| pixel(image, x, y).unwrap_or(lv.bright)).collect();
            let mut i = 0;
            while i < row.len() {
                if row[i] < bright_at {
                    i += 1;
                    continue;
                }
                let start = i;
                while i < row.len() && row[i] >= bright_at {
                    i += 1;
                }
                let end = i; // run is [start, end)
                if start == 0 || end >= row.len() || (end - start) as f64 > max_width {
                    continue;
                }
                // Flanks: the pixels one and two beyond the run.
                let flank = |j: i64| -> bool {
                    let j = j.clamp(0, row.len() as i64 - 1) as usize;
                    row[j] < black_at
                };
                let left_black = flank(start as i64 - 2) || flank(start as i64 - 1);
                let right_black = flank(end as i64) || flank(end as i64 + 1);
                // Half-level crossings of the run's two sides, sub-pixel.
                let half_level = lv.at(0.5);
                let cross = |a: usize, b: usize| -> f64 {
                    let (va, vb) = (row[a], row[b]);
                    a as f64 + ((half_level - va) / (vb - va)).clamp(0.0, 1.0) * (b as f64 - a as f64)
                };
                let left = cross(start - 1, start) + xa as f64;
                let right = cross(end - 1, end) + xa as f64;
                match (left_black, right_black) {
                    (true, true) => {
                        // Grey-weighted centroid over the run and a pixel either side.
                        let (mut sw, mut sx) = (0.0, 0.0);
                        let from = start.saturating_sub(1);
                        for (j, v) in row.iter().enumerate().take(end + 1).skip(from) {
                            let w = (v - lv.dark).max(0.0);
                            sw += w;
                            sx += w * (j as f64 + xa as f64);
                        }
                        whole.push((sx / sw, right - left));
                    }
                    (true, false) => clipped.push((left, true)),
                    (false, true) => clipped.push((right, false)),
                    _ => {}
                }
            }
        }
    }
    if whole.len() >= 4 {
        let x = robust_mean(whole.iter().map(|w| w.0).collect(), 1.5)?;
        let width = robust_mean(whole.iter().map(|w| w.1).collect(), 1.5)?;
        return Some(Strip { x, width });
    }
    // Only clipped rows: the strip's black-side edge and the width a strip has on this disk.
    if clipped.len() >= 6 {
        let width = if whole.is_empty() {
            0.2 * e.a
        } else {
            whole.iter().map(|w| w.1).sum::<f64>() / whole.len() as f64
        };
        let lefts = clipped.iter().filter(|c| c.1).count();
        let use_left = lefts * 2 >= clipped.len();
        let edges: Vec<f64> = clipped.iter().filter(|c| c.1 == use_left).map(|c| c.0).collect();
        let edge = robust_mean(edges, 1.5)?;
        let x = if use_left { edge + width / 2.0 } else { edge - width / 2.0 };
        return Some(Strip { x, width });
    }
    None
}

/// The mean of the values within `gate` of their median.
fn robust_mean(mut v: Vec<f64>, gate: f64) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let m = v[v.len() / 2];
    let near: Vec<f64> = v.into_iter().filter(|x| (x - m).abs() <= gate).collect();
    Some(near.iter().sum::<f64>() / near.len() as f64)
}

/// The secondary disk: in each column beside the strip, the white run through the horizon row
/// with the primary disk's black above and below it is a chord of the secondary disk's
/// projection, an ellipse centred on the horizon; chord² is a quadratic in the column
/// (c² = A x² + B x + C), whose vertex is the ellipse's middle — found from whatever part of it
/// an occluder and the strip leave. `r_px` is its expected vertical semi-axis, `half_width_px`
/// its expected horizontal one (r_px·cos θ); `reach` how far from the strip its middle may be,
/// pixels.
pub fn find_secondary(
    image: &GrayImage,
    e: &Ellipse,
    strip: &Strip,
    lv: &Levels,
    r_px: f64,
    half_width_px: f64,
    reach: f64,
) -> Option<Secondary> {
    if r_px < 1.5 {
        return None;
    }
    let half = lv.at(0.5);
    let black = lv.at(0.3);
    let y0 = e.y0.round() as i64;
    let limit = (1.6 * r_px).ceil() as i64 + 2;
    let strip_lo = strip.x - strip.width / 2.0 - 1.5;
    let strip_hi = strip.x + strip.width / 2.0 + 1.5;
    let span = (reach + 1.3 * r_px).min(0.85 * e.a);
    let (xa, xb) = ((strip.x - span).floor() as i64, (strip.x + span).ceil() as i64);
    let at = |x: i64, y: i64| pixel(image, x, y).unwrap_or(lv.bright);
    // The half-level crossing going from row `y` (bright) one way, sub-pixel; `None` unless the
    // primary disk's black follows.
    let crossing = |x: i64, dir: i64| -> Option<f64> {
        let mut y = y0;
        for _ in 0..limit {
            let next = y + dir;
            let (v, w) = (at(x, y), at(x, next));
            if w < half {
                if at(x, next + dir) >= black && at(x, next + 2 * dir) >= black {
                    return None;
                }
                return Some(y as f64 + dir as f64 * ((v - half) / (v - w)).clamp(0.0, 1.0));
            }
            y = next;
        }
        None
    };
    let mut samples: Vec<(f64, f64)> = Vec::new();
    for x in xa..=xb {
        let xf = x as f64;
        if xf >= strip_lo && xf <= strip_hi || at(x, y0) < half {
            continue;
        }
        let (Some(top), Some(bottom)) = (crossing(x, -1), crossing(x, 1)) else { continue };
        let chord = bottom - top;
        // Centred on the horizon, no taller than the disk.
        if ((top + bottom) / 2.0 - e.y0).abs() > 1.5 || chord > 2.0 * r_px * 1.3 + 1.0 {
            continue;
        }
        samples.push((xf, chord * chord));
    }
    if samples.len() < 3 {
        return None;
    }
    let (lo, hi) =
        samples.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), s| (l.min(s.0), h.max(s.0)));
    // The vertex of the chord parabola, when it is one and the disk's shape.
    let vertex =
        (hi - lo >= 2.0).then(|| chord_vertex(&samples)).flatten().filter(|&(centre, height, half_width)| {
            (height - r_px).abs() <= 0.3 * r_px + 1.0
                && half_width <= 1.3 * r_px + 1.0
                && half_width >= 0.2 * r_px
                && centre
                    >= lo
                        - 0.35 * r_px
                        - if lo <= strip_hi + 2.0 && lo >= strip.x { strip.width } else { 0.0 }
                && centre
                    <= hi
                        + 0.35 * r_px
                        + if hi >= strip_lo - 2.0 && hi <= strip.x { strip.width } else { 0.0 }
        });
    if let Some((centre, ..)) = vertex
        && centre > lo + 1.0
        && centre < hi - 1.0
    {
        return ((centre - strip.x).abs() <= reach + 1.0).then_some(Secondary { x: centre });
    }
    // With the vertex outside the columns seen, or no parabola of the disk's shape through them,
    // the part seen lies beside the strip or an occluder that hides the rest: on the vertex's
    // side, or else on the side where the primary disk's black does not follow the last column
    // seen.
    let side = match vertex {
        Some((centre, ..)) => {
            if centre >= hi - 1.0 {
                1.0
            } else {
                -1.0
            }
        }
        None => {
            let black_beyond = |x: f64| at(x.round() as i64, y0) < black;
            match (black_beyond(lo - 1.5), black_beyond(hi + 1.5)) {
                (true, false) => 1.0,
                (false, true) => -1.0,
                _ => return None,
            }
        }
    };
    // Seen from one side only (the rest under the strip or an occluder): the vertex is an
    // extrapolation. Take the disk's known shape instead — semi-axes `half_width_px` across and
    // `r_px` up — and place its middle from each chord: x ± a₂·√(1 − (c/2b₂)²).
    let mut from_chords: Vec<f64> = samples
        .iter()
        .filter_map(|&(x, c2)| {
            let u = c2.sqrt() / (2.0 * r_px);
            (0.3..=0.92).contains(&u).then(|| x + side * half_width_px * (1.0 - u * u).sqrt())
        })
        .collect();
    if from_chords.len() < 2 {
        return None;
    }
    from_chords.sort_by(f64::total_cmp);
    let x = from_chords[from_chords.len() / 2];
    ((x - strip.x).abs() <= reach + 1.0).then_some(Secondary { x })
}

/// The vertex of c² = A x² + B x + C fitted to (column, chord²) samples by least squares:
/// (its column, the ellipse's vertical semi-axis, its horizontal one); `None` unless it opens
/// downwards.
fn chord_vertex(samples: &[(f64, f64)]) -> Option<(f64, f64, f64)> {
    // x centred for conditioning.
    let xm = samples.iter().map(|s| s.0).sum::<f64>() / samples.len() as f64;
    let mut m = nalgebra::Matrix3::<f64>::zeros();
    let mut v = nalgebra::Vector3::<f64>::zeros();
    for &(x, c2) in samples {
        let u = x - xm;
        let row = nalgebra::Vector3::new(u * u, u, 1.0);
        m += row * row.transpose();
        v += row * c2;
    }
    let p = m.try_inverse()? * v;
    let (a, b, c) = (p[0], p[1], p[2]);
    if !(a < 0.0) {
        return None;
    }
    let peak = (c - b * b / (4.0 * a)).max(0.0);
    Some((xm - b / (2.0 * a), peak.sqrt() / 2.0, (peak / -a).sqrt()))
}

/// Without the strip, the share of the outline that must be seen (an arc of 160°): on a shorter
/// arc the centre, a and b trade for each other and the aspect is not to be trusted (measured:
/// errors past 8° on a 130° arc at 4 m).
pub const MIN_OUTLINE_WITHOUT_STRIP: f64 = 160.0 / 360.0;

/// Verify `e` and measure the landmark's pose (see the module doc). `outline_seen` is the share
/// of its outline the edge pixels support.
pub fn measure(
    image: &GrayImage,
    e: &Ellipse,
    camera: &CameraModel,
    geometry: &LandmarkGeometry,
    max_aspect: f64,
    outline_seen: f64,
) -> Result<Detection, Rejection> {
    let r = geometry.primary_radius;
    let lv = levels(image, e).ok_or(Rejection::NotDark)?;
    let Some(strip) = find_strip(image, e, &lv) else {
        return if outline_seen >= MIN_OUTLINE_WITHOUT_STRIP && strip_may_be_hidden(image, e, &lv) {
            measure_without_strip(e, camera, r, max_aspect)
        } else {
            Err(Rejection::NoStrip)
        };
    };
    // The strip is the vertical diameter: its length is the ellipse's height at its column.
    let u = (strip.x - e.x0) / e.a;
    if u.abs() > 0.6 {
        return Err(Rejection::Proportions);
    }
    let h_strip = 2.0 * e.b * (1.0 - u * u).sqrt();
    let bearing = bearing_of_column(camera, strip.x);
    // Forward depth of the centre is D cos φ.
    let distance = 2.0 * camera.fy * r / (h_strip * bearing.cos());
    // Seen from the line of sight (a virtual camera turned by φ), the disk is on the axis and
    // eq. 5.18 holds exactly for the two ends of its horizontal diameter.
    let xl = rotate_column(camera, e.x0 - e.a, bearing);
    let xr = rotate_column(camera, e.x0 + e.a, bearing);
    let xs = rotate_column(camera, strip.x, bearing);
    let w = xr - xl;
    let f = camera.fx;
    // Proportions: a strip a tenth of the disk's width, the width no more than a frontal disk's,
    // the height no less than the strip's.
    let frontal = 2.0 * f * r / distance;
    let strip_share = strip.width / w;
    let expected_share = geometry.strip_width / (2.0 * r);
    if !(w <= frontal * 1.08 + 2.0
        && w >= frontal * max_aspect.cos() * 0.8
        && (strip_share - expected_share).abs() <= 0.6 * expected_share + 2.0 / w
        && e.b >= 0.97 * h_strip / 2.0)
    {
        return Err(Rejection::Proportions);
    }
    let theta_w = aspect_from_width(f, distance, r, w.min(frontal)).unwrap_or(0.0);
    // The secondary disk: its side of the strip is the sign, its parallax the angle.
    let offset = geometry.secondary_offset;
    let r2_px = camera.fy * geometry.secondary_radius / (distance - offset * theta_w.cos());
    let reach = f * offset * max_aspect.sin() / (distance - offset) + 2.0;
    let secondary = if geometry.secondary_radius > 0.0 {
        find_secondary(image, e, &strip, &lv, r2_px, r2_px * theta_w.cos(), reach)
    } else {
        None
    };
    let centre_side = (xl + xr) / 2.0 - xs; // > 0 when θ > 0 (the near side is on the right)
    let (aspect, sign_from) = match secondary {
        Some(s) => {
            // The middle of the secondary's projection is off its centre by eq. 5.30 (its own
            // radius, its own depth), towards the near side.
            let xs2 = rotate_column(camera, s.x, bearing);
            let mut theta = theta_w.copysign(xs - xs2);
            for _ in 0..3 {
                let c2 =
                    centre_offset_px(f, distance - offset * theta.cos(), geometry.secondary_radius, theta);
                let parallax = xs - (xs2 - c2);
                let theta_p = aspect_from_parallax(f, distance, offset, parallax).unwrap_or(theta);
                theta = fuse(f, distance, r, offset, w, theta_w, theta_p);
            }
            (theta, SignFrom::SecondaryDisk)
        }
        None => (theta_w.copysign(centre_side), SignFrom::CentreOffset),
    };
    Ok(Detection {
        ellipse: *e,
        strip_x: strip.x,
        distance_m: distance,
        aspect,
        bearing,
        sign_from,
        secondary_seen: secondary.is_some(),
        strip_seen: true,
    })
}

/// Whether something other than the disk covers its middle (columns within 0.35 a of the
/// centre that are neither the disk's black nor white in most rows 0.3–0.8 b from the centre),
/// so that a missing strip may be hidden rather than absent.
fn strip_may_be_hidden(image: &GrayImage, e: &Ellipse, lv: &Levels) -> bool {
    let (black, white) = (lv.at(0.3), lv.at(0.7));
    let band = (0.35 * e.a).ceil() as i64;
    let mut hidden = 0;
    for dx in -band..=band {
        let x = e.x0.round() as i64 + dx;
        let (mut grey, mut n) = (0, 0);
        let mut dy = 0.3 * e.b;
        while dy <= 0.8 * e.b {
            for y in [e.y0 - dy, e.y0 + dy] {
                if let Some(v) = pixel(image, x, y.round() as i64) {
                    n += 1;
                    if v > black && v < white {
                        grey += 1;
                    }
                }
            }
            dy += 1.0;
        }
        if n > 0 && grey * 10 >= n * 6 {
            hidden += 1;
        }
    }
    hidden as f64 >= (0.1 * e.a).max(2.0)
}

/// Where the ends of the horizontal diameter appear (image columns) and the ellipse's vertical
/// semi-axis, for a disk of radius `r` at distance `d`, aspect `theta` and bearing `phi`: the
/// exact projection (the disk's outline is exactly an ellipse centred on the horizon row).
pub fn project_disk(camera: &CameraModel, r: f64, d: f64, theta: f64, phi: f64) -> (f64, f64, f64) {
    // Camera frame: x forward, y left. The normal faces the camera, turned by −θ (SPEC §4).
    let c = (d * phi.cos(), d * phi.sin());
    let back = phi + std::f64::consts::PI - theta;
    let n = (back.cos(), back.sin());
    let h = (-n.1, n.0);
    let column = |u: f64| {
        let (x, y) = (c.0 + u * h.0, c.1 + u * h.1);
        camera.cx - camera.fx * y / x
    };
    let (x1, x2) = (column(r), column(-r));
    // The vertical semi-axis: the highest rim point, by golden-section search over the rim angle.
    let height = |t: f64| {
        let u = r * t.cos();
        camera.fy * r * t.sin() / (c.0 + u * h.0)
    };
    let (mut lo, mut hi) = (0.2f64, std::f64::consts::PI - 0.2);
    for _ in 0..60 {
        let m1 = hi - (hi - lo) * 0.618_033_988_75;
        let m2 = lo + (hi - lo) * 0.618_033_988_75;
        if height(m1) < height(m2) {
            lo = m1;
        } else {
            hi = m2;
        }
    }
    (x1.min(x2), x1.max(x2), height(0.5 * (lo + hi)))
}

/// The pose from the ellipse alone (the strip hidden): distance, |θ| and bearing such that the
/// exact projection has the ellipse's two horizontal ends and its height (Gauss–Newton from
/// D = fR/b, θ = acos(a/b), the bearing of its middle). The sign of θ is not observable from
/// the outline — only the strip and the secondary disk tell it — so it is reported as unknown,
/// and the bearing is good to the perceived-centre offset (eq. 5.30).
fn measure_without_strip(
    e: &Ellipse,
    camera: &CameraModel,
    r: f64,
    max_aspect: f64,
) -> Result<Detection, Rejection> {
    if !(e.a <= e.b * 1.1 && e.a >= e.b * max_aspect.cos() * 0.8) {
        return Err(Rejection::Proportions);
    }
    let target = nalgebra::Vector3::new(e.x0 - e.a, e.x0 + e.a, e.b);
    let model = |p: &nalgebra::Vector3<f64>| {
        let (xl, xr, b) = project_disk(camera, r, p[0], p[1], p[2]);
        nalgebra::Vector3::new(xl, xr, b)
    };
    let mut p = nalgebra::Vector3::new(
        camera.fy * r / e.b,
        (e.a / e.b).clamp(0.0, 1.0).acos().max(0.02),
        bearing_of_column(camera, e.x0),
    );
    for _ in 0..12 {
        let f0 = model(&p);
        let mut j = nalgebra::Matrix3::zeros();
        for k in 0..3 {
            let mut q = p;
            let h = if k == 0 { 1e-5 * p[0] } else { 1e-6 };
            q[k] += h;
            j.set_column(k, &((model(&q) - f0) / h));
        }
        let Some(step) = j.try_inverse().map(|ji| ji * (target - f0)) else { break };
        p += step;
        p[1] = p[1].clamp(0.0, max_aspect + 0.2);
        if step.norm() < 1e-9 {
            break;
        }
    }
    let residual = (model(&p) - target).norm();
    if !(p.iter().all(|v| v.is_finite()) && p[0] > 0.0 && residual < 1.0) {
        return Err(Rejection::Proportions);
    }
    Ok(Detection {
        ellipse: *e,
        strip_x: super::camera::column_of_bearing(camera, p[2]),
        distance_m: p[0],
        aspect: p[1],
        bearing: p[2],
        sign_from: SignFrom::Unknown,
        secondary_seen: false,
        strip_seen: false,
    })
}

/// The aspect from the width (|θ|, `theta_w`) and from the parallax (signed, `theta_p`), weighted
/// by how well each is conditioned at the estimate: the width's through dθ/dw (acos is flat near
/// 0), the parallax's through dθ/dp = (D − offset cos θ)/(f·offset·cos θ).
fn fuse(f: f64, d: f64, r: f64, offset: f64, w: f64, theta_w: f64, theta_p: f64) -> f64 {
    const SD_WIDTH_PX: f64 = 0.35;
    const SD_DISTANCE: f64 = 0.003;
    const SD_PARALLAX_PX: f64 = 0.3;
    let sign = if theta_p == 0.0 { 1.0 } else { theta_p.signum() };
    let at = |w: f64, d: f64| aspect_from_width(f, d, r, w).unwrap_or(0.0);
    let dw = (at(w - 0.5, d) - at(w + 0.5, d)).abs();
    let dd = (at(w, d * (1.0 + SD_DISTANCE)) - at(w, d * (1.0 - SD_DISTANCE))).abs() / 2.0;
    let sd_w = (dw * SD_WIDTH_PX).hypot(dd).max(1e-4);
    let c = theta_p.cos().max(0.2);
    let sd_p = (SD_PARALLAX_PX * (d - offset * c) / (f * offset * c)).max(1e-4);
    let (ww, wp) = (1.0 / (sd_w * sd_w), 1.0 / (sd_p * sd_p));
    (ww * theta_w * sign + wp * theta_p) / (ww + wp)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vision::geometry::{centre_offset_px, projected_width};

    use sparta_drivers::sim::vision_scenes::camera_model as camera;

    #[test]
    fn the_exact_projection_on_the_axis_is_eq_5_18_and_5_30() {
        let c = camera();
        for deg in [-50.0f64, -10.0, 0.0, 25.0, 60.0] {
            let t = deg.to_radians();
            let (xl, xr, b) = project_disk(&c, 0.25, 2.0, t, 0.0);
            assert!((xr - xl - projected_width(800.0, 2.0, 0.25, t)).abs() < 1e-9, "{deg}");
            // The true centre (the principal point) is c left of the middle when θ > 0.
            assert!(((xl + xr) / 2.0 - c.cx - centre_offset_px(800.0, 2.0, 0.25, t)).abs() < 1e-9, "{deg}");
            // The height is at least the strip's half-length fR/D, more when tilted.
            assert!((100.0 - 1e-9..100.0 * 1.01).contains(&b), "{deg}: {b}");
        }
        // Off the axis by φ the disk appears at its bearing.
        let (xl, xr, _) = project_disk(&c, 0.25, 3.0, 0.0, 8f64.to_radians());
        let centre = super::super::camera::column_of_bearing(&c, 8f64.to_radians());
        assert!(xl < centre && centre < xr);
    }

    #[test]
    fn the_pose_from_the_outline_inverts_the_projection() {
        let c = camera();
        let (d, t, phi) = (2.2, 35f64.to_radians(), -5f64.to_radians());
        let (xl, xr, b) = project_disk(&c, 0.25, d, t, phi);
        let e = Ellipse { x0: (xl + xr) / 2.0, y0: c.cy, a: (xr - xl) / 2.0, b };
        let det = measure_without_strip(&e, &c, 0.25, 70f64.to_radians()).unwrap();
        assert!((det.distance_m - d).abs() < 1e-6 && (det.aspect - t).abs() < 1e-6, "{det:?}");
        assert!((det.bearing - phi).abs() < 1e-6 && det.sign_from == SignFrom::Unknown, "{det:?}");
    }
}
