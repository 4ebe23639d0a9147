//! Class-2 integration of sonar and infrared (SPEC §2, Table 3.1 with its inner branch as SPEC
//! resolves it) and the 3×3 averaging mask of fig. 3.6(d): one per-scan map from one scan.
//!
//! [`UtIr`] keeps its buffers between scans and visits only the cells the beams reach, which is
//! what makes a scan cost tens of microseconds; [`ut_ir_map`] is the same as a plain function.

use sparta_drivers::geometry::P2;

use super::grid::Grid;
use super::infrared::IrEnvelope;
use super::scan::{Scan, SensorModels};
use super::sonar::{ColumnMap, Footprint, SonarBeam, Zone, combine_readings};

/// Table 3.1's value for a cell in ZONE1 of a sonar: O_j of the infrared detectors whose
/// envelope (within R_ir) contains `p`, or 1 ("sonar says occupied") when none does. When
/// several detectors cover `p` and disagree, the clear one wins (min over O_j; see
/// [`super::infrared::ir_map`] for why).
#[inline]
pub fn zone1_value(p: P2, envelopes: &[IrEnvelope]) -> f64 {
    let mut v: f64 = 1.0;
    for e in envelopes {
        if e.covers(p) {
            v = v.min(e.output());
        }
    }
    v
}

/// Table 3.1 at one cell centre `p`, before the mask: for each fired sonar covering `p`,
/// ZONE1 → [`zone1_value`], ZONE0 → 0, otherwise no opinion; the covering sonars' values
/// combine by [`combine_readings`] (Table 3.1 assumes one sonar covers each point; where beams
/// overlap the more decided value wins, a tie going to empty); no opinion at all → 0.5.
/// The reference implementation: [`UtIr`] computes the same over whole beams at once.
pub fn table_3_1_value(p: P2, scan: &Scan, models: &SensorModels) -> f64 {
    let envelopes: Vec<IrEnvelope> = scan.ir.iter().map(|r| IrEnvelope::new(r, models)).collect();
    let mut f = 0.5;
    for beam in scan.sonar.iter().filter_map(|r| SonarBeam::new(r, models)) {
        let v = match beam.zone(p) {
            Zone::Zone1 => zone1_value(p, &envelopes),
            Zone::Zone0 => 0.0,
            Zone::Unknown => continue,
        };
        f = combine_readings(f, v);
    }
    f
}

/// The 3×3 averaging mask of fig. 3.6(d) at cell (i, j) of `src`: the mean of the cell and its
/// neighbours inside the grid (8 at an edge, 4 at a corner → 6 and 4 cells averaged).
#[inline]
pub fn mask_3x3_at(src: &[f64], width: usize, height: usize, i: usize, j: usize) -> f64 {
    let (i0, i1) = (i.saturating_sub(1), (i + 2).min(width));
    let (j0, j1) = (j.saturating_sub(1), (j + 2).min(height));
    let mut sum = 0.0;
    for k in j0..j1 {
        let row = &src[k * width..k * width + width];
        for v in &row[i0..i1] {
            sum += v;
        }
    }
    sum / ((i1 - i0) * (j1 - j0)) as f64
}

/// The 3×3 averaging mask of fig. 3.6(d) over every cell of `src` ([`mask_3x3_at`]).
pub fn mask_3x3(src: &Grid) -> Grid {
    let mut out = src.like(0.5);
    for j in 0..src.height {
        for i in 0..src.width {
            out.cells[j * src.width + i] = mask_3x3_at(&src.cells, src.width, src.height, i, j);
        }
    }
    out
}

/// How far inside ZONE0 (metres, perpendicular to its boundary) a cell centre must lie to be
/// filled without a test: far above rounding (≈ 1e-15 m), far below a cell.
const INTERIOR_MARGIN_M: f64 = 1e-6;

/// Table 3.1's three values in half-units, the integrator's raw encoding: f = value / 2.
const EMPTY: u8 = 0;
const UNKNOWN: u8 = 1;
const OCCUPIED: u8 = 2;

/// `MEAN_OF_HALVES[count][n] = n / (2·count)`: the mean of `count` raw cells whose half-units
/// sum to n. Exactly what [`mask_3x3_at`] computes (both round the same real number once).
static MEAN_OF_HALVES: [[f64; 19]; 10] = {
    let mut t = [[0.0; 19]; 10];
    let mut count = 1;
    while count < 10 {
        let mut n = 0;
        while n < 19 {
            t[count][n] = n as f64 / (2 * count) as f64;
            n += 1;
        }
        count += 1;
    }
    t
};

/// The per-scan UT-IR integrator: Table 3.1 then the 3×3 mask, with its buffers kept between
/// scans so that a scan touches only the cells within reach of its readings.
///
/// Table 3.1's values are 0, 0.5 and 1, so the unmasked map is kept in half-units (one byte a
/// cell), where [`combine_readings`] reads: empty wins, else occupied, else unknown.
/// Invariants between calls: every raw cell is unknown; `out` is 0.5 outside `out_footprint`.
#[derive(Debug, Clone)]
pub struct UtIr {
    raw: Vec<u8>,
    raw_footprint: Footprint,
    out: Grid,
    out_footprint: Footprint,
    beams: Vec<SonarBeam>,
    envelopes: Vec<IrEnvelope>,
    /// Scratch for the separable mask: one row of column sums (half-units).
    column_sums: Vec<u8>,
}

impl UtIr {
    /// An integrator for maps shaped like `like`.
    pub fn new(like: &Grid) -> Self {
        Self {
            raw: vec![UNKNOWN; like.cells.len()],
            raw_footprint: Footprint::new(like.height),
            out: like.like(0.5),
            out_footprint: Footprint::new(like.height),
            beams: Vec::new(),
            envelopes: Vec::new(),
            column_sums: vec![0; like.width],
        }
    }

    /// Table 3.1 for every cell, then the 3×3 mask (fig. 3.6(d)): returns the per-scan map
    /// (0.5 where the scan says nothing) and the cells of it that may differ from 0.5. Equal,
    /// bit for bit, to [`table_3_1_value`] at every cell centre followed by [`mask_3x3`].
    ///
    /// Each fired sonar's beam is visited row by row over its chord, out to r + δ (R_ut with no
    /// echo): ZONE0 → 0, ZONE1 → [`zone1_value`], overlaps by [`combine_readings`]; cells no
    /// beam reaches are 0.5. The mask then runs over those cells grown by one.
    pub fn integrate(&mut self, scan: &Scan, models: &SensorModels) -> (&Grid, &Footprint) {
        for (j, cols) in self.out_footprint.rows() {
            self.out.cells[j * self.out.width..][cols].fill(0.5);
        }
        self.beams.clear();
        self.beams.extend(scan.sonar.iter().filter_map(|r| SonarBeam::new(r, models)));
        self.envelopes.clear();
        self.envelopes.extend(scan.ir.iter().map(|r| IrEnvelope::new(r, models)));

        let (width, height, res) = (self.out.width, self.out.height, self.out.resolution);
        let origin = self.out.origin;
        self.raw_footprint.clear();
        for beam in &self.beams {
            let apex = beam.sector.apex;
            let columns = ColumnMap::new(&self.out, apex);
            let zone0_radius = beam.zone0_radius();
            for (j, span) in beam.sector.spans(&self.out) {
                self.raw_footprint.add(j, span.clone());
                // As `Grid::center` computes it, so that the cells match `table_3_1_value`'s.
                let cy = origin.y + (j as f64 + 0.5) * res;
                let dy = cy - apex.y;
                // Cells strictly inside ZONE0 need no test; only those near the beam's edges and
                // its arc do.
                let inner = beam
                    .sector
                    .chord(dy, zone0_radius, -INTERIOR_MARGIN_M)
                    .map(|(lo, hi)| columns.covering(lo, hi))
                    .unwrap_or(span.start..span.start);
                let inner = inner.start.clamp(span.start, span.end)..inner.end.clamp(span.start, span.end);
                let row = &mut self.raw[j * width..j * width + width];
                row[inner.clone()].fill(EMPTY);
                for i in (span.start..inner.start).chain(inner.end.max(inner.start)..span.end) {
                    let cx = origin.x + (i as f64 + 0.5) * res;
                    let dx = cx - apex.x;
                    match beam.zone_offset(dx, dy, dx * dx + dy * dy) {
                        Zone::Zone0 => row[i] = EMPTY,
                        Zone::Zone1 => {
                            if zone1_value(P2::new(cx, cy), &self.envelopes) == 0.0 {
                                row[i] = EMPTY;
                            } else if row[i] != EMPTY {
                                row[i] = OCCUPIED;
                            }
                        }
                        Zone::Unknown => {}
                    }
                }
            }
        }

        self.raw_footprint.dilate_into(&mut self.out_footprint, width);
        for (j, cols) in self.out_footprint.rows() {
            // The mask is separable: sums down the (up to) three rows, then across three columns.
            let (k0, k1) = (j.saturating_sub(1), (j + 2).min(height));
            let (c0, c1) = (cols.start.saturating_sub(1), (cols.end + 1).min(width));
            let sums = &mut self.column_sums[c0..c1];
            sums.copy_from_slice(&self.raw[k0 * width + c0..k0 * width + c1]);
            for k in k0 + 1..k1 {
                for (s, v) in sums.iter_mut().zip(&self.raw[k * width + c0..k * width + c1]) {
                    *s += v;
                }
            }
            let sums = &self.column_sums;
            let out = &mut self.out.cells[j * width..j * width + width];
            let rows = k1 - k0;
            let edge = |i: usize| {
                let (l0, l1) = (i.saturating_sub(1), (i + 2).min(width));
                let n: u8 = sums[l0..l1].iter().sum();
                MEAN_OF_HALVES[rows * (l1 - l0)][n as usize]
            };
            let inner = cols.start.max(1)..cols.end.min(width - 1).max(cols.start.max(1));
            if cols.start < inner.start {
                out[cols.start] = edge(cols.start);
            }
            let means = &MEAN_OF_HALVES[rows * 3];
            for (o, w) in out[inner.clone()].iter_mut().zip(sums[inner.start - 1..].windows(3)) {
                *o = means[(w[0] + w[1] + w[2]) as usize];
            }
            if inner.end < cols.end {
                out[cols.end - 1] = edge(cols.end - 1);
            }
        }
        for (j, cols) in self.raw_footprint.rows() {
            self.raw[j * width..][cols].fill(UNKNOWN);
        }
        (&self.out, &self.out_footprint)
    }
}

/// The per-scan UT-IR map (Table 3.1, then the 3×3 mask of fig. 3.6(d)) on a grid shaped like
/// `like`; 0.5 where the scan says nothing.
pub fn ut_ir_map(like: &Grid, scan: &Scan, models: &SensorModels) -> Grid {
    UtIr::new(like).integrate(scan, models).0.clone()
}

#[cfg(test)]
mod tests {
    use sparta_drivers::Echo;

    use super::*;
    use crate::fusion::scan::{IrReading, SonarReading};
    use crate::fusion::sonar::tests::models;

    /// 1 m × 0.5 m at 0.05 m, sensors at the left edge looking along +x through row 5.
    fn tiny() -> Grid {
        Grid::new(P2::new(0.0, -0.25), 0.05, 20, 10, 0.5)
    }

    fn sonar(range: f64) -> SonarReading {
        SonarReading { origin: P2::new(0.0, 0.0), heading: 0.0, echo: Echo::Range(range) }
    }

    fn ir(seen: bool) -> IrReading {
        IrReading { origin: P2::new(0.0, 0.0), heading: 0.0, seen }
    }

    /// The unmasked Table 3.1 map, through the reference.
    fn raw(grid: &Grid, scan: &Scan) -> Grid {
        let m = models();
        let mut out = grid.like(0.5);
        for j in 0..grid.height {
            for i in 0..grid.width {
                out.set(i, j, table_3_1_value(grid.center(i, j), scan, &m));
            }
        }
        out
    }

    #[test]
    fn arc_confirmed_by_infrared_is_occupied() {
        let g = tiny();
        let scan = Scan { sonar: vec![sonar(0.6)], ir: vec![ir(true)] };
        // Cell 11 of row 5 is centred at (0.575, 0.025): on the arc, inside the IR envelope.
        assert_eq!(raw(&g, &scan).get(11, 5), 1.0);
    }

    #[test]
    fn arc_cleared_by_infrared_is_empty() {
        let g = tiny();
        let scan = Scan { sonar: vec![sonar(0.6)], ir: vec![ir(false)] };
        assert_eq!(raw(&g, &scan).get(11, 5), 0.0);
    }

    #[test]
    fn arc_outside_every_envelope_is_occupied_by_the_sonar_alone() {
        let g = tiny();
        // Beyond R_ir = 0.8 the detector says nothing about the arc at 0.9 m.
        let scan = Scan { sonar: vec![sonar(0.9)], ir: vec![ir(false)] };
        assert_eq!(raw(&g, &scan).get(17, 5), 1.0);
        let scan = Scan { sonar: vec![sonar(0.6)], ir: vec![] };
        assert_eq!(raw(&g, &scan).get(11, 5), 1.0);
    }

    #[test]
    fn empty_zone_is_free_and_the_rest_unknown() {
        let g = tiny();
        let scan = Scan { sonar: vec![sonar(0.6)], ir: vec![ir(true)] };
        let r = raw(&g, &scan);
        assert_eq!(r.get(5, 5), 0.0);
        assert_eq!(r.get(15, 5), 0.5);
        assert_eq!(r.get(5, 0), 0.5);
    }

    #[test]
    fn mask_averages_the_nine_neighbours_by_hand() {
        // Sonar alone at 0.6 m (ZONE0: d < 0.55, ZONE1: 0.55 ≤ d ≤ 0.65). Rows 4, 5, 6 are
        // centred at y = −0.025, 0.025, 0.075; columns 9–13 at x = 0.475 … 0.675. Distances:
        // column 10 ≈ 0.526–0.530 (ZONE0), 11 ≈ 0.576–0.580 and 12 ≈ 0.626–0.629 (ZONE1),
        // 13 ≈ 0.676–0.679 (unknown), all within 9° of the axis — inside the 12.5° beam.
        let g = tiny();
        let scan = Scan { sonar: vec![sonar(0.6)], ir: vec![] };
        let r = raw(&g, &scan);
        let block: Vec<f64> =
            (4..7).flat_map(|j| (11..14).map(move |i| (i, j))).map(|(i, j)| r.get(i, j)).collect();
        assert_eq!(block, vec![1.0, 1.0, 0.5, 1.0, 1.0, 0.5, 1.0, 1.0, 0.5]);
        let smoothed = ut_ir_map(&g, &scan, &models());
        assert!((smoothed.get(12, 5) - 7.5 / 9.0).abs() < 1e-12);
        // (10, 5): three ZONE0 columns 9, 10 at 0 and column 11 at 1 → 3/9.
        assert!((smoothed.get(10, 5) - 3.0 / 9.0).abs() < 1e-12, "{}", smoothed.get(10, 5));
    }

    #[test]
    fn mask_at_edges_and_corners_averages_the_cells_inside_the_grid() {
        let mut g = Grid::new(P2::new(0.0, 0.0), 1.0, 3, 3, 0.0);
        g.cells = vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0];
        let m = mask_3x3(&g);
        assert_eq!(m.get(0, 0), (1.0 + 2.0 + 4.0 + 5.0) / 4.0);
        assert_eq!(m.get(1, 0), (1.0 + 2.0 + 3.0 + 4.0 + 5.0 + 6.0) / 6.0);
        assert_eq!(m.get(1, 1), 45.0 / 9.0);
    }

    #[test]
    fn fast_path_matches_the_reference_and_the_plain_mask() {
        let (grid, scan, m) = crate::fusion::method::bench_scan();
        let mut reference = grid.like(0.5);
        for j in 0..grid.height {
            for i in 0..grid.width {
                reference.set(i, j, table_3_1_value(grid.center(i, j), &scan, &m));
            }
        }
        let expected = mask_3x3(&reference);
        let mut ut = UtIr::new(&grid);
        // Twice, so the buffers' reset between scans is exercised too.
        for _ in 0..2 {
            let (map, footprint) = ut.integrate(&scan, &m);
            assert_eq!(map.cells, expected.cells);
            let mut inside = vec![false; grid.cells.len()];
            for (j, cols) in footprint.rows() {
                cols.for_each(|i| inside[j * grid.width + i] = true);
            }
            assert!(map.cells.iter().zip(&inside).all(|(&v, &fp)| fp || v == 0.5));
        }
        let empty = ut.integrate(&Scan::default(), &m).0;
        assert!(empty.cells.iter().all(|&v| v == 0.5));
    }
}
