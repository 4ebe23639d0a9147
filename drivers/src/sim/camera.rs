//! The simulated camera: an exact pinhole rendering of the 2-D scene and its landmarks
//! (SPEC.md §4).
//!
//! **Camera.** A pinhole at the height of the landmark centres, looking along the pose's heading
//! (its x axis). A pixel's centre is at integer coordinates (the camera file's `cx = 319.5` is the
//! middle of a 640-pixel row); image x grows to the right, towards the camera's −y side, and
//! image y grows downwards, so the ray through the continuous image point (x, y) is
//! `forward − (x − cx)/fx · left − (y − cy)/fy · up`. Row `cy` is the horizon: landmark centres
//! project onto it.
//!
//! **Scene.** Walls and obstacles are vertical prisms from the floor ([`Style::floor_below_m`]
//! under the camera) to the ceiling ([`Style::ceiling_above_m`] over it). One 2-D ray per pixel
//! column finds the nearest surface; its forward depth fixes, for the whole column, where the
//! surface ends and the ceiling and floor begin (those two boundary rows are blended by the
//! fraction of the pixel each part covers). Surfaces are shaded by how their normal faces a
//! fixed light direction, walls and obstacles in distinct grey bands (see [`Style`]).
//!
//! **Landmarks** (SPEC §4, FORMATS "Landmark geometry") are traced exactly, per pixel, inside
//! their projected bounding box: the black primary disk (radius R) in the vertical plane through
//! the landmark position with normal `normal`; the white vertical strip through its centre,
//! clipped to the disk; a square white board of half-side [`Style::board_factor`] · R around the
//! disk in the same plane; and the white secondary disk in a parallel plane
//! `secondary_offset` in front of the primary one (towards the normal), on the axis. The planes
//! are vertical, so the ray–plane intersection of a pixel column is one computation, and a pixel
//! only adds a multiply for its height. Nearer wins: an obstacle or wall in front of a landmark
//! hides it (compared per sub-pixel column), the secondary disk hides what is behind it, nearer
//! landmarks are drawn over farther ones. A landmark is seen from its front side only (nothing of
//! it renders from behind or edge-on).
//!
//! **Anti-aliasing.** Landmark pixels average five samples: the pixel centre and a rotated 4-grid
//! (offsets ±1/8, ±3/8 in both axes, all distinct). An odd count means a 50 % threshold never
//! ties, and for a near-vertical edge "more than half the samples dark" is the same decision as
//! "the pixel centre is inside", so thresholded widths keep the exact ±1 px of centre sampling
//! while grey levels carry sub-pixel edge positions. Labels ([`render_labeled`]) are the pixel
//! centre's sample.
//!
//! **Noise.** [`render`] adds independent Gaussian noise of `model.noise_sd` grey levels to every
//! pixel when given a random number generator, then rounds and clamps to 0–255.

use image::{GrayImage, Luma};
use nalgebra::Isometry2;
use rand::Rng;
use rand_distr::{Distribution, Normal};

use super::scene::{Scene, Surface};
use crate::geometry::{P2, V2};
use crate::profile::CameraModel;
use crate::world::Landmark;

/// Heights and grey levels of the simulated world. Plain data; [`Style::default`] is what
/// [`render`] uses.
#[derive(Debug, Clone, PartialEq)]
pub struct Style {
    /// Ceiling (top of every wall and obstacle) above the camera, metres.
    pub ceiling_above_m: f64,
    /// Floor (bottom of every wall and obstacle) below the camera, metres.
    pub floor_below_m: f64,
    /// Grey level of the ceiling.
    pub ceiling: u8,
    /// Grey level of the floor.
    pub floor: u8,
    /// Mid grey of walls; the shade is `wall ± relief · (normal · light)`.
    pub wall: u8,
    /// Mid grey of obstacles; the shade is `obstacle ± relief · (normal · light)`.
    pub obstacle: u8,
    /// How much a surface's orientation changes its shade, grey levels.
    pub relief: f64,
    /// Heading of the light (the direction towards it), radians, world frame.
    pub light: f64,
    /// The primary disk.
    pub black: u8,
    /// The strip, the secondary disk and the board.
    pub white: u8,
    /// Half-side of the square white board around the primary disk, in primary radii.
    pub board_factor: f64,
}

impl Default for Style {
    fn default() -> Self {
        Self {
            ceiling_above_m: 1.5,
            floor_below_m: 1.0,
            ceiling: 200,
            floor: 60,
            wall: 150,
            obstacle: 100,
            relief: 20.0,
            light: 60f64.to_radians(),
            black: 20,
            white: 235,
            board_factor: 1.5,
        }
    }
}

/// What a pixel's centre sees. Obstacle indices are into [`Scene::shapes`], landmark indices
/// into the landmark slice given to the renderer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Label {
    Ceiling,
    Floor,
    Wall,
    Obstacle(usize),
    /// The white board around the primary disk.
    Board(usize),
    /// The black primary disk.
    Disk(usize),
    /// The white strip on the primary disk.
    Strip(usize),
    /// The white secondary disk.
    Secondary(usize),
}

impl Label {
    /// The landmark this pixel shows, if any.
    pub fn landmark(self) -> Option<usize> {
        match self {
            Label::Board(i) | Label::Disk(i) | Label::Strip(i) | Label::Secondary(i) => Some(i),
            _ => None,
        }
    }
}

/// A label per pixel, row-major, the same size as the image.
#[derive(Debug, Clone, PartialEq)]
pub struct Labels {
    pub width: u32,
    pub height: u32,
    pub data: Vec<Label>,
}

impl Labels {
    /// The label of pixel (x, y).
    pub fn get(&self, x: u32, y: u32) -> Label {
        self.data[y as usize * self.width as usize + x as usize]
    }
}

/// Render what the camera at `camera_pose` (world frame; it looks along the pose's x axis) sees,
/// with the default [`Style`]. With `rng`, Gaussian pixel noise of `model.noise_sd` grey levels
/// is added.
pub fn render<R: Rng + ?Sized>(
    scene: &Scene,
    landmarks: &[Landmark],
    camera_pose: Isometry2<f64>,
    model: &CameraModel,
    rng: Option<&mut R>,
) -> GrayImage {
    let mut image = draw(scene, landmarks, camera_pose, model, &Style::default(), None);
    if let Some(rng) = rng {
        add_noise(&mut image, model.noise_sd, rng);
    }
    image
}

/// Render without noise in the given style, and say what every pixel's centre shows (ground
/// truth for vision tests: occlusion fractions, strip pixels, which landmark is where).
pub fn render_labeled(
    scene: &Scene,
    landmarks: &[Landmark],
    camera_pose: Isometry2<f64>,
    model: &CameraModel,
    style: &Style,
) -> (GrayImage, Labels) {
    let (w, h) = (model.width as u32, model.height as u32);
    let mut labels = Labels { width: w, height: h, data: vec![Label::Wall; w as usize * h as usize] };
    let image = draw(scene, landmarks, camera_pose, model, style, Some(&mut labels));
    (image, labels)
}

/// Add independent Gaussian noise of standard deviation `sd` grey levels to every pixel (rounded,
/// clamped to 0–255). Does nothing unless `sd` is a positive finite number.
pub fn add_noise<R: Rng + ?Sized>(image: &mut GrayImage, sd: f64, rng: &mut R) {
    if !(sd > 0.0) {
        return;
    }
    let Ok(normal) = Normal::new(0.0f32, sd as f32) else { return };
    for p in image.iter_mut() {
        let v: f32 = *p as f32 + normal.sample(rng);
        *p = v.round().clamp(0.0, 255.0) as u8;
    }
}

/// Sample offsets (dx, dy) of an anti-aliased landmark pixel; the first is the pixel centre.
const SAMPLES: [(f64, f64); 5] =
    [(0.0, 0.0), (-0.375, -0.125), (0.125, -0.375), (0.375, 0.125), (-0.125, 0.375)];
const NS: usize = SAMPLES.len();

/// A landmark surface counts as in front of the scene surface up to this much behind it, metres,
/// so a landmark mounted flush on a wall shows.
const FLUSH_M: f64 = 1e-3;

/// The camera's frame in the world.
struct Frame {
    origin: P2,
    forward: V2,
    left: V2,
    cx: f64,
    cy: f64,
    fx: f64,
    fy: f64,
}

impl Frame {
    /// The horizontal part of the ray through image column `x` (forward component 1).
    fn column(&self, x: f64) -> V2 {
        self.forward - self.left * ((x - self.cx) / self.fx)
    }

    /// Image coordinates of a world point at height `z` above the camera, if in front of it.
    fn project(&self, p: P2, z: f64) -> Option<(f64, f64)> {
        let r = p - self.origin;
        let depth = r.dot(&self.forward);
        (depth > 1e-9).then(|| (self.cx - self.fx * r.dot(&self.left) / depth, self.cy - self.fy * z / depth))
    }
}

/// Shade of a surface by its normal (flipped to face the viewer along `dir`).
fn shade(base: u8, relief: f64, light: V2, normal: V2, dir: V2) -> f64 {
    let n = if normal.dot(&dir) > 0.0 { -normal } else { normal };
    base as f64 + relief * n.dot(&light)
}

/// Distance along the unit horizontal `dir` to the nearest scene surface (infinite if none).
fn occluder(scene: &Scene, origin: P2, dir: V2) -> f64 {
    scene.ray(origin, dir).map_or(f64::INFINITY, |(h, _)| h.distance)
}

fn draw(
    scene: &Scene,
    landmarks: &[Landmark],
    pose: Isometry2<f64>,
    model: &CameraModel,
    style: &Style,
    mut labels: Option<&mut Labels>,
) -> GrayImage {
    let (w, h) = (model.width as u32, model.height as u32);
    let mut image = GrayImage::new(w, h);
    if w == 0 || h == 0 {
        return image;
    }
    let heading = pose.rotation.angle();
    let frame = Frame {
        origin: P2::from(pose.translation.vector),
        forward: V2::new(heading.cos(), heading.sin()),
        left: V2::new(-heading.sin(), heading.cos()),
        cx: model.cx,
        cy: model.cy,
        fx: model.fx,
        fy: model.fy,
    };
    background(scene, &frame, style, &mut image, labels.as_deref_mut());

    // Painter's order between landmarks: farthest first.
    let mut order: Vec<usize> = (0..landmarks.len()).collect();
    let dist2 = |i: usize| (landmarks[i].position - frame.origin).norm_squared();
    order.sort_by(|&a, &b| dist2(b).total_cmp(&dist2(a)));
    for i in order {
        draw_landmark(scene, &landmarks[i], i, &frame, style, &mut image, labels.as_deref_mut());
    }
    image
}

/// Per column: the nearest surface, where it meets the ceiling and the floor, and its shade.
fn background(
    scene: &Scene,
    frame: &Frame,
    style: &Style,
    image: &mut GrayImage,
    labels: Option<&mut Labels>,
) {
    let (w, h) = image.dimensions();
    let light = V2::new(style.light.cos(), style.light.sin());
    struct Column {
        top: f64,
        bottom: f64,
        shade: f64,
        label: Option<Label>,
    }
    let columns: Vec<Column> = (0..w)
        .map(|u| {
            let d = frame.column(u as f64);
            let len = d.norm();
            let dir = d / len;
            match scene.ray(frame.origin, dir) {
                Some((hit, surface)) => {
                    let depth = hit.distance / len;
                    let (base, label) = match surface {
                        Surface::Wall => (style.wall, Label::Wall),
                        Surface::Obstacle(i) => (style.obstacle, Label::Obstacle(i)),
                    };
                    Column {
                        top: frame.cy - frame.fy * style.ceiling_above_m / depth,
                        bottom: frame.cy + frame.fy * style.floor_below_m / depth,
                        shade: shade(base, style.relief, light, hit.normal, dir),
                        label: Some(label),
                    }
                }
                // Nothing to hit: ceiling and floor meet at the horizon.
                None => Column { top: frame.cy, bottom: frame.cy, shade: 0.0, label: None },
            }
        })
        .collect();
    let (ceiling, floor) = (style.ceiling as f64, style.floor as f64);
    // Integer row bounds per column: pure ceiling before `first`, pure floor from `floor_from`,
    // pure surface in `solid`; only the (at most three) rows in between are blended.
    let row = |y: f64| y.clamp(-4.0, h as f64 + 4.0) as i64;
    let bounds: Vec<(i64, i64, std::ops::Range<i64>, u8)> = columns
        .iter()
        .map(|c| {
            let first = row((c.top - 0.5).floor()) + 1;
            let floor_from = row((c.bottom + 0.5).ceil());
            let solid = row((c.top + 0.5).ceil())..row((c.bottom - 0.5).floor()) + 1;
            (first, floor_from, solid, c.shade.round().clamp(0.0, 255.0) as u8)
        })
        .collect();
    for (v, pixels) in image.rows_mut().enumerate() {
        let vi = v as i64;
        let (y0, y1) = (v as f64 - 0.5, v as f64 + 0.5);
        for ((c, (first, floor_from, solid, shade)), p) in columns.iter().zip(&bounds).zip(pixels) {
            p.0[0] = if vi < *first {
                style.ceiling
            } else if vi >= *floor_from {
                style.floor
            } else if solid.contains(&vi) {
                *shade
            } else {
                let up = (c.top - y0).clamp(0.0, 1.0);
                let down = (y1 - c.bottom).clamp(0.0, 1.0);
                let mid = (1.0 - up - down).max(0.0);
                (up * ceiling + down * floor + mid * c.shade).round().clamp(0.0, 255.0) as u8
            };
        }
    }
    if let Some(labels) = labels {
        for v in 0..h {
            let y = v as f64;
            for (u, c) in columns.iter().enumerate() {
                let label = match c.label {
                    _ if y < c.top => Label::Ceiling,
                    Some(l) if y <= c.bottom => l,
                    _ => Label::Floor,
                };
                labels.data[v as usize * w as usize + u] = label;
            }
        }
    }
}

/// One sub-pixel column's intersections with a landmark's two planes.
#[derive(Clone, Copy, Default)]
struct Sub {
    /// Ray parameter of the primary plane (the pixel's height there is −t·b), if visible.
    primary: Option<f64>,
    /// Horizontal offset in the primary plane from the centre, metres.
    s: f64,
    /// The same for the secondary disk's plane.
    secondary: Option<f64>,
    s2: f64,
}

/// What one sample sees of a landmark.
#[derive(Clone, Copy)]
enum Part {
    Board,
    Disk,
    Strip,
    Secondary,
}

fn draw_landmark(
    scene: &Scene,
    landmark: &Landmark,
    index: usize,
    frame: &Frame,
    style: &Style,
    image: &mut GrayImage,
    mut labels: Option<&mut Labels>,
) {
    let g = &landmark.geometry;
    let r = g.primary_radius;
    if !(r > 0.0) {
        return;
    }
    let n = landmark.normal_vector();
    let e = V2::new(-n.y, n.x);
    let c = landmark.position;
    let c2 = c + n * g.secondary_offset;
    // Seen from its front side only.
    if (frame.origin - c).dot(&n) <= 0.0 {
        return;
    }
    let board = style.board_factor.max(1.0) * r;
    let r2 = g.secondary_radius.max(0.0);
    let half_strip = g.strip_width / 2.0;

    // Projected bounding box of the board and the secondary disk (convex and planar, so when all
    // corners are in front of the camera their projections bound the image region).
    let (w, h) = image.dimensions();
    let mut corners = vec![];
    for (centre, half) in [(c, board), (c2, r2)] {
        for (ds, dz) in [(-1.0, -1.0), (-1.0, 1.0), (1.0, -1.0), (1.0, 1.0)] {
            corners.push(frame.project(centre + e * (ds * half), dz * half));
        }
    }
    let (mut x0, mut x1, mut y0, mut y1) = (0.0, w as f64 - 1.0, 0.0, h as f64 - 1.0);
    if corners.iter().all(Option::is_some) {
        let pts: Vec<(f64, f64)> = corners.into_iter().flatten().collect();
        x0 = pts.iter().map(|p| p.0).fold(f64::INFINITY, f64::min).floor() - 1.0;
        x1 = pts.iter().map(|p| p.0).fold(f64::NEG_INFINITY, f64::max).ceil() + 1.0;
        y0 = pts.iter().map(|p| p.1).fold(f64::INFINITY, f64::min).floor() - 1.0;
        y1 = pts.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max).ceil() + 1.0;
    } else if corners.iter().all(Option::is_none) {
        return;
    }
    if x1 < 0.0 || y1 < 0.0 || x0 > w as f64 - 1.0 || y0 > h as f64 - 1.0 {
        return;
    }
    let (u0, u1) = (x0.max(0.0) as usize, x1.min(w as f64 - 1.0) as usize);
    let (v0, v1) = (y0.max(0.0) as usize, y1.min(h as f64 - 1.0) as usize);

    // Per sub-pixel column: both plane intersections, already tested against the scene.
    let to_c = (c - frame.origin).dot(&n);
    let to_c2 = (c2 - frame.origin).dot(&n);
    let ncols = u1 - u0 + 1;
    let mut subs = vec![Sub::default(); ncols * NS];
    let mut any = vec![false; ncols];
    for (k, u) in (u0..=u1).enumerate() {
        for (j, (dx, _)) in SAMPLES.iter().enumerate() {
            let d = frame.column(u as f64 + dx);
            let denom = d.dot(&n);
            if !(denom < -1e-12) {
                continue;
            }
            let len = d.norm();
            let occ = occluder(scene, frame.origin, d / len) + FLUSH_M;
            let sub = &mut subs[k * NS + j];
            let t = to_c / denom;
            if t > 0.0 && t * len <= occ {
                let s = (frame.origin + d * t - c).dot(&e);
                if s.abs() <= board {
                    sub.primary = Some(t);
                    sub.s = s;
                }
            }
            let t2 = to_c2 / denom;
            if r2 > 0.0 && t2 > 0.0 && t2 * len <= occ {
                let s2 = (frame.origin + d * t2 - c2).dot(&e);
                if s2.abs() <= r2 {
                    sub.secondary = Some(t2);
                    sub.s2 = s2;
                }
            }
            any[k] |= sub.primary.is_some() || sub.secondary.is_some();
        }
    }

    let (rr, rr2) = (r * r, r2 * r2);
    let classify = |sub: &Sub, b: f64| -> Option<Part> {
        if let Some(t2) = sub.secondary {
            let z = t2 * b;
            if sub.s2 * sub.s2 + z * z <= rr2 {
                return Some(Part::Secondary);
            }
        }
        let t = sub.primary?;
        let z = t * b;
        if sub.s * sub.s + z * z <= rr {
            Some(if sub.s.abs() <= half_strip { Part::Strip } else { Part::Disk })
        } else if z.abs() <= board {
            Some(Part::Board)
        } else {
            None
        }
    };
    let (black, white) = (style.black as f64, style.white as f64);
    let fy = frame.fy;
    let stride = w as usize;
    for v in v0..=v1 {
        // Heights are −t·b; the sign does not matter to the symmetric shapes.
        let bs: [f64; NS] = SAMPLES.map(|(_, dy)| (v as f64 + dy - frame.cy) / fy);
        for (k, u) in (u0..=u1).enumerate() {
            if !any[k] {
                continue;
            }
            let subs = &subs[k * NS..(k + 1) * NS];
            let mut sum = 0.0;
            let mut hits = 0usize;
            let mut centre = None;
            for j in 0..NS {
                if let Some(part) = classify(&subs[j], bs[j]) {
                    sum += if matches!(part, Part::Disk) { black } else { white };
                    hits += 1;
                    if j == 0 {
                        centre = Some(part);
                    }
                }
            }
            if hits == 0 {
                continue;
            }
            let p = image.get_pixel_mut(u as u32, v as u32);
            let value = (sum + (NS - hits) as f64 * p.0[0] as f64) / NS as f64;
            *p = Luma([value.round().clamp(0.0, 255.0) as u8]);
            if let (Some(labels), Some(part)) = (labels.as_deref_mut(), centre) {
                labels.data[v * stride + u] = match part {
                    Part::Board => Label::Board(index),
                    Part::Disk => Label::Disk(index),
                    Part::Strip => Label::Strip(index),
                    Part::Secondary => Label::Secondary(index),
                };
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use std::f64::consts::PI;

    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    use super::*;
    use crate::geometry::{Circle, Polygon, Shape};
    use crate::profile::Profile;
    use crate::world::LandmarkGeometry;

    fn model() -> CameraModel {
        Profile::sparta().camera
    }

    fn room(shapes: Vec<Shape>) -> Scene {
        Scene { walls: Polygon::rectangle(P2::new(0.0, 0.0), P2::new(10.0, 8.0)), shapes }
    }

    /// A landmark 0.1 m in front of the right-hand wall, facing into the room.
    fn landmark() -> Landmark {
        Landmark {
            id: "L".into(),
            position: P2::new(9.9, 4.0),
            normal: PI,
            geometry: LandmarkGeometry::default(),
        }
    }

    /// The camera at distance `d` from the landmark centre, at aspect `theta` (counter-clockwise
    /// from the normal, seen from above), looking at the centre.
    fn looking_at(l: &Landmark, d: f64, theta: f64) -> Isometry2<f64> {
        let a = l.normal + theta;
        let p = l.position + V2::new(a.cos(), a.sin()) * d;
        Isometry2::new(p.coords, a + PI)
    }

    fn clean(scene: &Scene, landmarks: &[Landmark], pose: Isometry2<f64>) -> (GrayImage, Labels) {
        render_labeled(scene, landmarks, pose, &model(), &Style::default())
    }

    /// Eq. 5.18.
    fn width(f: f64, d: f64, r: f64, theta: f64) -> f64 {
        2.0 * f * d * r * theta.cos() / (d * d - r * r * theta.sin().powi(2))
    }

    /// Eq. 5.30.
    fn centre_offset(f: f64, d: f64, r: f64, theta: f64) -> f64 {
        f * r * r * theta.sin() * theta.cos() / (d * d - r * r * theta.sin().powi(2))
    }

    /// The horizon row (cy = 239.5 lies between rows; either neighbour is within half a pixel).
    fn horizon() -> u32 {
        model().cy.round() as u32
    }

    /// First and last dark pixel (< 128) of a row.
    fn dark_extent(image: &GrayImage, row: u32) -> Option<(u32, u32)> {
        let dark: Vec<u32> = (0..image.width()).filter(|&x| image.get_pixel(x, row).0[0] < 128).collect();
        Some((*dark.first()?, *dark.last()?))
    }

    /// Measured width (dark-or-strip pixels between the outermost dark ones) against eq. 5.18.
    fn measured_width(image: &GrayImage) -> f64 {
        let (a, b) = dark_extent(image, horizon()).expect("a dark disk on the horizon");
        (b - a + 1) as f64
    }

    #[test]
    fn width_straight_ahead_matches_eq_5_18() {
        let l = landmark();
        let scene = room(vec![]);
        let f = model().fx;
        for d in [0.8, 1.0, 1.25, 1.5, 2.0, 2.5, 3.0] {
            let (image, _) = clean(&scene, std::slice::from_ref(&l), looking_at(&l, d, 0.0));
            let (got, want) = (measured_width(&image), width(f, d, 0.25, 0.0));
            eprintln!("D = {d} m, θ = 0: width {got} px, eq. 5.18 {want:.2} px");
            assert!((got - want).abs() <= 1.0, "D = {d}: {got} px against {want} px");
        }
    }

    #[test]
    fn width_at_an_aspect_matches_eq_5_18() {
        let l = landmark();
        let scene = room(vec![]);
        let f = model().fx;
        for deg in [30.0, -30.0, 45.0, -45.0] {
            for d in [0.8, 1.0, 1.5, 2.0, 3.0] {
                let theta = f64::to_radians(deg);
                let (image, _) = clean(&scene, std::slice::from_ref(&l), looking_at(&l, d, theta));
                let (got, want) = (measured_width(&image), width(f, d, 0.25, theta));
                eprintln!("D = {d} m, θ = {deg}°: width {got} px, eq. 5.18 {want:.2} px");
                assert!((got - want).abs() <= 1.0, "D = {d}, θ = {deg}: {got} px against {want} px");
            }
        }
    }

    #[test]
    fn at_sixty_degrees_the_secondary_disk_hides_the_far_rim_and_without_it_eq_5_18_holds() {
        let scene = room(vec![]);
        let f = model().fx;
        let mut bare = landmark();
        bare.geometry.secondary_radius = 0.0;
        for deg in [60.0, -60.0] {
            for d in [0.8, 1.0, 1.5, 2.0, 3.0] {
                let theta = f64::to_radians(deg);
                let (image, _) = clean(&scene, std::slice::from_ref(&bare), looking_at(&bare, d, theta));
                let (got, want) = (measured_width(&image), width(f, d, 0.25, theta));
                eprintln!("D = {d} m, θ = {deg}° (no secondary disk): width {got} px, eq. 5.18 {want:.2} px");
                assert!((got - want).abs() <= 1.0, "D = {d}, θ = {deg}: {got} px against {want} px");

                // With the secondary disk, the far rim (left for θ > 0) is behind it on the
                // horizon, so the visible dark run is shorter there, and the near rim is intact.
                let l = landmark();
                let (image, labels) = clean(&scene, std::slice::from_ref(&l), looking_at(&l, d, theta));
                let (a, b) = dark_extent(&image, horizon()).unwrap();
                let (ba, bb) = dark_extent(&image_of(&bare, d, theta), horizon()).unwrap();
                if deg > 0.0 {
                    assert!(a > ba && b == bb, "{a}..{b} against {ba}..{bb}");
                    assert_eq!(labels.get(ba, horizon()), Label::Secondary(0));
                } else {
                    assert!(b < bb && a == ba, "{a}..{b} against {ba}..{bb}");
                    assert_eq!(labels.get(bb, horizon()), Label::Secondary(0));
                }
            }
        }
    }

    fn image_of(l: &Landmark, d: f64, theta: f64) -> GrayImage {
        clean(&room(vec![]), std::slice::from_ref(l), looking_at(l, d, theta)).0
    }

    #[test]
    fn the_perceived_centre_is_offset_by_eq_5_30() {
        let l = landmark();
        let f = model().fx;
        for deg in [30.0, -30.0, 45.0, -45.0] {
            for d in [0.8, 1.0, 2.0, 3.0] {
                let theta = f64::to_radians(deg);
                let (a, b) = dark_extent(&image_of(&l, d, theta), horizon()).unwrap();
                // The strip (the true centre) is at cx; the middle of the dark run is offset.
                let got = (a + b) as f64 / 2.0 - model().cx;
                let want = centre_offset(f, d, 0.25, theta);
                eprintln!("D = {d} m, θ = {deg}°: centre offset {got} px, eq. 5.30 {want:.2} px");
                assert!((got - want).abs() <= 1.0, "D = {d}, θ = {deg}: {got} px against {want} px");
            }
        }
    }

    /// First and last row showing the strip in column `x`.
    fn strip_rows(labels: &Labels, x: u32) -> Option<(u32, u32)> {
        let rows: Vec<u32> = (0..labels.height).filter(|&y| labels.get(x, y) == Label::Strip(0)).collect();
        Some((*rows.first()?, *rows.last()?))
    }

    #[test]
    fn the_strip_is_2fr_over_d_long_at_any_aspect() {
        let l = landmark();
        let scene = room(vec![]);
        let fy = model().fy;
        let column = model().cx.round() as u32;
        for deg in [0.0, 30.0, -45.0, 60.0, -60.0] {
            for d in [0.8, 1.0, 1.5, 2.0, 3.0] {
                let (image, labels) =
                    clean(&scene, std::slice::from_ref(&l), looking_at(&l, d, f64::to_radians(deg)));
                let (top, bottom) = strip_rows(&labels, column).unwrap();
                let (got, want) = ((bottom - top + 1) as f64, 2.0 * fy * 0.25 / d);
                eprintln!("D = {d} m, θ = {deg}°: strip {got} px, 2fR/D {want:.2} px");
                assert!((got - want).abs() <= 1.0, "D = {d}, θ = {deg}: {got} px against {want} px");
                // The strip is white, and so is everything between its ends in that column
                // (the secondary disk over its middle included).
                assert!((top..=bottom).all(|y| image.get_pixel(column, y).0[0] > 200));
            }
        }
    }

    #[test]
    fn the_secondary_disk_appears_left_of_the_strip_when_theta_is_positive() {
        // Two landmark orientations, so a frame mix-up cannot cancel out.
        for normal in [PI, PI / 2.0] {
            let mut l = landmark();
            l.normal = normal;
            l.position = if normal == PI { P2::new(9.9, 4.0) } else { P2::new(5.0, 0.1) };
            for deg in [30.0, -30.0, 45.0, -45.0] {
                for d in [1.0, 3.0] {
                    let theta = f64::to_radians(deg);
                    let (image, labels) =
                        clean(&room(vec![]), std::slice::from_ref(&l), looking_at(&l, d, theta));
                    let row = horizon();
                    let (a, b) = dark_extent(&image, row).unwrap();
                    // White pixels on the horizon inside the disk: the strip and the secondary.
                    let white: Vec<u32> = (a..=b).filter(|&x| image.get_pixel(x, row).0[0] > 128).collect();
                    let cx = model().cx;
                    let left = cx - *white.first().unwrap() as f64;
                    let right = *white.last().unwrap() as f64 - cx;
                    let sec: Vec<f64> = (0..image.width())
                        .filter(|&x| labels.get(x, row) == Label::Secondary(0))
                        .map(f64::from)
                        .collect();
                    let sec_mean = sec.iter().sum::<f64>() / sec.len() as f64;
                    if theta > 0.0 {
                        assert!(left > right + 2.0 && sec_mean < cx, "θ = {deg}: {left} / {right}");
                    } else {
                        assert!(right > left + 2.0 && sec_mean > cx, "θ = {deg}: {left} / {right}");
                    }
                }
            }
        }
    }

    #[test]
    fn an_obstacle_in_front_hides_the_landmark() {
        let l = landmark();
        let pose = looking_at(&l, 2.0, 0.0);
        let between = Shape::Circle(Circle { center: P2::new(8.9, 4.0), radius: 0.3 });
        let (image, labels) = clean(&room(vec![between]), std::slice::from_ref(&l), pose);
        assert!(labels.data.iter().all(|l| l.landmark().is_none()));
        assert!(image.iter().all(|&p| p > 50), "no black disk");
        assert_eq!(labels.get(320, horizon()), Label::Obstacle(0));

        // A thin post in front of the centre: the landmark shows on both sides of it.
        let post = Shape::Polygon(Polygon {
            vertices: vec![P2::new(8.4, 3.98), P2::new(8.44, 3.98), P2::new(8.44, 4.02), P2::new(8.4, 4.02)],
        });
        let (_, labels) = clean(&room(vec![post]), std::slice::from_ref(&l), pose);
        let row = horizon();
        assert_eq!(labels.get(320, row), Label::Obstacle(0));
        assert_eq!(labels.get(320, row - 100), Label::Obstacle(0));
        assert_eq!(labels.get(280, row), Label::Disk(0));
        assert_eq!(labels.get(360, row), Label::Disk(0));
    }

    #[test]
    fn the_secondary_disk_hides_the_strip_behind_it() {
        let l = landmark();
        let (image, labels) = clean(&room(vec![]), std::slice::from_ref(&l), looking_at(&l, 1.0, 0.0));
        assert_eq!(labels.get(320, horizon()), Label::Secondary(0));
        assert_eq!(labels.get(320, horizon() - 100), Label::Strip(0));
        // The secondary disk's image radius at 1 m is f·0.05/0.88 = 34 px.
        assert_eq!(labels.get(320 + 33, horizon()), Label::Secondary(0));
        assert_eq!(labels.get(320 + 36, horizon()), Label::Disk(0));
        assert_eq!(image.get_pixel(320 + 36, horizon()).0[0], Style::default().black);
        // The board surrounds the disk; the wall is beyond the board.
        let board = 0.375 * 600.0; // half-side in pixels at 1 m
        assert_eq!(labels.get(320 + (board * 0.9) as u32, horizon()), Label::Board(0));
        assert_eq!(labels.get(320 + (board * 1.1) as u32, horizon()), Label::Wall);
    }

    #[test]
    fn nothing_renders_from_behind_a_landmark() {
        // A free-standing landmark in the middle of the room, facing +x.
        let l = Landmark { position: P2::new(5.0, 4.0), normal: 0.0, ..landmark() };
        for (d, deg) in [(2.0, 180.0), (1.0, 150.0), (1.5, -120.0), (1.0, 90.0), (1.0, -90.0)] {
            let pose = looking_at(&l, d, f64::to_radians(deg));
            let (image, labels) = clean(&room(vec![]), std::slice::from_ref(&l), pose);
            let (bare, _) = clean(&room(vec![]), &[], pose);
            assert!(labels.data.iter().all(|l| l.landmark().is_none()), "θ = {deg}°");
            assert_eq!(image, bare, "θ = {deg}°");
        }
        // From the front the same landmark shows.
        let (_, labels) = clean(&room(vec![]), std::slice::from_ref(&l), looking_at(&l, 2.0, 0.0));
        assert_eq!(labels.get(340, horizon()), Label::Disk(0));
    }

    #[test]
    fn walls_floor_and_ceiling_follow_the_pinhole() {
        // 5 m from the far wall, looking straight at it.
        let pose = Isometry2::new(V2::new(5.0, 4.0), 0.0);
        let (image, labels) = clean(&room(vec![]), &[], pose);
        let s = Style::default();
        // Top edge at cy − f·1.5/5 = 59.5, bottom edge at cy + f·1.0/5 = 359.5.
        assert_eq!(labels.get(320, 59), Label::Ceiling);
        assert_eq!(labels.get(320, 60), Label::Wall);
        assert_eq!(labels.get(320, 359), Label::Wall);
        assert_eq!(labels.get(320, 360), Label::Floor);
        assert_eq!(image.get_pixel(320, 10).0[0], s.ceiling);
        assert_eq!(image.get_pixel(320, 470).0[0], s.floor);
        let wall = image.get_pixel(320, 200).0[0];
        assert!((s.wall - 20..=s.wall + 20).contains(&wall));
        // The wall's boundary rows blend half and half.
        let mid = |a: u8, b: u8| (a as f64 + b as f64) / 2.0;
        assert!((image.get_pixel(320, 59).0[0] as f64 - mid(s.ceiling, s.ceiling)).abs() <= 1.0);
        // An obstacle is darker than the wall, shaded by its normal across its face.
        let post = Shape::Circle(Circle { center: P2::new(7.0, 4.0), radius: 0.5 });
        let (image, labels) = clean(&room(vec![post]), &[], pose);
        assert_eq!(labels.get(320, horizon()), Label::Obstacle(0));
        let o = image.get_pixel(320, horizon()).0[0];
        assert!((s.obstacle - 20..=s.obstacle + 20).contains(&o) && o < wall);
        let (l, r) = (image.get_pixel(200, horizon()).0[0], image.get_pixel(440, horizon()).0[0]);
        assert_ne!(l, r, "a cylinder is shaded across its face");
    }

    #[test]
    fn an_off_axis_landmark_appears_at_its_bearing() {
        let l = landmark();
        for (d, bearing) in [(1.5, 10.0), (2.0, -15.0), (3.0, 25.0)] {
            let base = looking_at(&l, d, 0.0);
            // Turn the camera right by the bearing: the landmark is then `bearing` to the left.
            let pose =
                Isometry2::new(base.translation.vector, base.rotation.angle() - f64::to_radians(bearing));
            let (_, labels) = clean(&room(vec![]), std::slice::from_ref(&l), pose);
            let row = horizon() - (0.6 * 600.0 * 0.25 / d) as u32;
            let strip: Vec<f64> =
                (0..640).filter(|&x| labels.get(x, row) == Label::Strip(0)).map(f64::from).collect();
            let got = strip.iter().sum::<f64>() / strip.len() as f64;
            let want = model().cx - model().fx * f64::to_radians(bearing).tan();
            assert!((got - want).abs() <= 1.0, "bearing {bearing}°: strip at {got}, expected {want}");
        }
    }

    #[test]
    fn noise_has_the_model_sd_and_is_reproducible() {
        let l = landmark();
        let pose = looking_at(&l, 1.5, 0.3);
        let m = model();
        let scene = room(vec![]);
        let clean_image = render(&scene, std::slice::from_ref(&l), pose, &m, None::<&mut ChaCha8Rng>);
        let noisy = |seed| {
            render(&scene, std::slice::from_ref(&l), pose, &m, Some(&mut ChaCha8Rng::seed_from_u64(seed)))
        };
        let (a, b) = (noisy(7), noisy(7));
        assert_eq!(a, b);
        assert_ne!(a, noisy(8));
        let diffs: Vec<f64> = a.iter().zip(clean_image.iter()).map(|(&x, &y)| x as f64 - y as f64).collect();
        let n = diffs.len() as f64;
        let mean = diffs.iter().sum::<f64>() / n;
        let sd = (diffs.iter().map(|d| (d - mean).powi(2)).sum::<f64>() / n).sqrt();
        assert!(mean.abs() < 0.05 && (sd - m.noise_sd).abs() < 0.1 * m.noise_sd, "mean {mean}, sd {sd}");
        assert_eq!(clean_image, clean(&scene, std::slice::from_ref(&l), pose).0);
    }

    #[test]
    fn degenerate_inputs_do_not_panic() {
        let l = landmark();
        let mut m = model();
        m.width = 0;
        assert_eq!(
            render(
                &room(vec![]),
                std::slice::from_ref(&l),
                looking_at(&l, 1.0, 0.0),
                &m,
                None::<&mut ChaCha8Rng>
            )
            .len(),
            0
        );
        // Standing in the landmark's plane, and a camera outside every wall.
        let m = model();
        for pose in [
            Isometry2::new(V2::new(9.9, 2.0), PI / 2.0),
            Isometry2::new(V2::new(-5.0, 4.0), PI),
            Isometry2::new(V2::new(9.85, 4.0), 0.0),
        ] {
            let image = render(&room(vec![]), std::slice::from_ref(&l), pose, &m, None::<&mut ChaCha8Rng>);
            assert_eq!(image.dimensions(), (640, 480));
        }
    }
}
