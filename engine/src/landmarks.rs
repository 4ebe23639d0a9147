//! `sparta landmarks place`: landmark sites for a floor plan (behaviors::placement), as JSON
//! (FORMATS.md), a table, a plot of the plan and its visibility graph, and a copy of the world
//! file with the landmarks added.

use std::path::Path;
use std::time::Instant;

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use sparta_behaviors::placement::{
    Instance, LandmarkRecord, Method, PlaceError, Sighting, SiteKind, approx_ratio,
};
use sparta_drivers::geometry::P2;
use sparta_drivers::world::World;

use crate::plot::{draw_plan, err, map_chart, xy};

/// A placement for one world.
pub struct Placed {
    pub method: Method,
    pub instance: Instance,
    /// The chosen sites, sorted.
    pub chosen: Vec<usize>,
    /// Their ids, in the order of `chosen`.
    pub ids: Vec<String>,
    pub records: Vec<LandmarkRecord>,
    /// Wall time of the visibility graph and the method, milliseconds.
    pub ms: f64,
}

/// Place landmarks in `world` by `method`, sites seeing each other as `sighting` says. The error
/// is a one-line reason naming the points of interest concerned.
pub fn place(world: &World, method: Method, sighting: Sighting) -> Result<Placed, String> {
    let t0 = Instant::now();
    let instance = Instance::new(world, sighting);
    let chosen = instance.place(method).map_err(|e| reason(world, &e, sighting))?;
    let ms = t0.elapsed().as_secs_f64() * 1e3;
    let records = instance.records(&chosen);
    let ids = fresh_ids(world, chosen.len());
    Ok(Placed { method, instance, chosen, ids, records, ms })
}

fn reason(world: &World, e: &PlaceError, sighting: Sighting) -> String {
    let range = sighting.range;
    let aspect = sighting.max_aspect.to_degrees();
    let poi = |k: usize| world.points_of_interest.get(k).map_or("?", |p| p.id.as_str()).to_owned();
    match e {
        PlaceError::NoPointsOfInterest => {
            "the world has no `points_of_interest`: there is nothing for landmarks to serve".into()
        }
        PlaceError::Apart { a, b } => format!(
            "points of interest `{}` and `{}` cannot be joined by landmarks in sight of each other within {range} m \
             and {aspect:.0}° of their faces (landmark.detect_range_m; try --range or --max-aspect)",
            poi(*a),
            poi(*b)
        ),
        PlaceError::Alone { poi: k } => format!(
            "point of interest `{}` sees no other site within {range} m and {aspect:.0}° of its face, so no second landmark \
             could see the first (Rule 2)",
            poi(*k)
        ),
        PlaceError::TooLarge { points, limit } => format!(
            "--method exact takes at most {limit} points of interest (its time grows as 3^k); this plan has {points}: use --method approx"
        ),
    }
}

/// `n` landmark ids P1, P2, … that the world does not use yet.
fn fresh_ids(world: &World, n: usize) -> Vec<String> {
    (1..).map(|k| format!("P{k}")).filter(|id| world.landmark(id).is_none()).take(n).collect()
}

impl Placed {
    fn position(&self, k: usize) -> P2 {
        self.instance.sites[self.chosen[k]].position
    }

    fn site_name(&self, world: &World, k: usize) -> String {
        match self.instance.sites[self.chosen[k]].kind {
            SiteKind::PointOfInterest(p) => {
                format!("at point of interest `{}`", world.points_of_interest[p].id)
            }
            SiteKind::Corner { obstacle, corner } => format!("corner {corner} of obstacle {obstacle}"),
            SiteKind::Face { obstacle: Some(o), edge } => format!("face {edge} of obstacle {o}"),
            SiteKind::Face { obstacle: None, edge } => {
                format!("{} wall", ["south", "east", "north", "west"][edge % 4])
            }
        }
    }

    fn normal_deg(&self, k: usize) -> f64 {
        round(self.instance.facing(&self.chosen, self.chosen[k]).to_degrees(), 1)
    }

    /// The FORMATS.md JSON object.
    pub fn json(&self, world: &World) -> serde_json::Value {
        let landmarks: Vec<serde_json::Value> = (0..self.chosen.len())
            .map(|k| {
                let p = self.position(k);
                let neighbors: Vec<serde_json::Value> = self.records[k]
                    .neighbors
                    .iter()
                    .map(|&(m, d, b)| {
                        serde_json::json!({
                            "id": self.ids[m],
                            "distance_m": round(d, 3),
                            "bearing_deg": round(b.to_degrees(), 1),
                        })
                    })
                    .collect();
                serde_json::json!({
                    "id": self.ids[k],
                    "position": [round(p.x, 3), round(p.y, 3)],
                    "normal_deg": self.normal_deg(k),
                    "site": self.site_name(world, k),
                    "neighbors": neighbors,
                })
            })
            .collect();
        let covers: Vec<&str> = self
            .instance
            .covered(&self.chosen)
            .into_iter()
            .map(|p| world.points_of_interest[p].id.as_str())
            .collect();
        let k = world.points_of_interest.len();
        serde_json::json!({
            "method": self.method.name(),
            "landmarks": landmarks,
            "covers": covers,
            "range_m": self.instance.sighting.range,
            "max_aspect_deg": round(self.instance.sighting.max_aspect.to_degrees(), 3),
            "sites": self.instance.sites.len(),
            "visibility_edges": self.instance.graph.edge_count(),
            "approx_ratio_bound": (self.method == Method::Approx).then(|| round(approx_ratio(k), 3)),
            "ms": round(self.ms, 3),
        })
    }

    /// A human summary: one line per landmark and its neighbours.
    pub fn text(&self, world: &World) -> String {
        let mut s = format!(
            "{}: {} landmarks by `{}` ({} sites, {} sight lines within {} m and {:.0}° of a face, {:.1} ms)\n",
            world.name,
            self.chosen.len(),
            self.method.name(),
            self.instance.sites.len(),
            self.instance.graph.edge_count(),
            self.instance.sighting.range,
            self.instance.sighting.max_aspect.to_degrees(),
            self.ms
        );
        for k in 0..self.chosen.len() {
            let p = self.position(k);
            let sees: Vec<String> = self.records[k]
                .neighbors
                .iter()
                .map(|&(m, d, _)| format!("{} {d:.2} m", self.ids[m]))
                .collect();
            s += &format!(
                "  {:<4} ({:6.2}, {:6.2})  facing {:6.1}°  {:<34} sees {}\n",
                self.ids[k],
                p.x,
                p.y,
                self.normal_deg(k),
                self.site_name(world, k),
                sees.join(", ")
            );
        }
        let covered = self.instance.covered(&self.chosen);
        let names: Vec<&str> = covered.iter().map(|&p| world.points_of_interest[p].id.as_str()).collect();
        s += &format!("  points of interest served: {}\n", names.join(", "));
        s
    }

    /// A PNG of the floor plan, every sight line (light), the landmarks' own sight lines and the
    /// landmarks (numbered), and the points of interest.
    pub fn plot(&self, world: &World, path: &Path) -> Result<(), String> {
        let (span_x, span_y) = (world.max.x - world.min.x, world.max.y - world.min.y);
        let w = 1000u32;
        let h = ((f64::from(w) * span_y / span_x.max(1e-9)) as u32).clamp(300, 1200) + 60;
        crate::plot::png(path, (w, h), |root| {
            let title =
                format!("landmarks — {} ({}, {} placed)", world.name, self.method.name(), self.chosen.len());
            let area = root.titled(&title, ("sans-serif", 22)).map_err(err)?;
            let mut chart = map_chart(&area, world, 0.3)?;
            draw_plan(&mut chart, world)?;
            let sites = &self.instance.sites;
            let light = RGBColor(200, 215, 235).stroke_width(1);
            let sight =
                self.instance.graph.edge_indices().filter_map(|e| self.instance.graph.edge_endpoints(e));
            chart
                .draw_series(sight.map(|(a, b)| {
                    PathElement::new([xy(sites[a.index()].position), xy(sites[b.index()].position)], light)
                }))
                .map_err(err)?;
            let blue = RGBColor(31, 119, 180);
            for (k, r) in self.records.iter().enumerate() {
                for &(m, _, _) in r.neighbors.iter().filter(|n| n.0 > k) {
                    let seg = [xy(self.position(k)), xy(self.position(m))];
                    chart.draw_series([PathElement::new(seg, blue.stroke_width(3))]).map_err(err)?;
                }
            }
            chart
                .draw_series(
                    sites.iter().map(|s| Circle::new(xy(s.position), 2, RGBColor(120, 120, 120).filled())),
                )
                .map_err(err)?;
            let red = RGBColor(214, 39, 40);
            for p in &world.points_of_interest {
                chart.draw_series([Cross::new(xy(p.position), 8, red.stroke_width(3))]).map_err(err)?;
                let style = TextStyle::from(("sans-serif", 15).into_font())
                    .color(&red)
                    .pos(Pos::new(HPos::Left, VPos::Top));
                chart
                    .draw_series([Text::new(
                        p.id.clone(),
                        xy(p.position + nalgebra::Vector2::new(0.12, -0.12)),
                        style,
                    )])
                    .map_err(err)?;
            }
            for k in 0..self.chosen.len() {
                let at = self.position(k);
                chart.draw_series([Circle::new(xy(at), 7, blue.filled())]).map_err(err)?;
                let style =
                    TextStyle::from(("sans-serif", 16).into_font()).pos(Pos::new(HPos::Left, VPos::Bottom));
                chart
                    .draw_series([Text::new(
                        self.ids[k].clone(),
                        xy(at + nalgebra::Vector2::new(0.12, 0.12)),
                        style,
                    )])
                    .map_err(err)?;
            }
            Ok(())
        })
    }

    /// `source` (the world file's text) with the placed landmarks added to its `landmarks:`
    /// section — appended to a block list, or the section written out when it is absent or in
    /// flow style. Comments and everything else stay as they were. A flow list spread over several
    /// lines is not edited (the error says so).
    pub fn with_landmarks(&self, world: &World, source: &str) -> Result<String, String> {
        let item = |k: usize| {
            let p = self.position(k);
            format!(
                "{{ id: {}, position: [{}, {}], normal_deg: {} }}   # placed by `sparta landmarks place --method {}`: {}",
                self.ids[k],
                round(p.x, 3),
                round(p.y, 3),
                self.normal_deg(k),
                self.method.name(),
                self.site_name(world, k).replace('`', "")
            )
        };
        let lines: Vec<&str> = source.lines().collect();
        let key = lines.iter().position(|l| l.starts_with("landmarks:"));
        let mut out: Vec<String> = vec![];
        match key {
            Some(i)
                if lines[i]["landmarks:".len()..].split('#').next().is_some_and(|v| v.trim().is_empty()) =>
            {
                // A block list: find its last item line and its indentation.
                let mut end = i;
                let mut indent = "  ".to_owned();
                for (j, l) in lines.iter().enumerate().skip(i + 1) {
                    let t = l.trim_start();
                    if l.is_empty() || t.starts_with('#') {
                        continue;
                    }
                    if l.starts_with(' ') || l.starts_with('-') {
                        if t.starts_with('-') && end == i {
                            indent = l[..l.len() - t.len()].to_owned();
                        }
                        end = j;
                    } else {
                        break;
                    }
                }
                out.extend(lines[..=end].iter().map(|l| (*l).to_owned()));
                out.extend((0..self.chosen.len()).map(|k| format!("{indent}- {}", item(k))));
                out.extend(lines[end + 1..].iter().map(|l| (*l).to_owned()));
            }
            Some(i) if !lines[i].split('#').next().is_some_and(|v| v.trim_end().ends_with(']')) => {
                return Err(format!(
                    "line {}: `landmarks:` is a flow list over several lines; write it as a block list (`  - {{ id: … }}` per line) to add to it",
                    i + 1
                ));
            }
            Some(i) => {
                // Flow style (`landmarks: []` or `[{…}, …]`): write the section out as a block.
                out.extend(lines[..i].iter().map(|l| (*l).to_owned()));
                out.push("landmarks:".into());
                for l in &world.landmarks {
                    out.push(format!(
                        "  - {{ id: {}, position: [{}, {}], normal_deg: {} }}",
                        l.id,
                        l.position.x,
                        l.position.y,
                        round(l.normal.to_degrees(), 6)
                    ));
                }
                out.extend((0..self.chosen.len()).map(|k| format!("  - {}", item(k))));
                out.extend(lines[i + 1..].iter().map(|l| (*l).to_owned()));
            }
            None => {
                out.extend(lines.iter().map(|l| (*l).to_owned()));
                out.push("landmarks:".into());
                out.extend((0..self.chosen.len()).map(|k| format!("  - {}", item(k))));
            }
        }
        let mut text = out.join("\n");
        text.push('\n');
        Ok(text)
    }
}

fn round(x: f64, digits: i32) -> f64 {
    let f = 10f64.powi(digits);
    let r = (x * f).round() / f;
    if r == 0.0 { 0.0 } else { r }
}
