//! Vision (SPEC §4, dissertation ch. 5): finding the landmark in a grey image and measuring its
//! pose, as plain functions over `image` buffers.
//!
//! The pipeline of [`locate`]:
//! 1. [`edges`]: Sobel gradients, thinned to edge pixels with sub-pixel positions.
//! 2. [`lssd`]: the tangent slope at each edge pixel by LSSD line fitting (eq. 5.7–5.12).
//! 3. [`meht`]: the Modified Elliptical Hough Transform (Table 5.1): axis-aligned ellipses
//!    centred on the horizon row, voted for by edge pixels and their tangents.
//! 4. [`landmark`]: verification (the white strip, the secondary disk, proportions) and the exact
//!    pose: distance from the strip's length, aspect from the width (eq. 5.20–5.21), its sign from
//!    the secondary disk, bearing from the strip (§5.5.1).
//!
//! [`track`] is the servo's circle tracker (§5.7); [`geometry`] the exact projection model (§5.6)
//! and [`camera`] the pinhole (eq. 5.1).

pub mod baseline;
pub mod camera;
pub mod edges;
pub mod fit;
pub mod geometry;
pub mod landmark;
pub mod lssd;
pub mod meht;
pub mod track;

/// An axis-aligned ellipse in image pixels: centre (`x0`, `y0`), `a` the horizontal and `b` the
/// vertical semi-axis (FORMATS.md `ellipse`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ellipse {
    pub x0: f64,
    pub y0: f64,
    pub a: f64,
    pub b: f64,
}

/// Where the sign of the aspect angle came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SignFrom {
    /// The secondary disk's side of the strip (SPEC §4): the reliable source.
    SecondaryDisk,
    /// The strip's side of the ellipse's middle (the perceived-centre offset, eq. 5.30): used when
    /// the secondary disk is hidden; weak far away.
    CentreOffset,
    /// Neither the strip nor the secondary disk shows (an occluder hides both): the sign is not
    /// observable, and `aspect` holds |θ|.
    Unknown,
}

/// A landmark found in an image, and its pose relative to the camera.
#[derive(Debug, Clone, PartialEq)]
pub struct Detection {
    /// The primary disk's outline.
    pub ellipse: Ellipse,
    /// Image column of the strip: the true centre's projection.
    pub strip_x: f64,
    /// Camera to disk centre, metres.
    pub distance_m: f64,
    /// Aspect angle θ, radians, signed (SPEC §4: positive when the camera lies counter-clockwise
    /// from the disk normal).
    pub aspect: f64,
    /// Bearing of the disk centre from the optical axis, radians, positive to the left.
    pub bearing: f64,
    pub sign_from: SignFrom,
    /// Whether the secondary disk was found.
    pub secondary_seen: bool,
    /// Whether the strip was found (when not, an occluder covers the disk's middle, and the pose
    /// comes from the outline alone).
    pub strip_seen: bool,
}

/// What [`locate`] searches for.
#[derive(Debug, Clone, PartialEq)]
pub struct LocateOptions {
    /// Nearest and farthest landmark distance to look for, metres (the Hough array's a and b).
    pub distance_range_m: (f64, f64),
    /// Largest |aspect| to look for, radians.
    pub max_aspect: f64,
    /// How far the disk centre may sit off the horizon row, pixels (a small camera tilt).
    pub max_tilt_px: f64,
    /// Refine the Hough peak by a least-squares fit on the inlier edge pixels.
    pub refine: bool,
}

impl Default for LocateOptions {
    fn default() -> Self {
        Self { distance_range_m: (1.0, 5.0), max_aspect: 70f64.to_radians(), max_tilt_px: 4.0, refine: true }
    }
}

/// Find the landmark of `geometry` in a grey `image` taken by `camera`, and measure its pose.
/// `None` when no dark ellipse on the horizon passes as a landmark.
pub fn locate(
    image: &image::GrayImage,
    camera: &sparta_drivers::profile::CameraModel,
    geometry: &sparta_drivers::world::LandmarkGeometry,
    options: &LocateOptions,
) -> Option<Detection> {
    search(image, camera, geometry, options, false).0
}

/// What [`locate_traced`] saw on the way: for plots and for understanding a miss.
#[derive(Debug, Clone)]
pub struct Trace {
    pub edges: Vec<edges::EdgePixel>,
    pub accumulator: meht::Accumulator,
    /// The Hough peaks tried, strongest first, with the refined ellipse (if the fit held) and
    /// why it was not taken (if it was not).
    pub candidates: Vec<(meht::Peak, Option<Ellipse>, Option<landmark::Rejection>)>,
}

/// [`locate`], keeping the edges, the Hough array and the candidates tried.
pub fn locate_traced(
    image: &image::GrayImage,
    camera: &sparta_drivers::profile::CameraModel,
    geometry: &sparta_drivers::world::LandmarkGeometry,
    options: &LocateOptions,
) -> (Option<Detection>, Trace) {
    let (d, t) = search(image, camera, geometry, options, true);
    (d, t.unwrap_or_else(|| unreachable!("traced on request")))
}

/// Edge pixels are at least this Sobel magnitude (the 3×3 sums; a step of Δ grey levels gives
/// 4Δ, pixel noise of σ gives about 3.5σ).
const EDGE_THRESHOLD: f32 = 120.0;
/// Hough peaks tried, strongest first.
const CANDIDATES: usize = 8;

fn search(
    image: &image::GrayImage,
    camera: &sparta_drivers::profile::CameraModel,
    geometry: &sparta_drivers::world::LandmarkGeometry,
    options: &LocateOptions,
    keep: bool,
) -> (Option<Detection>, Option<Trace>) {
    let g = edges::sobel(image);
    let edge_pixels = edges::edge_pixels(&g, EDGE_THRESHOLD);
    let index = edges::edge_index(&g, &edge_pixels);
    let tangents = lssd::tangents(&g, &edge_pixels, &index);
    let space = meht::HoughSpace::for_landmark(
        image.width() as usize,
        camera.cy,
        camera.fx,
        camera.fy,
        geometry.primary_radius,
        options.distance_range_m,
        options.max_aspect,
    );
    let acc = meht::vote(&space, &edge_pixels, &tangents);
    let peaks = meht::peaks(&acc, CANDIDATES, 8);
    let mut tried = Vec::new();
    let mut found = None;
    for p in &peaks {
        let refined = if options.refine {
            fit::refine_tilt_tolerant(&edge_pixels, &p.ellipse, 4.0, options.max_tilt_px, 12).map(|(e, _)| e)
        } else {
            Some(p.ellipse)
        };
        let outcome = match refined.map(|e| (e, arc_coverage(&edge_pixels, &e))) {
            Some((e, sectors)) if sectors >= MIN_ARC_SECTORS => {
                landmark::measure(image, &e, camera, geometry, options.max_aspect, sectors as f64 / 36.0)
            }
            Some(_) => Err(landmark::Rejection::Proportions),
            None => Err(landmark::Rejection::NotDark),
        };
        tried.push((*p, refined, outcome.as_ref().err().copied()));
        if let Ok(d) = outcome {
            found = Some(d);
            break;
        }
    }
    let trace = keep.then_some(Trace { edges: edge_pixels, accumulator: acc, candidates: tried });
    (found, trace)
}

/// Of 36 sectors of 10° round an ellipse, how many hold an inlier edge pixel (within 1.5 px,
/// polarity right): a disk's outline is a curve, a box's edges touch an ellipse in four places.
fn arc_coverage(edges: &[edges::EdgePixel], e: &Ellipse) -> usize {
    let mut sectors = [false; 36];
    for i in fit::inliers(edges, e, 1.5, 35f64.to_radians()) {
        let p = &edges[i];
        let t = ((p.y as f64 - e.y0) / e.b).atan2((p.x as f64 - e.x0) / e.a);
        let k = (((t + std::f64::consts::PI) / std::f64::consts::TAU * 36.0) as usize).min(35);
        sectors[k] = true;
    }
    sectors.iter().filter(|s| **s).count()
}

/// Sectors [`arc_coverage`] must find: a quarter of the outline (what a 75 % occlusion leaves).
const MIN_ARC_SECTORS: usize = 9;

#[cfg(test)]
mod tests {
    use super::*;
    use sparta_drivers::sim::vision_scenes::{Case, Kind, Side, camera_model, render_case};
    use sparta_drivers::world::LandmarkGeometry;

    fn run(case: &Case) -> (Option<Detection>, sparta_drivers::sim::vision_scenes::Truth) {
        let (image, truth) = render_case(case);
        (locate(&image, &camera_model(), &LandmarkGeometry::default(), &LocateOptions::default()), truth)
    }

    #[test]
    fn a_landmark_is_found_and_measured() {
        for (d, theta, off) in [(1.2, 60.0, 8.0), (2.5, -30.0, 0.0), (4.0, -60.0, -8.0), (3.0, 3.0, 4.0)] {
            let (found, truth) = run(&Case::new(Kind::Landmark, d, theta, off, 0.0, Side::None, 7));
            let det = found.unwrap_or_else(|| panic!("D {d} θ {theta}: not found"));
            assert!((det.distance_m / truth.distance_m - 1.0).abs() < 0.005, "D {d} θ {theta}: {det:?}");
            assert!((det.aspect - truth.aspect).abs().to_degrees() < 1.0, "D {d} θ {theta}: {det:?}");
            assert!((det.bearing - truth.bearing).abs().to_degrees() < 0.1, "D {d} θ {theta}: {det:?}");
            assert_eq!(det.sign_from, SignFrom::SecondaryDisk, "D {d} θ {theta}");
            assert!(det.strip_seen);
        }
    }

    #[test]
    fn decoys_are_not_landmarks() {
        for kind in [Kind::DecoyDisk, Kind::DarkBox, Kind::ClutterOnly] {
            for seed in 0..3 {
                let (found, _) = run(&Case::new(kind, 2.0, 20.0, 0.0, 0.0, Side::None, seed));
                assert!(found.is_none(), "{kind:?} seed {seed}: {found:?}");
            }
        }
    }

    #[test]
    fn half_hidden_from_the_far_side_the_outline_alone_gives_distance_and_aspect_but_no_sign() {
        // θ = 45° from the left at 50 %: the area's halfway line falls past the strip (the near
        // side looks bigger), so both the strip and the secondary disk are hidden.
        let (found, truth) = run(&Case::new(Kind::Landmark, 1.6, 45.0, 0.0, 0.5, Side::Left, 3));
        let det = found.expect("found from its outline");
        assert!(!det.strip_seen && !det.secondary_seen);
        assert_eq!(det.sign_from, SignFrom::Unknown);
        assert!((det.aspect - truth.aspect.abs()).abs().to_degrees() < 2.0, "{det:?}");
        assert!((det.distance_m / truth.distance_m - 1.0).abs() < 0.01, "{det:?}");
    }

    #[test]
    fn three_quarters_hidden_without_the_strip_is_not_reported() {
        // A 130° arc: too short for the outline alone (MIN_OUTLINE_WITHOUT_STRIP).
        let (found, _) = run(&Case::new(Kind::Landmark, 4.0, -5.0, 0.0, 0.75, Side::Left, 3));
        assert!(found.is_none(), "{found:?}");
        // From below, the strip still shows above the panel: measured.
        let (found, truth) = run(&Case::new(Kind::Landmark, 2.0, 30.0, 0.0, 0.75, Side::Bottom, 3));
        let det = found.expect("found with the strip");
        assert!((det.aspect.abs() - truth.aspect.abs()).abs().to_degrees() < 2.0, "{det:?}");
    }

    #[test]
    fn without_refinement_the_hough_bin_is_the_answer() {
        let (image, _) = render_case(&Case::new(Kind::Landmark, 2.0, 20.0, 0.0, 0.0, Side::None, 1));
        let options = LocateOptions { refine: false, ..LocateOptions::default() };
        let (found, trace) = locate_traced(&image, &camera_model(), &LandmarkGeometry::default(), &options);
        let det = found.expect("found");
        let peak = trace.candidates[0].0.ellipse;
        assert_eq!(det.ellipse, peak);
        assert!(!trace.edges.is_empty());
    }
}
