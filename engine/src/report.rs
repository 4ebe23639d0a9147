//! `sparta report RUN.mcap --out DIR`: plots of a mission log (`mcap_log`) — the trajectory over
//! the map (true, dead-reckoned and localized), speed, WODF and the sensing level against time
//! (the dissertation's fig. 4.3), and the tree's status timeline. Reads logs cut short too (a
//! killed run): every message up to the last complete chunk.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use plotters::prelude::*;
use sparta_drivers::geometry::P2;

use crate::experiment::{Sample, Strategy, Trial};
use crate::plot::{X_LABELS, Y_LABELS, err};
use crate::sim_run::RunReport;

/// What a mission log holds for the plots.
pub struct LoggedRun {
    /// The world file's text (metadata `sparta.world`), if stored.
    pub world_text: Option<String>,
    /// The `/cycle` messages.
    pub cycles: Vec<Sample>,
    /// The `/tree` messages.
    pub ticks: Vec<TreeTick>,
    /// The run's outcome (metadata `sparta.outcome`), when it finished.
    pub outcome: Option<String>,
    /// The run's seed, from its summary.
    pub seed: Option<u64>,
    /// Whether the file ended cleanly (its summary and end magic are there).
    pub complete: bool,
}

/// One `/tree` message.
pub struct TreeTick {
    pub t: f64,
    /// The root's status.
    pub status: String,
    /// Each leaf that ticked and what it returned, in tick order.
    pub ticked: Vec<(String, String)>,
}

/// Read a mission log. Errors name the file and what is wrong with it.
pub fn read(path: &Path) -> Result<LoggedRun, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
    let complete = bytes.ends_with(mcap::MAGIC) && bytes.len() > 2 * mcap::MAGIC.len();
    let mut run =
        LoggedRun { world_text: None, cycles: vec![], ticks: vec![], outcome: None, seed: None, complete };
    let options = enumset::enum_set!(mcap::read::Options::IgnoreEndMagic);
    let records = mcap::read::LinearReader::new_with_options(&bytes, options)
        .map_err(|e| format!("{}: not an MCAP file: {e}", path.display()))?;
    let mut channels: BTreeMap<u16, String> = BTreeMap::new();
    for record in records {
        let record = match record {
            Ok(r) => r,
            // A killed run: the last chunk was never finished. Keep what came before.
            Err(_) if !complete => break,
            Err(e) => return Err(format!("{}: {e}", path.display())),
        };
        match record {
            mcap::records::Record::Chunk { header, data } => {
                match mcap::read::ChunkReader::new(header, &data) {
                    Ok(inner) => inner.filter_map(Result::ok).for_each(|r| run.take(&mut channels, r)),
                    Err(_) if !complete => break,
                    Err(e) => return Err(format!("{}: {e}", path.display())),
                }
            }
            other => run.take(&mut channels, other),
        }
    }
    if run.cycles.is_empty() {
        return Err(format!(
            "{}: no `/cycle` messages — not a sparta mission log, or cut before its first chunk",
            path.display()
        ));
    }
    Ok(run)
}

impl LoggedRun {
    /// Take in one record of the log (`channels`: the topic of each channel seen so far).
    fn take(&mut self, channels: &mut BTreeMap<u16, String>, record: mcap::records::Record<'_>) {
        match record {
            mcap::records::Record::Metadata(m) if m.name == "sparta.world" => {
                self.world_text = m.metadata.get("text").cloned();
            }
            mcap::records::Record::Metadata(m) if m.name == "sparta.outcome" => {
                self.outcome = m.metadata.get("outcome").cloned();
                self.seed = m
                    .metadata
                    .get("report")
                    .and_then(|r| serde_json::from_str::<serde_json::Value>(r).ok())
                    .and_then(|r| r["seed"].as_u64());
            }
            mcap::records::Record::Channel(c) => {
                channels.insert(c.id, c.topic.clone());
            }
            mcap::records::Record::Message { header, data } => {
                match channels.get(&header.channel_id).map(String::as_str) {
                    Some("/cycle") => {
                        if let Some(s) =
                            serde_json::from_slice::<serde_json::Value>(&data).ok().and_then(|v| sample(&v))
                        {
                            self.cycles.push(s);
                        }
                    }
                    Some("/tree") => {
                        if let Ok(v) = serde_json::from_slice::<serde_json::Value>(&data) {
                            let pair = |p: &serde_json::Value| {
                                Some((p[0].as_str()?.to_owned(), p[1].as_str()?.to_owned()))
                            };
                            let ticked = v["ticked"]
                                .as_array()
                                .map(|a| a.iter().filter_map(pair).collect())
                                .unwrap_or_default();
                            let status = v["status"].as_str().unwrap_or("-").to_owned();
                            self.ticks.push(TreeTick { t: v["t"].as_f64().unwrap_or(0.0), status, ticked });
                        }
                    }
                    _ => {}
                }
            }
            _ => {}
        }
    }
}

fn sample(v: &serde_json::Value) -> Option<Sample> {
    let p = |key: &str| Some(P2::new(v[key][0].as_f64()?, v[key][1].as_f64()?));
    Some(Sample {
        time_s: v["t"].as_f64()?,
        true_position: p("true_pose")?,
        estimated_position: p("odometry_pose")?,
        believed_position: p("estimated_pose")?,
        speed_mps: v["speed_mps"].as_f64().unwrap_or(0.0),
        wodf: v["wodf"].as_f64(),
        level: v["level"].as_f64().map(|l| l.round() as i64),
    })
}

/// Write the report's PNGs into `dir`; returns their paths.
pub fn write(run: &LoggedRun, dir: &Path) -> Result<Vec<PathBuf>, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let loaded = match &run.world_text {
        Some(text) => {
            Some(crate::world_file::world_from_str(Path::new("sparta.world"), text).map_err(|d| {
                format!("the log's world does not load: {}", d.first().map_or(String::new(), |d| d.render()))
            })?)
        }
        None => None,
    };
    let outcome = run
        .outcome
        .clone()
        .unwrap_or_else(|| if run.complete { "finished".into() } else { "cut short".into() });
    let trial = Trial {
        strategy: Strategy::Ans,
        seed: run.seed.unwrap_or(0),
        report: RunReport::default(),
        trace: run.cycles.clone(),
        label: Some(format!("run: {outcome}")),
    };
    let mut out = vec![];
    match &loaded {
        Some(l) => {
            crate::experiment::plot(dir, &l.world, &l.profile, std::slice::from_ref(&trial))?;
            out.push(dir.join("trajectory.png"));
            out.push(dir.join("speed_wodf.png"));
        }
        None => return Err("the log has no `sparta.world` metadata: no map to draw the trajectory on".into()),
    }
    let tree = dir.join("tree.png");
    tree_timeline(run, &tree)?;
    out.push(tree);
    Ok(out)
}

/// One row per leaf (in the order they first ticked), one bar per tick coloured by what it
/// returned: running blue, success green, failure red.
fn tree_timeline(run: &LoggedRun, path: &Path) -> Result<(), String> {
    let mut rows: Vec<String> = vec![];
    for tick in &run.ticks {
        for (k, _) in &tick.ticked {
            if !rows.contains(k) {
                rows.push(k.clone());
            }
        }
    }
    let t_max = run.ticks.last().map_or(1.0, |t| t.t).max(1e-3);
    let h = (80 + 22 * (rows.len() as u32 + 1)).clamp(200, 2400);
    crate::plot::png(path, (1400, h), |root| {
        let root = root.titled("tree status per SID cycle", ("sans-serif", 22)).map_err(err)?;
        let n = rows.len() as f64 + 1.0;
        let mut chart = ChartBuilder::on(&root)
            .margin(10)
            .margin_right(30)
            .x_label_area_size(X_LABELS)
            .y_label_area_size(Y_LABELS + 260)
            .build_cartesian_2d(0.0..t_max, 0.0..n)
            .map_err(err)?;
        let names: Vec<String> = std::iter::once("(root)".to_owned()).chain(rows.iter().cloned()).collect();
        let label = |y: &f64| {
            let k = (n - y - 0.5).round();
            if (k - (n - y - 0.5)).abs() < 0.01 && k >= 0.0 {
                names.get(k as usize).cloned().unwrap_or_default()
            } else {
                String::new()
            }
        };
        chart
            .configure_mesh()
            .x_desc("simulated time (s)")
            .y_labels(names.len() * 2 + 1)
            .y_label_formatter(&label)
            .label_style(("sans-serif", 13))
            .light_line_style(RGBColor(245, 245, 245))
            .draw()
            .map_err(err)?;
        let color = |s: &str| match s {
            "running" => Some(RGBColor(31, 119, 180)),
            "success" => Some(RGBColor(44, 160, 44)),
            "failure" => Some(RGBColor(214, 39, 40)),
            _ => None,
        };
        for (k, tick) in run.ticks.iter().enumerate() {
            let (t, ticked) = (tick.t, &tick.ticked);
            let t1 = run.ticks.get(k + 1).map_or(t + 0.05, |n| n.t);
            let bar = |row: usize, c: RGBColor| {
                let y = n - row as f64 - 1.0;
                Rectangle::new([(t, y + 0.15), (t1, y + 0.85)], c.filled())
            };
            if let Some(c) = color(&tick.status) {
                chart.draw_series([bar(0, c)]).map_err(err)?;
            }
            for (r, name) in rows.iter().enumerate() {
                if let Some(c) = ticked.iter().find(|(k, _)| k == name).and_then(|(_, s)| color(s)) {
                    chart.draw_series([bar(r + 1, c)]).map_err(err)?;
                }
            }
        }
        Ok(())
    })
}
