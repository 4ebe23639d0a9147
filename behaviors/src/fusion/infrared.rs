//! The infrared inverse model (SPEC §2, eq. 3.2–3.3): a binary detector says O_j ∈ {0, 1} about
//! the narrow envelope around its axis out to R_ir, and nothing about anywhere else.

use sparta_drivers::geometry::P2;

use super::grid::Grid;
use super::scan::{IrReading, Scan, SensorModels};
use super::sonar::{Sector, combine_readings};

/// One infrared reading with its envelope precomputed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IrEnvelope {
    /// The ±δφ envelope around the axis, out to R_ir, with its apex at the detector.
    pub sector: Sector,
    /// O_j (eq. 3.2): a surface meets the envelope within R_ir.
    pub seen: bool,
}

impl IrEnvelope {
    /// The envelope of `reading` under `models`.
    pub fn new(reading: &IrReading, models: &SensorModels) -> Self {
        Self {
            sector: Sector::new(reading.origin, reading.heading, models.ir_half_angle, models.ir_range),
            seen: reading.seen,
        }
    }

    /// Whether `p` lies within the ±δφ envelope of the axis and within R_ir of the detector.
    #[inline]
    pub fn covers(&self, p: P2) -> bool {
        self.sector.contains(p)
    }

    /// O_j as a probability: 1 when seen, 0 when clear.
    #[inline]
    pub fn output(&self) -> f64 {
        if self.seen { 1.0 } else { 0.0 }
    }
}

/// Eq. 3.3: f_IR(p | O_j) = O_j when `p` lies within the ±δφ envelope of detector j's axis and
/// within R_ir of the detector, else 0.5. The envelope's apex is the detector itself (SPEC: "the
/// ±δφ envelope of the axis"), not the robot centre Table 3.1 measures aspect angles from.
pub fn ir_value(reading: &IrReading, p: P2, models: &SensorModels) -> f64 {
    let e = IrEnvelope::new(reading, models);
    if e.covers(p) { e.output() } else { 0.5 }
}

/// The per-scan infrared map of eq. 3.3 over every detector of `scan`, on a grid shaped like
/// `like`: O_j inside envelope j, 0.5 outside all of them. Where envelopes overlap,
/// [`combine_readings`] decides, so a clear detector (0) wins over one that sees (1): O_j = 0
/// says the whole envelope is free, O_j = 1 only that something lies somewhere along it.
pub fn ir_map(like: &Grid, scan: &Scan, models: &SensorModels) -> Grid {
    let mut out = like.like(0.5);
    for reading in &scan.ir {
        let e = IrEnvelope::new(reading, models);
        for (j, cols) in e.sector.spans(&out) {
            for i in cols {
                if e.covers(out.center(i, j)) {
                    let k = out.index(i, j);
                    out.cells[k] = combine_readings(out.cells[k], e.output());
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fusion::sonar::tests::models;

    fn detector(heading_deg: f64, seen: bool) -> IrReading {
        IrReading { origin: P2::new(0.0, 0.0), heading: heading_deg.to_radians(), seen }
    }

    fn polar(deg: f64, x: f64) -> P2 {
        let a = deg.to_radians();
        P2::new(x * a.cos(), x * a.sin())
    }

    #[test]
    fn detector_output_inside_the_envelope_unknown_outside() {
        let m = models();
        let seen = detector(30.0, true);
        assert_eq!(ir_value(&seen, polar(30.0, 0.5), &m), 1.0);
        assert_eq!(ir_value(&seen, polar(34.9, 0.79), &m), 1.0);
        assert_eq!(ir_value(&seen, polar(35.1, 0.5), &m), 0.5);
        assert_eq!(ir_value(&seen, polar(30.0, 0.81), &m), 0.5);
        assert_eq!(ir_value(&seen, polar(210.0, 0.3), &m), 0.5);
        let clear = detector(30.0, false);
        assert_eq!(ir_value(&clear, polar(26.0, 0.4), &m), 0.0);
    }

    #[test]
    fn ir_map_marks_each_envelope_and_clear_wins_an_overlap() {
        let m = models();
        let grid = Grid::new(P2::new(-1.0, -1.0), 0.05, 40, 40, 0.5);
        let scan =
            Scan { sonar: vec![], ir: vec![detector(0.0, true), detector(4.0, false), detector(90.0, true)] };
        let map = ir_map(&grid, &scan, &m);
        let at = |p: P2| {
            let (i, j) = map.cell_of(p).unwrap();
            map.get(i, j)
        };
        assert_eq!(at(polar(-3.0, 0.6)), 1.0);
        assert_eq!(at(polar(2.0, 0.6)), 0.0);
        assert_eq!(at(polar(90.0, 0.5)), 1.0);
        assert_eq!(at(polar(45.0, 0.5)), 0.5);
    }
}
