//! What leaves share besides blackboard values: sensor scans and maps, too large and too
//! structured for the blackboard. One per mission; leaves reach it through `TickCtx::shared`.

use nalgebra::Isometry2;

use crate::ans::SpeedLaw;
use sparta_drivers::Echo;
use sparta_drivers::geometry::{P2, V2};

use crate::fusion::infrared::IrEnvelope;
use crate::fusion::{Grid, MapBuilder, Scan, SensorModels};
use crate::hybrid::calibrate::LandmarkPose;
use crate::hybrid::zone::{CalibrationRegion, K_95, TargetZone, target_zone};
use crate::nav::PriorMap;
use crate::nav::costmap::OCCUPIED;
use crate::nav::movers::{Heard, Ping};

/// Mission-wide state the sensing and mapping leaves hand to each other.
#[derive(Default)]
pub struct Shared {
    /// The latest scan `sense` took, in the world frame of the robot's pose estimate.
    pub scan: Option<Scan>,
    /// Scans taken so far.
    pub scans_taken: u64,
    /// Scans integrated into the map so far.
    pub scans_fused: u64,
    /// The navigation map `fuse` builds.
    pub map: Option<MapBuilder>,
    /// What the robot knows before it moves (the world file), set by whoever starts the mission.
    pub prior: Option<PriorMap>,
    /// The speed law the last `assess` applied (reported in the run summary).
    pub speed_law: Option<SpeedLaw>,
    /// The correction `localize` has found for dead reckoning: the pose estimate is
    /// `pose_correction * odometry` (identity without `localize`).
    pub pose_correction: Isometry2<f64>,
    /// The standard deviation of the pose estimate's position, metres, when a localizer keeps
    /// one (`localize`); without, dead reckoning's e·(distance driven) stands for it.
    pub position_sd_m: Option<f64>,
    /// A position uncertainty, metres (1 σ), that what the robot senses says the estimate has at
    /// least: `navigate` sets it when the goal lies inside something sensed where the prior map
    /// has floor; `localize` widens its filter to it and clears it.
    pub pose_doubt_m: Option<f64>,
    /// The last self-calibration (`calibrate`), and how many there were.
    pub calibration: Option<Calibration>,
    pub calibrations: u32,
    /// The mission leg under way: an index into the prior map's `legs` (`next_leg` advances it).
    pub leg: usize,
    nav: Option<NavView>,
    /// Recent echoes nothing settled explains (see [`Shared::movers`]), with the scan number
    /// that heard them.
    movers: Vec<(Heard, u64)>,
    /// The lanes walkers were seen walking, for the whole mission.
    pub lanes: crate::nav::lanes::Lanes,
    /// The walkers a leaf that plans round them (`navigate`, `give_way`) took this cycle —
    /// position and velocity, in the pose estimate's frame, as it acted on them — for logs and
    /// for measuring the tracker against the truth. The simulator's run loop clears it before
    /// each cycle; elsewhere it holds the latest.
    pub walkers_seen: Vec<(P2, V2)>,
}

/// A self-calibration: the landmark, what the camera saw, and the pose it gave.
#[derive(Debug, Clone, PartialEq)]
pub struct Calibration {
    pub landmark: String,
    pub sighting: crate::hybrid::calibrate::Sighting,
    pub pose: Isometry2<f64>,
}

/// How many fused scans an echo of a mover is remembered.
const MOVER_MEMORY_SCANS: u64 = 4;
/// A cell occupied in the fused map for this many scans is settled: an echo from it is not a
/// mover's (a person moves on to new cells; a crate stays).
const SETTLED_SCANS: u64 = 12;
/// `since` of a cell that is not occupied.
const NOT_OCCUPIED: u64 = u64::MAX;
/// An echo arc passing this close to a prior obstacle or wall is explained by it, metres.
const EXPLAINED_WITHIN_M: f64 = 0.15;

/// The fused map with the prior burnt in, cached per fused scan.
struct NavView {
    scans_fused: u64,
    prior: Grid,
    /// Per cell, the scan from which the fused map has held it occupied.
    since: Vec<u64>,
    /// Per cell, whether a walker was tracked on it since then ([`Shared::mark_walked`]).
    walked: Vec<bool>,
    grid: Grid,
    /// The prior, with what settled (held occupied for [`SETTLED_SCANS`] or more, no walker
    /// tracked on it: a crate nobody mapped) at 1: what the robot knows of where it cannot see now.
    known: Grid,
}

/// Cells within this of 0.5 carry no evidence worth the name: never seen, or faded.
const UNSEEN: f64 = 0.05;
/// Points of an unexplained echo arc where the fused map holds at least this are where the
/// echo likely came from ([`Shared::movers`]).
const ARC_LIKELY: f64 = 0.6;

impl Shared {
    /// The pose estimate for an odometry pose: dead reckoning, corrected by what `localize` found.
    pub fn pose(&self, odometry: &Isometry2<f64>) -> Isometry2<f64> {
        self.pose_correction * odometry
    }

    /// The mission leg under way, when the prior map has a mission.
    pub fn current_leg(&self) -> Option<&crate::nav::Leg> {
        let legs = &self.prior.as_ref()?.legs;
        legs.get(self.leg.min(legs.len().checked_sub(1)?))
    }

    /// The 1 σ of the pose estimate's position, metres: `localize`'s when it keeps one, else dead
    /// reckoning's ([`dead_reckoning_sd`]).
    pub fn position_sd(&self, profile: &sparta_drivers::Profile, distance_driven_m: f64) -> f64 {
        self.position_sd_m.unwrap_or_else(|| dead_reckoning_sd(profile, distance_driven_m))
    }

    /// The target zone of the leg under way (SPEC §5, ch. 6) for a pose estimate whose position
    /// is uncertain by `sd` metres (1 σ): the circle round `leg_pose` holding the robot with 95 %
    /// confidence, no larger than the room round it from which the leg's landmark can be
    /// calibrated ([`crate::hybrid::zone::target_zone`]).
    pub fn leg_zone(&self, region: &CalibrationRegion, sd: f64) -> Option<TargetZone> {
        let leg = self.current_leg()?;
        let landmark = self.prior.as_ref()?.landmark(&leg.landmark)?;
        let cov = nalgebra::Matrix2::identity() * sd * sd;
        Some(target_zone(
            &cov,
            K_95,
            region,
            &LandmarkPose::from(landmark),
            P2::from(leg.pose.translation.vector),
        ))
    }

    /// Whether the leg under way is the mission's last (the one that docks); true without a
    /// mission.
    pub fn on_last_leg(&self) -> bool {
        self.prior.as_ref().is_none_or(|p| self.leg + 1 >= p.legs.len())
    }

    /// The map the robot navigates on: the fused map, with every cell the prior map marks (a
    /// known obstacle, or beyond the walls) at 1, every cell without evidence (never seen, or
    /// faded: within 0.05 of 0.5) at the prior's value (0 for open floor) — so that density and
    /// planning see known clutter before the sensors do, and unseen floor does not count as half
    /// an obstacle — and where the latest scan's echoes came from at 1. `None` before the first
    /// fuse. Recomputed only when a scan was fused since the last call; each recomputation also
    /// updates [`Shared::movers`].
    pub fn nav_map(&mut self) -> Option<&Grid> {
        let map = self.map.as_ref()?;
        let stale = self.nav.as_ref().is_none_or(|v| v.scans_fused != self.scans_fused);
        if stale {
            let fused = map.map();
            let stamp = self.scans_fused;
            let (prior, mut since, mut walked) = match self.nav.take() {
                Some(v) if v.prior.width == fused.width && v.prior.origin == fused.origin => {
                    (v.prior, v.since, v.walked)
                }
                _ => {
                    let prior = match &self.prior {
                        Some(p) => p.rasterize(&fused),
                        None => fused.like(0.0),
                    };
                    (prior, vec![NOT_OCCUPIED; fused.cells.len()], vec![false; fused.cells.len()])
                }
            };
            for ((t, w), &v) in since.iter_mut().zip(walked.iter_mut()).zip(&fused.cells) {
                *t = match (v >= OCCUPIED, *t) {
                    (false, _) => NOT_OCCUPIED,
                    (true, NOT_OCCUPIED) => stamp,
                    (true, t) => t,
                };
                if *t == NOT_OCCUPIED {
                    *w = false;
                }
            }
            // Settled: held occupied for a while, and no walker tracked on it meanwhile (a trail
            // held out of sight is not a crate).
            let settled = |k: usize| {
                since[k] != NOT_OCCUPIED && stamp.saturating_sub(since[k]) >= SETTLED_SCANS && !walked[k]
            };
            self.movers.retain(|(_, seen)| stamp.saturating_sub(*seen) < MOVER_MEMORY_SCANS);
            if let Some(scan) = &self.scan {
                for (ping, arc) in echo_arcs(scan, map.models(), fused.resolution) {
                    let explained = arc.iter().any(|&p| {
                        near_prior_obstacle(&prior, p, EXPLAINED_WITHIN_M)
                            || fused.cell_of(p).is_some_and(|(i, j)| settled(fused.index(i, j)))
                    });
                    if !explained {
                        // Where on the arc: where the fused map (earlier scans, other beams, other
                        // viewpoints) does not already show free floor — all of it when nothing
                        // narrows it.
                        let likely =
                            |p: &P2| fused.cell_of(*p).is_none_or(|(i, j)| fused.get(i, j) >= ARC_LIKELY);
                        let narrowed: Vec<P2> = arc.iter().copied().filter(likely).collect();
                        let points = if narrowed.is_empty() { arc } else { narrowed };
                        self.movers.push((Heard { ping, points }, stamp));
                    }
                }
            }
            let mut grid = fused;
            for (g, &q) in grid.cells.iter_mut().zip(&prior.cells) {
                if q >= 0.5 {
                    *g = 1.0;
                } else if (*g - 0.5).abs() < UNSEEN {
                    *g = q;
                }
            }
            if let Some(scan) = &self.scan {
                for p in
                    echo_points(scan, map.models()).chain(unexplained_ir_points(scan, map.models(), &grid))
                {
                    if let Some((i, j)) = grid.cell_of(p) {
                        grid.set(i, j, 1.0);
                    }
                }
            }
            let mut known = prior.clone();
            for (k, cell) in known.cells.iter_mut().enumerate() {
                if settled(k) {
                    *cell = 1.0;
                }
            }
            self.nav = Some(NavView { scans_fused: stamp, prior, since, walked, grid, known });
        }
        self.nav.as_ref().map(|v| &v.grid)
    }

    /// The navigation map as last built by [`Shared::nav_map`], without refreshing it (for logs
    /// and plots).
    pub fn last_nav_map(&self) -> Option<&Grid> {
        self.nav.as_ref().map(|v| &v.grid)
    }

    /// Points on the arcs of the last few scans' echoes that neither the prior map nor anything
    /// the map has held for a while explains: something that moved in (a person, a cart) or was
    /// just found — for a planner to give a wider berth. Refreshed with [`Shared::nav_map`].
    pub fn movers(&self) -> impl Iterator<Item = P2> + '_ {
        self.movers.iter().flat_map(|(h, _)| h.points.iter().copied())
    }

    /// The echoes behind [`Shared::movers`] heard in the latest scan only.
    pub fn new_movers(&self) -> impl Iterator<Item = &Heard> + '_ {
        let stamp = self.scans_fused;
        self.movers.iter().filter(move |(_, s)| *s == stamp).map(|(h, _)| h)
    }

    /// The walkers `tracker` follows at mission time `now` (position, velocity), those on a lane
    /// seen walked before turned to walk along it, and which were ([`crate::nav::lanes`]). First
    /// the lanes of the walkers it has followed long enough are remembered
    /// ([`crate::nav::lanes::Lanes::learn`]), as far along them as the prior map lets them go.
    pub fn walkers_on_lanes(
        &mut self,
        tracker: &crate::nav::movers::MoverTracker,
        now: f64,
    ) -> (Vec<(P2, V2)>, Vec<bool>) {
        self.nav_map();
        self.lanes.learn(tracker, now, self.nav.as_ref().map(|v| &v.prior));
        let mut walkers = tracker.walkers(now);
        let on_lane = self.lanes.steer(&mut walkers);
        (walkers, on_lane)
    }

    /// Mark the cells within `radius` of each of `points` (where walkers are tracked) as walked
    /// on: until the fused map sees them free again, they do not settle.
    pub fn mark_walked(&mut self, points: impl IntoIterator<Item = P2>, radius: f64) {
        let Some(v) = self.nav.as_mut() else { return };
        for p in points {
            for k in v.grid.cells_within(p, radius) {
                v.walked[k] = true;
            }
        }
    }

    /// [`Shared::nav_map`], the prior map rasterized on its cells (1 = known obstacle or beyond
    /// the walls), and that prior with what settled in the fused map (held occupied for
    /// [`SETTLED_SCANS`] with no walker tracked on it: a crate nobody mapped) burnt in.
    pub fn nav_prior_known(&mut self) -> Option<(&Grid, &Grid, &Grid)> {
        self.nav_map()?;
        self.nav.as_ref().map(|v| (&v.grid, &v.prior, &v.known))
    }
}

/// Dead reckoning's own 1 σ position uncertainty after `distance_driven_m`: e · the distance
/// (e, the profile's odometry error fraction).
pub fn dead_reckoning_sd(profile: &sparta_drivers::Profile, distance_driven_m: f64) -> f64 {
    profile.odometry.error_fraction * distance_driven_m.abs()
}

/// Every sonar echo of `scan` within the range limit, as what it measured.
fn pings<'a>(scan: &'a Scan, models: &'a SensorModels) -> impl Iterator<Item = Ping> + 'a {
    scan.sonar.iter().filter_map(move |r| match r.echo {
        Echo::Range(d) if d < models.sonar_max_range => {
            Some(Ping { origin: r.origin, heading: r.heading, half_angle: models.sonar_half_angle, range: d })
        }
        _ => None,
    })
}

/// Where every sonar echo of `scan` came from (the point on the beam's axis at its range): the
/// latest readings, marked occupied in the navigation map before fusion has gathered evidence
/// for them, so that an obstacle that just appeared — a person walking in — counts at once.
fn echo_points<'a>(scan: &'a Scan, models: &'a SensorModels) -> impl Iterator<Item = P2> + 'a {
    pings(scan, models).map(|p| p.axis_point())
}

/// Where an infrared detector of `scan` sees something that nothing in `grid` explains (no
/// occupied cell in its envelope): the far half of its axis, R_ir/2 to R_ir, points a cell
/// apart. Sonar misses a surface it meets obliquely (a wedge's face); the detector does not, and
/// what it sees is within R_ir — the near half is mostly inside the robot.
fn unexplained_ir_points(scan: &Scan, models: &SensorModels, grid: &Grid) -> Vec<P2> {
    let mut out = Vec::new();
    for r in scan.ir.iter().filter(|r| r.seen) {
        let envelope = IrEnvelope::new(r, models);
        let explained = envelope.sector.spans(grid).any(|(j, cols)| {
            cols.into_iter().any(|i| envelope.covers(grid.center(i, j)) && grid.get(i, j) >= OCCUPIED)
        });
        if !explained {
            let n = ((0.5 * models.ir_range) / grid.resolution).ceil().max(1.0) as usize;
            let axis = V2::new(r.heading.cos(), r.heading.sin());
            out.extend(
                (0..=n).map(|k| r.origin + axis * models.ir_range * (0.5 + 0.5 * k as f64 / n as f64)),
            );
        }
    }
    out
}

/// Every sonar echo of `scan`, with its arc at its range across the beam (ZONE1 of SPEC §2) as
/// points about `step` apart: somewhere on it is what echoed.
fn echo_arcs(scan: &Scan, models: &SensorModels, step: f64) -> Vec<(Ping, Vec<P2>)> {
    pings(scan, models)
        .map(|p| {
            let (half, d) = (p.half_angle, p.range);
            let n = ((2.0 * half * d) / step).ceil().max(1.0) as usize;
            let arc = (0..=n)
                .map(|k| {
                    let a = p.heading - half + 2.0 * half * k as f64 / n as f64;
                    p.origin + V2::new(a.cos(), a.sin()) * d
                })
                .collect();
            (p, arc)
        })
        .collect()
}

/// Whether a cell of `prior` within `radius` of `p` is a known obstacle or beyond the walls.
fn near_prior_obstacle(prior: &Grid, p: P2, radius: f64) -> bool {
    let (is, js) = prior.window(p, radius);
    js.into_iter()
        .any(|j| is.clone().any(|i| prior.get(i, j) >= 0.5 && (prior.center(i, j) - p).norm() <= radius))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nav::Leg;
    use sparta_drivers::world::{Landmark, LandmarkGeometry};

    /// A mission of one leg, to a landmark at (5, 2) facing west, docking 1 m in front of it.
    fn one_leg() -> Shared {
        let landmark = Landmark {
            id: "G".into(),
            position: P2::new(5.0, 2.0),
            normal: std::f64::consts::PI,
            geometry: LandmarkGeometry::default(),
        };
        let leg = Leg { landmark: "G".into(), pose: landmark.docking_pose(1.0) };
        let prior = PriorMap {
            min: P2::new(0.0, 0.0),
            max: P2::new(6.0, 4.0),
            obstacles: vec![],
            landmarks: vec![landmark],
            mission: None,
            legs: vec![leg],
        };
        Shared { prior: Some(prior), ..Default::default() }
    }

    #[test]
    fn a_legs_target_zone_is_the_estimates_95_percent_circle_within_the_calibration_room() {
        // SPARTA's camera (f_y 600 px, 480 px high) fits the 0.25 m disk from 2·600·0.25/480 =
        // 0.625 m out to 4 m, up to 60° off the axis: 1 m out on the axis, the room round the
        // docking pose is min(4 − 1, 1 − 0.625, 1 · sin 60°) = 0.375 m.
        let region = CalibrationRegion::of_profile(&sparta_drivers::Profile::sparta());
        let shared = one_leg();
        let sure = shared.leg_zone(&region, 0.05).unwrap();
        assert!((sure.radius_m - K_95 * 0.05).abs() < 1e-12 && sure.calibratable, "{sure:?}");
        assert!((sure.radius_m - 0.122387).abs() < 1e-6);
        let unsure = shared.leg_zone(&region, 0.5).unwrap();
        assert!((unsure.radius_m - 0.375).abs() < 1e-12 && !unsure.calibratable, "{unsure:?}");
        assert!(Shared::default().leg_zone(&region, 0.05).is_none(), "no mission, no zone");
    }
}
