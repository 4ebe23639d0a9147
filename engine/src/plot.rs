//! PNG plots with plotters: line charts (match-index curves, fig. 3.8) and heat maps (SSD
//! surfaces, fig. 3.7). Text is drawn with the DejaVu Sans font shipped by the `dejavu` crate,
//! registered once before the first plot (plotters' ab_glyph backend panics without a font).

use std::path::Path;
use std::sync::Once;

use plotters::prelude::*;

static FONT: Once = Once::new();

fn register_font() {
    FONT.call_once(|| {
        // The bytes are a valid TrueType font shipped by the crate; failure would only lose text.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular());
    });
}

/// One named line of a chart.
pub struct Series<'a> {
    pub name: &'a str,
    pub points: &'a [(f64, f64)],
}

/// A heat map: `values[j * width + i]` for cell (i, j), `None` outside the plotted region.
pub struct HeatMap<'a> {
    pub title: &'a str,
    pub width: usize,
    pub height: usize,
    pub values: &'a [Option<f64>],
}

/// A plotters error as this module's message.
pub(crate) fn err(e: impl std::fmt::Display) -> String {
    format!("cannot draw the plot: {e}")
}

/// A whole PNG image being drawn.
pub(crate) type Canvas<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;

/// Draw a `w` × `h` PNG at `path`: `draw` gets the white canvas, with the font registered.
pub(crate) fn png(
    path: &Path,
    (w, h): (u32, u32),
    draw: impl FnOnce(&Canvas<'_>) -> Result<(), String>,
) -> Result<(), String> {
    register_font();
    let mut buf = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        draw(&root)?;
        root.present().map_err(err)?;
    }
    let img = image::RgbImage::from_raw(w, h, buf).ok_or_else(|| err("buffer size"))?;
    img.save(path).map_err(|e| format!("cannot write {}: {e}", path.display()))
}

/// Draw `series` as lines (left panel) and, if given, `heat` as a heat map (right panel) into
/// a PNG at `path`.
pub fn chart_png(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series<'_>],
    heat: Option<&HeatMap<'_>>,
) -> Result<(), String> {
    let w = if heat.is_some() { 1400u32 } else { 800 };
    png(path, (w, 600), |root| {
        let (left, right) =
            if heat.is_some() { root.split_horizontally(800) } else { (root.clone(), root.clone()) };
        let mut chart = ChartBuilder::on(&left)
            .caption(title, ("sans-serif", 22))
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(55)
            .build_cartesian_2d(0.0..1.0, 0.0..1.0)
            .map_err(err)?;
        chart.configure_mesh().x_desc(x_label).y_desc(y_label).draw().map_err(err)?;
        for (k, s) in series.iter().enumerate() {
            let color = Palette99::pick(k).to_rgba();
            chart
                .draw_series(LineSeries::new(s.points.iter().copied(), color.stroke_width(2)))
                .map_err(err)?
                .label(s.name)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .position(SeriesLabelPosition::LowerRight)
            .draw()
            .map_err(err)?;
        if let Some(hm) = heat {
            let mut c = ChartBuilder::on(&right)
                .caption(hm.title, ("sans-serif", 20))
                .margin(15)
                .x_label_area_size(30)
                .y_label_area_size(40)
                .build_cartesian_2d(0..hm.width, 0..hm.height)
                .map_err(err)?;
            c.configure_mesh().disable_mesh().draw().map_err(err)?;
            let max = hm.values.iter().flatten().copied().fold(0.0f64, f64::max).max(1e-12);
            c.draw_series(hm.values.iter().enumerate().filter_map(|(k, v)| {
                v.map(|v| {
                    let (i, j) = (k % hm.width, k / hm.width);
                    let color = ViridisRGB::get_color(v / max);
                    Rectangle::new([(i, j), (i + 1, j + 1)], color.filled())
                })
            }))
            .map_err(err)?;
        }
        Ok(())
    })
}

/// Grey of a known obstacle in map plots.
pub(crate) const KNOWN: RGBColor = RGBColor(150, 150, 150);
/// Map plots: margin, and room for the x and y axis labels, pixels.
const MARGIN: u32 = 15;
pub(crate) const X_LABELS: u32 = 40;
pub(crate) const Y_LABELS: u32 = 55;

/// A point as plotters' coordinate pair.
pub(crate) fn xy(p: sparta_drivers::geometry::P2) -> (f64, f64) {
    (p.x, p.y)
}

/// Axis ranges that show `min..max` (plus `pad` metres) at one scale on both axes in a plotting
/// area of `w` × `h` pixels.
fn equal_aspect(
    min: sparta_drivers::geometry::P2,
    max: sparta_drivers::geometry::P2,
    pad: f64,
    (w, h): (u32, u32),
) -> (std::ops::Range<f64>, std::ops::Range<f64>) {
    let (sx, sy) = (max.x - min.x + 2.0 * pad, max.y - min.y + 2.0 * pad);
    let scale = (sx / f64::from(w.max(1))).max(sy / f64::from(h.max(1)));
    let (hx, hy) = (scale * f64::from(w) / 2.0, scale * f64::from(h) / 2.0);
    let c = nalgebra::center(&min, &max);
    (c.x - hx..c.x + hx, c.y - hy..c.y + hy)
}

/// A shape's outline, closed, circles as 48-gons.
pub(crate) fn outline(shape: &sparta_drivers::geometry::Shape) -> Vec<(f64, f64)> {
    let mut pts: Vec<(f64, f64)> = shape.to_polygon(48).vertices.into_iter().map(xy).collect();
    pts.extend(pts.first().copied());
    pts
}

/// A map plot's chart: world metres at one scale on both axes.
pub(crate) type MapChart<'a, 'b> = ChartContext<
    'a,
    BitMapBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// A map chart on `area` showing `world`'s bounds with `pad` metres around them, its mesh and
/// axis labels drawn.
pub(crate) fn map_chart<'a, 'b>(
    area: &'a Canvas<'b>,
    world: &sparta_drivers::world::World,
    pad: f64,
) -> Result<MapChart<'a, 'b>, String> {
    let (w, h) = area.dim_in_pixel();
    let inner = (w.saturating_sub(2 * MARGIN + Y_LABELS), h.saturating_sub(2 * MARGIN + X_LABELS));
    let (xr, yr) = equal_aspect(world.min, world.max, pad, inner);
    let mut chart = ChartBuilder::on(area)
        .margin(MARGIN)
        .x_label_area_size(X_LABELS)
        .y_label_area_size(Y_LABELS)
        .build_cartesian_2d(xr, yr)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .axis_desc_style(("sans-serif", 16))
        .label_style(("sans-serif", 14))
        .light_line_style(RGBColor(240, 240, 240))
        .draw()
        .map_err(err)?;
    Ok(chart)
}

/// The floor plan: the walls and the known obstacles (filled grey).
pub(crate) fn draw_plan(
    chart: &mut MapChart<'_, '_>,
    world: &sparta_drivers::world::World,
) -> Result<(), String> {
    let (lo, hi) = (world.min, world.max);
    let walls = [(lo.x, lo.y), (hi.x, lo.y), (hi.x, hi.y), (lo.x, hi.y), (lo.x, lo.y)];
    chart.draw_series([PathElement::new(walls, BLACK.stroke_width(3))]).map_err(err)?;
    chart
        .draw_series(world.obstacles.iter().map(|s| Polygon::new(outline(s), KNOWN.filled())))
        .map_err(err)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_a_chart_with_text_and_a_heat_map() {
        let dir = std::env::temp_dir().join(format!("sparta-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("c.png");
        let pts = [(0.0, 0.2), (0.5, 0.9), (1.0, 0.4)];
        let vals: Vec<Option<f64>> = (0..100).map(|k| (k % 3 != 0).then_some(k as f64)).collect();
        let heat = HeatMap { title: "surface", width: 10, height: 10, values: &vals };
        chart_png(&path, "curves", "threshold", "index", &[Series { name: "a", points: &pts }], Some(&heat))
            .unwrap();
        let img = image::open(&path).unwrap().to_rgb8();
        assert_eq!(img.dimensions(), (1400, 600));
        // Not blank: some pixels are not white.
        assert!(img.pixels().any(|p| p.0 != [255, 255, 255]));
    }
}
