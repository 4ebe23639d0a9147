//! `sparta experiment ans`: the Adaptive Navigation Strategy against fixed sensing (SPEC §3, §5).
//!
//! One tree runs on the same seeds three ways — choosing its sensing level on line (`ans`),
//! pinned to the sparsest level (`fixed-minimal`) and pinned to the richest (`fixed-richest`) —
//! and each strategy is measured on what ANS trades: whether the mission succeeds, how safely
//! (contacts, clearance to obstacles), how fast (mean speed against the profile's top speed,
//! mission time) and how close it ends to the docking pose. The plots draw the first seed's
//! trajectories and its speed and WODF against time (the dissertation's fig. 4.3).

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;

use nalgebra::Isometry2;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use rayon::prelude::*;
use sparta_behaviors::Value;
use sparta_drivers::geometry::{P2, Shape};
use sparta_drivers::sim::Sim;
use sparta_drivers::{Profile, World};

use crate::plot::{Canvas, KNOWN, MapChart, X_LABELS, Y_LABELS, draw_plan, err, map_chart, outline, xy};
use crate::runtime::Mission;
use crate::sim_run::{self, RunOptions, RunReport};
use crate::tree::Program;

/// The blackboard key the strategies set: `-1` adapts, `0` and `2` pin a level.
pub const FIXED_LEVEL: &str = "fixed_level";

/// How a run chooses its sensing level (the tree's [`FIXED_LEVEL`] key).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Strategy {
    /// The tree's own on-line choice: no override.
    Ans,
    /// The sparsest level throughout (`fixed_level = 0`).
    FixedMinimal,
    /// The richest level throughout (`fixed_level = 2`).
    FixedRichest,
}

impl Strategy {
    /// Every strategy, in the order they are reported.
    pub const ALL: [Strategy; 3] = [Strategy::Ans, Strategy::FixedMinimal, Strategy::FixedRichest];

    /// The name in tables and JSON.
    pub fn name(self) -> &'static str {
        match self {
            Strategy::Ans => "ans",
            Strategy::FixedMinimal => "fixed-minimal",
            Strategy::FixedRichest => "fixed-richest",
        }
    }

    /// The strategy called `name` in tables and JSON.
    pub fn from_name(name: &str) -> Option<Strategy> {
        Strategy::ALL.into_iter().find(|s| s.name() == name)
    }

    /// The initial blackboard values that select this strategy.
    pub fn overrides(self) -> Vec<(String, Value)> {
        let level = match self {
            Strategy::Ans => return Vec::new(),
            Strategy::FixedMinimal => 0,
            Strategy::FixedRichest => 2,
        };
        vec![(FIXED_LEVEL.to_owned(), Value::Int(level))]
    }
}

/// Which runs to make.
#[derive(Debug, Clone)]
pub struct Plan {
    /// The strategies to run, in [`Strategy::ALL`] order (all three unless `--strategy` narrows
    /// them).
    pub strategies: Vec<Strategy>,
    /// The first seed; the runs use `first_seed .. first_seed + seeds`.
    pub first_seed: u64,
    /// Runs per strategy (at least one).
    pub seeds: u64,
    /// Simulated seconds after which a run ends as a timeout.
    pub max_time_s: f64,
    /// Record the per-cycle trace of the first seed's runs (for the plots).
    pub trace_first_seed: bool,
    /// Initial blackboard values every strategy's runs start from (`--set`), applied after the
    /// strategy's own; see [`parse_override`] and [`check_tree`].
    pub overrides: Vec<(String, Value)>,
}

/// One `--set KEY=VALUE` of an experiment: [`parse_setting`], and an error when the key is
/// [`FIXED_LEVEL`] (the strategies own it).
pub fn parse_override(arg: &str) -> Result<(String, Value), String> {
    let (key, value) = parse_setting(arg)?;
    if key == FIXED_LEVEL {
        return Err(format!(
            "--set {FIXED_LEVEL}: the strategies set `{FIXED_LEVEL}` (ans -1, fixed-minimal 0, \
             fixed-richest 2); it cannot be overridden"
        ));
    }
    Ok((key, value))
}

/// One `--set KEY=VALUE`: the value is a bool (`true`, `false`), else an int, else a finite
/// float, else text. An error when there is no `=` or the key is empty.
pub fn parse_setting(arg: &str) -> Result<(String, Value), String> {
    let Some((key, text)) = arg.split_once('=') else {
        return Err(format!("--set `{arg}`: expected KEY=VALUE"));
    };
    if key.is_empty() {
        return Err(format!("--set `{arg}`: the key is empty"));
    }
    let value = match text {
        "true" => Value::Bool(true),
        "false" => Value::Bool(false),
        _ => match (text.parse::<i64>(), text.parse::<f64>()) {
            (Ok(i), _) => Value::Int(i),
            (_, Ok(x)) if x.is_finite() => Value::Float(x),
            _ => Value::Text(text.to_owned()),
        },
    };
    Ok((key.to_owned(), value))
}

/// The robot after one SID cycle.
#[derive(Debug, Clone, Copy)]
pub struct Sample {
    pub time_s: f64,
    pub true_position: P2,
    /// The dead-reckoned estimate (odometry alone).
    pub estimated_position: P2,
    /// The estimate the tree navigates on: dead reckoning with the tree's corrections (its
    /// `localize` leaf), if any.
    pub believed_position: P2,
    pub speed_mps: f64,
    /// The tree's `wodf` key (eq. 4.11), once assessed.
    pub wodf: Option<f64>,
    /// The tree's `level` key: the sensing level chosen this cycle.
    pub level: Option<i64>,
}

impl Sample {
    pub(crate) fn of(mission: &Mission, sim: &Sim) -> Self {
        let bb = mission.blackboard();
        let value = |name: &str| bb.layout().key(name).and_then(|k| bb.get(k));
        let position = |pose: Isometry2<f64>| P2::from(pose.translation.vector);
        Sample {
            time_s: sim.time(),
            true_position: position(sim.true_pose()),
            estimated_position: position(sim.estimated_pose()),
            believed_position: position(sim_run::believed_pose(mission, sim)),
            speed_mps: sim.speed(),
            wodf: value("wodf").and_then(Value::as_f64),
            level: value("level").and_then(Value::as_i64),
        }
    }
}

/// One run of one strategy on one seed.
#[derive(Debug, Clone)]
pub struct Trial {
    pub strategy: Strategy,
    pub seed: u64,
    pub report: RunReport,
    /// Every cycle, when the plan recorded this run; empty otherwise.
    pub trace: Vec<Sample>,
    /// What the plots' legends call the run (default: the strategy and the outcome).
    pub label: Option<String>,
}

impl Trial {
    fn label(&self) -> String {
        self.label.clone().unwrap_or_else(|| format!("{}: {}", self.strategy.name(), self.report.outcome))
    }
}

/// Check that `program` takes every strategy's overrides and then `overrides` (`--set`), so a
/// tree without `fixed_level`, an unknown key or a value of the wrong type is rejected before
/// anything runs. Returns `overrides` as the runs will apply them (an int given for a float key
/// becomes a float).
pub fn check_tree(
    program: &Arc<Program>,
    overrides: &[(String, Value)],
) -> Result<Vec<(String, Value)>, String> {
    for strategy in Strategy::ALL {
        let mut mission = Mission::new(program.clone())?;
        sim_run::apply_overrides(&mut mission, &strategy.overrides())
            .map_err(|e| format!("strategy `{}`: {e}", strategy.name()))?;
    }
    check_overrides(program, overrides)
}

/// Check that `program` takes `overrides` (`--set`): every key is the tree's, once, with a value
/// of its type. Returns them as the runs will apply them (an int given for a float key becomes
/// a float).
pub fn check_overrides(
    program: &Arc<Program>,
    overrides: &[(String, Value)],
) -> Result<Vec<(String, Value)>, String> {
    let mut mission = Mission::new(program.clone())?;
    let mut applied = Vec::with_capacity(overrides.len());
    for (name, value) in overrides {
        if applied.iter().any(|(n, _): &(String, Value)| n == name) {
            return Err(format!("--set {name}: given more than once"));
        }
        sim_run::apply_overrides(&mut mission, std::slice::from_ref(&(name.clone(), value.clone())))
            .map_err(|e| {
                let layout = mission.blackboard().layout();
                let hint = match layout.key(name) {
                    Some(_) => None,
                    None => crate::diag::did_you_mean(name, layout.names()),
                };
                match hint {
                    Some(hint) => format!("--set {name}={value}: {e} ({hint})"),
                    None => format!("--set {name}={value}: {e}"),
                }
            })?;
        let set = mission.blackboard().get_by_name(name).cloned().unwrap_or_else(|| value.clone());
        applied.push((name.clone(), set));
    }
    Ok(applied)
}

/// Run every strategy on every seed of `plan`, in parallel, calling `done` after each run.
/// Returns the trials strategy by strategy (in the plan's order), seeds ascending.
pub fn run_trials(
    program: &Arc<Program>,
    world: &World,
    profile: &Profile,
    plan: &Plan,
    done: impl Fn() + Sync,
) -> Result<Vec<Trial>, String> {
    let seeds = plan.first_seed..plan.first_seed + plan.seeds;
    let jobs: Vec<(Strategy, u64)> =
        plan.strategies.iter().flat_map(|&s| seeds.clone().map(move |seed| (s, seed))).collect();
    jobs.into_par_iter()
        .map(|(strategy, seed)| {
            let traced = plan.trace_first_seed && seed == plan.first_seed;
            let trial = run_trial(program, world, profile, strategy, seed, plan, traced);
            done();
            trial
        })
        .collect()
}

fn run_trial(
    program: &Arc<Program>,
    world: &World,
    profile: &Profile,
    strategy: Strategy,
    seed: u64,
    plan: &Plan,
    traced: bool,
) -> Result<Trial, String> {
    let mut overrides = strategy.overrides();
    overrides.extend(plan.overrides.iter().cloned());
    let opts = RunOptions { overrides, ..RunOptions::new(seed, plan.max_time_s) };
    let (report, trace) = run_traced(program, world, profile, &opts, traced)?;
    Ok(Trial { strategy, seed, report, trace, label: None })
}

/// One simulator run of `program`, with every cycle's [`Sample`] when `traced`.
pub(crate) fn run_traced(
    program: &Arc<Program>,
    world: &World,
    profile: &Profile,
    opts: &RunOptions,
    traced: bool,
) -> Result<(RunReport, Vec<Sample>), String> {
    let mut trace = Vec::new();
    let report = sim_run::run(program.clone(), world.clone(), profile.clone(), opts, |m, sim| {
        if traced {
            trace.push(Sample::of(m, sim));
        }
    })?;
    Ok((report, trace))
}

/// A run that did not succeed.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Failure {
    pub seed: u64,
    /// `failure` or `timeout`.
    pub outcome: &'static str,
    pub reason: Option<String>,
    /// The run's first contact, if it had one.
    pub contact: Option<crate::sim_run::ContactReport>,
}

impl Failure {
    /// The runs among `reports` that did not succeed.
    pub fn of_runs<'a>(reports: impl IntoIterator<Item = &'a RunReport>) -> Vec<Failure> {
        reports
            .into_iter()
            .filter(|r| r.outcome != "success")
            .map(|r| Failure {
                seed: r.seed,
                outcome: r.outcome,
                reason: r.reason.clone(),
                contact: r.first_contact.clone(),
            })
            .collect()
    }
}

/// One strategy over all its runs. Medians are `None` only when no run has the value.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Summary {
    pub name: &'static str,
    pub runs: usize,
    pub successes: usize,
    /// The true success rate with 95 % confidence (Wilson), fractions.
    pub success_ci95: Option<[f64; 2]>,
    /// Runs that ended short of a goal the sensors showed cut off.
    pub goal_blocked: usize,
    /// Runs with at least one contact.
    pub contact_runs: usize,
    /// Contact events over all runs.
    pub contacts: u64,
    /// The smallest clearance of any run, metres.
    pub min_clearance_m: Option<f64>,
    /// The median of the runs' smallest clearances, metres.
    pub median_min_clearance_m: Option<f64>,
    pub median_mean_speed_mps: Option<f64>,
    /// The median of mean speed / the profile's top speed.
    pub median_speed_ratio: Option<f64>,
    pub median_time_s: Option<f64>,
    /// The median distance of the final true position from the docking pose, metres.
    pub median_final_position_error_m: Option<f64>,
    /// The median over runs of each run's largest pose-estimate error, metres.
    pub median_max_pose_error_m: Option<f64>,
    /// The largest pose-estimate error of any run, metres.
    pub max_pose_error_m: Option<f64>,
    pub failures: Vec<Failure>,
}

/// The experiment's result (the `--json` object).
#[derive(Debug, Clone, serde::Serialize)]
pub struct Experiment {
    /// The world's name.
    pub world: String,
    /// Runs per strategy.
    pub seeds: u64,
    pub first_seed: u64,
    pub max_time_s: f64,
    /// The profile's top speed, the reference of `median_speed_ratio`.
    pub top_speed_mps: f64,
    /// The `--set` blackboard values every strategy's runs started from, by key (e.g. the tree's
    /// `switching_rule`); empty when none were given.
    pub overrides: BTreeMap<String, serde_json::Value>,
    pub strategies: Vec<Summary>,
}

/// `overrides` as the JSON object of [`Experiment::overrides`].
pub fn overrides_json(overrides: &[(String, Value)]) -> BTreeMap<String, serde_json::Value> {
    let json = |v: &Value| match v {
        Value::Bool(b) => serde_json::json!(b),
        Value::Int(i) => serde_json::json!(i),
        Value::Float(x) => serde_json::json!(x),
        Value::Text(t) => serde_json::json!(t),
        Value::Numbers(xs) => serde_json::json!(xs),
    };
    overrides.iter().map(|(k, v)| (k.clone(), json(v))).collect()
}

/// The median of `values`, `None` when there are none.
pub(crate) fn median(mut values: Vec<f64>) -> Option<f64> {
    values.sort_by(f64::total_cmp);
    let n = values.len();
    match n {
        0 => None,
        _ if n % 2 == 1 => Some(values[n / 2]),
        _ => Some((values[n / 2 - 1] + values[n / 2]) / 2.0),
    }
}

/// The Wilson score interval holding the true success rate with 95 % confidence, after
/// `successes` of `runs` (fractions; `None` without runs). Unlike the plain p ± 1.96·σ it
/// stays within [0, 1] and does not shrink to nothing at 20 of 20: a mission that succeeded
/// every time in 20 runs may still fail up to 16 % of the time.
pub(crate) fn success_ci95(successes: usize, runs: usize) -> Option<[f64; 2]> {
    if runs == 0 {
        return None;
    }
    const Z: f64 = 1.959_963_984_540_054;
    let (n, p) = (runs as f64, successes.min(runs) as f64 / runs as f64);
    let z2 = Z * Z;
    let centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
    let half = Z * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt() / (1.0 + z2 / n);
    Some([(centre - half).max(0.0), (centre + half).min(1.0)])
}

/// The success rate's 95 % interval as percentages for the tables ("84–100 %"), "-" without runs.
pub(crate) fn percent_range(ci: Option<[f64; 2]>) -> String {
    ci.map_or_else(|| "-".to_owned(), |[lo, hi]| format!("{:.0}–{:.0} %", 100.0 * lo, 100.0 * hi))
}

/// Summarize each strategy's trials (the strategies that have any, in [`Strategy::ALL`] order);
/// `top_speed_mps` is the reference of the speed ratio.
pub fn summarize(trials: &[Trial], top_speed_mps: f64) -> Vec<Summary> {
    Strategy::ALL
        .iter()
        .filter(|&&s| trials.iter().any(|t| t.strategy == s))
        .map(|&s| {
            let runs: Vec<&RunReport> =
                trials.iter().filter(|t| t.strategy == s).map(|t| &t.report).collect();
            summarize_runs(s.name(), &runs, top_speed_mps)
        })
        .collect()
}

fn summarize_runs(name: &'static str, runs: &[&RunReport], top_speed_mps: f64) -> Summary {
    let each = |f: fn(&RunReport) -> f64| median(runs.iter().map(|r| f(r)).collect());
    let count = |f: fn(&RunReport) -> bool| runs.iter().filter(|r| f(r)).count();
    let successes = count(|r| r.outcome == "success");
    Summary {
        name,
        runs: runs.len(),
        successes,
        success_ci95: success_ci95(successes, runs.len()),
        goal_blocked: count(|r| r.goal_blocked == Some(true)),
        contact_runs: count(|r| r.collisions > 0),
        contacts: runs.iter().map(|r| u64::from(r.collisions)).sum(),
        min_clearance_m: runs.iter().map(|r| r.min_clearance_m).min_by(f64::total_cmp),
        median_min_clearance_m: each(|r| r.min_clearance_m),
        median_mean_speed_mps: each(|r| r.mean_speed_mps),
        median_speed_ratio: (top_speed_mps > 0.0)
            .then(|| median(runs.iter().map(|r| r.mean_speed_mps / top_speed_mps).collect()))
            .flatten(),
        median_time_s: each(|r| r.sim_time_s),
        median_final_position_error_m: median(runs.iter().filter_map(|r| r.final_position_error_m).collect()),
        median_max_pose_error_m: each(|r| r.max_pose_error_m),
        max_pose_error_m: runs.iter().map(|r| r.max_pose_error_m).max_by(f64::total_cmp),
        failures: Failure::of_runs(runs.iter().copied()),
    }
}

/// `rows` as text with every column padded to its widest cell, right-aligned where `align` has
/// `r` at the column's index (left-aligned elsewhere).
pub(crate) fn aligned(rows: &[Vec<String>], align: &str) -> String {
    let cols = rows.iter().map(Vec::len).max().unwrap_or(0);
    let widths: Vec<usize> = (0..cols)
        .map(|c| rows.iter().filter_map(|r| r.get(c)).map(|s| s.chars().count()).max().unwrap_or(0))
        .collect();
    let line = |r: &Vec<String>| {
        let cells: Vec<String> = r
            .iter()
            .zip(&widths)
            .enumerate()
            .map(|(c, (s, &w))| match align.as_bytes().get(c) {
                Some(b'r') => format!("{s:>w$}"),
                _ => format!("{s:<w$}"),
            })
            .collect();
        cells.join("  ").trim_end().to_owned()
    };
    rows.iter().map(line).collect::<Vec<_>>().join("\n")
}

pub(crate) fn fixed(v: Option<f64>, decimals: usize) -> String {
    v.map_or_else(|| "-".to_owned(), |v| format!("{v:.decimals$}"))
}

/// The per-strategy table for people, one line per strategy under a header.
pub fn table(summaries: &[Summary]) -> String {
    let header = [
        "strategy",
        "runs",
        "success",
        "95% CI",
        "blocked",
        "contact runs",
        "contacts",
        "min clear m",
        "med clear m",
        "med v m/s",
        "v/v_top",
        "med time s",
        "med dock err m",
        "med pose err m",
        "max pose err m",
    ];
    let mut rows = vec![header.iter().map(|h| (*h).to_owned()).collect::<Vec<_>>()];
    rows.extend(summaries.iter().map(|s| {
        vec![
            s.name.to_owned(),
            s.runs.to_string(),
            s.successes.to_string(),
            percent_range(s.success_ci95),
            s.goal_blocked.to_string(),
            s.contact_runs.to_string(),
            s.contacts.to_string(),
            fixed(s.min_clearance_m, 3),
            fixed(s.median_min_clearance_m, 3),
            fixed(s.median_mean_speed_mps, 3),
            fixed(s.median_speed_ratio, 3),
            fixed(s.median_time_s, 1),
            fixed(s.median_final_position_error_m, 2),
            fixed(s.median_max_pose_error_m, 2),
            fixed(s.max_pose_error_m, 2),
        ]
    }));
    aligned(&rows, "lrrrrrrrrrrrrrr")
}

/// The runs that did not succeed, one line each (strategy, seed, outcome, reason, and what a
/// contact touched); `None` when every run succeeded.
pub fn failures_text(summaries: &[Summary]) -> Option<String> {
    failed_runs_text(summaries.iter().flat_map(|s| s.failures.iter().map(move |f| (s.name, f))))
}

/// Failed runs, one line each, under the name of what ran them; `None` when there are none.
pub fn failed_runs_text<'a>(failures: impl Iterator<Item = (&'a str, &'a Failure)>) -> Option<String> {
    let rows: Vec<Vec<String>> = failures
        .map(|(name, f)| {
            vec![
                name.to_owned(),
                format!("seed {}", f.seed),
                f.outcome.to_owned(),
                match &f.contact {
                    Some(c) => format!("{}: {c}", f.reason.as_deref().unwrap_or_default()),
                    None => f.reason.clone().unwrap_or_default(),
                },
            ]
        })
        .collect();
    (!rows.is_empty()).then(|| aligned(&rows, "lrll"))
}

/// Draw `trajectory.png` and `speed_wodf.png` into `dir` (created if needed) from the trials
/// that carry a trace (the first seed's).
pub fn plot(dir: &Path, world: &World, profile: &Profile, trials: &[Trial]) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let traced: Vec<&Trial> = trials.iter().filter(|t| !t.trace.is_empty()).collect();
    plot_trajectories(&dir.join("trajectory.png"), world, profile, &traced)?;
    plot_speed_wodf(&dir.join("speed_wodf.png"), profile, &traced)
}

fn color(strategy: Strategy) -> RGBColor {
    match strategy {
        Strategy::Ans => RGBColor(31, 119, 180),
        Strategy::FixedMinimal => RGBColor(214, 39, 40),
        Strategy::FixedRichest => RGBColor(44, 160, 44),
    }
}

const UNKNOWN: RGBColor = RGBColor(150, 75, 0);
const MOVING: RGBColor = RGBColor(128, 0, 160);
pub(crate) const LEGEND_W: u32 = 300;

/// How an entry of the legend panel is drawn.
pub(crate) enum Mark {
    Line(RGBColor),
    Thin(RGBColor),
    Dashed(RGBColor),
    Filled(RGBColor),
    Outline(RGBColor),
    Cross,
}

/// Whether the tree corrected its dead reckoning (by more than a centimetre) during `trial`.
fn corrected(trial: &Trial) -> bool {
    trial.trace.iter().any(|s| (s.believed_position - s.estimated_position).norm() > 0.01)
}

fn plot_trajectories(path: &Path, world: &World, profile: &Profile, traced: &[&Trial]) -> Result<(), String> {
    let (span_x, span_y) = (world.max.x - world.min.x, world.max.y - world.min.y);
    let map_w = 1000u32;
    let map_h = ((f64::from(map_w) * span_y / span_x.max(1e-9)) as u32).clamp(400, 1100) + 60;
    crate::plot::png(path, (map_w + LEGEND_W, map_h), |root| {
        let (map, legend) = root.split_horizontally(map_w);
        let seed = traced.first().map_or(String::new(), |t| format!(", seed {}", t.seed));
        let map =
            map.titled(&format!("trajectories — {}{seed}", world.name), ("sans-serif", 22)).map_err(err)?;
        let mut chart = map_chart(&map, world, 0.2)?;
        draw_world(&mut chart, world, profile)?;
        for t in traced {
            let c = color(t.strategy);
            let truth = t.trace.iter().map(|s| xy(s.true_position));
            chart.draw_series(LineSeries::new(truth, c.stroke_width(2))).map_err(err)?;
            if t.strategy == Strategy::Ans {
                let est: Vec<(f64, f64)> = t.trace.iter().map(|s| xy(s.estimated_position)).collect();
                chart.draw_series(DashedLineSeries::new(est, 8, 5, c.stroke_width(2))).map_err(err)?;
                if corrected(t) {
                    let belief = t.trace.iter().map(|s| xy(s.believed_position));
                    chart.draw_series(LineSeries::new(belief, BLACK.stroke_width(1))).map_err(err)?;
                }
            }
            if let Some(end) = t.trace.last() {
                chart.draw_series([Circle::new(xy(end.true_position), 5, c.filled())]).map_err(err)?;
            }
        }
        let mut entries: Vec<(String, Mark)> =
            traced.iter().map(|t| (t.label(), Mark::Line(color(t.strategy)))).collect();
        if let Some(ans) = traced.iter().find(|t| t.strategy == Strategy::Ans) {
            entries.push(("dead-reckoned (odometry)".to_owned(), Mark::Dashed(color(Strategy::Ans))));
            if corrected(ans) {
                entries.push(("localized estimate".to_owned(), Mark::Thin(BLACK)));
            }
        }
        entries.push(("known obstacle".to_owned(), Mark::Filled(KNOWN)));
        if !world.unknown_obstacles.is_empty() {
            entries.push(("unknown obstacle".to_owned(), Mark::Outline(UNKNOWN)));
        }
        if !world.moving_obstacles.is_empty() {
            entries.push(("moving obstacle, its path".to_owned(), Mark::Dashed(MOVING)));
        }
        if world.mission.is_some() {
            entries.push(("docking pose".to_owned(), Mark::Cross));
        }
        draw_legend(&legend, &entries)
    })
}

/// Bounds, obstacles, moving obstacles' paths, landmarks, the start and the docking pose.
pub(crate) fn draw_world(
    chart: &mut MapChart<'_, '_>,
    world: &World,
    profile: &Profile,
) -> Result<(), String> {
    draw_plan(chart, world)?;
    chart
        .draw_series(
            world.unknown_obstacles.iter().map(|s| PathElement::new(outline(s), UNKNOWN.stroke_width(3))),
        )
        .map_err(err)?;
    for m in &world.moving_obstacles {
        let path: Vec<(f64, f64)> = m.waypoints.iter().copied().map(xy).collect();
        chart.draw_series(DashedLineSeries::new(path, 6, 4, MOVING.stroke_width(1))).map_err(err)?;
        chart.draw_series([PathElement::new(outline(&m.shape), MOVING.stroke_width(1))]).map_err(err)?;
    }
    for l in &world.landmarks {
        let half = l.geometry.primary_radius;
        let along = nalgebra::Vector2::new(-l.normal.sin(), l.normal.cos()) * half;
        let face = [xy(l.position - along), xy(l.position + along)];
        chart.draw_series([PathElement::new(face, BLACK.stroke_width(5))]).map_err(err)?;
        // Centred in front of the face and beside it, so a label on a wall stays inside the plot.
        let label = l.position + l.normal_vector() * 0.35 - along * 2.0;
        let style = TextStyle::from(("sans-serif", 16).into_font()).pos(Pos::new(HPos::Center, VPos::Center));
        chart.draw_series([Text::new(l.id.clone(), xy(label), style)]).map_err(err)?;
    }
    draw_pose(chart, world.robot.start, profile.drive.robot_radius_m, "start")?;
    let dock = world
        .mission
        .as_ref()
        .and_then(|m| world.landmark(&m.goal_landmark).map(|l| l.docking_pose(m.dock_distance)));
    if let Some(dock) = dock {
        draw_pose(chart, dock, profile.drive.robot_radius_m, "dock")?;
        let p = xy(P2::from(dock.translation.vector));
        chart.draw_series([Cross::new(p, 8, BLACK.stroke_width(2))]).map_err(err)?;
    }
    Ok(())
}

/// A pose: the robot's outline (thin) and an arrow along its heading, labelled.
fn draw_pose(
    chart: &mut MapChart<'_, '_>,
    pose: Isometry2<f64>,
    radius: f64,
    label: &str,
) -> Result<(), String> {
    let p = P2::from(pose.translation.vector);
    let heading = nalgebra::Vector2::new(pose.rotation.cos_angle(), pose.rotation.sin_angle());
    let body = Shape::Circle(sparta_drivers::geometry::Circle { center: p, radius });
    let style = RGBColor(60, 60, 60).stroke_width(1);
    chart.draw_series([PathElement::new(outline(&body), style)]).map_err(err)?;
    let tip = p + heading * radius;
    chart.draw_series([PathElement::new([xy(p), xy(tip)], BLACK.stroke_width(2))]).map_err(err)?;
    let at = p + nalgebra::Vector2::new(-radius, -radius - 0.15);
    chart.draw_series([Text::new(label.to_owned(), xy(at), ("sans-serif", 15).into_font())]).map_err(err)?;
    Ok(())
}

pub(crate) fn draw_legend(area: &Canvas<'_>, entries: &[(String, Mark)]) -> Result<(), String> {
    let font = ("sans-serif", 17).into_font();
    for (k, (label, mark)) in entries.iter().enumerate() {
        let y = 70 + 30 * k as i32;
        let (x0, x1) = (10, 50);
        match *mark {
            Mark::Line(c) => area.draw(&PathElement::new([(x0, y), (x1, y)], c.stroke_width(3))),
            Mark::Thin(c) => area.draw(&PathElement::new([(x0, y), (x1, y)], c.stroke_width(1))),
            Mark::Dashed(c) => {
                area.draw(&DashedPathElement::new([(x0, y), (x1, y)], 8, 5, c.stroke_width(2)))
            }
            Mark::Filled(c) => area.draw(&Rectangle::new([(x0, y - 8), (x1, y + 8)], c.filled())),
            Mark::Outline(c) => area.draw(&Rectangle::new([(x0, y - 8), (x1, y + 8)], c.stroke_width(3))),
            Mark::Cross => area.draw(&Cross::new(((x0 + x1) / 2, y), 8, BLACK.stroke_width(2))),
        }
        .map_err(err)?;
        area.draw(&Text::new(label.clone(), (x1 + 12, y - 9), font.clone())).map_err(err)?;
    }
    Ok(())
}

/// One line of a time panel.
struct Line {
    color: RGBColor,
    points: Vec<(f64, f64)>,
}

/// The lines of one strategy value per cycle, for every traced trial that has it.
fn lines(traced: &[&Trial], value: impl Fn(&Sample) -> Option<f64>) -> Vec<Line> {
    traced
        .iter()
        .map(|t| Line {
            color: color(t.strategy),
            points: t.trace.iter().filter_map(|s| value(s).map(|v| (s.time_s, v))).collect(),
        })
        .filter(|l| !l.points.is_empty())
        .collect()
}

/// `points` as a step line: each value holds until the next sample.
fn steps(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(points.len() * 2);
    for (k, &(t, v)) in points.iter().enumerate() {
        if k > 0 {
            out.push((t, points[k - 1].1));
        }
        out.push((t, v));
    }
    out
}

fn plot_speed_wodf(path: &Path, profile: &Profile, traced: &[&Trial]) -> Result<(), String> {
    let t_max = traced.iter().filter_map(|t| t.trace.last()).map(|s| s.time_s).fold(1.0, f64::max);
    let speed = lines(traced, |s| Some(s.speed_mps));
    let wodf = lines(traced, |s| s.wodf);
    let mut level =
        lines(&traced.iter().copied().filter(|t| t.strategy == Strategy::Ans).collect::<Vec<_>>(), |s| {
            s.level.map(|l| l as f64)
        });
    for l in &mut level {
        l.points = steps(&l.points);
    }
    let seed = traced.first().map_or(String::new(), |t| format!(" (seed {})", t.seed));
    let entries: Vec<(String, Mark)> =
        traced.iter().map(|t| (t.label(), Mark::Line(color(t.strategy)))).collect();
    crate::plot::png(path, (1100 + LEGEND_W, 900), |root| {
        let root =
            root.titled(&format!("speed and WODF against time{seed}"), ("sans-serif", 22)).map_err(err)?;
        let (plots, legend) = root.split_horizontally(1100);
        let panels = plots.split_evenly((3, 1));
        time_panel(
            &panels[0],
            "speed (m/s)",
            t_max,
            span(&speed, profile.drive.top_speed_mps),
            &speed,
            false,
        )?;
        time_panel(&panels[1], "WODF (eq. 4.11)", t_max, span(&wodf, 0.05), &wodf, false)?;
        time_panel(&panels[2], "sensing level", t_max, -0.2..2.4, &level, true)?;
        draw_legend(&legend, &entries)
    })
}

/// A value axis from 0 (or the lowest value, if negative) to the highest value but at least
/// `at_least`, with a little room above and below.
fn span(lines: &[Line], at_least: f64) -> std::ops::Range<f64> {
    let values = || lines.iter().flat_map(|l| l.points.iter().map(|p| p.1));
    let (lo, hi) = (values().fold(0.0, f64::min), values().fold(at_least, f64::max));
    let pad = 0.06 * (hi - lo);
    lo - if lo < 0.0 { pad } else { 0.0 }..hi + pad
}

fn time_panel(
    area: &Canvas<'_>,
    y_desc: &str,
    t_max: f64,
    y: std::ops::Range<f64>,
    lines: &[Line],
    last: bool,
) -> Result<(), String> {
    let mut chart = ChartBuilder::on(area)
        .margin(10)
        .margin_right(30)
        .x_label_area_size(if last { X_LABELS } else { 25 })
        .y_label_area_size(Y_LABELS + 10)
        .build_cartesian_2d(0.0..t_max, y)
        .map_err(err)?;
    let time_label = |t: &f64| if t_max >= 20.0 { format!("{t:.0}") } else { format!("{t:.1}") };
    let level_label = |v: &f64| format!("{v:.0}");
    let mut mesh = chart.configure_mesh();
    mesh.y_desc(y_desc)
        .light_line_style(RGBColor(240, 240, 240))
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .x_label_formatter(&time_label);
    if last {
        mesh.x_desc("simulated time (s)").y_labels(3).y_label_formatter(&level_label);
    }
    mesh.draw().map_err(err)?;
    for l in lines {
        chart.draw_series(LineSeries::new(l.points.iter().copied(), l.color.stroke_width(2))).map_err(err)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_success_interval_is_wilsons_by_hand() {
        // 20 of 20, z = 1.96: centre (1 + z²/40) / (1 + z²/20) = 0.9194, half-width
        // z·√(z²/1600) / (1 + z²/20) = 0.0806: 83.9–100 %.
        let close = |ci: Option<[f64; 2]>, want: [f64; 2]| {
            ci.is_some_and(|[lo, hi]| (lo - want[0]).abs() < 5e-4 && (hi - want[1]).abs() < 5e-4)
        };
        assert!(close(success_ci95(20, 20), [0.8389, 1.0]), "{:?}", success_ci95(20, 20));
        // 18 of 20: centre 0.8355, half-width z·√(0.09/20 + z²/1600) / 1.1921 = 0.1366.
        assert!(close(success_ci95(18, 20), [0.6990, 0.9721]), "{:?}", success_ci95(18, 20));
        assert!(close(success_ci95(0, 20), [0.0, 0.1611]), "{:?}", success_ci95(0, 20));
        assert_eq!(success_ci95(0, 0), None);
        assert_eq!(percent_range(success_ci95(20, 20)), "84–100 %");
        assert_eq!(percent_range(None), "-");
    }

    #[test]
    fn median_of_odd_even_and_no_values() {
        assert_eq!(median(vec![3.0, 1.0, 2.0]), Some(2.0));
        assert_eq!(median(vec![4.0, 1.0, 2.0, 3.0]), Some(2.5));
        assert_eq!(median(vec![]), None);
    }

    #[test]
    fn strategies_pin_the_documented_levels() {
        assert!(Strategy::Ans.overrides().is_empty());
        assert_eq!(Strategy::FixedMinimal.overrides(), vec![("fixed_level".to_owned(), Value::Int(0))]);
        assert_eq!(Strategy::FixedRichest.overrides(), vec![("fixed_level".to_owned(), Value::Int(2))]);
    }

    #[test]
    fn overrides_parse_as_bool_int_float_or_text() {
        let parsed = |arg: &str| parse_override(arg).unwrap().1;
        assert_eq!(parsed("a=true"), Value::Bool(true));
        assert_eq!(parsed("a=-3"), Value::Int(-3));
        assert_eq!(parsed("a=0.5"), Value::Float(0.5));
        assert_eq!(parsed("a=delta"), Value::Text("delta".into()));
        assert_eq!(parsed("a=inf"), Value::Text("inf".into()));
        assert_eq!(parsed("a=x=y"), Value::Text("x=y".into()));
        assert_eq!(parsed("a="), Value::Text(String::new()));
    }

    #[test]
    fn overrides_need_a_key_other_than_fixed_level() {
        assert!(parse_override("switching_rule").unwrap_err().contains("KEY=VALUE"));
        assert!(parse_override("=1").unwrap_err().contains("empty"));
        assert!(parse_override("fixed_level=1").unwrap_err().contains("strategies"));
    }

    #[test]
    fn steps_hold_each_value_until_the_next_sample() {
        assert_eq!(
            steps(&[(0.0, 2.0), (1.0, 0.0), (3.0, 1.0)]),
            vec![(0.0, 2.0), (1.0, 2.0), (1.0, 0.0), (3.0, 0.0), (3.0, 1.0)]
        );
    }

    #[test]
    fn table_columns_line_up() {
        let rows = vec![vec!["a".to_owned(), "1".to_owned()], vec!["long".to_owned(), "100".to_owned()]];
        assert_eq!(aligned(&rows, "lr"), "a       1\nlong  100");
        assert_eq!(aligned(&rows, "ll"), "a     1\nlong  100");
    }
}
