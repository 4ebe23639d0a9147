//! `sparta landmark error-surface`: the dissertation's error analysis of the landmark's pose (§5.6)
//! from the exact projection model — the aspect-angle error surface (fig. 5.11), the bias of the
//! acos(a/b) approximation (eq. 5.17) and the perceived-centre offsets (fig. 5.12) — as numbers and
//! PNGs.
//!
//! The numbers are plain functions ([`aspect_error_grid`], [`approx_error`], [`centre_offset`],
//! [`distance_error`]) over a [`View`]; the drawing and the command are separate.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use plotters::coord::Shift;
use plotters::prelude::*;
use sparta_behaviors::vision::geometry;

use crate::diag::BAD_INPUT;
use crate::plot::{Canvas, err, png};
/// The figure files, in the `--plot` directory.
const SURFACE_PNG: &str = "aspect_error_surface.png";
const CENTRE_PNG: &str = "centre_offset.png";
/// Fig. 5.12's aspect range, and the approximation's curves', degrees.
const SWEEP_MAX_DEG: f64 = 80.0;
/// The distances drawn as separate lines besides `--distance`, metres.
const COMPARED_DISTANCES_M: [f64; 4] = [0.5, 1.0, 2.0, 4.0];

/// Arguments of `sparta landmark error-surface`.
#[derive(clap::Args, Debug)]
pub struct ErrorSurfaceArgs {
    /// Distance D from the camera to the disk centre, metres; more than the disk radius (0.25 m).
    #[arg(long, default_value_t = 2.0, allow_negative_numbers = true)]
    pub distance: f64,
    /// True aspect angle θ, degrees, |θ| < 90 (positive when the camera lies counter-clockwise of
    /// the disk normal, SPEC §4).
    #[arg(long, default_value_t = 45.0, allow_negative_numbers = true)]
    pub aspect: f64,
    /// Focal length f, pixels.
    #[arg(long, default_value_t = 800.0, allow_negative_numbers = true)]
    pub focal: f64,
    /// How far the perceived width and height range either way, percent (the EHT's ±10 %, §5.6).
    #[arg(long, default_value_t = 10.0, allow_negative_numbers = true)]
    pub percent: f64,
    /// Grid points per axis of the error surface: odd (so 0 % lies on it), 3 to 201.
    #[arg(long, default_value_t = 41)]
    pub grid: usize,
    /// Draw aspect_error_surface.png (fig. 5.11 and the acos(a/b) bias) and centre_offset.png
    /// (fig. 5.12) into this directory (created if needed).
    #[arg(long, value_name = "DIR")]
    pub plot: Option<PathBuf>,
    /// Print one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
}

/// What the camera sees: a disk of radius `radius_m` whose centre lies `distance_m` along the
/// optical axis at aspect `aspect_rad`, through a pinhole of focal length `focal_px`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    pub focal_px: f64,
    pub distance_m: f64,
    pub radius_m: f64,
    pub aspect_rad: f64,
}

impl View {
    /// The same view at another distance and aspect.
    pub fn at(&self, distance_m: f64, aspect_rad: f64) -> View {
        View { distance_m, aspect_rad, ..*self }
    }

    /// The true width of the projection, pixels (eq. 5.18).
    pub fn width_px(&self) -> f64 {
        geometry::projected_width(self.focal_px, self.distance_m, self.radius_m, self.aspect_rad)
    }

    /// The true height of the projection, the strip's image length, pixels (eq. 5.19).
    pub fn height_px(&self) -> f64 {
        geometry::strip_height(self.focal_px, self.distance_m, self.radius_m)
    }

    /// `magnitude` (≥ 0) with the sign of the true aspect: the secondary disk gives the sign
    /// (SPEC §4), the projection only |θ|; θ = 0 counts as positive.
    fn signed(&self, magnitude: f64) -> f64 {
        magnitude.copysign(self.aspect_rad)
    }
}

/// θ(w′, h′) − θ, radians, when the width is perceived `w_err` and the height `h_err` (fractions:
/// 0.1 is 10 % too large) off the true projection, θ(w′, h′) by eq. 5.24 (D ≥ √2·R) or eq. 5.26
/// (D < √2·R) — eq. 5.25/5.27's error with 2a = w′, 2b = h′, the EHT's ellipse. `None` when no
/// angle fits the perceived pair (eq. 5.21 has no real root, or w′ exceeds a frontal disk's
/// width at D′ = 2fR/h′ by more than geometry's 5 % tolerance).
pub fn aspect_error(view: &View, w_err: f64, h_err: f64) -> Option<f64> {
    let w = view.width_px() * (1.0 + w_err);
    let h = view.height_px() * (1.0 + h_err);
    let theta = geometry::aspect_from_width_height(view.focal_px, w, h, view.radius_m)?;
    Some(view.signed(theta) - view.aspect_rad)
}

/// The aspect error over a square grid of perception errors (fig. 5.11).
#[derive(Debug, Clone, PartialEq)]
pub struct ErrorGrid {
    /// The perception errors along both axes, fractions, ascending from −p to +p.
    pub errors: Vec<f64>,
    /// [`aspect_error`] at width error `errors[i]` and height error `errors[j]`, radians, at
    /// `values[j * n + i]`.
    pub values: Vec<Option<f64>>,
}

impl ErrorGrid {
    /// Grid points per axis.
    pub fn n(&self) -> usize {
        self.errors.len()
    }

    /// The error at width index `i`, height index `j`.
    pub fn at(&self, i: usize, j: usize) -> Option<f64> {
        self.values[j * self.n() + i]
    }

    /// The largest |error| and its indices (i, j); `None` when no cell has an angle.
    pub fn max_abs(&self) -> Option<(f64, usize, usize)> {
        let n = self.n();
        self.values
            .iter()
            .enumerate()
            .filter_map(|(k, v)| v.map(|v| (v.abs(), k % n, k / n)))
            .max_by(|a, b| a.0.total_cmp(&b.0))
    }

    /// The corners (i, j): (−p, −p), (+p, −p), (−p, +p), (+p, +p) as (width, height) errors.
    pub fn corners(&self) -> [(usize, usize); 4] {
        let last = self.n() - 1;
        [(0, 0), (last, 0), (0, last), (last, last)]
    }
}

/// [`aspect_error`] on an `n` × `n` grid of width and height errors from −`max_err` to
/// +`max_err` (fractions) each; `n` ≥ 2.
pub fn aspect_error_grid(view: &View, max_err: f64, n: usize) -> ErrorGrid {
    let errors: Vec<f64> = (0..n).map(|k| max_err * (2.0 * k as f64 / (n - 1) as f64 - 1.0)).collect();
    let values =
        errors.iter().flat_map(|&eh| errors.iter().map(move |&ew| aspect_error(view, ew, eh))).collect();
    ErrorGrid { errors, values }
}

/// acos(a/b) − θ, radians: the error of the approximation of eq. 5.17 when a and b are the true
/// projection's half-width and half-height (b from the strip, so the bias is the model's alone).
/// `None` when a > b (close in, below √2·R).
pub fn approx_error(view: &View) -> Option<f64> {
    let theta = geometry::aspect_approx(view.width_px() / 2.0, view.height_px() / 2.0)?;
    Some(view.signed(theta) - view.aspect_rad)
}

/// D′ − D, metres, when the height is perceived `h_err` (a fraction) off: D′ = 2fR/h′ (eq. 5.28);
/// to first order −D·h_err, i.e. dD = −(fR/b²)·db (eq. 5.29 as printed has h where b belongs,
/// a quarter of this).
pub fn distance_error(view: &View, h_err: f64) -> f64 {
    let h = view.height_px() * (1.0 + h_err);
    geometry::distance_from_strip(view.focal_px, h, view.radius_m) - view.distance_m
}

/// How far the true disk centre lies from the perceived one (the middle of the projection's width).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct CentreOffset {
    /// In the image, pixels (eq. 5.30).
    pub image_px: f64,
    /// In the world, across the line of sight at the centre's depth, metres (eq. 5.31).
    pub normal_m: f64,
    /// Along the disk's horizontal diameter, metres (eq. 5.32 as `geometry` derives it).
    pub in_plane_m: f64,
}

/// The perceived-centre offsets of `view` (fig. 5.12), signed like the aspect.
pub fn centre_offset(view: &View) -> CentreOffset {
    let (f, d, r, t) = (view.focal_px, view.distance_m, view.radius_m, view.aspect_rad);
    CentreOffset {
        image_px: geometry::centre_offset_px(f, d, r, t),
        normal_m: geometry::centre_offset_normal_m(d, r, t),
        in_plane_m: geometry::centre_offset_in_plane_m(d, r, t),
    }
}

/// `--distance` and the compared distances above the disk radius, ascending, without repeats.
fn compared_distances(view: &View) -> Vec<f64> {
    let mut ds: Vec<f64> = COMPARED_DISTANCES_M
        .iter()
        .copied()
        .filter(|&d| d > view.radius_m)
        .chain([view.distance_m])
        .collect();
    ds.sort_by(f64::total_cmp);
    ds.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    ds
}

/// Aspect angles 0…80° every half degree, radians.
fn sweep() -> impl Iterator<Item = f64> + Clone {
    (0..=(2.0 * SWEEP_MAX_DEG) as usize).map(|k| (k as f64 / 2.0).to_radians())
}

/// One point of the error surface in the JSON.
#[derive(Debug, serde::Serialize)]
struct GridPoint {
    w_error_pct: f64,
    h_error_pct: f64,
    error_deg: Option<f64>,
}

/// The distance error for one height error in the JSON.
#[derive(Debug, serde::Serialize)]
struct DistancePoint {
    h_error_pct: f64,
    error_m: f64,
}

/// The command's JSON object.
#[derive(Debug, serde::Serialize)]
struct Summary {
    distance_m: f64,
    aspect_deg: f64,
    focal_px: f64,
    radius_m: f64,
    percent: f64,
    grid: usize,
    width_px: f64,
    height_px: f64,
    max_abs_error_deg: Option<f64>,
    max_abs_error_at: Option<GridPoint>,
    corners: Vec<GridPoint>,
    cells_without_angle: usize,
    approx_error_deg: Option<f64>,
    distance_error: Vec<DistancePoint>,
    centre_offset: CentreOffset,
    files: Vec<String>,
}

fn point(grid: &ErrorGrid, (i, j): (usize, usize)) -> GridPoint {
    GridPoint {
        w_error_pct: 100.0 * grid.errors[i],
        h_error_pct: 100.0 * grid.errors[j],
        error_deg: grid.at(i, j).map(f64::to_degrees),
    }
}

/// The view and the error range from the flags, or the one-line complaint.
fn check(args: &ErrorSurfaceArgs) -> Result<(View, f64), String> {
    let radius_m = sparta_drivers::world::LandmarkGeometry::default().primary_radius;
    if !(args.distance.is_finite() && args.distance > radius_m) {
        return Err(format!(
            "--distance {}: must be more than the disk radius, {radius_m} m (closer, part of the disk lies beside or behind the camera)",
            args.distance
        ));
    }
    if !(args.aspect.is_finite() && args.aspect.abs() < 90.0) {
        return Err(format!("--aspect {}: must lie strictly between -90 and 90 degrees", args.aspect));
    }
    if !(args.focal.is_finite() && args.focal > 0.0) {
        return Err(format!("--focal {}: must be a positive number of pixels", args.focal));
    }
    if !(args.percent.is_finite() && args.percent > 0.0 && args.percent < 100.0) {
        return Err(format!("--percent {}: must lie strictly between 0 and 100", args.percent));
    }
    if !(3..=201).contains(&args.grid) || args.grid.is_multiple_of(2) {
        return Err(format!("--grid {}: must be odd, from 3 to 201", args.grid));
    }
    let view = View {
        focal_px: args.focal,
        distance_m: args.distance,
        radius_m,
        aspect_rad: args.aspect.to_radians(),
    };
    Ok((view, args.percent / 100.0))
}

// Writing to a closed pipe must not panic: write errors are ignored.
macro_rules! say {
    ($($t:tt)*) => {{ use std::io::Write as _; let _ = writeln!(std::io::stderr(), $($t)*); }};
}

/// Run the command: 0 on success, 2 on bad flags or an unwritable `--plot` directory, 1 when a
/// figure cannot be drawn.
pub fn run(args: &ErrorSurfaceArgs) -> ExitCode {
    let (view, max_err) = match check(args) {
        Ok(v) => v,
        Err(e) => {
            say!("error: {e}");
            return ExitCode::from(BAD_INPUT);
        }
    };
    let grid = aspect_error_grid(&view, max_err, args.grid);
    let mut files = vec![];
    if let Some(dir) = &args.plot {
        let paths = [dir.join(SURFACE_PNG), dir.join(CENTRE_PNG)];
        if let Err(e) = writable(dir, &paths) {
            say!("error: --plot {}: {e}", dir.display());
            return ExitCode::from(BAD_INPUT);
        }
        let drawn =
            draw_surface_figure(&paths[0], &view, &grid).and_then(|()| draw_centre_figure(&paths[1], &view));
        if let Err(e) = drawn {
            say!("error: {e}");
            return ExitCode::from(1);
        }
        files = paths.iter().map(|p| p.display().to_string()).collect();
    }
    let max = grid.max_abs();
    let summary = Summary {
        distance_m: view.distance_m,
        aspect_deg: args.aspect,
        focal_px: view.focal_px,
        radius_m: view.radius_m,
        percent: args.percent,
        grid: args.grid,
        width_px: view.width_px(),
        height_px: view.height_px(),
        max_abs_error_deg: max.map(|m| m.0.to_degrees()),
        max_abs_error_at: max.map(|(_, i, j)| point(&grid, (i, j))),
        corners: grid.corners().into_iter().map(|c| point(&grid, c)).collect(),
        cells_without_angle: grid.values.iter().filter(|v| v.is_none()).count(),
        approx_error_deg: approx_error(&view).map(f64::to_degrees),
        distance_error: [-max_err, max_err]
            .into_iter()
            .map(|e| DistancePoint { h_error_pct: 100.0 * e, error_m: distance_error(&view, e) })
            .collect(),
        centre_offset: centre_offset(&view),
        files,
    };
    if args.json {
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), "{}", serde_json::to_string(&summary).unwrap_or_default());
    } else {
        say!("{}", text(&summary));
    }
    ExitCode::SUCCESS
}

/// Create `dir` and check each of `paths` can be opened for writing (they are overwritten by the
/// figures next).
fn writable(dir: &Path, paths: &[PathBuf]) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create the directory: {e}"))?;
    for p in paths {
        std::fs::OpenOptions::new()
            .write(true)
            .create(true)
            .truncate(false)
            .open(p)
            .map_err(|e| format!("cannot write {}: {e}", p.display()))?;
    }
    Ok(())
}

/// `x` degrees with its sign, or "no angle".
fn deg(x: Option<f64>) -> String {
    x.map_or("no angle".to_owned(), |x| format!("{x:+.2}°"))
}

/// The human summary.
fn text(s: &Summary) -> String {
    let mut t = format!(
        "aspect error θ(w′, h′) − θ over w and h ±{} % ({} × {}), D = {} m, θ = {}°, f = {} px, R = {} m\n",
        s.percent, s.grid, s.grid, s.distance_m, s.aspect_deg, s.focal_px, s.radius_m
    );
    t += &format!("  true projection: width {:.2} px, strip height {:.2} px\n", s.width_px, s.height_px);
    if let (Some(m), Some(at)) = (s.max_abs_error_deg, &s.max_abs_error_at) {
        t += &format!("  largest |error| {m:.2}° at w {:+} %, h {:+} %\n", at.w_error_pct, at.h_error_pct);
    }
    for c in &s.corners {
        t += &format!("  w {:+} %, h {:+} %: {}\n", c.w_error_pct, c.h_error_pct, deg(c.error_deg));
    }
    if s.cells_without_angle > 0 {
        t += &format!(
            "  {} grid cells fit no angle (width too large for the height)\n",
            s.cells_without_angle
        );
    }
    t += &format!("  acos(a/b) (eq. 5.17) on the true projection: {}\n", deg(s.approx_error_deg));
    for d in &s.distance_error {
        t += &format!("  distance error from h {:+} %: {:+.3} m\n", d.h_error_pct, d.error_m);
    }
    let c = &s.centre_offset;
    t += &format!(
        "  perceived-centre offset: {:.2} px in the image, {:.1} mm across the line of sight, {:.1} mm in the disk plane",
        c.image_px,
        1e3 * c.normal_m,
        1e3 * c.in_plane_m
    );
    if !s.files.is_empty() {
        t += &format!("\nplots: {}", s.files.join(", "));
    }
    t
}

// ---- drawing ----

/// A diverging colour for `t` in −1…1: blue below zero, white at zero, red above.
fn diverging(t: f64) -> RGBColor {
    const NEG: (f64, f64, f64) = (49.0, 54.0, 149.0);
    const POS: (f64, f64, f64) = (165.0, 0.0, 38.0);
    let t = if t.is_finite() { t.clamp(-1.0, 1.0) } else { 0.0 };
    let end = if t < 0.0 { NEG } else { POS };
    let mix = |e: f64| (255.0 + (e - 255.0) * t.abs()).round() as u8;
    RGBColor(mix(end.0), mix(end.1), mix(end.2))
}

/// A round step (1, 2 or 5 times a power of ten) that cuts `span` into about `parts` pieces.
fn nice_step(span: f64, parts: f64) -> f64 {
    let raw = (span / parts).max(1e-12);
    let p = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0].into_iter().map(|m| m * p).find(|s| *s >= raw).unwrap_or(10.0 * p)
}

/// The iso-lines of `values` (at the grid points (xs[i], xs[j]), `values[j * n + i]`) at `level`,
/// as segments, by marching squares; cells with a missing corner are skipped.
fn contour_segments(xs: &[f64], values: &[Option<f64>], level: f64) -> Vec<[(f64, f64); 2]> {
    let n = xs.len();
    let mut segs = vec![];
    for j in 0..n.saturating_sub(1) {
        for i in 0..n - 1 {
            let corner =
                |di: usize, dj: usize| values[(j + dj) * n + i + di].map(|v| (xs[i + di], xs[j + dj], v));
            let (Some(a), Some(b), Some(c), Some(d)) =
                (corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 1))
            else {
                continue;
            };
            // Around the cell; where an edge's ends lie on both sides of the level, it crosses.
            let ring = [a, b, c, d];
            let cuts: Vec<(f64, f64)> = (0..4)
                .filter_map(|k| {
                    let (p, q) = (ring[k], ring[(k + 1) % 4]);
                    ((p.2 >= level) != (q.2 >= level)).then(|| {
                        let s = (level - p.2) / (q.2 - p.2);
                        (p.0 + s * (q.0 - p.0), p.1 + s * (q.1 - p.1))
                    })
                })
                .collect();
            match cuts.as_slice() {
                [p, q] => segs.push([*p, *q]),
                // A saddle: pair the cuts so the cell's mean stays on its side.
                [p, q, r, s] if ((a.2 + b.2 + c.2 + d.2) / 4.0 >= level) == (a.2 >= level) => {
                    segs.push([*p, *s]);
                    segs.push([*q, *r]);
                }
                [p, q, r, s] => {
                    segs.push([*p, *q]);
                    segs.push([*r, *s]);
                }
                _ => {}
            }
        }
    }
    segs
}

/// A polyline in chart coordinates.
type Line = Vec<(f64, f64)>;

/// Runs of consecutive defined points, for lines with gaps.
fn runs(points: impl Iterator<Item = (f64, Option<f64>)>) -> Vec<Line> {
    let mut out: Vec<Line> = vec![vec![]];
    for (x, y) in points {
        match y {
            Some(y) if y.is_finite() => out.last_mut().map_or((), |r| r.push((x, y))),
            _ => out.push(vec![]),
        }
    }
    out.retain(|r| r.len() > 1);
    out
}

/// Lowest and highest y of `lines`, padded by a tenth (and never an empty range).
fn y_range(lines: &[Line]) -> std::ops::Range<f64> {
    let ys = lines.iter().flatten().map(|p| p.1);
    let (lo, hi) = ys.fold((0.0f64, 0.0f64), |(lo, hi), y| (lo.min(y), hi.max(y)));
    let pad = ((hi - lo) * 0.1).max(1e-6);
    lo - pad..hi + pad
}

/// The colour of the `k`-th compared distance; `--distance` itself is black.
fn line_color(k: usize, d: f64, view: &View) -> RGBColor {
    const COLORS: [RGBColor; 5] = [
        RGBColor(31, 119, 180),
        RGBColor(255, 127, 14),
        RGBColor(44, 160, 44),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
    ];
    if (d - view.distance_m).abs() < 1e-9 { BLACK } else { COLORS[k % COLORS.len()] }
}

/// A chart of y against the aspect angle 0…80° on `area`, one line per compared distance
/// (`--distance` thick and black), the true aspect marked by a dotted vertical line, the
/// legend at `legend`.
fn sweep_panel(
    area: &Canvas<'_>,
    view: &View,
    caption: &str,
    y_desc: &str,
    legend: SeriesLabelPosition,
    y: impl Fn(&View) -> Option<f64>,
) -> Result<(), String> {
    let distances = compared_distances(view);
    let lines: Vec<(f64, Vec<Line>)> =
        distances.iter().map(|&d| (d, runs(sweep().map(|t| (t.to_degrees(), y(&view.at(d, t))))))).collect();
    let all: Vec<Line> = lines.iter().flat_map(|l| l.1.iter().cloned()).collect();
    let yr = y_range(&all);
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..SWEEP_MAX_DEG, yr.clone())
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("aspect angle θ (°)")
        .y_desc(y_desc)
        .axis_desc_style(("sans-serif", 15))
        .label_style(("sans-serif", 13))
        .light_line_style(RGBColor(240, 240, 240))
        .draw()
        .map_err(err)?;
    let mark = view.aspect_rad.abs().to_degrees();
    chart
        .draw_series(DashedLineSeries::new(
            [(mark, yr.start), (mark, yr.end)],
            4,
            4,
            BLACK.mix(0.5).stroke_width(1),
        ))
        .map_err(err)?;
    for (k, (d, pieces)) in lines.iter().enumerate() {
        let color = line_color(k, *d, view);
        let width = if color == BLACK { 3 } else { 2 };
        for (p, piece) in pieces.iter().enumerate() {
            let series = chart
                .draw_series(LineSeries::new(piece.iter().copied(), color.stroke_width(width)))
                .map_err(err)?;
            if p == 0 {
                series.label(format!("D = {d} m")).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(width))
                });
            }
        }
    }
    chart
        .configure_series_labels()
        .label_font(("sans-serif", 13))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(legend)
        .draw()
        .map_err(err)?;
    Ok(())
}

/// aspect_error_surface.png: fig. 5.11 as a 3-D surface and as a map with iso-lines and a colour
/// bar, and below them the acos(a/b) bias (eq. 5.17) against θ.
fn draw_surface_figure(path: &Path, view: &View, grid: &ErrorGrid) -> Result<(), String> {
    let deg: Vec<Option<f64>> = grid.values.iter().map(|v| v.map(f64::to_degrees)).collect();
    let pct: Vec<f64> = grid.errors.iter().map(|e| 100.0 * e).collect();
    let lim = deg.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-6);
    png(path, (1500, 1180), |root| {
        let title = format!(
            "aspect-angle error θ(w′, h′) − θ (eq. 5.24–5.27): D = {} m, θ = {}°, f = {} px, R = {} m",
            view.distance_m,
            view.aspect_rad.to_degrees(),
            view.focal_px,
            view.radius_m
        );
        let root = root.titled(&title, ("sans-serif", 22)).map_err(err)?;
        let (top, bottom) = root.split_vertically(740);
        let (left, right) = top.split_horizontally(720);
        draw_surface_3d(&left, &pct, &deg, lim)?;
        draw_surface_map(&right, &pct, &deg, lim)?;
        sweep_panel(
            &bottom,
            view,
            "error of the approximation acos(a/b) (eq. 5.17), a, b the true half-width and strip half-height",
            "acos(a/b) − θ (°)",
            SeriesLabelPosition::LowerLeft,
            |v| approx_error(v).map(f64::to_degrees),
        )
    })
}

/// The error surface in 3-D: width error and height error across, the error (degrees) up.
fn draw_surface_3d(area: &Canvas<'_>, pct: &[f64], deg: &[Option<f64>], lim: f64) -> Result<(), String> {
    let n = pct.len();
    let (p0, p1) = (pct[0], pct[n - 1]);
    let (lo, hi) = deg.iter().flatten().fold((0.0f64, 0.0f64), |(lo, hi), v| (lo.min(*v), hi.max(*v)));
    let mut chart = ChartBuilder::on(area)
        .caption("surface (degrees)", ("sans-serif", 18))
        .margin(20)
        .build_cartesian_3d(p0..p1, lo..hi.max(lo + 1e-6), p0..p1)
        .map_err(err)?;
    chart.with_projection(|mut p| {
        p.yaw = 0.6;
        p.pitch = 0.35;
        p.scale = 0.8;
        p.into_matrix()
    });
    chart
        .configure_axes()
        .label_style(("sans-serif", 12))
        .light_grid_style(RGBColor(235, 235, 235))
        .max_light_lines(2)
        .draw()
        .map_err(err)?;
    // Painter's order: the farthest cells first.
    let mut cells = vec![];
    for j in 0..n - 1 {
        for i in 0..n - 1 {
            let corner =
                |di: usize, dj: usize| deg[(j + dj) * n + i + di].map(|v| (pct[i + di], v, pct[j + dj]));
            if let (Some(a), Some(b), Some(c), Some(d)) =
                (corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 1))
            {
                let mean = (a.1 + b.1 + c.1 + d.1) / 4.0;
                let centre = ((a.0 + c.0) / 2.0, mean, (a.2 + c.2) / 2.0);
                let depth = chart.as_coord_spec().projected_depth(&centre.0, &centre.1, &centre.2);
                cells.push((depth, [a, b, c, d], mean));
            }
        }
    }
    cells.sort_by_key(|c| std::cmp::Reverse(c.0));
    chart
        .draw_series(
            cells.iter().map(|(_, quad, mean)| Polygon::new(quad.to_vec(), diverging(mean / lim).filled())),
        )
        .map_err(err)?;
    chart
        .draw_series(cells.iter().map(|(_, quad, _)| {
            let mut ring = quad.to_vec();
            ring.push(quad[0]);
            PathElement::new(ring, BLACK.mix(0.12).stroke_width(1))
        }))
        .map_err(err)?;
    // Axis names beyond the tick labels (plotters draws none in 3-D): w runs along the front
    // edge (h = +p), h along the right one (w = +p) at this yaw.
    let span = p1 - p0;
    let label = ("sans-serif", 15).into_font();
    chart
        .draw_series([
            Text::new("w error (%)", (p0 + 0.3 * span, lo, p1 + 0.35 * span), label.clone()),
            Text::new("h error (%)", (p1 + 0.3 * span, lo, 0.0), label),
        ])
        .map_err(err)?;
    let corners = [(0, 0), (n - 1, 0), (0, n - 1), (n - 1, n - 1)];
    chart
        .draw_series(corners.into_iter().filter_map(|(i, j)| {
            deg[j * n + i]
                .map(|v| Text::new(format!("{v:+.1}°"), (pct[i], v, pct[j]), ("sans-serif", 14).into_font()))
        }))
        .map_err(err)?;
    Ok(())
}

/// The error surface as a map over (width error, height error), with labelled iso-lines, the
/// zero line bold, the truth marked, and a colour bar.
fn draw_surface_map(area: &Canvas<'_>, pct: &[f64], deg: &[Option<f64>], lim: f64) -> Result<(), String> {
    let n = pct.len();
    let (p0, p1) = (pct[0], pct[n - 1]);
    let half = (p1 - p0) / (n - 1) as f64 / 2.0;
    let caption = if deg.iter().any(Option::is_none) {
        "map, iso-lines in degrees; grey: no angle fits"
    } else {
        "map, iso-lines in degrees"
    };
    let (map, bar) = area.split_horizontally(area.dim_in_pixel().0.saturating_sub(110));
    let mut chart = ChartBuilder::on(&map)
        .caption(caption, ("sans-serif", 18))
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(50)
        .build_cartesian_2d(p0 - half..p1 + half, p0 - half..p1 + half)
        .map_err(err)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("perceived width error (%)")
        .y_desc("perceived height error (%)")
        .axis_desc_style(("sans-serif", 15))
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(err)?;
    chart
        .draw_series(deg.iter().enumerate().map(|(k, v)| {
            let (x, y) = (pct[k % n], pct[k / n]);
            let color = v.map_or(RGBColor(200, 200, 200), |v| diverging(v / lim));
            Rectangle::new([(x - half, y - half), (x + half, y + half)], color.filled())
        }))
        .map_err(err)?;
    let step = nice_step(2.0 * lim, 10.0);
    let levels: Vec<f64> =
        ((-lim / step).ceil() as i64..=(lim / step).floor() as i64).map(|k| k as f64 * step).collect();
    for &level in &levels {
        let segs = contour_segments(pct, deg, level);
        let style = if level == 0.0 { BLACK.stroke_width(3) } else { BLACK.mix(0.6).stroke_width(1) };
        chart.draw_series(segs.iter().map(|s| PathElement::new(s.to_vec(), style))).map_err(err)?;
        // The label at the line's end nearest the top right corner, pulled a little inside.
        let end = segs.iter().flatten().copied().max_by(|a, b| (a.0 + a.1).total_cmp(&(b.0 + b.1)));
        if let Some((x, y)) = end {
            let inset = 0.06 * (p1 - p0);
            let at = (x.min(p1 - inset), y.min(p1 - inset / 2.0));
            let text = format!("{level}°");
            chart
                .draw_series([EmptyElement::at(at)
                    + Rectangle::new([(-18, -8), (18, 8)], WHITE.mix(0.85).filled())
                    + Text::new(
                        text,
                        (0, 0),
                        TextStyle::from(("sans-serif", 12).into_font()).pos(text_center()),
                    )])
                .map_err(err)?;
        }
    }
    chart
        .draw_series([EmptyElement::at((0.0, 0.0))
            + Cross::new((0, 0), 6, BLACK.stroke_width(2))
            + Text::new("truth", (8, -16), ("sans-serif", 13).into_font())])
        .map_err(err)?;
    draw_colour_bar(&bar, lim, &levels)
}

fn text_center() -> plotters::style::text_anchor::Pos {
    use plotters::style::text_anchor::{HPos, Pos, VPos};
    Pos::new(HPos::Center, VPos::Center)
}

/// The colour bar for errors −`lim`…+`lim` degrees, with the iso-line levels as ticks.
fn draw_colour_bar(
    area: &DrawingArea<BitMapBackend<'_>, Shift>,
    lim: f64,
    levels: &[f64],
) -> Result<(), String> {
    let mut chart = ChartBuilder::on(area)
        .margin_top(45)
        .margin_bottom(55)
        .margin_right(10)
        .y_label_area_size(55)
        .build_cartesian_2d(0.0..1.0, -lim..lim)
        .map_err(err)?;
    let steps = 200;
    chart
        .draw_series((0..steps).map(|k| {
            let y0 = -lim + 2.0 * lim * k as f64 / steps as f64;
            let y1 = -lim + 2.0 * lim * (k + 1) as f64 / steps as f64;
            Rectangle::new([(0.0, y0), (1.0, y1)], diverging((y0 + y1) / 2.0 / lim).filled())
        }))
        .map_err(err)?;
    chart
        .draw_series(levels.iter().map(|&l| PathElement::new(vec![(0.0, l), (1.0, l)], BLACK.mix(0.6))))
        .map_err(err)?;
    let step = levels.get(1).zip(levels.first()).map_or(lim, |(b, a)| b - a);
    chart
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_labels((2.0 * lim / step).round() as usize + 2)
        .y_label_formatter(&|y| format!("{y:.1}°"))
        .label_style(("sans-serif", 12))
        .draw()
        .map_err(err)?;
    Ok(())
}

/// centre_offset.png: fig. 5.12, the perceived-centre offsets against θ in the image (eq. 5.30),
/// across the line of sight (eq. 5.31) and in the disk plane (eq. 5.32).
fn draw_centre_figure(path: &Path, view: &View) -> Result<(), String> {
    const UPPER_LEFT: SeriesLabelPosition = SeriesLabelPosition::UpperLeft;
    png(path, (1500, 560), |root| {
        let title = format!(
            "perceived-centre offset against the aspect angle (fig. 5.12): f = {} px, R = {} m, --distance {} m in black",
            view.focal_px, view.radius_m, view.distance_m
        );
        let root = root.titled(&title, ("sans-serif", 20)).map_err(err)?;
        let panels = root.split_evenly((1, 3));
        sweep_panel(&panels[0], view, "in the image, c (eq. 5.30)", "c (px)", UPPER_LEFT, |v| {
            Some(centre_offset(v).image_px)
        })?;
        sweep_panel(
            &panels[1],
            view,
            "across the line of sight (eq. 5.31)",
            "C_normal (mm)",
            UPPER_LEFT,
            |v| Some(1e3 * centre_offset(v).normal_m),
        )?;
        sweep_panel(&panels[2], view, "in the disk plane (eq. 5.32)", "C_in-plane (mm)", UPPER_LEFT, |v| {
            Some(1e3 * centre_offset(v).in_plane_m)
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The defaults: D = 2 m, θ = 45°, f = 800 px, R = 0.25 m.
    fn view() -> View {
        View { focal_px: 800.0, distance_m: 2.0, radius_m: 0.25, aspect_rad: 45f64.to_radians() }
    }

    fn deg(v: &View, w: f64, h: f64) -> f64 {
        aspect_error(v, w, h).unwrap().to_degrees()
    }

    #[test]
    fn no_perception_error_means_no_aspect_error() {
        for (d, t) in [(2.0, 45.0), (0.3, 20.0), (4.0, -60.0), (1.0, 0.0)] {
            let v = view().at(d, f64::to_radians(t));
            assert!(aspect_error(&v, 0.0, 0.0).unwrap().abs() < 1e-7, "D = {d}, θ = {t}");
        }
        let g = aspect_error_grid(&view(), 0.1, 41);
        assert!(g.at(20, 20).unwrap().abs() < 1e-9);
        assert_eq!(g.errors[20], 0.0);
        assert!((g.errors[0] + 0.1).abs() < 1e-15 && (g.errors[40] - 0.1).abs() < 1e-15);
    }

    #[test]
    fn a_height_misread_by_hand() {
        // w exact (142.535 px), h −10 % = 180 px: D′ = 2fR/h′ = 400/180 = 2.2222 m,
        // p = 2fD′/(wR) = 99.7806, q = (D′/R)² − 1 = 78.0123,
        // cos θ′ = (p − √(p² − 4q))/2 = 0.788063 (eq. 5.23) → θ′ = 37.995°, error −7.005°.
        let v = view();
        assert!((v.width_px() - 142.53491).abs() < 1e-4);
        let e = deg(&v, 0.0, -0.1);
        assert!((e - (0.788063f64.acos().to_degrees() - 45.0)).abs() < 1e-3, "{e}");
        assert!((e + 7.005).abs() < 1e-3, "{e}");
    }

    #[test]
    fn an_over_read_width_makes_the_disk_look_more_frontal() {
        // A wider projection means a larger cos θ: the angle reads low, the error is negative;
        // a taller one means a nearer disk, whose frontal width is larger: the angle reads high.
        let v = view();
        assert!(deg(&v, 0.05, 0.0) < -1.0);
        assert!(deg(&v, -0.05, 0.0) > 1.0);
        assert!(deg(&v, 0.0, 0.05) > 1.0);
        assert!(deg(&v, 0.0, -0.05) < -1.0);
        // The error grows monotonically with the width error along every row.
        let g = aspect_error_grid(&v, 0.1, 21);
        for j in 0..21 {
            for i in 1..21 {
                assert!(g.at(i, j).unwrap() < g.at(i - 1, j).unwrap(), "row {j}, column {i}");
            }
        }
    }

    #[test]
    fn only_the_ratio_matters_to_first_order() {
        // w/h = cos θ / (1 − (R/D)² sin² θ) (eq. 5.18 over 5.19): far away, θ′ ≈ acos(cos θ · (1 +
        // e_w)/(1 + e_h)); the (R/D)² = 1/64 term moves it by under half a degree at 2 m. So
        // equal errors on both (the diagonal) nearly cancel: D′ = D/(1 + e) only changes R/D.
        let v = view();
        for (ew, eh) in [(0.1, -0.1), (-0.1, 0.1), (0.1, 0.0), (0.0, 0.1), (0.05, -0.03)] {
            let ratio = (v.aspect_rad.cos() * (1.0 + ew) / (1.0 + eh)).acos().to_degrees() - 45.0;
            let e = deg(&v, ew, eh);
            assert!((e - ratio).abs() < 0.5 && e.signum() == ratio.signum(), "({ew}, {eh}): {e} vs {ratio}");
        }
        // On the diagonal both over-read: a nearer disk, a larger (R/D)² — θ reads a little high.
        assert!(deg(&v, 0.1, 0.1) > 0.0 && deg(&v, 0.1, 0.1) < 0.15);
        assert!(deg(&v, -0.1, -0.1) < 0.0 && deg(&v, -0.1, -0.1) > -0.15);
    }

    #[test]
    fn the_error_changes_sign_with_the_aspect() {
        // The projection gives |θ|, the secondary disk the sign: at −θ every error is mirrored.
        let (pos, neg) = (view(), view().at(2.0, (-45f64).to_radians()));
        for (ew, eh) in [(0.1, 0.1), (0.1, -0.1), (-0.07, 0.02)] {
            assert!((deg(&pos, ew, eh) + deg(&neg, ew, eh)).abs() < 1e-12);
        }
        let (a, b) = (approx_error(&pos).unwrap(), approx_error(&neg).unwrap());
        assert!((a + b).abs() < 1e-12);
        let (c, d) = (centre_offset(&pos), centre_offset(&neg));
        assert!((c.image_px + d.image_px).abs() < 1e-12 && (c.in_plane_m + d.in_plane_m).abs() < 1e-12);
    }

    #[test]
    fn the_grid_reports_its_largest_error_and_corners() {
        let g = aspect_error_grid(&view(), 0.1, 41);
        assert_eq!(g.values.len(), 41 * 41);
        // The worst corner: the width over-read and the height under-read, w′/h′ = 1.1/0.9 · w/h.
        let (m, i, j) = g.max_abs().unwrap();
        assert_eq!((i, j), (40, 0));
        assert!((m.to_degrees() - 15.27).abs() < 0.01, "{}", m.to_degrees());
        assert_eq!(g.corners(), [(0, 0), (40, 0), (0, 40), (40, 40)]);
        // Only the width misread: D is right, so this is eq. 5.23 at the true D.
        let v = view();
        let t = geometry::aspect_from_width(800.0, 2.0, 0.25, 1.1 * v.width_px()).unwrap();
        assert!((g.at(40, 20).unwrap() - (t - v.aspect_rad)).abs() < 1e-12);
    }

    #[test]
    fn a_width_too_wide_for_the_height_fits_no_angle() {
        // Nearly frontal, w ≈ h: +10 % on w and −10 % on h make w′/h′ ≈ 1.22, wider than any disk.
        let v = view().at(2.0, 5f64.to_radians());
        assert_eq!(aspect_error(&v, 0.1, -0.1), None);
        let g = aspect_error_grid(&v, 0.1, 11);
        assert!(g.values.iter().any(Option::is_none) && g.values.iter().any(Option::is_some));
    }

    #[test]
    fn acos_a_over_b_reads_the_angle_low() {
        // a/b = w/h = cos θ / (1 − (R/D)² sin² θ) > cos θ: at 2 m, 45°, a/b = 0.712675 against
        // cos 45° = 0.707107, so acos(a/b) = 44.547°, an error of −0.453°; it shrinks with D.
        let v = view();
        let e = approx_error(&v).unwrap().to_degrees();
        assert!(
            (e - (0.712675f64.acos().to_degrees() - 45.0)).abs() < 1e-3 && (e + 0.453).abs() < 1e-3,
            "{e}"
        );
        let far = approx_error(&v.at(4.0, v.aspect_rad)).unwrap().to_degrees();
        assert!(far < 0.0 && far.abs() < e.abs() / 3.0, "{far}");
        assert_eq!(approx_error(&v.at(2.0, 0.0)), Some(0.0));
    }

    #[test]
    fn distance_errors_by_hand() {
        // D′ = D/(1 + e): h +10 % → 2/1.1 − 2 = −0.1818 m; −10 % → 2/0.9 − 2 = +0.2222 m.
        let v = view();
        assert!((distance_error(&v, 0.1) + 0.181818).abs() < 1e-6);
        assert!((distance_error(&v, -0.1) - 0.222222).abs() < 1e-6);
        assert!(distance_error(&v, 0.0).abs() < 1e-12);
    }

    #[test]
    fn centre_offsets_vanish_face_on_and_edge_on() {
        // sin θ cos θ is zero at 0° and 90°; at 45°, D = 2: c = 800·0.0625·0.5/(4 − 0.03125).
        let v = view();
        assert!((centre_offset(&v).image_px - 25.0 / 3.96875).abs() < 1e-9);
        assert!((centre_offset(&v).normal_m - 2.0 * 0.03125 / 3.96875).abs() < 1e-12);
        assert_eq!(centre_offset(&v.at(2.0, 0.0)).image_px, 0.0);
        assert!(centre_offset(&v.at(2.0, 89.999f64.to_radians())).image_px.abs() < 1e-3);
    }

    #[test]
    fn compared_distances_include_the_chosen_one_once() {
        assert_eq!(compared_distances(&view()), vec![0.5, 1.0, 2.0, 4.0]);
        assert_eq!(compared_distances(&view().at(3.0, 0.0)), vec![0.5, 1.0, 2.0, 3.0, 4.0]);
        assert_eq!(compared_distances(&view().at(0.3, 0.0)), vec![0.3, 0.5, 1.0, 2.0, 4.0]);
    }

    #[test]
    fn contours_cross_a_linear_ramp_where_expected() {
        // v = x on a 3 × 3 grid over −1…1: the level 0.5 is the vertical line x = 0.5.
        let xs = [-1.0, 0.0, 1.0];
        let vals: Vec<Option<f64>> = (0..9).map(|k| Some(xs[k % 3])).collect();
        let segs = contour_segments(&xs, &vals, 0.5);
        assert_eq!(segs.len(), 2);
        assert!(segs.iter().flatten().all(|p| (p.0 - 0.5).abs() < 1e-12));
        assert!(contour_segments(&xs, &vals, 2.0).is_empty());
    }

    #[test]
    fn nice_steps() {
        assert_eq!(nice_step(25.0, 10.0), 5.0);
        assert_eq!(nice_step(10.0, 10.0), 1.0);
        assert!((nice_step(0.9, 10.0) - 0.1).abs() < 1e-15);
        assert_eq!(nice_step(30.0, 10.0), 5.0);
    }

    #[test]
    fn bad_flags_are_refused() {
        let ok = || ErrorSurfaceArgs {
            distance: 2.0,
            aspect: 45.0,
            focal: 800.0,
            percent: 10.0,
            grid: 41,
            plot: None,
            json: false,
        };
        assert!(check(&ok()).is_ok());
        for bad in [
            ErrorSurfaceArgs { distance: 0.0, ..ok() },
            ErrorSurfaceArgs { distance: f64::NAN, ..ok() },
            ErrorSurfaceArgs { distance: 0.25, ..ok() },
            ErrorSurfaceArgs { aspect: 90.0, ..ok() },
            ErrorSurfaceArgs { aspect: -91.0, ..ok() },
            ErrorSurfaceArgs { focal: 0.0, ..ok() },
            ErrorSurfaceArgs { percent: 0.0, ..ok() },
            ErrorSurfaceArgs { grid: 40, ..ok() },
        ] {
            let e = check(&bad).unwrap_err();
            assert!(!e.contains('\n') && e.starts_with("--"), "{e}");
        }
    }
}
