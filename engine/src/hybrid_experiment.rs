//! `sparta experiment hybrid`: the three-stage hybrid plan (SPEC §5, dissertation ch. 6) over
//! many seeded simulator runs — whether each mission docks, whether it touched anything, and how
//! far from the docking pose it ended — with the dissertation's fig. 6.1: the mission's legs,
//! the dead-reckoning uncertainty ellipses growing along each, and the target zone round each
//! leg's goal, under the first seed's trajectory.

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;

use nalgebra::{Matrix2, Point2};
use plotters::prelude::*;
use rayon::prelude::*;
use sparta_behaviors::Value;
use sparta_behaviors::hybrid::calibrate::LandmarkPose;
use sparta_behaviors::hybrid::zone::{
    CalibrationRegion, K_95, SigmaEllipse, TargetZone, leg_covariance, target_zone,
};
use sparta_behaviors::nav::PriorMap;
use sparta_drivers::sim::odometry::OdometryErrors;
use sparta_drivers::{Profile, World};

use crate::experiment::{Failure, Sample, aligned, fixed, median, run_traced};
use crate::plot::{err, map_chart, xy};
use crate::sim_run::{RunOptions, RunReport, WalkerPhase};
use crate::tree::Program;
use crate::walker_tracking;

/// Which runs to make.
#[derive(Debug, Clone)]
pub struct Plan {
    /// The runs use seeds `first_seed .. first_seed + seeds`.
    pub first_seed: u64,
    pub seeds: u64,
    /// Simulated seconds after which a run ends as a timeout.
    pub max_time_s: f64,
    /// The dead-reckoning error (1 σ, a fraction of the distance driven) the runs simulate in
    /// place of the world's `odometry_error`; `None` keeps the world's.
    pub odometry_error: Option<f64>,
    /// Initial blackboard values (`--set`), checked against the tree.
    pub overrides: Vec<(String, Value)>,
    /// Record the first seed's trajectory (for the plot).
    pub trace_first_seed: bool,
    /// Where the walkers start their rounds.
    pub walker_phase: WalkerPhase,
}

/// One run.
#[derive(Debug, Clone)]
pub struct Trial {
    pub seed: u64,
    pub report: RunReport,
    /// Every cycle, when the plan recorded this run; empty otherwise.
    pub trace: Vec<Sample>,
}

/// `world` as the plan's runs simulate it.
pub fn world_for(world: &World, plan: &Plan) -> World {
    let mut world = world.clone();
    if let Some(e) = plan.odometry_error {
        world.robot.odometry_error = Some(e);
    }
    world
}

/// Run every seed of `plan` in `world` — as the runs simulate it, [`world_for`] — in parallel,
/// calling `done` after each; trials by ascending seed.
pub fn run_trials(
    program: &Arc<Program>,
    world: &World,
    profile: &Profile,
    plan: &Plan,
    done: impl Fn() + Sync,
) -> Result<Vec<Trial>, String> {
    (plan.first_seed..plan.first_seed + plan.seeds)
        .into_par_iter()
        .map(|seed| {
            let traced = plan.trace_first_seed && seed == plan.first_seed;
            let opts = RunOptions {
                overrides: plan.overrides.clone(),
                walker_phase: plan.walker_phase,
                ..RunOptions::new(seed, plan.max_time_s)
            };
            let run = run_traced(program, world, profile, &opts, traced);
            done();
            let (report, trace) = run?;
            Ok(Trial { seed, report, trace })
        })
        .collect()
}

/// One run in the JSON: what the table summarises.
#[derive(Debug, Clone, serde::Serialize)]
pub struct RunRow {
    pub seed: u64,
    pub outcome: &'static str,
    pub contacts: u32,
    pub calibrations: u32,
    pub sim_time_s: f64,
    pub final_position_error_m: Option<f64>,
    pub final_heading_error_deg: Option<f64>,
}

/// All runs: success, contacts, calibrations, time and the final errors against the docking
/// pose (medians and worst over every run that has them, successful or not).
#[derive(Debug, Clone, serde::Serialize)]
pub struct Summary {
    pub runs: usize,
    pub successes: usize,
    /// The true success rate with 95 % confidence (Wilson), fractions.
    pub success_ci95: Option<[f64; 2]>,
    /// Runs with at least one contact, and contact events over all runs.
    pub contact_runs: usize,
    pub contacts: u64,
    pub median_calibrations: Option<f64>,
    pub median_time_s: Option<f64>,
    pub median_final_position_error_m: Option<f64>,
    pub max_final_position_error_m: Option<f64>,
    pub median_final_heading_error_deg: Option<f64>,
    pub max_final_heading_error_deg: Option<f64>,
    /// The runs whose first contact was with a moving obstacle, by how the robot had seen it
    /// ([`walker_tracking::ContactSighting::class`]): `not_tracked`, `seen_late`,
    /// `heading_wrong`, `seen_well`.
    pub walker_contacts: BTreeMap<&'static str, usize>,
    pub failures: Vec<Failure>,
}

/// The experiment's result (the `--json` object).
#[derive(Debug, Clone, serde::Serialize)]
pub struct Experiment {
    pub world: String,
    pub seeds: u64,
    pub first_seed: u64,
    pub max_time_s: f64,
    /// The dead-reckoning error the runs simulated (1 σ per metre driven).
    pub odometry_error: f64,
    pub overrides: BTreeMap<String, serde_json::Value>,
    /// Where the walkers started their rounds: `written` (as the world file has them) or
    /// `random` (drawn from each run's seed).
    pub walker_phase: WalkerPhase,
    pub summary: Summary,
    pub runs: Vec<RunRow>,
}

/// Summarise `trials`.
pub fn summarize(trials: &[Trial]) -> Summary {
    let reports: Vec<&RunReport> = trials.iter().map(|t| &t.report).collect();
    let values =
        |f: fn(&RunReport) -> Option<f64>| -> Vec<f64> { reports.iter().filter_map(|r| f(r)).collect() };
    let worst = |v: Vec<f64>| v.into_iter().max_by(f64::total_cmp);
    let position = |r: &RunReport| r.final_position_error_m;
    let heading = |r: &RunReport| r.final_heading_error_deg.map(f64::abs);
    let successes = reports.iter().filter(|r| r.outcome == "success").count();
    Summary {
        runs: reports.len(),
        successes,
        success_ci95: crate::experiment::success_ci95(successes, reports.len()),
        contact_runs: reports.iter().filter(|r| r.collisions > 0).count(),
        contacts: reports.iter().map(|r| u64::from(r.collisions)).sum(),
        median_calibrations: median(reports.iter().map(|r| f64::from(r.calibrations)).collect()),
        median_time_s: median(reports.iter().map(|r| r.sim_time_s).collect()),
        median_final_position_error_m: median(values(position)),
        max_final_position_error_m: worst(values(position)),
        median_final_heading_error_deg: median(values(heading)),
        max_final_heading_error_deg: worst(values(heading)),
        walker_contacts: walker_contacts(&reports),
        failures: Failure::of_runs(reports.iter().copied()),
    }
}

/// How many of `reports` first touched a moving obstacle, by sighting class (every class listed).
fn walker_contacts(reports: &[&RunReport]) -> BTreeMap<&'static str, usize> {
    let mut out: BTreeMap<&'static str, usize> =
        walker_tracking::ContactSighting::CLASSES.iter().map(|&c| (c, 0)).collect();
    for s in reports.iter().filter_map(|r| r.first_contact.as_ref()?.sighting) {
        *out.entry(s.class()).or_default() += 1;
    }
    out
}

/// One line on how the robot had seen the walkers that touched it, when any did: how many were
/// not tracked, seen late, tracked heading the wrong way, or seen well.
pub fn walker_contacts_text(s: &Summary) -> Option<String> {
    let n: usize = s.walker_contacts.values().sum();
    let count = |c: &str| s.walker_contacts.get(c).copied().unwrap_or(0);
    (n > 0).then(|| {
        format!(
            "first contacts with walkers: {n} — not tracked {}, tracked under {} s {}, heading over {}° off {}, \
             seen well {}",
            count("not_tracked"),
            walker_tracking::LATE_S,
            count("seen_late"),
            walker_tracking::WRONG_DEG,
            count("heading_wrong"),
            count("seen_well"),
        )
    })
}

/// The per-run rows of the JSON.
pub fn rows(trials: &[Trial]) -> Vec<RunRow> {
    trials
        .iter()
        .map(|t| RunRow {
            seed: t.seed,
            outcome: t.report.outcome,
            contacts: t.report.collisions,
            calibrations: t.report.calibrations,
            sim_time_s: t.report.sim_time_s,
            final_position_error_m: t.report.final_position_error_m,
            final_heading_error_deg: t.report.final_heading_error_deg,
        })
        .collect()
}

/// The table for people: one line under a header (errors in centimetres and degrees).
pub fn table(world: &str, s: &Summary) -> String {
    let cm = |m: Option<f64>| m.map(|m| m * 100.0);
    let header = [
        "world",
        "runs",
        "success",
        "95% CI",
        "contact runs",
        "contacts",
        "med calib",
        "med time s",
        "med err cm",
        "max err cm",
        "med head °",
        "max head °",
    ];
    let row = vec![
        world.to_owned(),
        s.runs.to_string(),
        s.successes.to_string(),
        crate::experiment::percent_range(s.success_ci95),
        s.contact_runs.to_string(),
        s.contacts.to_string(),
        fixed(s.median_calibrations, 1),
        fixed(s.median_time_s, 1),
        fixed(cm(s.median_final_position_error_m), 1),
        fixed(cm(s.max_final_position_error_m), 1),
        fixed(s.median_final_heading_error_deg, 2),
        fixed(s.max_final_heading_error_deg, 2),
    ];
    aligned(&[header.iter().map(|h| (*h).to_owned()).collect(), row], "lrrrrrrrrrrr")
}

/// A leg of the planned mission in fig. 6.1: straight from `from` to the pose on `landmark`'s
/// axis at the docking distance.
#[derive(Debug, Clone)]
pub struct PlannedLeg {
    pub landmark: String,
    pub from: Point2<f64>,
    pub to: Point2<f64>,
    /// 95 % uncertainty ellipses (semi-axes and angle, k = [`K_95`]) every `ELLIPSE_EVERY_M`
    /// along the leg, with their centres.
    pub ellipses: Vec<(Point2<f64>, SigmaEllipse)>,
    pub zone: TargetZone,
}

/// Ellipses of fig. 6.1 are drawn this far apart along a leg, metres.
const ELLIPSE_EVERY_M: f64 = 1.0;

/// The mission's legs as straight lines from the start, each starting with no uncertainty (the
/// calibration at the previous landmark, or the known start pose, resets it): the covariance of
/// dead reckoning (`leg_covariance`) along each, and the target zone round its end for the
/// profile's calibration region. Empty without a mission.
pub fn planned_legs(world: &World, profile: &Profile) -> Vec<PlannedLeg> {
    let e = world.robot.odometry_error.unwrap_or(profile.odometry.error_fraction);
    let errors = OdometryErrors::calibrated(e, profile.odometry.random_share);
    let region = CalibrationRegion::of_profile(profile);
    let mut from = Point2::from(world.robot.start.translation.vector);
    let mut legs = Vec::new();
    for leg in PriorMap::from_world(world).legs {
        let Some(landmark) = world.landmark(&leg.landmark) else { continue };
        let to = Point2::from(leg.pose.translation.vector);
        let length = (to - from).norm();
        let steps = (length / ELLIPSE_EVERY_M).floor() as usize;
        let ellipse_at = |p: Point2<f64>| {
            let cov = leg_covariance(&errors, from, p, Matrix2::zeros(), 0.0);
            let s = SigmaEllipse::of(&cov);
            (p, SigmaEllipse { major_m: K_95 * s.major_m, minor_m: K_95 * s.minor_m, angle: s.angle })
        };
        let mut ellipses: Vec<_> = (1..=steps)
            .map(|k| ellipse_at(from + (to - from) * (k as f64 * ELLIPSE_EVERY_M / length)))
            .collect();
        if length - steps as f64 * ELLIPSE_EVERY_M > 0.25 * ELLIPSE_EVERY_M {
            ellipses.push(ellipse_at(to));
        }
        let cov = leg_covariance(&errors, from, to, Matrix2::zeros(), 0.0);
        let zone = target_zone(&cov, K_95, &region, &LandmarkPose::from(landmark), to);
        legs.push(PlannedLeg { landmark: leg.landmark, from, to, ellipses, zone });
        from = to;
    }
    legs
}

const PLAN: RGBColor = RGBColor(90, 90, 90);
const ELLIPSE: RGBColor = RGBColor(255, 127, 14);
const ZONE: RGBColor = RGBColor(44, 160, 44);
const TRUTH: RGBColor = RGBColor(31, 119, 180);

/// Points round an ellipse centred at `c`.
fn ellipse_outline(c: Point2<f64>, e: &SigmaEllipse) -> Vec<(f64, f64)> {
    let (cos, sin) = (e.angle.cos(), e.angle.sin());
    (0..=48)
        .map(|k| {
            let t = k as f64 / 48.0 * std::f64::consts::TAU;
            let (u, v) = (e.major_m * t.cos(), e.minor_m * t.sin());
            (c.x + u * cos - v * sin, c.y + u * sin + v * cos)
        })
        .collect()
}

/// Draw fig. 6.1 into `path`: the world, the planned legs with their 95 % ellipses and target
/// zones, and the traced trial's true path and the estimate it navigated by.
pub fn plot(path: &Path, world: &World, profile: &Profile, trials: &[Trial]) -> Result<(), String> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    }
    let legs = planned_legs(world, profile);
    let traced = trials.iter().find(|t| !t.trace.is_empty());
    let (span_x, span_y) = (world.max.x - world.min.x, world.max.y - world.min.y);
    let map_w = 1000u32;
    let map_h = ((f64::from(map_w) * span_y / span_x.max(1e-9)) as u32).clamp(400, 1100) + 60;
    crate::plot::png(path, (map_w + crate::experiment::LEGEND_W, map_h), |root| {
        let (map, legend) = root.split_horizontally(map_w);
        let seed = traced.map_or(String::new(), |t| format!(", seed {}: {}", t.seed, t.report.outcome));
        let title = format!("hybrid plan — {}{seed}", world.name);
        let map = map.titled(&title, ("sans-serif", 22)).map_err(err)?;
        let mut chart = map_chart(&map, world, 0.2)?;
        crate::experiment::draw_world(&mut chart, world, profile)?;
        for leg in &legs {
            chart
                .draw_series([PathElement::new([xy(leg.from), xy(leg.to)], PLAN.stroke_width(1))])
                .map_err(err)?;
            for (c, e) in &leg.ellipses {
                chart
                    .draw_series([PathElement::new(ellipse_outline(*c, e), ELLIPSE.stroke_width(1))])
                    .map_err(err)?;
            }
            let zone = SigmaEllipse { major_m: leg.zone.radius_m, minor_m: leg.zone.radius_m, angle: 0.0 };
            chart
                .draw_series([PathElement::new(ellipse_outline(leg.to, &zone), ZONE.stroke_width(3))])
                .map_err(err)?;
        }
        if let Some(t) = traced {
            let truth = t.trace.iter().map(|s| xy(s.true_position));
            chart.draw_series(LineSeries::new(truth, TRUTH.stroke_width(2))).map_err(err)?;
            let est: Vec<(f64, f64)> = t.trace.iter().map(|s| xy(s.believed_position)).collect();
            chart.draw_series(DashedLineSeries::new(est, 8, 5, TRUTH.stroke_width(1))).map_err(err)?;
        }
        use crate::experiment::Mark;
        let mut entries = vec![
            ("planned legs".to_owned(), Mark::Thin(PLAN)),
            ("95 % dead-reckoning ellipse".to_owned(), Mark::Thin(ELLIPSE)),
            ("target zone".to_owned(), Mark::Line(ZONE)),
        ];
        if traced.is_some() {
            entries.push(("true path".to_owned(), Mark::Line(TRUTH)));
            entries.push(("pose estimate".to_owned(), Mark::Dashed(TRUTH)));
        }
        entries.push(("known obstacle".to_owned(), Mark::Filled(crate::plot::KNOWN)));
        crate::experiment::draw_legend(&legend, &entries)
    })
}

/// The planned legs for people: length, 95 % uncertainty at the end and the target zone.
pub fn legs_text(legs: &[PlannedLeg]) -> String {
    let mut rows = vec![
        ["leg", "to", "length m", "95% unc m", "zone m", "calibratable"]
            .iter()
            .map(|s| (*s).to_owned())
            .collect(),
    ];
    for (k, l) in legs.iter().enumerate() {
        rows.push(vec![
            (k + 1).to_string(),
            l.landmark.clone(),
            format!("{:.2}", (l.to - l.from).norm()),
            format!("{:.2}", l.zone.uncertainty_m),
            format!("{:.2}", l.zone.radius_m),
            if l.zone.calibratable { "yes" } else { "no: needs a landmark between" }.to_owned(),
        ]);
    }
    aligned(&rows, "rlrrrl")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trial(seed: u64, outcome: &'static str, err_m: f64, head_deg: f64, contacts: u32) -> Trial {
        let report = RunReport {
            outcome,
            seed,
            collisions: contacts,
            calibrations: 3,
            sim_time_s: 100.0 + seed as f64,
            final_position_error_m: Some(err_m),
            final_heading_error_deg: Some(head_deg),
            ..RunReport::default()
        };
        Trial { seed, report, trace: Vec::new() }
    }

    #[test]
    fn the_summary_takes_medians_and_the_worst_of_every_run_with_headings_unsigned() {
        let trials = [
            trial(0, "success", 0.01, -0.2, 0),
            trial(1, "success", 0.03, 0.4, 0),
            trial(2, "failure", 0.50, -3.0, 2),
        ];
        let s = summarize(&trials);
        assert_eq!((s.runs, s.successes, s.contact_runs, s.contacts), (3, 2, 1, 2));
        assert_eq!(s.median_final_position_error_m, Some(0.03));
        assert_eq!(s.max_final_position_error_m, Some(0.50));
        assert_eq!(s.median_final_heading_error_deg, Some(0.4));
        assert_eq!(s.max_final_heading_error_deg, Some(3.0));
        assert_eq!(s.median_time_s, Some(101.0));
        assert_eq!(s.failures.len(), 1);
        assert_eq!(s.failures[0].seed, 2);
        let text = table("w", &s);
        assert!(text.lines().nth(1).is_some_and(|l| l.starts_with("w ") && l.contains("50.0")), "{text}");
        // 2 of 3: Wilson's 95 % interval is 20.8–93.9 %.
        let [lo, hi] = s.success_ci95.unwrap();
        assert!((lo - 0.2077).abs() < 5e-4 && (hi - 0.9385).abs() < 5e-4, "{lo} {hi}");
        assert!(text.contains("21–94 %"), "{text}");
    }

    #[test]
    fn planned_legs_go_through_the_via_landmarks_and_their_ellipses_grow() {
        let world = crate::world_file::world_from_str(
            Path::new("worlds/l_corridor.yaml"),
            include_str!("../../worlds/l_corridor.yaml"),
        )
        .expect("l_corridor loads")
        .world;
        let profile = Profile::sparta();
        let legs = planned_legs(&world, &profile);
        assert_eq!(legs.iter().map(|l| l.landmark.as_str()).collect::<Vec<_>>(), ["L1", "L2"]);
        // Leg 1: from the start (1, 1.2) to L1's docking pose 1 m in front of (11.95, 1.2).
        assert!((legs[0].to - Point2::new(10.95, 1.2)).norm() < 1e-9);
        assert_eq!(legs[1].from, legs[0].to);
        for leg in &legs {
            let majors: Vec<f64> = leg.ellipses.iter().map(|(_, e)| e.major_m).collect();
            assert!(majors.windows(2).all(|w| w[0] < w[1]), "{majors:?}");
            // The zone is the end's 95 % uncertainty, or the calibration room if that is less.
            assert!(leg.zone.radius_m <= leg.zone.uncertainty_m + 1e-12);
            let last = leg.ellipses.last().expect("a leg of metres has ellipses");
            assert!((last.1.major_m - leg.zone.uncertainty_m).abs() < 1e-9);
        }
    }
}
