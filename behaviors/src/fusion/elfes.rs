//! Elfes's sonar model (SPEC §2, eq. 2.1–2.6, Definition 2.1) and his four-step map update:
//! two arrays, the probability that a cell is empty (p_E) and that it is occupied (p_O).
//!
//! Reading of the dissertation's ch. 2.1 (its printed formulas are legible here):
//! - eq. 2.2 `E_r(δ) = 1 − ((δ − R_min)/(R − ε − R_min))²` for δ ∈ [R_min, R − ε], else 0;
//! - eq. 2.3 and 2.6 `E_a(θ) = O_a(θ) = 1 − (2θ/Ω)²` for θ ∈ [−Ω/2, Ω/2], else 0;
//! - eq. 2.5 `O_r(δ) = 1 − ((δ − R)/ε)²` for δ ∈ [R − ε, R + ε], else 0;
//! - eq. 2.1 `p_E = E_r · E_a`, eq. 2.4 `p_O = O_r · O_a`.
//!
//! δ is the distance from the sensor S to the point P and θ the angle of P off the beam axis as
//! seen from S. R is the reading, ε "the maximum sonar measurement error" — here δ of the zones
//! ([`SensorModels::zone_delta`]), so Elfes's occupied band is exactly ZONE1 — and Ω the beam's
//! full angle, 2 · [`SensorModels::sonar_half_angle`]. R_min, the sensor's minimum range, is not
//! in [`SensorModels`]; [`ElfesModel::from_models`] uses 0 (cells that close to a transducer lie
//! inside the robot) and it can be set. A reading with no echo (or at R_ut) has no occupied
//! band and its empty band runs to R_ut (R − ε := R_ut), as ZONE0 does.

use sparta_drivers::geometry::P2;

use super::grid::Grid;
use super::scan::{Scan, SensorModels, SonarReading};
use super::sonar::{Return, Sector};

/// The parameters of Elfes's model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ElfesModel {
    /// R_min: where the empty profile starts, metres.
    pub r_min: f64,
    /// ε: the maximum measurement error, half the occupied band, metres.
    pub epsilon: f64,
    /// Ω: the full beam angle, radians.
    pub omega: f64,
    /// R_ut: readings at or beyond it are "no echo", metres.
    pub r_ut: f64,
}

impl ElfesModel {
    /// The model for `models` (module doc): ε = δ, Ω = 2·(ω/2), R_min = 0.
    pub fn from_models(models: &SensorModels) -> Self {
        Self {
            r_min: 0.0,
            epsilon: models.zone_delta,
            omega: 2.0 * models.sonar_half_angle,
            r_ut: models.sonar_max_range,
        }
    }
}

/// Eq. 2.2 with the empty band ending at `far` (R − ε, or R_ut with no echo): `1 − ((δ −
/// R_min)/(far − R_min))²` for δ ∈ [R_min, far], else 0 (and 0 when the band is empty).
pub fn empty_range_profile(delta: f64, r_min: f64, far: f64) -> f64 {
    if far > r_min && (r_min..=far).contains(&delta) {
        let t = (delta - r_min) / (far - r_min);
        1.0 - t * t
    } else {
        0.0
    }
}

/// Eq. 2.5: `1 − ((δ − R)/ε)²` for δ ∈ [R − ε, R + ε], else 0.
pub fn occupied_range_profile(delta: f64, r: f64, epsilon: f64) -> f64 {
    if epsilon > 0.0 && (delta - r).abs() <= epsilon {
        let t = (delta - r) / epsilon;
        1.0 - t * t
    } else {
        0.0
    }
}

/// Eq. 2.3 (and 2.6, the same function): `1 − (2θ/Ω)²` for θ ∈ [−Ω/2, Ω/2], else 0.
pub fn angular_profile(theta: f64, omega: f64) -> f64 {
    if omega > 0.0 && theta.abs() <= 0.5 * omega {
        let t = 2.0 * theta / omega;
        1.0 - t * t
    } else {
        0.0
    }
}

/// One fired reading, ready to evaluate eq. 2.1 and 2.4 at many points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ElfesBeam {
    /// Every point with p_E or p_O above 0: the beam out to R + ε (R_ut with no echo).
    pub sector: Sector,
    /// Where the empty band ends: R − ε, or R_ut with no echo.
    empty_far: f64,
    /// The reading R, `None` with no echo (no occupied band).
    range: Option<f64>,
    model: ElfesModel,
}

impl ElfesBeam {
    /// The beam of `reading`; `None` when the sensor was not fired.
    pub fn new(reading: &SonarReading, model: &ElfesModel) -> Option<Self> {
        let (empty_far, range, reach) = match Return::of(reading.echo, model.r_ut)? {
            Return::Echo(r) => (r - model.epsilon, Some(r), r + model.epsilon),
            Return::NoEcho => (model.r_ut, None, model.r_ut),
        };
        let sector = Sector::new(reading.origin, reading.heading, 0.5 * model.omega, reach);
        Some(Self { sector, empty_far, range, model: *model })
    }

    /// (p_E, p_O) of eq. 2.1 and 2.4 at the offset `(dx, dy)` from the sensor.
    #[inline]
    pub fn at_offset(&self, dx: f64, dy: f64) -> (f64, f64) {
        let delta = (dx * dx + dy * dy).sqrt();
        let axis = self.sector.axis;
        let theta = (axis.x * dy - axis.y * dx).atan2(axis.x * dx + axis.y * dy);
        let a = angular_profile(theta, self.model.omega);
        if a == 0.0 {
            return (0.0, 0.0);
        }
        let e = empty_range_profile(delta, self.model.r_min, self.empty_far);
        let o = self.range.map_or(0.0, |r| occupied_range_profile(delta, r, self.model.epsilon));
        (e * a, o * a)
    }

    /// (p_E, p_O) at world point `p`.
    pub fn at(&self, p: P2) -> (f64, f64) {
        self.at_offset(p.x - self.sector.apex.x, p.y - self.sector.apex.y)
    }
}

/// Eq. 2.1 and 2.4 for one reading at point `p`: (p_E, p_O); (0, 0) for a sensor not fired.
pub fn elfes_reading(reading: &SonarReading, p: P2, model: &ElfesModel) -> (f64, f64) {
    ElfesBeam::new(reading, model).map_or((0.0, 0.0), |b| b.at(p))
}

/// Step 4, thresholding "by comparing the strengths of the empty and occupied values", as a
/// value in [0, 1]: the stronger of the two decides the side of 0.5 and its strength the
/// distance from it — `0.5 + 0.5·p_O` when p_O > p_E, `0.5 − 0.5·p_E` when p_E > p_O, 0.5 on a
/// tie (no evidence). A graded value rather than {0, 0.5, 1}, so that the map can be
/// thresholded by δ like the others (Def. 3.2) and [f ≥ 0.5] is Elfes's own comparison.
pub fn threshold(p_empty: f64, p_occupied: f64) -> f64 {
    if p_occupied > p_empty {
        0.5 + 0.5 * p_occupied
    } else if p_empty > p_occupied {
        0.5 - 0.5 * p_empty
    } else {
        0.5
    }
}

/// `p ← p + q − p·q`: Elfes's superposition of two certainties.
#[inline]
pub fn superpose(p: f64, q: f64) -> f64 {
    p + q - p * q
}

/// Elfes's two arrays and his four-step update (SPEC §2).
#[derive(Debug, Clone, PartialEq)]
pub struct ElfesMap {
    /// p_E per cell.
    pub p_empty: Grid,
    /// p_O per cell.
    pub p_occupied: Grid,
    pub model: ElfesModel,
    beams: Vec<ElfesBeam>,
}

impl ElfesMap {
    /// Step 1, initialisation: every cell unknown (p_E = p_O = 0, no evidence either way).
    pub fn new(like: &Grid, model: ElfesModel) -> Self {
        Self { p_empty: like.like(0.0), p_occupied: like.like(0.0), model, beams: Vec::new() }
    }

    /// Steps 2 and 3 for one scan, the map of earlier scans carried over ("the map from the
    /// last sonar scanning will be updated according to current sonar data"):
    /// 2. for every reading, `p_E(cell) ← p_E(cell) + p_E(reading) − p_E(cell)·p_E(reading)`;
    /// 3. then for every reading, `p_O(reading) ← p_O(reading)·(1 − p_E(cell))` and
    ///    `p_O(cell) ← p_O(cell) + p_O(reading) − p_O(cell)·p_O(reading)`.
    ///
    /// Step 2 runs over the whole scan before step 3, so an arc is weakened by the empty evidence
    /// of every beam of the scan. Both arrays only grow: Elfes's update never forgets, so a cell
    /// a moving obstacle has left keeps its p_O (it can only be outweighed by p_E).
    pub fn update(&mut self, scan: &Scan) {
        self.beams.clear();
        self.beams.extend(scan.sonar.iter().filter_map(|r| ElfesBeam::new(r, &self.model)));
        for step in [Step::Empty, Step::Occupied] {
            for beam in &self.beams {
                let (origin, res, width) = (self.p_empty.origin, self.p_empty.resolution, self.p_empty.width);
                for (j, cols) in beam.sector.spans(&self.p_empty) {
                    let dy = origin.y + (j as f64 + 0.5) * res - beam.sector.apex.y;
                    for i in cols {
                        let dx = origin.x + (i as f64 + 0.5) * res - beam.sector.apex.x;
                        let (pe, po) = beam.at_offset(dx, dy);
                        let k = j * width + i;
                        match step {
                            Step::Empty if pe > 0.0 => {
                                self.p_empty.cells[k] = superpose(self.p_empty.cells[k], pe);
                            }
                            Step::Occupied if po > 0.0 => {
                                let weakened = po * (1.0 - self.p_empty.cells[k]);
                                self.p_occupied.cells[k] = superpose(self.p_occupied.cells[k], weakened);
                            }
                            _ => {}
                        }
                    }
                }
            }
        }
    }

    /// Step 4: the map, each cell [`threshold`] of its p_E and p_O.
    pub fn map(&self) -> Grid {
        let mut out = self.p_empty.like(0.5);
        for (o, (&e, &p)) in out.cells.iter_mut().zip(self.p_empty.cells.iter().zip(&self.p_occupied.cells)) {
            *o = threshold(e, p);
        }
        out
    }
}

#[derive(Clone, Copy)]
enum Step {
    Empty,
    Occupied,
}

#[cfg(test)]
mod tests {
    use sparta_drivers::Echo;

    use super::*;
    use crate::fusion::sonar::tests::{models, sonar_at_origin};

    fn model() -> ElfesModel {
        ElfesModel::from_models(&models())
    }

    #[test]
    fn profiles_by_hand() {
        // R = 2, ε = 0.05, R_min = 0: empty band [0, 1.95].
        assert_eq!(empty_range_profile(0.0, 0.0, 1.95), 1.0);
        assert!((empty_range_profile(0.975, 0.0, 1.95) - 0.75).abs() < 1e-12);
        assert_eq!(empty_range_profile(1.95, 0.0, 1.95), 0.0);
        assert_eq!(empty_range_profile(1.96, 0.0, 1.95), 0.0);
        assert_eq!(occupied_range_profile(2.0, 2.0, 0.05), 1.0);
        assert!((occupied_range_profile(2.025, 2.0, 0.05) - 0.75).abs() < 1e-12);
        assert_eq!(occupied_range_profile(2.06, 2.0, 0.05), 0.0);
        let omega = 25f64.to_radians();
        assert_eq!(angular_profile(0.0, omega), 1.0);
        assert!((angular_profile(omega / 4.0, omega) - 0.75).abs() < 1e-12);
        assert_eq!(angular_profile(omega, omega), 0.0);
    }

    #[test]
    fn reading_gives_empty_before_and_occupied_at_the_range() {
        let m = model();
        let s = sonar_at_origin(Echo::Range(2.0));
        let (pe, po) = elfes_reading(&s, P2::new(0.975, 0.0), &m);
        assert!((pe - 0.75).abs() < 1e-12 && po == 0.0);
        let (pe, po) = elfes_reading(&s, P2::new(2.0, 0.0), &m);
        assert!(pe == 0.0 && po == 1.0);
        let off = 6.25f64.to_radians();
        let (_, po) = elfes_reading(&s, P2::new(2.0 * off.cos(), 2.0 * off.sin()), &m);
        assert!((po - 0.75).abs() < 1e-9);
        let none = sonar_at_origin(Echo::None);
        let (pe, po) = elfes_reading(&none, P2::new(1.7, 0.0), &m);
        assert!((pe - 0.75).abs() < 1e-12 && po == 0.0);
        assert_eq!(elfes_reading(&sonar_at_origin(Echo::NotFired), P2::new(1.0, 0.0), &m), (0.0, 0.0));
    }

    #[test]
    fn superposition_weakening_and_threshold() {
        assert!((superpose(0.5, 0.5) - 0.75).abs() < 1e-15);
        assert_eq!(threshold(0.2, 0.6), 0.8);
        assert_eq!(threshold(0.6, 0.2), 0.2);
        assert_eq!(threshold(0.0, 0.0), 0.5);
    }

    #[test]
    fn four_steps_on_a_grid() {
        let m = model();
        let grid = Grid::new(P2::new(0.0, -0.5), 0.05, 60, 20, 0.5);
        let mut map = ElfesMap::new(&grid, m);
        assert!(map.map().cells.iter().all(|&v| v == 0.5));
        let scan = Scan { sonar: vec![sonar_at_origin(Echo::Range(2.0))], ir: vec![] };
        map.update(&scan);
        let (i, j) = grid.cell_of(P2::new(1.0, 0.01)).unwrap();
        let k = grid.index(i, j);
        let pe1 = map.p_empty.cells[k];
        assert!(pe1 > 0.5);
        map.update(&scan);
        assert!((map.p_empty.cells[k] - superpose(pe1, pe1)).abs() < 1e-12);
        assert!(map.map().get(i, j) < 0.5);
        let (i, j) = grid.cell_of(P2::new(2.01, 0.01)).unwrap();
        assert!(map.map().get(i, j) > 0.5);
    }

    #[test]
    fn occupied_evidence_is_weakened_by_empty_evidence_of_the_same_scan() {
        let m = model();
        let grid = Grid::new(P2::new(-0.5, -0.5), 0.05, 60, 40, 0.5);
        // A long beam along +x sees the cell at x ≈ 1 as empty; a second beam from (1, −0.5)
        // looking up reads 0.51 m, putting its arc on the same cell.
        let long = sonar_at_origin(Echo::Range(2.0));
        let up = SonarReading {
            origin: P2::new(1.025, -0.485),
            heading: std::f64::consts::FRAC_PI_2,
            echo: Echo::Range(0.51),
        };
        let cell = grid.cell_of(P2::new(1.01, 0.01)).unwrap();
        let k = grid.index(cell.0, cell.1);
        let mut alone = ElfesMap::new(&grid, m);
        alone.update(&Scan { sonar: vec![up], ir: vec![] });
        let mut both = ElfesMap::new(&grid, m);
        both.update(&Scan { sonar: vec![up, long], ir: vec![] });
        let pe = both.p_empty.cells[k];
        assert!(pe > 0.0);
        assert!((both.p_occupied.cells[k] - alone.p_occupied.cells[k] * (1.0 - pe)).abs() < 1e-12);
    }
}
