//! The five map-construction methods, one name each, behind one builder, so that every method can
//! be scored on the same scans (SPEC §2: the Match Index "to test different map construction
//! algorithms"), and the fixed workload the fusion benchmarks run.
//!
//! How they differ:
//! - `sonar`: eq. 3.1 alone ([`sonar_map_into`]); within a scan overlapping beams keep the more
//!   decided value; scans accumulate by eq. 2.7 in clamped log-odds ([`LogOddsMap`]).
//! - `ut-ir`: Table 3.1 (sonar zones confirmed or cleared by infrared) and the 3×3 mask
//!   ([`UtIr`]); scans accumulate by eq. 2.7 as for `sonar`.
//! - `elfes`: Elfes's profiles (eq. 2.1–2.6) and his own four-step update ([`ElfesMap`]):
//!   superposition `p + q − pq` that never forgets, thresholded by comparing p_E with p_O.
//! - `bayes`: Moravec's Bayesian certainty grid: Elfes's profiles as probabilities, every
//!   *reading* (not every scan) an independent source of eq. 2.7 ([`bayes_update`]) — it
//!   differs from `sonar` in the sensor model (quadratic Elfes bands ε wide instead of eq. 3.1's
//!   λ-sharp peak) and in how overlapping beams combine (multiplied odds instead of the more
//!   decided value).
//! - `himm`: Borenstein and Koren's histogram ([`Himm`]): only axis cells, counts 0–15, read as
//!   count / 15.

use std::fmt;

use sparta_drivers::Profile;
use sparta_drivers::geometry::{Circle, P2, Polygon, Shape, V2};
use sparta_drivers::hal::Echo;
use sparta_drivers::sim::Scene;
use sparta_drivers::sim::infrared::ir_detect;
use sparta_drivers::sim::sonar::sonar_true_range;

use super::bayes::{LogOddsMap, bayes_update};
use super::elfes::{ElfesMap, ElfesModel};
use super::grid::Grid;
use super::himm::Himm;
use super::integrate::UtIr;
use super::scan::{IrReading, Scan, SensorModels, SonarReading};
use super::sonar::{Footprint, sonar_map_into};

/// A map-construction method (module doc).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Method {
    /// Eq. 3.1 per scan, scans accumulated by eq. 2.7.
    Sonar,
    /// Table 3.1 and the 3×3 mask per scan, scans accumulated by eq. 2.7.
    UtIr,
    /// Elfes's model and four-step update.
    Elfes,
    /// Elfes's model, each reading a source of eq. 2.7.
    Bayes,
    /// Borenstein and Koren's HIMM.
    Himm,
}

impl Method {
    /// Every method, in the order reports list them.
    pub const ALL: [Method; 5] = [Method::Sonar, Method::UtIr, Method::Elfes, Method::Bayes, Method::Himm];

    /// The method named `name` (`sonar`, `ut-ir`, `elfes`, `bayes`, `himm`).
    pub fn parse(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.as_str() == name)
    }

    /// The method's name, as [`Method::parse`] reads it.
    pub fn as_str(self) -> &'static str {
        match self {
            Method::Sonar => "sonar",
            Method::UtIr => "ut-ir",
            Method::Elfes => "elfes",
            Method::Bayes => "bayes",
            Method::Himm => "himm",
        }
    }
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A map under construction by one method: feed it scans, read the map.
#[derive(Debug, Clone)]
pub struct MapBuilder {
    method: Method,
    models: SensorModels,
    state: State,
}

#[derive(Debug, Clone)]
enum State {
    Sonar { per_scan: Grid, footprint: Footprint, acc: LogOddsMap },
    UtIr { integrator: Box<UtIr>, acc: LogOddsMap },
    Elfes(ElfesMap),
    Bayes { model: ElfesModel, acc: LogOddsMap },
    Himm(Himm),
}

impl MapBuilder {
    /// An empty map of `method` with the geometry of `blank` (its cell values are ignored: every
    /// method starts from "nothing known"), under sensor models `models`.
    pub fn new(method: Method, blank: Grid, models: SensorModels) -> Self {
        let like = &blank;
        let state = match method {
            Method::Sonar => State::Sonar {
                per_scan: like.like(0.5),
                footprint: Footprint::new(like.height),
                acc: LogOddsMap::new(like),
            },
            Method::UtIr => State::UtIr { integrator: Box::new(UtIr::new(like)), acc: LogOddsMap::new(like) },
            Method::Elfes => State::Elfes(ElfesMap::new(like, ElfesModel::from_models(&models))),
            Method::Bayes => {
                State::Bayes { model: ElfesModel::from_models(&models), acc: LogOddsMap::new(like) }
            }
            Method::Himm => State::Himm(Himm::new(like)),
        };
        Self { method, models, state }
    }

    /// The method this builder runs.
    pub fn method(&self) -> Method {
        self.method
    }

    /// The sensor models it was built with.
    pub fn models(&self) -> &SensorModels {
        &self.models
    }

    /// Fuse one scan into the map, by the method's rule (module doc).
    pub fn integrate(&mut self, scan: &Scan) {
        match &mut self.state {
            State::Sonar { per_scan, footprint, acc } => {
                sonar_map_into(per_scan, footprint, scan, &self.models);
                acc.update_footprint(per_scan, footprint);
            }
            State::UtIr { integrator, acc } => {
                let (per_scan, footprint) = integrator.integrate(scan, &self.models);
                acc.update_footprint(per_scan, footprint);
            }
            State::Elfes(map) => map.update(scan),
            State::Bayes { model, acc } => bayes_update(acc, scan, model),
            State::Himm(h) => h.update(scan, &self.models),
        }
    }

    /// Fade the evidence gathered so far towards unknown by `factor` per call (0–1; see
    /// [`LogOddsMap::fade`]). The log-odds methods (`sonar`, `ut-ir`, `bayes`) fade; Elfes's
    /// two-map combination and HIMM's certainty counts are left as they are.
    pub fn fade(&mut self, factor: f64) {
        match &mut self.state {
            State::Sonar { acc, .. } | State::UtIr { acc, .. } | State::Bayes { acc, .. } => acc.fade(factor),
            State::Elfes(_) | State::Himm(_) => {}
        }
    }

    /// The map so far: values in [0, 1], 0.5 unknown (HIMM has no unknown: count / 15).
    pub fn map(&self) -> Grid {
        match &self.state {
            State::Sonar { acc, .. } | State::UtIr { acc, .. } | State::Bayes { acc, .. } => {
                acc.probabilities()
            }
            State::Elfes(map) => map.map(),
            State::Himm(h) => h.map(),
        }
    }
}

/// The fusion benchmark's workload, shared by `cargo bench --bench fusion` and `sparta bench`:
/// a 10 × 8 m room with six obstacles (the camera benchmark's scene with a table, a shelf and a
/// pillar beside the robot), 0.05 m cells, and one
/// noise-free scan of the built-in SPARTA profile's 8 sonars and 8 infrared detectors from a
/// robot at (3.6, 3.2) heading 30°, read by the simulator's sensor models. Returns the empty map
/// (all 0.5), the scan and the sensor models.
pub fn bench_scan() -> (Grid, Scan, SensorModels) {
    let profile = Profile::sparta();
    let v = P2::new;
    let scene = Scene {
        walls: Polygon { vertices: vec![v(0.0, 0.0), v(10.0, 0.0), v(10.0, 8.0), v(0.0, 8.0)] },
        shapes: vec![
            Shape::Polygon(Polygon { vertices: vec![v(2.0, 2.0), v(3.0, 2.0), v(3.0, 3.0), v(2.0, 3.0)] }),
            Shape::Circle(Circle { center: v(5.0, 5.0), radius: 0.3 }),
            Shape::Polygon(Polygon { vertices: vec![v(6.0, 3.0), v(6.5, 3.0), v(6.5, 3.5)] }),
            Shape::Circle(Circle { center: v(4.3, 3.1), radius: 0.25 }),
            Shape::Polygon(Polygon { vertices: vec![v(5.6, 4.0), v(6.4, 4.0), v(6.4, 4.6), v(5.6, 4.6)] }),
            Shape::Polygon(Polygon { vertices: vec![v(1.5, 6.2), v(5.0, 6.2), v(5.0, 6.6), v(1.5, 6.6)] }),
        ],
    };
    let (centre, robot_heading) = (P2::new(3.6, 3.2), 30f64.to_radians());
    // Profile::sonar_mount without nalgebra's pose type: the ring turns with the robot.
    let mount = |angle: f64, ring_radius: f64| {
        let heading = robot_heading + angle;
        (centre + V2::new(heading.cos(), heading.sin()) * ring_radius, heading)
    };
    let s = &profile.sonar;
    let sonar = (0..s.count)
        .map(|i| {
            let (origin, heading) = mount(profile.sonar_angle(i), s.ring_radius_m);
            let echo = match sonar_true_range(&scene, origin, heading, s) {
                Some(d) if d <= s.max_range_m => Echo::Range(d.max(s.min_range_m)),
                _ => Echo::None,
            };
            SonarReading { origin, heading, echo }
        })
        .collect();
    let ir = (0..profile.ir.count)
        .map(|i| {
            let (origin, heading) = mount(profile.ir_angle(i), profile.ir.ring_radius_m);
            IrReading { origin, heading, seen: ir_detect(&scene, origin, heading, &profile.ir) }
        })
        .collect();
    let grid = Grid::covering(P2::new(0.0, 0.0), P2::new(10.0, 8.0), super::grid::DEFAULT_RESOLUTION_M, 0.5);
    let models = SensorModels::from_profile(&profile, grid.resolution);
    (grid, Scan { sonar, ir }, models)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn method_names_round_trip() {
        for m in Method::ALL {
            assert_eq!(Method::parse(m.as_str()), Some(m));
            assert_eq!(m.to_string(), m.as_str());
        }
        assert_eq!(Method::parse("ut-ir"), Some(Method::UtIr));
        assert_eq!(Method::parse("utir"), None);
        assert_eq!(Method::parse("Sonar"), None);
    }

    #[test]
    fn bench_scan_is_a_realistic_mix() {
        let (grid, scan, models) = bench_scan();
        assert_eq!((grid.width, grid.height), (200, 160));
        assert_eq!((scan.sonar.len(), scan.ir.len()), (8, 8));
        let echoes = scan.sonar.iter().filter(|r| matches!(r.echo, Echo::Range(_))).count();
        assert!(echoes >= 4, "{:?}", scan.sonar);
        assert!(scan.ir.iter().any(|r| r.seen) && scan.ir.iter().any(|r| !r.seen), "{:?}", scan.ir);
        assert_eq!(models.sonar_max_range, 3.4);
    }

    #[test]
    fn every_method_maps_into_the_unit_interval_and_they_differ() {
        let (grid, scan, models) = bench_scan();
        let maps: Vec<Grid> = Method::ALL
            .into_iter()
            .map(|m| {
                let mut b = MapBuilder::new(m, grid.clone(), models);
                assert_eq!(b.method(), m);
                for _ in 0..3 {
                    b.integrate(&scan);
                }
                b.map()
            })
            .collect();
        for (m, map) in Method::ALL.iter().zip(&maps) {
            assert!(map.cells.iter().all(|v| (0.0..=1.0).contains(v)), "{m}");
            assert!(map.cells.iter().any(|&v| v > 0.5), "{m} marks something occupied");
            assert!(map.cells.iter().any(|&v| v < 0.5), "{m} marks something empty");
        }
        for a in 0..maps.len() {
            for b in a + 1..maps.len() {
                assert_ne!(maps[a].cells, maps[b].cells, "{} = {}", Method::ALL[a], Method::ALL[b]);
            }
        }
    }

    #[test]
    fn the_robot_sees_the_wall_ahead_as_occupied_and_the_way_there_as_free() {
        let (grid, scan, models) = bench_scan();
        // A sonar hearing something between 1 and 3 m: its ZONE0 is free and the cell at the
        // reading occupied, whatever it hit.
        let (r0, r) = scan
            .sonar
            .iter()
            .find_map(|s| match s.echo {
                Echo::Range(r) if (1.0..3.0).contains(&r) => Some((*s, r)),
                _ => None,
            })
            .expect("a mid-range echo");
        let dir = V2::new(r0.heading.cos(), r0.heading.sin());
        for m in [Method::Sonar, Method::UtIr, Method::Elfes, Method::Bayes] {
            let mut b = MapBuilder::new(m, grid.clone(), models);
            b.integrate(&scan);
            b.integrate(&scan);
            let map = b.map();
            let at = |d: f64| {
                let (i, j) = map.cell_of(r0.origin + dir * d).unwrap();
                map.get(i, j)
            };
            assert!(at(0.5 * r) < 0.5, "{m}: free before the reading");
            assert!(at(r) > 0.5, "{m}: occupied at the reading ({})", at(r));
        }
    }
}
