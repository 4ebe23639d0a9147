//! The synthetic landmark-image suite (SPEC §4): seeded cases — the landmark at a distance,
//! aspect, off-axis bearing and occlusion, and decoys — rendered by [`super::camera`], with truth.
//!
//! **Scene.** A 10 × 12 m room; the landmark is mounted flush on the back wall (x = 10 m) at
//! (10, 4), its normal facing into the room (heading π). The camera stands at distance D and
//! aspect θ from the disk centre (θ > 0 counter-clockwise from the normal, SPEC §4) and is turned
//! so that the disk centre lies `off_axis` to the left of the optical axis. The camera is
//! [`camera_model`]: 640 × 480, f = 800 px, noise σ = 4 grey levels.
//!
//! **Image-space layers**, painted over the noiseless render in this order, then noise:
//! 1. For [`Kind::DarkBox`], a dark rectangle (0.35–0.55 × 0.40–0.55 m) on the wall where the
//!    landmark would be, in exact perspective (the projection of its corners, 4 × 4 samples per
//!    pixel), on a white landmark-sized board in every other case.
//! 2. Clutter: 3–6 axis-aligned rectangles of random grey (about 40 % dark, 20–60), painted in
//!    image space (not perspective) with exact area coverage at sub-pixel edges. They lie wholly
//!    on the wall (every pixel along their top and bottom edges shows a wall) and keep 4 px clear
//!    of the landmark's board, the secondary disk and the dark box.
//! 3. For an occluded [`Kind::Landmark`], a flat grey panel (100–140) in front of everything,
//!    from the left, the right or the bottom edge of the image to a straight edge at a sub-pixel
//!    position found by bisection so that the panel covers the requested fraction of the primary
//!    disk's area (exact pixel coverage over the disk's pixels, which come from a render without
//!    the secondary disk). Nothing in the scene casts it: it stands for an occluder nearer than
//!    the landmark.
//!
//! Everything random (clutter, greys, box size, noise) comes from one ChaCha8 stream seeded by
//! the case's seed, so a case renders the same image every time.

use std::f64::consts::PI;

use image::GrayImage;
use nalgebra::Isometry2;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::camera::{Label, Labels, Style, add_noise, render_labeled};
use super::scene::Scene;
use crate::geometry::{P2, Polygon, V2};
use crate::profile::{CameraModel, Profile};
use crate::world::{Landmark, LandmarkGeometry};

/// The disk centre of the landmark (or where a decoy stands), on the back wall.
const SPOT: P2 = P2::new(10.0, 4.0);
/// Clutter keeps this far (pixels) from the landmark's board and the dark box.
const KEEP_OUT_PX: f64 = 4.0;
/// A secondary disk counts as visible when more than this share of its unoccluded pixels shows.
const SECONDARY_VISIBLE_SHARE: f64 = 0.5;

/// What a case's image shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Kind {
    /// The landmark (SPEC §4) with its default geometry.
    Landmark,
    /// A dark disk of the primary's radius on its white board, without strip or secondary disk.
    DecoyDisk,
    /// A dark rectangle of landmark-like size on the wall.
    DarkBox,
    /// Only the wall clutter.
    ClutterOnly,
}

impl Kind {
    /// Every kind, the landmark first.
    pub const ALL: [Kind; 4] = [Kind::Landmark, Kind::DecoyDisk, Kind::DarkBox, Kind::ClutterOnly];

    /// Short name for ids and reports.
    pub fn name(self) -> &'static str {
        match self {
            Kind::Landmark => "landmark",
            Kind::DecoyDisk => "decoy-disk",
            Kind::DarkBox => "dark-box",
            Kind::ClutterOnly => "clutter",
        }
    }
}

/// The image edge an occluding panel comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Side {
    /// No occluder.
    None,
    /// A panel from the left image edge to a vertical edge.
    Left,
    /// A panel from the right image edge to a vertical edge.
    Right,
    /// A panel from the bottom image edge to a horizontal edge.
    Bottom,
}

impl Side {
    /// Short name for ids and reports.
    pub fn name(self) -> &'static str {
        match self {
            Side::None => "none",
            Side::Left => "left",
            Side::Right => "right",
            Side::Bottom => "bottom",
        }
    }
}

/// One synthetic image to render and score.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// Unique within a suite, usable as a file name.
    pub id: String,
    pub kind: Kind,
    /// Camera to disk centre (or to where a decoy stands), metres.
    pub distance_m: f64,
    /// Aspect θ, degrees, signed as in SPEC §4.
    pub aspect_deg: f64,
    /// Bearing of the disk centre from the optical axis, degrees, positive to the left.
    pub off_axis_deg: f64,
    /// Share of the primary disk's area the occluder is to cover, 0–1 (landmarks only).
    pub occlusion: f64,
    pub side: Side,
    pub seed: u64,
}

impl Case {
    /// A case with an id made from its parameters (and the seed, which keeps ids unique).
    pub fn new(
        kind: Kind,
        distance_m: f64,
        aspect_deg: f64,
        off_axis_deg: f64,
        occlusion: f64,
        side: Side,
        seed: u64,
    ) -> Self {
        let occ = if side == Side::None || occlusion <= 0.0 {
            "occ0".to_string()
        } else {
            format!("occ{}-{}", (occlusion * 100.0).round(), side.name())
        };
        let id = format!("{}_D{distance_m:.1}_t{aspect_deg:+}_b{off_axis_deg:+}_{occ}_s{seed}", kind.name());
        Self { id, kind, distance_m, aspect_deg, off_axis_deg, occlusion, side, seed }
    }

    /// The occlusion level in whole percent (0 when there is no occluder).
    pub fn occlusion_pct(&self) -> u32 {
        if self.side == Side::None { 0 } else { (self.occlusion * 100.0).round().max(0.0) as u32 }
    }

    /// The camera pose in the world: at `distance_m` and `aspect_deg` from the spot, turned so
    /// that the spot lies `off_axis_deg` to the left of the optical axis.
    pub fn camera_pose(&self) -> Isometry2<f64> {
        let a = spot(LandmarkGeometry::default()).normal + self.aspect_deg.to_radians();
        let p = SPOT + V2::new(a.cos(), a.sin()) * self.distance_m;
        Isometry2::new(p.coords, a + PI - self.off_axis_deg.to_radians())
    }
}

/// An axis-aligned rectangle in continuous image coordinates (a pixel's centre at integers).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rect {
    pub x0: f64,
    pub y0: f64,
    pub x1: f64,
    pub y1: f64,
}

impl Rect {
    fn overlaps(&self, o: &Rect) -> bool {
        self.x0 < o.x1 && o.x0 < self.x1 && self.y0 < o.y1 && o.y0 < self.y1
    }

    fn grown(&self, by: f64) -> Rect {
        Rect { x0: self.x0 - by, y0: self.y0 - by, x1: self.x1 + by, y1: self.y1 + by }
    }

    /// The smallest rectangle holding both.
    fn union(&self, o: &Rect) -> Rect {
        Rect { x0: self.x0.min(o.x0), y0: self.y0.min(o.y0), x1: self.x1.max(o.x1), y1: self.y1.max(o.y1) }
    }
}

/// A painted clutter rectangle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Clutter {
    pub rect: Rect,
    pub grey: u8,
}

/// The occluding panel: it covers the image from its side up to `edge` (an image x for
/// left/right, an image y for bottom).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Occluder {
    pub side: Side,
    pub edge: f64,
    pub grey: u8,
}

impl Occluder {
    /// Share of pixel (u, v)'s area behind the panel.
    fn coverage(&self, u: u32, v: u32) -> f64 {
        let (u, v) = (u as f64, v as f64);
        match self.side {
            Side::None => 0.0,
            Side::Left => (self.edge - (u - 0.5)).clamp(0.0, 1.0),
            Side::Right => ((u + 0.5) - self.edge).clamp(0.0, 1.0),
            Side::Bottom => ((v + 0.5) - self.edge).clamp(0.0, 1.0),
        }
    }

    /// Whether pixel (u, v)'s centre is behind the panel.
    fn hides(&self, u: u32, v: u32) -> bool {
        let (u, v) = (u as f64, v as f64);
        match self.side {
            Side::None => false,
            Side::Left => u < self.edge,
            Side::Right => u > self.edge,
            Side::Bottom => v > self.edge,
        }
    }
}

/// What is true of a rendered case. Pose values refer to the spot for the decoys too.
#[derive(Debug, Clone, PartialEq)]
pub struct Truth {
    /// Camera to disk centre, metres.
    pub distance_m: f64,
    /// Aspect θ, radians, signed (SPEC §4).
    pub aspect: f64,
    /// Bearing of the disk centre from the optical axis, radians, positive to the left.
    pub bearing: f64,
    /// Image column of the disk centre (where the strip is).
    pub centre_x: f64,
    /// The exact image extent of the primary disk's outline (landmark and decoy disk), occluder
    /// or not.
    pub disk_extent: Option<Rect>,
    /// Pixels whose centre lies on the primary disk (strip included), unoccluded.
    pub disk_pixels: usize,
    /// Share of those pixels whose centre the occluder hides.
    pub occluded_fraction: f64,
    /// Pixels showing the secondary disk, unoccluded and visible.
    pub secondary_pixels: (usize, usize),
    /// More than half of the secondary disk's pixels show.
    pub secondary_visible: bool,
    /// Visible pixels of the strip.
    pub strip_pixels: usize,
    pub clutter: Vec<Clutter>,
    pub occluder: Option<Occluder>,
    /// Where the dark box was painted (its corners in the image), for [`Kind::DarkBox`].
    pub dark_box: Option<[(f64, f64); 4]>,
}

/// The suite's camera: the SPARTA camera (640 × 480, principal point at the middle) with
/// f = 800 px and noise σ = 4 grey levels.
pub fn camera_model() -> CameraModel {
    CameraModel { fx: 800.0, fy: 800.0, noise_sd: 4.0, ..Profile::sparta().camera }
}

/// The room: back wall at x = 10 m, side walls at y = −2 and y = 10 m.
pub fn room() -> Scene {
    Scene::from_parts(Polygon::rectangle(P2::new(0.0, -2.0), P2::new(10.0, 10.0)), vec![])
}

/// A landmark of `geometry` at the spot, flush on the back wall, facing into the room.
fn spot(geometry: LandmarkGeometry) -> Landmark {
    Landmark { id: "L".into(), position: SPOT, normal: PI, geometry }
}

/// What the renderer draws of a kind: the landmark, the decoy disk (a landmark without strip
/// and secondary disk), or nothing (the dark box is painted).
fn landmarks_of(kind: Kind) -> Vec<Landmark> {
    let geometry = LandmarkGeometry::default();
    match kind {
        Kind::Landmark => vec![spot(geometry)],
        Kind::DecoyDisk => {
            vec![spot(LandmarkGeometry { strip_width: 0.0, secondary_radius: 0.0, ..geometry })]
        }
        Kind::DarkBox | Kind::ClutterOnly => vec![],
    }
}

/// Image point of a world point at height `z` above the camera (the renderer's pinhole), if in
/// front of the camera.
fn project(model: &CameraModel, pose: Isometry2<f64>, p: P2, z: f64) -> Option<(f64, f64)> {
    let h = pose.rotation.angle();
    let (forward, left) = (V2::new(h.cos(), h.sin()), V2::new(-h.sin(), h.cos()));
    let r = p - P2::from(pose.translation.vector);
    let depth = r.dot(&forward);
    (depth > 1e-9).then(|| (model.cx - model.fx * r.dot(&left) / depth, model.cy - model.fy * z / depth))
}

/// The exact image extent of a vertical disk (centre `c`, in-plane unit horizontal `e`, radius
/// `r`), from its rim sampled every 0.05°.
fn disk_extent(model: &CameraModel, pose: Isometry2<f64>, c: P2, e: V2, r: f64) -> Option<Rect> {
    let mut rect =
        Rect { x0: f64::INFINITY, y0: f64::INFINITY, x1: f64::NEG_INFINITY, y1: f64::NEG_INFINITY };
    for k in 0..7200 {
        let phi = k as f64 * PI / 3600.0;
        let (x, y) = project(model, pose, c + e * (r * phi.cos()), r * phi.sin())?;
        rect = rect.union(&Rect { x0: x, y0: y, x1: x, y1: y });
    }
    Some(rect)
}

/// Render a case: the noisy 8-bit image and what is true of it.
pub fn render_case(case: &Case) -> (GrayImage, Truth) {
    let model = camera_model();
    let scene = room();
    let pose = case.camera_pose();
    let style = Style::default();
    let geometry = LandmarkGeometry::default();
    let landmarks = landmarks_of(case.kind);
    let (mut image, labels) = render_labeled(&scene, &landmarks, pose, &model, &style);
    let mut rng = ChaCha8Rng::seed_from_u64(case.seed);

    // The primary disk's pixels, those behind the secondary disk included.
    let disk: Vec<(u32, u32)> = match landmarks.first() {
        Some(l) if l.geometry.secondary_radius > 0.0 => {
            let bare =
                Landmark { geometry: LandmarkGeometry { secondary_radius: 0.0, ..l.geometry }, ..l.clone() };
            primary_pixels(&render_labeled(&scene, &[bare], pose, &model, &style).1)
        }
        Some(_) => primary_pixels(&labels),
        None => vec![],
    };

    let mut keep_out = label_box(&labels, |l| l.landmark().is_some());
    let dark_box = (case.kind == Kind::DarkBox).then(|| {
        let on_board = case.seed.is_multiple_of(2);
        let (w, h) = (rng.random_range(0.35..0.55), rng.random_range(0.40..0.55));
        let grey = rng.random_range(15..=45);
        let quad = |half_w: f64, half_h: f64| {
            let e = V2::new(0.0, 1.0);
            [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
                .map(|(s, t)| project(&model, pose, SPOT + e * (s * half_w), t * half_h))
        };
        let board = style.board_factor * geometry.primary_radius;
        if on_board && let Some(q) = flatten(quad(board, board)) {
            paint_quad(&mut image, &q, style.white);
            keep_out = Some(quad_box(&q));
        }
        let q = flatten(quad(w / 2.0, h / 2.0))?;
        paint_quad(&mut image, &q, grey);
        keep_out = Some(keep_out.map_or(quad_box(&q), |k| k.union(&quad_box(&q))));
        Some(q)
    });
    let dark_box = dark_box.flatten();

    let clutter = paint_clutter(&mut image, &labels, keep_out.map(|k| k.grown(KEEP_OUT_PX)), &mut rng);

    let occluder = (case.kind == Kind::Landmark && case.side != Side::None && case.occlusion > 0.0)
        .then(|| {
            let grey = rng.random_range(100..=140);
            place_occluder(&disk, case.side, case.occlusion, grey)
        })
        .flatten();
    if let Some(o) = occluder {
        paint(&mut image, o.grey, |u, v| o.coverage(u, v));
    }
    let hidden = |u: u32, v: u32| occluder.is_some_and(|o| o.hides(u, v));
    let count = |want: fn(Label) -> bool, visible_only: bool| {
        (0..labels.height)
            .flat_map(|v| (0..labels.width).map(move |u| (u, v)))
            .filter(|&(u, v)| want(labels.get(u, v)) && !(visible_only && hidden(u, v)))
            .count()
    };
    let secondary = (
        count(|l| matches!(l, Label::Secondary(_)), false),
        count(|l| matches!(l, Label::Secondary(_)), true),
    );
    let strip_pixels = count(|l| matches!(l, Label::Strip(_)), true);
    let occluded = disk.iter().filter(|&&(u, v)| hidden(u, v)).count();

    add_noise(&mut image, model.noise_sd, &mut rng);

    let origin = P2::from(pose.translation.vector);
    let n = spot(geometry).normal_vector();
    let to_camera = origin - SPOT;
    let h = pose.rotation.angle();
    let r = SPOT - origin;
    let bearing = r.dot(&V2::new(-h.sin(), h.cos())).atan2(r.dot(&V2::new(h.cos(), h.sin())));
    let truth = Truth {
        distance_m: to_camera.norm(),
        aspect: (n.x * to_camera.y - n.y * to_camera.x).atan2(n.dot(&to_camera)),
        bearing,
        centre_x: project(&model, pose, SPOT, 0.0).map_or(f64::NAN, |p| p.0),
        disk_extent: match case.kind {
            Kind::Landmark | Kind::DecoyDisk => {
                disk_extent(&model, pose, SPOT, V2::new(-n.y, n.x), geometry.primary_radius)
            }
            Kind::DarkBox | Kind::ClutterOnly => None,
        },
        disk_pixels: disk.len(),
        occluded_fraction: if disk.is_empty() { 0.0 } else { occluded as f64 / disk.len() as f64 },
        secondary_pixels: secondary,
        secondary_visible: secondary.0 > 0
            && secondary.1 as f64 > SECONDARY_VISIBLE_SHARE * secondary.0 as f64,
        strip_pixels,
        clutter,
        occluder,
        dark_box,
    };
    (image, truth)
}

/// Pixels labelled as the primary disk or its strip.
fn primary_pixels(labels: &Labels) -> Vec<(u32, u32)> {
    (0..labels.height)
        .flat_map(|v| (0..labels.width).map(move |u| (u, v)))
        .filter(|&(u, v)| matches!(labels.get(u, v), Label::Disk(_) | Label::Strip(_)))
        .collect()
}

/// The pixel-area box of every pixel whose label passes `want`.
fn label_box(labels: &Labels, want: impl Fn(Label) -> bool) -> Option<Rect> {
    let mut rect: Option<Rect> = None;
    for v in 0..labels.height {
        for u in 0..labels.width {
            if want(labels.get(u, v)) {
                let (x, y) = (u as f64, v as f64);
                let px = Rect { x0: x - 0.5, y0: y - 0.5, x1: x + 0.5, y1: y + 0.5 };
                rect = Some(rect.map_or(px, |r| r.union(&px)));
            }
        }
    }
    rect
}

fn flatten(q: [Option<(f64, f64)>; 4]) -> Option<[(f64, f64); 4]> {
    Some([q[0]?, q[1]?, q[2]?, q[3]?])
}

fn quad_box(q: &[(f64, f64); 4]) -> Rect {
    let (xs, ys) = (q.map(|p| p.0), q.map(|p| p.1));
    Rect {
        x0: xs.iter().copied().fold(f64::INFINITY, f64::min),
        y0: ys.iter().copied().fold(f64::INFINITY, f64::min),
        x1: xs.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        y1: ys.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    }
}

/// Pixels whose area overlaps the open interval (a, b) along an axis of `n` pixels.
fn pixel_span(a: f64, b: f64, n: u32) -> std::ops::Range<u32> {
    let first = (a + 0.5).floor().max(0.0);
    let last = (b - 0.5).ceil().min(n as f64 - 1.0);
    if last < first || n == 0 { 0..0 } else { first as u32..last as u32 + 1 }
}

/// Blend `grey` into every pixel by the share `coverage(u, v)` of its area it covers.
fn paint(image: &mut GrayImage, grey: u8, coverage: impl Fn(u32, u32) -> f64) {
    for (u, v, p) in image.enumerate_pixels_mut() {
        let c = coverage(u, v);
        if c > 0.0 {
            p.0[0] = (p.0[0] as f64 * (1.0 - c) + grey as f64 * c).round().clamp(0.0, 255.0) as u8;
        }
    }
}

/// Paint an axis-aligned rectangle with exact area coverage.
fn paint_rect(image: &mut GrayImage, r: &Rect, grey: u8) {
    let (w, h) = image.dimensions();
    let overlap = |a: f64, b: f64, p: f64| (b.min(p + 0.5) - a.max(p - 0.5)).max(0.0);
    for v in pixel_span(r.y0, r.y1, h) {
        let cy = overlap(r.y0, r.y1, v as f64);
        for u in pixel_span(r.x0, r.x1, w) {
            let c = cy * overlap(r.x0, r.x1, u as f64);
            let p = image.get_pixel_mut(u, v);
            p.0[0] = (p.0[0] as f64 * (1.0 - c) + grey as f64 * c).round().clamp(0.0, 255.0) as u8;
        }
    }
}

/// Paint a convex quadrilateral (either winding), 4 × 4 samples per pixel.
fn paint_quad(image: &mut GrayImage, q: &[(f64, f64); 4], grey: u8) {
    let (w, h) = image.dimensions();
    let inside = |x: f64, y: f64| {
        let cross = |i: usize| {
            let (a, b) = (q[i], q[(i + 1) % 4]);
            (b.0 - a.0) * (y - a.1) - (b.1 - a.1) * (x - a.0)
        };
        let c = [cross(0), cross(1), cross(2), cross(3)];
        c.iter().all(|&v| v >= 0.0) || c.iter().all(|&v| v <= 0.0)
    };
    let b = quad_box(q);
    for v in pixel_span(b.y0, b.y1, h) {
        for u in pixel_span(b.x0, b.x1, w) {
            let mut hits = 0;
            for i in 0..4 {
                for j in 0..4 {
                    let (dx, dy) = ((i as f64 + 0.5) / 4.0 - 0.5, (j as f64 + 0.5) / 4.0 - 0.5);
                    hits += inside(u as f64 + dx, v as f64 + dy) as u32;
                }
            }
            if hits > 0 {
                let c = hits as f64 / 16.0;
                let p = image.get_pixel_mut(u, v);
                p.0[0] = (p.0[0] as f64 * (1.0 - c) + grey as f64 * c).round().clamp(0.0, 255.0) as u8;
            }
        }
    }
}

/// Paint 3–6 clutter rectangles wholly on the wall and clear of `keep_out`.
fn paint_clutter(
    image: &mut GrayImage,
    labels: &Labels,
    keep_out: Option<Rect>,
    rng: &mut ChaCha8Rng,
) -> Vec<Clutter> {
    let (w, h) = (labels.width, labels.height);
    let on_wall = |r: &Rect| {
        let (us, vs) = (pixel_span(r.x0, r.x1, w), pixel_span(r.y0, r.y1, h));
        let (top, bottom) = (vs.start, vs.end.saturating_sub(1));
        !us.is_empty()
            && !vs.is_empty()
            && us.clone().all(|u| labels.get(u, top) == Label::Wall && labels.get(u, bottom) == Label::Wall)
    };
    let wanted = rng.random_range(3..=6);
    let mut placed = vec![];
    for _ in 0..wanted {
        for _attempt in 0..40 {
            let (rw, rh) = (rng.random_range(15.0..140.0), rng.random_range(15.0..160.0));
            let (x0, y0) = (rng.random_range(0.0..(w as f64 - rw)), rng.random_range(0.0..(h as f64 - rh)));
            let rect = Rect { x0, y0, x1: x0 + rw, y1: y0 + rh };
            let grey =
                if rng.random_bool(0.4) { rng.random_range(20..=60) } else { rng.random_range(70..=230) };
            if keep_out.is_some_and(|k| k.overlaps(&rect)) || !on_wall(&rect) {
                continue;
            }
            paint_rect(image, &rect, grey);
            placed.push(Clutter { rect, grey });
            break;
        }
    }
    placed
}

/// The panel from `side` covering `fraction` of the area of the `disk` pixels: its edge by
/// bisection on the exact covered area (monotone in the edge position).
fn place_occluder(disk: &[(u32, u32)], side: Side, fraction: f64, grey: u8) -> Option<Occluder> {
    if disk.is_empty() || side == Side::None {
        return None;
    }
    // The panel's coverage of a pixel depends on one coordinate only: count the disk's pixels
    // per column (or row) once.
    let coord = |&(u, v): &(u32, u32)| if side == Side::Bottom { v } else { u };
    let (first, last) = (disk.iter().map(coord).min()?, disk.iter().map(coord).max()?);
    let mut per = vec![0usize; (last - first + 1) as usize];
    for p in disk {
        per[(coord(p) - first) as usize] += 1;
    }
    let (lo, hi) = (first as f64 - 1.0, last as f64 + 1.0);
    let covered = |edge: f64| {
        let o = Occluder { side, edge, grey };
        let at = |c: u32| if side == Side::Bottom { o.coverage(0, c) } else { o.coverage(c, 0) };
        per.iter().zip(first..).map(|(&n, c)| n as f64 * at(c)).sum::<f64>() / disk.len() as f64
    };
    // Left: the covered share grows with the edge; right and bottom: it shrinks.
    let grows = side == Side::Left;
    let (mut a, mut b) = (lo, hi);
    for _ in 0..60 {
        let m = (a + b) / 2.0;
        if (covered(m) < fraction) == grows {
            a = m;
        } else {
            b = m;
        }
    }
    Some(Occluder { side, edge: (a + b) / 2.0, grey })
}

/// Distances of the full grid, metres.
pub const DISTANCES_M: [f64; 7] = [1.2, 1.6, 2.0, 2.5, 3.0, 3.5, 4.0];
/// Aspects of the full grid, degrees.
pub const ASPECTS_DEG: [f64; 11] = [-60.0, -45.0, -30.0, -15.0, -5.0, 0.0, 5.0, 15.0, 30.0, 45.0, 60.0];
/// Off-axis bearings of the full grid, degrees.
pub const OFF_AXIS_DEG: [f64; 3] = [-8.0, 0.0, 8.0];
/// Occlusion levels, with the sides each is applied from.
pub const OCCLUSIONS: [f64; 3] = [0.25, 0.5, 0.75];
pub const SIDES: [Side; 3] = [Side::Left, Side::Right, Side::Bottom];

/// The full suite: every distance × aspect × off-axis bearing unoccluded and occluded 25/50/75 %
/// from each side (2310 landmark images), and 30 images of each decoy kind spread over the grid;
/// 2400 cases, seeds 0, 1, 2, …
pub fn full_suite() -> Vec<Case> {
    let mut poses = vec![];
    for &d in &DISTANCES_M {
        for &t in &ASPECTS_DEG {
            for &b in &OFF_AXIS_DEG {
                poses.push((d, t, b));
            }
        }
    }
    let mut occlusions = vec![(0.0, Side::None)];
    for &o in &OCCLUSIONS {
        occlusions.extend(SIDES.map(|s| (o, s)));
    }
    let mut specs = vec![];
    for &(o, s) in &occlusions {
        specs.extend(poses.iter().map(|&(d, t, b)| (Kind::Landmark, d, t, b, o, s)));
    }
    for kind in [Kind::DecoyDisk, Kind::DarkBox, Kind::ClutterOnly] {
        for i in 0..30 {
            let (d, t, b) = (DISTANCES_M[i % 7], ASPECTS_DEG[(i * 3) % 11], OFF_AXIS_DEG[i % 3]);
            specs.push((kind, d, t, b, 0.0, Side::None));
        }
    }
    numbered(specs, 0)
}

/// The reduced suite for `cargo test`: the extremes of the grid — 21 unoccluded (D 1.2/2.5/4 m
/// × θ −60…60°, off-axis cycling −8/0/8°), 4 poses (near and far, ±60° included) × 25/50/75 %
/// × left/right/bottom, and 4 images of each decoy kind; 69 cases, seeds from 100 000.
pub fn reduced_suite() -> Vec<Case> {
    let mut specs = vec![];
    let mut i = 0;
    for d in [1.2, 2.5, 4.0] {
        for t in [-60.0, -30.0, -5.0, 0.0, 15.0, 45.0, 60.0] {
            specs.push((Kind::Landmark, d, t, OFF_AXIS_DEG[i % 3], 0.0, Side::None));
            i += 1;
        }
    }
    for (d, t, b) in [(1.2, 60.0, -8.0), (2.0, -30.0, 0.0), (3.0, 15.0, 8.0), (4.0, -60.0, 0.0)] {
        for &o in &OCCLUSIONS {
            for s in SIDES {
                specs.push((Kind::Landmark, d, t, b, o, s));
            }
        }
    }
    for kind in [Kind::DecoyDisk, Kind::DarkBox, Kind::ClutterOnly] {
        for (d, t, b) in [(1.2, 0.0, 0.0), (1.6, -15.0, 0.0), (2.5, 45.0, 8.0), (4.0, -60.0, -8.0)] {
            specs.push((kind, d, t, b, 0.0, Side::None));
        }
    }
    numbered(specs, 100_000)
}

type Spec = (Kind, f64, f64, f64, f64, Side);

fn numbered(specs: Vec<Spec>, first_seed: u64) -> Vec<Case> {
    specs
        .into_iter()
        .zip(first_seed..)
        .map(|((kind, d, t, b, o, s), seed)| Case::new(kind, d, t, b, o, s, seed))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn landmark_case(d: f64, t: f64, b: f64, occlusion: f64, side: Side) -> Case {
        Case::new(Kind::Landmark, d, t, b, occlusion, side, 7)
    }

    /// Eq. 5.18 recomputed here (drivers cannot use behaviors).
    fn width(f: f64, d: f64, r: f64, theta: f64) -> f64 {
        2.0 * f * d * r * theta.cos() / (d * d - (r * theta.sin()).powi(2))
    }

    /// First and last column of a row whose label passes `want`.
    fn span(labels: &Labels, row: u32, want: impl Fn(Label) -> bool) -> Option<(u32, u32)> {
        let xs: Vec<u32> = (0..labels.width).filter(|&u| want(labels.get(u, row))).collect();
        Some((*xs.first()?, *xs.last()?))
    }

    fn labels_of(case: &Case) -> Labels {
        render_labeled(
            &room(),
            &landmarks_of(case.kind),
            case.camera_pose(),
            &camera_model(),
            &Style::default(),
        )
        .1
    }

    #[test]
    fn truth_pose_is_the_requested_one() {
        for (d, t, b) in [(1.2, -60.0, 8.0), (2.5, 30.0, -8.0), (4.0, 0.0, 0.0), (3.0, 5.0, 8.0)] {
            let (_, truth) = render_case(&landmark_case(d, t, b, 0.0, Side::None));
            assert!((truth.distance_m - d).abs() < 1e-9);
            assert!(
                (truth.aspect.to_degrees() - t).abs() < 1e-9,
                "{} against {t}",
                truth.aspect.to_degrees()
            );
            assert!((truth.bearing.to_degrees() - b).abs() < 1e-9);
            let m = camera_model();
            assert!((truth.centre_x - (m.cx - m.fx * truth.bearing.tan())).abs() < 1e-9);
        }
    }

    #[test]
    fn the_disk_spans_eq_5_18_and_the_strip_2fr_over_d() {
        let m = camera_model();
        let row = m.cy.round() as u32;
        for d in [1.2, 2.0, 4.0] {
            for t in [0.0f64, 30.0, -45.0] {
                let case = landmark_case(d, t, 0.0, 0.0, Side::None);
                let (_, truth) = render_case(&case);
                let want = width(m.fx, d, 0.25, t.to_radians());
                let e = truth.disk_extent.unwrap();
                assert!(
                    (e.x1 - e.x0 - want).abs() < 1e-3,
                    "D = {d}, θ = {t}: extent {} against {want}",
                    e.x1 - e.x0
                );
                // Dark pixels on the horizon: the disk, strip and the secondary disk over it.
                let labels = labels_of(&case);
                let (a, b) = span(&labels, row, |l| matches!(l, Label::Disk(_) | Label::Strip(_))).unwrap();
                let got = (b - a + 1) as f64;
                assert!((got - want).abs() <= 1.0, "D = {d}, θ = {t}: {got} px against {want:.2} px");
            }
            // On axis, frontal: the strip (the secondary disk hides its middle) is 2fR/D long.
            let labels = labels_of(&landmark_case(d, 0.0, 0.0, 0.0, Side::None));
            let col = m.cx.round() as u32;
            let rows: Vec<u32> = (0..labels.height)
                .filter(|&v| matches!(labels.get(col, v), Label::Strip(_) | Label::Secondary(_)))
                .collect();
            let got = (rows.last().unwrap() - rows.first().unwrap() + 1) as f64;
            let want = 2.0 * m.fy * 0.25 / d;
            assert!((got - want).abs() <= 1.0, "D = {d}: strip {got} px against {want:.2} px");
        }
    }

    #[test]
    fn occluders_cover_the_requested_share_of_the_disk() {
        for (d, t, b) in [(1.2, 60.0, -8.0), (2.5, -30.0, 0.0), (4.0, -60.0, 8.0), (3.0, 0.0, 0.0)] {
            for &o in &OCCLUSIONS {
                for s in SIDES {
                    let (_, truth) = render_case(&landmark_case(d, t, b, o, s));
                    assert!(
                        (truth.occluded_fraction - o).abs() <= 0.03,
                        "D = {d}, θ = {t}, {o} from {s:?}: {}",
                        truth.occluded_fraction
                    );
                    assert!(truth.disk_pixels > 1000);
                }
            }
            let (_, truth) = render_case(&landmark_case(d, t, b, 0.0, Side::None));
            assert_eq!(truth.occluded_fraction, 0.0);
            assert!(truth.secondary_visible && truth.strip_pixels > 0 && truth.occluder.is_none());
        }
    }

    #[test]
    fn the_secondary_disk_is_hidden_at_75_percent_from_below_and_seen_at_25_from_its_far_side() {
        let visible = |d, t, o, s| render_case(&landmark_case(d, t, 0.0, o, s)).1.secondary_visible;
        for (d, t) in [(1.2, 0.0), (2.5, 45.0), (4.0, -60.0), (1.6, -15.0)] {
            assert!(!visible(d, t, 0.75, Side::Bottom), "D = {d}, θ = {t}");
            assert!(visible(d, t, 0.25, Side::Bottom), "D = {d}, θ = {t}");
            // For θ > 0 the secondary disk appears left of the strip (SPEC §4): a panel from the
            // right leaves it, and one from the left takes it at a steep aspect.
            let (far, near) = if t >= 0.0 { (Side::Right, Side::Left) } else { (Side::Left, Side::Right) };
            assert!(visible(d, t, 0.25, far), "D = {d}, θ = {t}, {far:?}");
            if t.abs() >= 45.0 {
                assert!(!visible(d, t, 0.25, near), "D = {d}, θ = {t}, {near:?}");
            }
        }
    }

    #[test]
    fn decoys_have_no_strip_and_no_secondary_disk() {
        for kind in [Kind::DecoyDisk, Kind::DarkBox, Kind::ClutterOnly] {
            for (d, t) in [(1.2, 0.0), (4.0, 60.0)] {
                let (image, truth) = render_case(&Case::new(kind, d, t, 0.0, 0.0, Side::None, 3));
                assert_eq!(truth.strip_pixels, 0, "{kind:?}");
                assert_eq!(truth.secondary_pixels, (0, 0), "{kind:?}");
                assert!(!truth.secondary_visible);
                assert_eq!(truth.disk_pixels > 0, kind == Kind::DecoyDisk, "{kind:?}");
                assert_eq!(truth.dark_box.is_some(), kind == Kind::DarkBox, "{kind:?}");
                if kind != Kind::ClutterOnly {
                    // Something dark (< 60) where the decoy stands.
                    let m = camera_model();
                    let dark = (0..image.width())
                        .filter(|&u| image.get_pixel(u, m.cy.round() as u32).0[0] < 60)
                        .count();
                    assert!(dark > 20, "{kind:?} at {d} m: {dark} dark pixels on the horizon");
                }
            }
        }
    }

    #[test]
    fn clutter_lies_on_the_wall_clear_of_the_board() {
        let mut seen = 0;
        for case in reduced_suite() {
            let (_, truth) = render_case(&case);
            let labels = labels_of(&case);
            let board = label_box(&labels, |l| l.landmark().is_some());
            for c in &truth.clutter {
                seen += 1;
                if let Some(b) = board {
                    assert!(!b.grown(KEEP_OUT_PX).overlaps(&c.rect), "{}: {c:?} over {b:?}", case.id);
                }
                if let Some(q) = truth.dark_box {
                    assert!(!quad_box(&q).overlaps(&c.rect), "{}: {c:?} over the dark box", case.id);
                }
                let (us, vs) = (pixel_span(c.rect.x0, c.rect.x1, 640), pixel_span(c.rect.y0, c.rect.y1, 480));
                for v in vs {
                    for u in us.clone() {
                        assert_eq!(labels.get(u, v), Label::Wall, "{}: {c:?} at ({u}, {v})", case.id);
                    }
                }
            }
        }
        assert!(seen > 100, "{seen} clutter rectangles");
    }

    #[test]
    fn cases_render_the_same_every_time_and_differ_by_seed() {
        let case = landmark_case(2.0, 30.0, 8.0, 0.5, Side::Right);
        let (a, ta) = render_case(&case);
        let (b, tb) = render_case(&case);
        assert_eq!(a, b);
        assert_eq!(ta, tb);
        let (c, _) = render_case(&Case { seed: 8, ..case });
        assert_ne!(a, c);
    }

    #[test]
    fn suites_have_the_documented_sizes_and_unique_ids() {
        for (suite, n) in [(full_suite(), 2400), (reduced_suite(), 69)] {
            assert_eq!(suite.len(), n);
            let ids: std::collections::HashSet<&str> = suite.iter().map(|c| c.id.as_str()).collect();
            assert_eq!(ids.len(), n);
            assert!(
                suite
                    .iter()
                    .all(|c| c.id.chars().all(|ch| ch.is_ascii_alphanumeric() || "_-+.".contains(ch)))
            );
        }
        let full = full_suite();
        let count =
            |k: Kind, pct: u32| full.iter().filter(|c| c.kind == k && c.occlusion_pct() == pct).count();
        assert_eq!(count(Kind::Landmark, 0), 231);
        assert_eq!(count(Kind::Landmark, 50), 693);
        assert_eq!(count(Kind::DarkBox, 0), 30);
    }
}
