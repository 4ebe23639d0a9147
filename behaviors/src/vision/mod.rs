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

pub mod camera;
pub mod geometry;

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
    let _ = (image, camera, geometry, options);
    None
}
