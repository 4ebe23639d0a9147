//! `sparta map-eval`: scan a world from given poses, build the map with each method, and score
//! it against ground truth — the SSD surface (eq. 3.4), the match index over a sweep of
//! thresholds (eq. 3.5), the threshold of the maximal averaged index (§3.4), and, beyond the
//! dissertation, ROC AUC, Brier score and a held-out threshold choice.
//!
//! A view is one scan position. At each view the robot stands still and turns its turntable
//! through `pan_steps` positions spread over one sonar spacing (45° for the 8-sonar ring), firing
//! every sonar and infrared detector at each, so the ring's gaps are covered; the scans are taken
//! from the true pose (map-eval judges the sensor models, not odometry). The region R_msi of a
//! view is what its sensors could observe ([`observable_region`]).

use std::path::Path;

use nalgebra::{Isometry2, Vector2};
use sparta_behaviors::fusion::quality::{self, HeldOut, Region};
use sparta_behaviors::fusion::{Grid, MapBuilder, Method, Scan, SensorModels};
use sparta_drivers::sim::Sim;
use sparta_drivers::{InfraredArray, PanUnit, Profile, SonarRing, World};

/// Side of the SSD window (eq. 3.4).
pub const WINDOW: usize = 3;

/// What to evaluate.
#[derive(Debug, Clone)]
pub struct EvalOptions {
    pub methods: Vec<Method>,
    /// Views: x, y (m), heading (rad).
    pub views: Vec<(f64, f64, f64)>,
    pub pan_steps: usize,
    pub seed: u64,
    pub resolution: f64,
}

/// One method's scores.
#[derive(Debug, Clone, serde::Serialize)]
pub struct MethodResult {
    pub method: &'static str,
    pub best_threshold: f64,
    /// At the best threshold, averaged over the views.
    pub match_index: f64,
    /// [[threshold, averaged match index], ...].
    pub curve: Vec<[f64; 2]>,
    /// Area under the ROC curve, averaged over the views (threshold-free).
    pub roc_auc: Option<f64>,
    /// Mean squared error of the map's probabilities against ground truth, averaged over views.
    pub brier: f64,
    /// Threshold chosen on the even-numbered views, index reported on the odd-numbered ones.
    pub held_out: Option<HeldOutJson>,
    /// Match index at the best threshold, per view.
    pub per_view: Vec<f64>,
}

/// [`HeldOut`] for JSON.
#[derive(Debug, Clone, serde::Serialize)]
pub struct HeldOutJson {
    pub threshold: f64,
    pub fit_index: f64,
    pub held_out_index: f64,
    pub fit_views: Vec<usize>,
}

/// The scans of one view.
pub fn view_scans(
    world: &World,
    profile: &Profile,
    view: (f64, f64, f64),
    pan_steps: usize,
    seed: u64,
) -> Vec<Scan> {
    let mut w = world.clone();
    w.robot.start = Isometry2::new(Vector2::new(view.0, view.1), view.2);
    let mut sim = Sim::new(w, profile.clone(), seed);
    let pose = sim.true_pose();
    let spacing = std::f64::consts::TAU / profile.sonar.count.max(1) as f64;
    let steps = pan_steps.max(1);
    let mut scans = Vec::with_capacity(steps);
    for k in 0..steps {
        let pan = spacing * k as f64 / steps as f64;
        let _ = PanUnit::command(&mut sim, pan);
        // Let the turntable arrive (its rate limit), then read where it is.
        sim.advance(spacing / profile.pan.max_rate_radps.max(1e-3) + 0.05);
        let pan_now = PanUnit::angle(&mut sim).unwrap_or(pan);
        let mask = |n: usize| if n >= 32 { u32::MAX } else { (1u32 << n) - 1 };
        let echoes = SonarRing::fire(&mut sim, mask(profile.sonar.count)).unwrap_or_default();
        let seen = InfraredArray::fire(&mut sim, mask(profile.ir.count)).unwrap_or_default();
        scans.push(Scan::from_readings(profile, &pose, pan_now, &echoes, &seen));
    }
    scans
}

/// A view that the robot cannot stand at: inside or touching an obstacle, or outside the bounds.
pub fn bad_view(world: &World, profile: &Profile, view: (f64, f64, f64)) -> Option<String> {
    let mut w = world.clone();
    w.robot.start = Isometry2::new(Vector2::new(view.0, view.1), view.2);
    w.problems(profile.drive.robot_radius_m, f64::INFINITY)
        .into_iter()
        .find(|p| p.item == sparta_drivers::world::Item::RobotStart)
        .map(|p| p.message)
}

/// R_msi of one view: the cells within `range` of the view whose centre the sensors could see —
/// a clear line of sight up to and including the first surface (the cell a surface runs through
/// counts). Obstacle interiors and whatever lies behind a surface are not judged: no sensor can
/// say anything about them.
pub fn observable_region(world: &World, grid: &Grid, view: (f64, f64, f64), range: f64) -> Region {
    let scene = sparta_drivers::sim::Scene::at(world, 0.0);
    let v = nalgebra::Point2::new(view.0, view.1);
    let slack = 1.5 * grid.resolution;
    Region::from_fn(grid, |i, j| {
        let c = grid.center(i, j);
        let d = (c - v).norm();
        if d > range {
            return false;
        }
        if d < 1e-9 {
            return true;
        }
        match scene.ray(v, (c - v) / d) {
            Some((hit, _)) => hit.distance >= d - slack,
            None => true,
        }
    })
}

/// `k` views spread over the free space of `world`: candidates on a 1 m lattice where the robot
/// fits with 0.3 m to spare, headings turning by 90° from one to the next, taken evenly from the
/// candidate list (deterministic).
pub fn spread_views(world: &World, profile: &Profile, k: usize) -> Vec<(f64, f64, f64)> {
    let scene = sparta_drivers::sim::Scene::at(world, 0.0);
    let mut candidates = vec![];
    let mut y = world.min.y + 0.5;
    while y < world.max.y {
        let mut x = world.min.x + 0.5;
        while x < world.max.x {
            if scene.clearance(nalgebra::Point2::new(x, y)) >= profile.drive.robot_radius_m + 0.3 {
                candidates.push((x, y));
            }
            x += 1.0;
        }
        y += 1.0;
    }
    if candidates.is_empty() || k == 0 {
        return vec![];
    }
    (0..k)
        .map(|i| {
            let (x, y) = candidates[(i * candidates.len()) / k + candidates.len() / (2 * k)];
            (x, y, (i as f64) * std::f64::consts::FRAC_PI_2)
        })
        .collect()
}

/// Everything one evaluation computed, for reports and plots.
pub struct Evaluation {
    pub results: Vec<MethodResult>,
    /// The SSD surface of the first method at its best threshold, first view: (grid, region).
    pub surface: Option<(Grid, Region)>,
}

/// Evaluate every method on every view.
pub fn evaluate(world: &World, profile: &Profile, opts: &EvalOptions) -> Evaluation {
    let blank = Grid::covering(world.min, world.max, opts.resolution, 0.5);
    let truth = quality::ground_truth(world, &blank);
    let models = SensorModels::from_profile(profile, opts.resolution);
    let thresholds = quality::default_thresholds();
    let views: Vec<(Vec<Scan>, Region)> = opts
        .views
        .iter()
        .map(|&v| {
            let scans = view_scans(world, profile, v, opts.pan_steps, opts.seed);
            let region = observable_region(world, &blank, v, profile.sonar.max_range_m);
            (scans, region)
        })
        .collect();
    let mut results = vec![];
    let mut surface = None;
    for &method in &opts.methods {
        let maps: Vec<Grid> = views
            .iter()
            .map(|(scans, _)| {
                let mut b = MapBuilder::new(method, blank.clone(), models);
                for s in scans {
                    b.integrate(s);
                }
                b.map()
            })
            .collect();
        let curves: Vec<Vec<(f64, f64)>> = maps
            .iter()
            .zip(&views)
            .map(|(m, (_, region))| quality::index_curve(m, &truth, region, WINDOW, &thresholds))
            .collect();
        let curve = quality::average_curves(&curves);
        let (best, index) = quality::best_threshold(&curve);
        let per_view: Vec<f64> = curves
            .iter()
            .map(|c| c.iter().find(|(t, _)| (*t - best).abs() < 1e-12).map_or(f64::NAN, |x| x.1))
            .collect();
        let aucs: Vec<f64> =
            maps.iter().zip(&views).filter_map(|(m, (_, r))| quality::roc_auc(m, &truth, r)).collect();
        let roc_auc = (!aucs.is_empty()).then(|| aucs.iter().sum::<f64>() / aucs.len() as f64);
        let brier = maps.iter().zip(&views).map(|(m, (_, r))| quality::brier(m, &truth, r)).sum::<f64>()
            / views.len().max(1) as f64;
        let held_out = (views.len() >= 2).then(|| {
            let fit: Vec<usize> = (0..views.len()).step_by(2).collect();
            let HeldOut { threshold, fit_index, held_out_index } = quality::held_out(&curves, &fit);
            HeldOutJson { threshold, fit_index, held_out_index, fit_views: fit }
        });
        if surface.is_none()
            && let (Some(m), Some((_, region))) = (maps.first(), views.first())
        {
            let binary = quality::binary_map(m, best);
            surface = Some((quality::ssd_grid(&binary, &truth, region, WINDOW, f64::NAN), region.clone()));
        }
        results.push(MethodResult {
            method: method.as_str(),
            best_threshold: best,
            match_index: index,
            curve: curve.iter().map(|&(t, i)| [t, i]).collect(),
            roc_auc,
            brier,
            held_out,
            per_view,
        });
    }
    Evaluation { results, surface }
}

/// Draw the averaged match-index curves of every method (fig. 3.8) and the first method's SSD
/// surface (fig. 3.7) into `path`.
pub fn plot(path: &Path, eval: &Evaluation, world_name: &str) -> Result<(), String> {
    let curves: Vec<(String, Vec<(f64, f64)>)> = eval
        .results
        .iter()
        .map(|r| {
            (
                format!("{} (δ={:.2}, I={:.3})", r.method, r.best_threshold, r.match_index),
                r.curve.iter().map(|p| (p[0], p[1])).collect(),
            )
        })
        .collect();
    let series: Vec<crate::plot::Series<'_>> =
        curves.iter().map(|(n, p)| crate::plot::Series { name: n, points: p }).collect();
    let values: Vec<Option<f64>>;
    let title;
    let heat = match (&eval.surface, eval.results.first()) {
        (Some((g, _)), Some(r)) => {
            values = g.cells.iter().map(|v| v.is_finite().then_some(*v)).collect();
            title = format!("SSD surface ε, {} at δ={:.2}, view 1", r.method, r.best_threshold);
            Some(crate::plot::HeatMap { title: &title, width: g.width, height: g.height, values: &values })
        }
        _ => None,
    };
    crate::plot::chart_png(
        path,
        &format!("match index vs threshold — {world_name}"),
        "threshold δ",
        "averaged match index I",
        &series,
        heat.as_ref(),
    )
}
