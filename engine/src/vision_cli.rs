//! `sparta landmark locate`: find the landmark in one image file and print its pose (FORMATS.md),
//! optionally with the edge image (fig. 5.8) and the Hough array's slice through the peak
//! (fig. 5.9).

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use image::{GrayImage, Rgb, RgbImage};
use plotters::prelude::*;

use sparta_behaviors::vision::{self, Detection, LocateOptions, SignFrom, Trace};
use sparta_drivers::profile::CameraModel;

use crate::diag::BAD_INPUT;

/// `sparta landmark locate` arguments.
#[derive(clap::Args, Debug)]
pub struct LocateArgs {
    /// The image: 8-bit grey or RGB PNG (RGB is read as luminance).
    pub image: PathBuf,
    /// The camera file (FORMATS.md: width, height, fx, fy, cx, cy).
    #[arg(long, value_name = "CAMERA.yaml")]
    pub camera: PathBuf,
    /// The robot profile (built-in name or file) whose `landmark.*` geometry to look for
    /// (primary radius, strip width, secondary disk); the camera comes from `--camera`.
    #[arg(long, default_value = "sparta", value_name = "NAME|PATH")]
    pub profile: String,
    /// Nearest landmark distance to look for, metres.
    #[arg(long, default_value_t = 1.0)]
    pub min_distance: f64,
    /// Farthest landmark distance to look for, metres.
    #[arg(long, default_value_t = 5.0)]
    pub max_distance: f64,
    /// Take the Hough peak as it is, without the least-squares refinement.
    #[arg(long)]
    pub no_refine: bool,
    /// Write edges.png (fig. 5.8) and hough.png (fig. 5.9) into this directory.
    #[arg(long, value_name = "DIR")]
    pub plot: Option<PathBuf>,
    /// Print one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
}

/// Each diagnostic on its one `path:line:column: message` line; exit 2.
fn bad_file(diagnostics: &[crate::diag::Diagnostic]) -> ExitCode {
    for d in diagnostics {
        let _ = writeln!(std::io::stderr(), "{}", d.headline());
    }
    ExitCode::from(BAD_INPUT)
}

fn fail(message: impl std::fmt::Display) -> ExitCode {
    let _ = writeln!(std::io::stderr(), "{message}");
    ExitCode::from(BAD_INPUT)
}

/// Read an image file as grey levels; the message names the file.
pub fn read_grey(path: &Path) -> Result<GrayImage, String> {
    let img = image::ImageReader::open(path)
        .map_err(|e| format!("{}: cannot open: {e}", path.display()))?
        .with_guessed_format()
        .map_err(|e| format!("{}: cannot read: {e}", path.display()))?
        .decode()
        .map_err(|e| format!("{}: not a readable image: {e}", path.display()))?;
    Ok(img.to_luma8())
}

/// Run `sparta landmark locate`.
pub fn locate(args: &LocateArgs) -> ExitCode {
    let camera = match crate::profile_file::load_camera(&args.camera) {
        Ok(c) => c,
        Err(ds) => return bad_file(&ds),
    };
    // The profile's checks hold the primary radius positive.
    let geometry = match crate::profile_file::load_profile(&args.profile) {
        Ok(p) => p.profile.landmark,
        Err(ds) => return bad_file(&ds),
    };
    let (near, far) = (args.min_distance, args.max_distance);
    if !(near > 0.0 && far > near && far.is_finite()) {
        return fail(format!("--min-distance/--max-distance: need 0 < min < max, not {near} and {far}"));
    }
    let image = match read_grey(&args.image) {
        Ok(i) => i,
        Err(e) => return fail(e),
    };
    if (image.width() as usize, image.height() as usize) != (camera.width, camera.height) {
        return fail(format!(
            "{}: the image is {}×{} but {} is for {}×{}",
            args.image.display(),
            image.width(),
            image.height(),
            args.camera.display(),
            camera.width,
            camera.height
        ));
    }
    let options =
        LocateOptions { distance_range_m: (near, far), refine: !args.no_refine, ..LocateOptions::default() };
    let start = Instant::now();
    let (found, trace) = if args.plot.is_some() {
        let (d, t) = vision::locate_traced(&image, &camera, &geometry, &options);
        (d, Some(t))
    } else {
        (vision::locate(&image, &camera, &geometry, &options), None)
    };
    let ms = start.elapsed().as_secs_f64() * 1e3;
    if let (Some(dir), Some(trace)) = (&args.plot, &trace)
        && let Err(e) = plots(dir, &image, &camera, trace, found.as_ref())
    {
        return fail(e);
    }
    let json = detection_json(found.as_ref(), ms);
    if args.json {
        let _ = writeln!(std::io::stdout(), "{json}");
    } else {
        let mut err = std::io::stderr();
        match &found {
            Some(d) => {
                let _ = writeln!(
                    err,
                    "landmark at {:.3} m, aspect {:+.2}° (sign from the {}), bearing {:+.2}°; ellipse x0 {:.2} y0 {:.2} a {:.2} b {:.2} px; {ms:.1} ms",
                    d.distance_m,
                    d.aspect.to_degrees(),
                    match d.sign_from {
                        SignFrom::SecondaryDisk => "secondary disk",
                        SignFrom::CentreOffset => "centre offset",
                        SignFrom::Unknown => "nothing: strip and secondary disk hidden; |θ| shown",
                    },
                    d.bearing.to_degrees(),
                    d.ellipse.x0,
                    d.ellipse.y0,
                    d.ellipse.a,
                    d.ellipse.b
                );
            }
            None => {
                let _ = writeln!(err, "{}: no landmark found ({ms:.1} ms)", args.image.display());
            }
        }
    }
    if found.is_some() { ExitCode::SUCCESS } else { ExitCode::from(1) }
}

/// The FORMATS.md JSON of a detection (or of none).
pub fn detection_json(found: Option<&Detection>, ms: f64) -> serde_json::Value {
    match found {
        Some(d) => serde_json::json!({
            "found": true,
            "ellipse": { "x0": d.ellipse.x0, "y0": d.ellipse.y0, "a": d.ellipse.a, "b": d.ellipse.b },
            "distance_m": d.distance_m,
            "aspect_deg": d.aspect.to_degrees(),
            "bearing_deg": d.bearing.to_degrees(),
            "strip_x": d.strip_x,
            "sign_from": match d.sign_from {
                SignFrom::SecondaryDisk => "secondary_disk",
                SignFrom::CentreOffset => "centre_offset",
                SignFrom::Unknown => "unknown",
            },
            "secondary_seen": d.secondary_seen,
            "strip_seen": d.strip_seen,
            "ms": ms,
        }),
        None => serde_json::json!({ "found": false, "ms": ms }),
    }
}

/// edges.png: the edge pixels (white) on black, the candidates tried (grey) and the landmark's
/// ellipse and strip (red); hough.png: the (x0, b) slice of H through the strongest peak's a.
fn plots(
    dir: &Path,
    image: &GrayImage,
    camera: &CameraModel,
    trace: &Trace,
    found: Option<&Detection>,
) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: cannot create: {e}", dir.display()))?;
    let mut edges = RgbImage::new(image.width(), image.height());
    for e in &trace.edges {
        edges.put_pixel(e.px, e.py, Rgb([255, 255, 255]));
    }
    let mut draw_ellipse = |e: &vision::Ellipse, colour: Rgb<u8>| {
        let n = (8.0 * (e.a + e.b)).ceil() as usize;
        for k in 0..n {
            let t = k as f64 / n as f64 * std::f64::consts::TAU;
            let (x, y) = (e.x0 + e.a * t.cos(), e.y0 + e.b * t.sin());
            if x >= 0.0 && y >= 0.0 && (x as u32) < edges.width() && (y as u32) < edges.height() {
                edges.put_pixel(x as u32, y as u32, colour);
            }
        }
    };
    for (_, refined, _) in &trace.candidates {
        if let Some(e) = refined {
            draw_ellipse(e, Rgb([120, 120, 120]));
        }
    }
    if let Some(d) = found {
        draw_ellipse(&d.ellipse, Rgb([255, 40, 40]));
        let x = d.strip_x.round();
        if x >= 0.0 && (x as u32) < edges.width() {
            let half = d.ellipse.b;
            for y in ((d.ellipse.y0 - half).max(0.0) as u32)
                ..((d.ellipse.y0 + half).min(edges.height() as f64 - 1.0) as u32)
            {
                edges.put_pixel(x as u32, y, Rgb([255, 40, 40]));
            }
        }
    }
    let horizon = camera.cy.round();
    if horizon >= 0.0 && (horizon as u32) < edges.height() {
        for x in (0..edges.width()).step_by(4) {
            edges.put_pixel(x, horizon as u32, Rgb([60, 90, 200]));
        }
    }
    let path = dir.join("edges.png");
    edges.save(&path).map_err(|e| format!("cannot write {}: {e}", path.display()))?;

    let Some((peak, ..)) = trace.candidates.first() else {
        return Ok(());
    };
    let acc = &trace.accumulator;
    let (nx, nb, votes) = vision::meht::slice_through(acc, peak);
    let space = &acc.space;
    let max = votes.iter().copied().max().unwrap_or(1).max(1) as f64;
    let x_range = 0.0..(nx as f64 * space.bin);
    let b_range = space.b_range.0..(space.b_range.0 + nb as f64 * space.bin);
    let title = format!(
        "MEHT: H[x0][a = {:.0} px][b], peak at x0 {:.0}, b {:.0} px",
        peak.ellipse.a, peak.ellipse.x0, peak.ellipse.b
    );
    crate::plot::png(&dir.join("hough.png"), (1000, 500), |root| {
        let mut chart = ChartBuilder::on(root)
            .caption(&title, ("sans-serif", 20))
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(55)
            .build_cartesian_2d(x_range.clone(), b_range.clone())
            .map_err(crate::plot::err)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("x0 (px)")
            .y_desc("b (px)")
            .draw()
            .map_err(crate::plot::err)?;
        chart
            .draw_series(votes.iter().enumerate().filter(|(_, v)| **v > 0).map(|(k, &v)| {
                let (i, j) = (k % nx, k / nx);
                let (x, y) = (i as f64 * space.bin, space.b_range.0 + j as f64 * space.bin);
                Rectangle::new(
                    [(x, y), (x + space.bin, y + space.bin)],
                    ViridisRGB::get_color(v as f64 / max).filled(),
                )
            }))
            .map_err(crate::plot::err)?;
        Ok(())
    })
}
