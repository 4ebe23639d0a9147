//! The ultrasonic inverse model (SPEC §2, eq. 3.1 and the zones of fig. 3.2) and the per-scan
//! "sonar" map built from eq. 3.1 alone; also the sector rasteriser every beam model shares.
//!
//! Geometry is done on squared distances and dot products: a cell is inside a beam of
//! half-angle α when `d·u ≥ |d| cos α`, tested as `d·u ≥ 0 ∧ (d·u)² ≥ |d|² cos² α`, so no
//! trigonometry runs per cell. Beams are visited row by row over the exact chord of the sector
//! (disc ∩ wedge) inside [`Grid::window`], never over the whole grid.

use std::ops::Range;

use sparta_drivers::Echo;
use sparta_drivers::geometry::{P2, V2};

use super::grid::Grid;
use super::scan::{Scan, SensorModels, SonarReading};

/// Eq. 3.1, the radial occupancy profile of one sonar reading as SPEC §2 fixes it: the
/// probability that a point at distance `x` from the transducer is occupied, given the reading
/// `r`, the range limit `r_ut` (R_ut) and the length scale `lambda` (λ):
///
/// ```text
/// 0 ≤ x ≤ r:     f = (x / r) · exp((x − r) / λ)
/// r ≤ x ≤ R_ut:  f = 0.5 + 0.5 · (R_ut − x)/(R_ut − r) · exp(−(x − r) / λ)
/// otherwise:     f = 0.5
/// ```
///
/// f(0) = 0, f(r) = 1 from both sides, f(R_ut) = 0.5 and 0 ≤ f ≤ 1. The first branch wins at
/// x = r (so r = R_ut needs no 0/0); r = 0 gives f(0) = f(r) = 1. Callers treat a reading at or
/// beyond R_ut as no echo ([`SonarBeam::new`]).
pub fn radial_profile(x: f64, r: f64, r_ut: f64, lambda: f64) -> f64 {
    if !(x >= 0.0) {
        0.5
    } else if x <= r {
        if r > 0.0 { (x / r) * ((x - r) / lambda).exp() } else { 1.0 }
    } else if x <= r_ut {
        // x > r here, so r_ut > r and the denominator is positive.
        0.5 + 0.5 * (r_ut - x) / (r_ut - r) * (-(x - r) / lambda).exp()
    } else {
        0.5
    }
}

/// Where a point lies relative to one sonar reading (fig. 3.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Zone {
    /// ZONE0: inside the beam and nearer than r − δ (or, with no echo, anywhere in the beam out
    /// to R_ut): empty with high probability.
    Zone0,
    /// ZONE1: inside the beam with |x − r| ≤ δ: part of this arc is occupied.
    Zone1,
    /// Outside the beam, beyond the arc, or the sensor was not fired: the reading says nothing.
    Unknown,
}

/// A circular sector: apex, axis, half-angle, reach. Beams, infrared envelopes and the zones all
/// reduce to it. Precomputes everything the per-cell test and the row spans need.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sector {
    pub apex: P2,
    /// Unit vector along the axis.
    pub axis: V2,
    /// Radius, metres.
    pub reach: f64,
    reach_sq: f64,
    cos_half: f64,
    cos_half_sq: f64,
    /// The two straight edges as bounds on a row, for the chords; `None` when the sector is not
    /// convex (half-angle ≥ 90°), where the chord of the disc alone is used.
    edges: Option<[EdgeBound; 2]>,
    /// The sector's extent in y relative to the apex, so only its rows are looked at.
    dy_range: (f64, f64),
}

impl Sector {
    /// The sector at `apex` around `heading` (radians, world frame) of half-angle `half_angle`
    /// and radius `reach`.
    pub fn new(apex: P2, heading: f64, half_angle: f64, reach: f64) -> Self {
        let half = half_angle.abs();
        let reach = reach.max(0.0);
        let edges = (half < std::f64::consts::FRAC_PI_2 - 1e-9).then(|| {
            let (left, right) = (heading + half, heading - half);
            // Inward normals: the half-planes n·d ≥ 0 whose intersection is the wedge.
            [V2::new(left.sin(), -left.cos()), V2::new(-right.sin(), right.cos())].map(EdgeBound::new)
        });
        // y extent: the apex, both ends of the arc, and the arc's top or bottom if it is inside.
        let (mut lo, mut hi) = (0.0_f64, 0.0_f64);
        for a in [heading - half, heading + half] {
            lo = lo.min(reach * a.sin());
            hi = hi.max(reach * a.sin());
        }
        let within = |a: f64| {
            let off = (a - heading).rem_euclid(std::f64::consts::TAU);
            off <= half || off >= std::f64::consts::TAU - half
        };
        if within(std::f64::consts::FRAC_PI_2) {
            hi = reach;
        }
        if within(-std::f64::consts::FRAC_PI_2) {
            lo = -reach;
        }
        Self {
            apex,
            axis: V2::new(heading.cos(), heading.sin()),
            reach,
            reach_sq: reach * reach,
            cos_half: half.cos(),
            cos_half_sq: half.cos() * half.cos(),
            edges,
            dy_range: (lo, hi),
        }
    }

    /// Whether the offset `(dx, dy)` from the apex, of squared length `d2`, lies in the sector
    /// (edges included; the apex itself counts as inside).
    #[inline]
    pub fn contains_offset(&self, dx: f64, dy: f64, d2: f64) -> bool {
        if d2 > self.reach_sq {
            return false;
        }
        let dot = dx * self.axis.x + dy * self.axis.y;
        if self.cos_half >= 0.0 {
            dot >= 0.0 && dot * dot >= d2 * self.cos_half_sq
        } else {
            dot >= 0.0 || dot * dot <= d2 * self.cos_half_sq
        }
    }

    /// Whether world point `p` lies in the sector.
    #[inline]
    pub fn contains(&self, p: P2) -> bool {
        let (dx, dy) = (p.x - self.apex.x, p.y - self.apex.y);
        self.contains_offset(dx, dy, dx * dx + dy * dy)
    }

    /// The interval of dx (offset from the apex along x) where the row at offset `dy` crosses
    /// the sector shrunk to radius `radius` with every boundary moved outward by `grow` metres
    /// (inward when negative), or `None` when it misses. With `grow` < 0 every point of the
    /// interval lies strictly inside, by a margin far above rounding; with `grow` > 0 the interval
    /// covers every point inside.
    #[inline]
    pub fn chord(&self, dy: f64, radius: f64, grow: f64) -> Option<(f64, f64)> {
        let r = radius + grow;
        let h2 = r * r - dy * dy;
        if !(r > 0.0 && h2 >= 0.0) {
            return None;
        }
        let h = h2.sqrt();
        let (mut lo, mut hi) = (-h, h);
        if let Some(edges) = &self.edges {
            for e in edges {
                // n·(dx, dy) ≥ −grow: a half-line of dx on this row.
                match *e {
                    EdgeBound::Lower { slope, inv_nx } => lo = lo.max(slope * dy - grow * inv_nx),
                    EdgeBound::Upper { slope, inv_nx } => hi = hi.min(slope * dy - grow * inv_nx),
                    EdgeBound::Flat { ny } => {
                        if ny * dy < -grow {
                            return None;
                        }
                    }
                }
            }
        }
        (lo <= hi).then_some((lo, hi))
    }

    /// Each row `j` of `grid` whose cells the sector may contain, with the columns whose centres
    /// may lie inside: the chord of disc ∩ wedge at the row's centre line, grown by half a cell
    /// so rounding never loses a cell (callers still test each cell). Only rows of
    /// [`Grid::window`] around the apex are looked at. The iterator copies what it needs from
    /// `grid`, so the caller may write to the grid while iterating.
    pub fn spans(&self, grid: &Grid) -> impl Iterator<Item = (usize, Range<usize>)> + use<> {
        let s = *self;
        let (_, rows) = grid.window(s.apex, s.reach);
        let cols = ColumnMap::new(grid, s.apex);
        let margin = 0.5 * grid.resolution;
        // Rows whose centre line lies within the sector's y extent (widened by the margin).
        let (oy, res) = (grid.origin.y, grid.resolution);
        let row_of = |dy: f64| (s.apex.y + dy - oy) / res - 0.5;
        let first_row = (-floor(-row_of(s.dy_range.0 - margin))).max(0.0) as usize;
        let end_row = (floor(row_of(s.dy_range.1 + margin)) + 1.0).max(0.0) as usize;
        let rows = rows.start.max(first_row)..rows.end.min(end_row).max(rows.start.max(first_row));
        rows.filter_map(move |j| {
            let dy = oy + (j as f64 + 0.5) * res - s.apex.y;
            let (lo, hi) = s.chord(dy, s.reach, margin)?;
            let c = cols.covering(lo, hi);
            (!c.is_empty()).then_some((j, c))
        })
    }
}

/// One straight edge of a convex sector as a bound on dx along a row: n·(dx, dy) ≥ 0 for its
/// inward normal n is `dx ≥ slope·dy` (n_x > 0), `dx ≤ slope·dy` (n_x < 0), or a condition on dy
/// alone for a horizontal edge.
#[derive(Debug, Clone, Copy, PartialEq)]
enum EdgeBound {
    Lower { slope: f64, inv_nx: f64 },
    Upper { slope: f64, inv_nx: f64 },
    Flat { ny: f64 },
}

impl EdgeBound {
    fn new(n: V2) -> Self {
        if n.x.abs() < 1e-9 {
            EdgeBound::Flat { ny: n.y }
        } else if n.x > 0.0 {
            EdgeBound::Lower { slope: -n.y / n.x, inv_nx: 1.0 / n.x }
        } else {
            EdgeBound::Upper { slope: -n.y / n.x, inv_nx: 1.0 / n.x }
        }
    }
}

/// Converts intervals of dx from an apex into ranges of grid columns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ColumnMap {
    /// Column coordinate of dx = 0 minus half a cell: the column whose centre is at dx sits at
    /// `offset + dx · inv_res`.
    offset: f64,
    inv_res: f64,
    width: f64,
}

impl ColumnMap {
    /// The map for `grid`'s columns and offsets from `apex`.
    pub fn new(grid: &Grid, apex: P2) -> Self {
        let inv_res = 1.0 / grid.resolution;
        Self { offset: (apex.x - grid.origin.x) * inv_res - 0.5, inv_res, width: grid.width as f64 }
    }

    /// The columns whose centres lie in [lo, hi] (clamped to the grid).
    #[inline]
    pub fn covering(&self, lo: f64, hi: f64) -> Range<usize> {
        let first = (-floor(-(self.offset + lo * self.inv_res))).clamp(0.0, self.width) as usize;
        let last = (floor(self.offset + hi * self.inv_res) + 1.0).clamp(0.0, self.width) as usize;
        first..last.max(first)
    }
}

/// ⌊x⌋ for the cell coordinates of the rasteriser (|x| < 2⁶³), without a libm call: the target's
/// baseline instruction set has no rounding instruction and `f64::floor` is a call.
#[inline]
fn floor(x: f64) -> f64 {
    let t = x as i64 as f64;
    if t > x { t - 1.0 } else { t }
}

/// What a fired sonar reported, with Flynn's rule that a reading at the range limit means
/// "farther than that": `Echo::Range(r)` with r ≥ R_ut counts as no echo.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Return {
    /// Range to the first echo, metres (0 ≤ r < R_ut).
    Echo(f64),
    /// Nothing came back within R_ut.
    NoEcho,
}

impl Return {
    /// The return of `echo` under range limit `r_ut`; `None` when the sensor was not fired.
    pub fn of(echo: Echo, r_ut: f64) -> Option<Self> {
        match echo {
            Echo::NotFired => None,
            Echo::None => Some(Return::NoEcho),
            Echo::Range(r) if r >= r_ut || r.is_nan() => Some(Return::NoEcho),
            Echo::Range(r) => Some(Return::Echo(r.max(0.0))),
        }
    }
}

/// One fired sonar reading with its zone bounds precomputed (squared, for the per-cell test).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SonarBeam {
    /// The beam out to the farthest cell a zone can hold: r + δ with an echo, R_ut without.
    pub sector: Sector,
    pub ret: Return,
    /// ZONE0 is `d² < zone0_sq`.
    zone0_sq: f64,
    /// ZONE1 is `zone1_sq.0 ≤ d² ≤ zone1_sq.1`.
    zone1_sq: (f64, f64),
}

impl SonarBeam {
    /// The beam of `reading` under `models`; `None` for `Echo::NotFired` (it contributes nothing).
    pub fn new(reading: &SonarReading, models: &SensorModels) -> Option<Self> {
        let ret = Return::of(reading.echo, models.sonar_max_range)?;
        let delta = models.zone_delta.max(0.0);
        let (reach, zone0_sq, zone1_sq) = match ret {
            Return::Echo(r) => {
                let near = (r - delta).max(0.0);
                (r + delta, near * near, (near * near, (r + delta) * (r + delta)))
            }
            // The whole beam out to R_ut is ZONE0; the sector's reach already bounds it.
            Return::NoEcho => (models.sonar_max_range, f64::INFINITY, (1.0, 0.0)),
        };
        let sector = Sector::new(reading.origin, reading.heading, models.sonar_half_angle, reach);
        Some(Self { sector, ret, zone0_sq, zone1_sq })
    }

    /// The radius of ZONE0: r − δ (0 when the reading is nearer than δ), or R_ut with no echo.
    pub fn zone0_radius(&self) -> f64 {
        if self.zone0_sq.is_infinite() { self.sector.reach } else { self.zone0_sq.sqrt() }
    }

    /// The zone of the offset `(dx, dy)` from the transducer, `d2 = dx² + dy²`.
    #[inline]
    pub fn zone_offset(&self, dx: f64, dy: f64, d2: f64) -> Zone {
        if !self.sector.contains_offset(dx, dy, d2) {
            Zone::Unknown
        } else if d2 < self.zone0_sq {
            Zone::Zone0
        } else if d2 >= self.zone1_sq.0 && d2 <= self.zone1_sq.1 {
            Zone::Zone1
        } else {
            Zone::Unknown
        }
    }

    /// The zone of world point `p`.
    pub fn zone(&self, p: P2) -> Zone {
        let (dx, dy) = (p.x - self.sector.apex.x, p.y - self.sector.apex.y);
        self.zone_offset(dx, dy, dx * dx + dy * dy)
    }
}

/// The zone of world point `p` relative to one reading (fig. 3.2): ZONE0 inside the beam nearer
/// than r − δ, ZONE1 inside the beam with |x − r| ≤ δ, the whole beam out to R_ut ZONE0 when
/// there was no echo, `Unknown` elsewhere and for a sensor that was not fired.
pub fn zone(reading: &SonarReading, p: P2, models: &SensorModels) -> Zone {
    SonarBeam::new(reading, models).map_or(Zone::Unknown, |b| b.zone(p))
}

/// How two readings' opinions of one cell combine within a scan: the more decided value (the
/// one farther from 0.5) wins; on a tie between empty and occupied the emptier wins, because a
/// reading's empty evidence is about this very cell while its occupied evidence is about some
/// cell of an arc or an axis (Elfes's reason for weakening occupied by empty, eq. 2.1–2.6).
#[inline]
pub fn combine_readings(current: f64, new: f64) -> f64 {
    let (dc, dn) = ((current - 0.5).abs(), (new - 0.5).abs());
    if dn > dc || (dn == dc && new < current) { new } else { current }
}

/// The cells one scan touched: per row, a few disjoint spans of columns (sorted, merged when
/// they overlap or touch), so later passes (the 3×3 mask, the Bayes update, resetting scratch
/// buffers) visit only those — not the gaps between beams that share a row.
#[derive(Debug, Clone, PartialEq)]
pub struct Footprint {
    /// Per row, `(lo, hi)` column spans, sorted and disjoint.
    spans: Vec<Vec<(usize, usize)>>,
    /// Rows with a span lie in `rows.0..rows.1`.
    rows: (usize, usize),
}

impl Footprint {
    /// An empty footprint for a grid of `height` rows.
    pub fn new(height: usize) -> Self {
        Self { spans: vec![Vec::new(); height], rows: (usize::MAX, 0) }
    }

    /// Every cell of `grid`.
    pub fn full(grid: &Grid) -> Self {
        let mut f = Self::new(grid.height);
        for j in 0..grid.height {
            f.add(j, 0..grid.width);
        }
        f
    }

    /// Forget every span.
    pub fn clear(&mut self) {
        for j in self.row_range() {
            self.spans[j].clear();
        }
        self.rows = (usize::MAX, 0);
    }

    /// Add `cols` of row `j`, merging it with the spans it overlaps or touches.
    pub fn add(&mut self, j: usize, cols: Range<usize>) {
        if cols.is_empty() {
            return;
        }
        let row = &mut self.spans[j];
        let (mut lo, mut hi) = (cols.start, cols.end);
        let first = row.partition_point(|s| s.1 < lo);
        let mut last = first;
        while last < row.len() && row[last].0 <= hi {
            lo = lo.min(row[last].0);
            hi = hi.max(row[last].1);
            last += 1;
        }
        if last == first + 1 {
            row[first] = (lo, hi);
        } else {
            row.drain(first..last);
            row.insert(first, (lo, hi));
        }
        self.rows = (self.rows.0.min(j), self.rows.1.max(j + 1));
    }

    /// The rows that may have a span.
    pub fn row_range(&self) -> Range<usize> {
        self.rows.0.min(self.rows.1)..self.rows.1
    }

    /// Each span with its row, rows in order and spans left to right.
    pub fn rows(&self) -> impl Iterator<Item = (usize, Range<usize>)> + '_ {
        self.row_range().flat_map(move |j| self.spans[j].iter().map(move |&(lo, hi)| (j, lo..hi)))
    }

    /// Whether no cell is in the footprint.
    pub fn is_empty(&self) -> bool {
        self.rows.0 >= self.rows.1
    }

    /// Write into `out` this footprint grown by one cell in every direction (the cells a 3×3
    /// mask over this footprint can change), clamped to `width` × the footprint's height.
    pub fn dilate_into(&self, out: &mut Footprint, width: usize) {
        out.spans.resize(self.spans.len(), Vec::new());
        out.clear();
        let height = self.spans.len();
        let rows = self.row_range();
        if rows.is_empty() {
            return;
        }
        for k in rows.start.saturating_sub(1)..(rows.end + 1).min(height) {
            // Row k of the result: the spans of rows k − 1, k, k + 1, each grown by one column,
            // merged in one pass over their starts in order.
            let sources = [k.checked_sub(1), Some(k), (k + 1 < height).then_some(k + 1)];
            let mut next = [0usize; 3];
            let row = &mut out.spans[k];
            loop {
                let mut pick: Option<(usize, (usize, usize))> = None;
                for (n, src) in sources.iter().enumerate() {
                    if let Some(&(lo, hi)) = src.and_then(|r| self.spans[r].get(next[n])) {
                        let grown = (lo.saturating_sub(1), (hi + 1).min(width));
                        if pick.is_none_or(|(_, p)| grown.0 < p.0) {
                            pick = Some((n, grown));
                        }
                    }
                }
                let Some((n, (lo, hi))) = pick else { break };
                next[n] += 1;
                match row.last_mut() {
                    Some(last) if lo <= last.1 => last.1 = last.1.max(hi),
                    _ => row.push((lo, hi)),
                }
            }
            if !row.is_empty() {
                out.rows = (out.rows.0.min(k), out.rows.1.max(k + 1));
            }
        }
    }
}

/// Length scales beyond r at which eq. 3.1's far branch equals 0.5 in double precision
/// (0.5 · e^−40 is below half an ulp of 0.5).
const PROFILE_TAIL_LAMBDAS: f64 = 40.0;

/// The per-scan "sonar" map (`method sonar`, eq. 3.1 alone) into `out`, reusing the buffers of
/// the previous call: `out` must be 0.5 outside `footprint` on entry (as a fresh grid with an
/// empty footprint, or as the previous call left them); the old footprint is reset to 0.5 and
/// `footprint` then holds the cells this scan may have written.
///
/// Every cell inside a fired beam gets the profile of eq. 3.1 at the point of its radial extent
/// (centre distance ± half a cell) nearest the reading: the profile's peak is λ wide, narrower
/// than a cell at the default λ = 0.01 m, and sampling only centres would let the arc fall
/// between them. A reading with no echo is eq. 3.1's limit r → ∞ on [0, R_ut]: f = 0 over the
/// beam (the whole beam is ZONE0). Cells in several beams take [`combine_readings`]; cells in
/// none stay 0.5.
pub fn sonar_map_into(out: &mut Grid, footprint: &mut Footprint, scan: &Scan, models: &SensorModels) {
    for (j, cols) in footprint.rows() {
        out.cells[j * out.width..][cols].fill(0.5);
    }
    footprint.clear();
    let res = out.resolution;
    let half_cell = 0.5 * res;
    for reading in &scan.sonar {
        let Some(ret) = Return::of(reading.echo, models.sonar_max_range) else { continue };
        let reach = match ret {
            Return::Echo(r) => models.sonar_max_range.min(r + PROFILE_TAIL_LAMBDAS * models.lambda + res),
            Return::NoEcho => models.sonar_max_range,
        };
        let sector = Sector::new(reading.origin, reading.heading, models.sonar_half_angle, reach);
        let (ox, oy) = (out.origin.x, out.origin.y);
        let width = out.width;
        for (j, cols) in sector.spans(out) {
            footprint.add(j, cols.clone());
            let dy = oy + (j as f64 + 0.5) * res - sector.apex.y;
            for i in cols {
                let dx = ox + (i as f64 + 0.5) * res - sector.apex.x;
                let d2 = dx * dx + dy * dy;
                if !sector.contains_offset(dx, dy, d2) {
                    continue;
                }
                let f = match ret {
                    Return::Echo(r) => {
                        let x = d2.sqrt();
                        let nearest = r.clamp(x - half_cell, x + half_cell);
                        radial_profile(nearest, r, models.sonar_max_range, models.lambda)
                    }
                    Return::NoEcho => 0.0,
                };
                let k = j * width + i;
                out.cells[k] = combine_readings(out.cells[k], f);
            }
        }
    }
}

/// The per-scan "sonar" map of [`sonar_map_into`] on a fresh grid shaped like `like`.
pub fn sonar_map(like: &Grid, scan: &Scan, models: &SensorModels) -> Grid {
    let mut out = like.like(0.5);
    let mut footprint = Footprint::new(like.height);
    sonar_map_into(&mut out, &mut footprint, scan, models);
    out
}

#[cfg(test)]
pub(crate) mod tests {
    use proptest::prelude::*;

    use super::*;

    pub(crate) fn models() -> SensorModels {
        SensorModels {
            sonar_half_angle: 12.5_f64.to_radians(),
            sonar_max_range: 3.4,
            zone_delta: 0.05,
            lambda: 0.01,
            ir_range: 0.8,
            ir_half_angle: 5_f64.to_radians(),
        }
    }

    pub(crate) fn sonar_at_origin(echo: Echo) -> SonarReading {
        SonarReading { origin: P2::new(0.0, 0.0), heading: 0.0, echo }
    }

    const R_UT: f64 = 3.4;
    const LAMBDA: f64 = 0.01;

    #[test]
    fn profile_is_zero_at_the_sensor_one_at_the_reading_and_unknown_at_the_limit() {
        for r in [0.3, 1.0, 3.0] {
            assert_eq!(radial_profile(0.0, r, R_UT, LAMBDA), 0.0);
            assert_eq!(radial_profile(r, r, R_UT, LAMBDA), 1.0);
            assert!((radial_profile(R_UT, r, R_UT, LAMBDA) - 0.5).abs() < 1e-15);
            assert_eq!(radial_profile(R_UT + 0.1, r, R_UT, LAMBDA), 0.5);
            assert_eq!(radial_profile(-0.1, r, R_UT, LAMBDA), 0.5);
        }
    }

    #[test]
    fn profile_is_continuous_at_the_reading_from_both_sides() {
        let r = 1.2;
        let (below, above) =
            (radial_profile(r - 1e-9, r, R_UT, LAMBDA), radial_profile(r + 1e-9, r, R_UT, LAMBDA));
        assert!((below - 1.0).abs() < 1e-6 && (above - 1.0).abs() < 1e-6, "{below} {above}");
    }

    #[test]
    fn profile_hand_values() {
        // x = r − λ: (1 − λ/r)·e^−1; x = r + λ: 0.5 + 0.5·(R_ut − r − λ)/(R_ut − r)·e^−1.
        let r = 1.0;
        let below = (1.0 - LAMBDA / r) * (-1f64).exp();
        assert!((radial_profile(r - LAMBDA, r, R_UT, LAMBDA) - below).abs() < 1e-12);
        let above = 0.5 + 0.5 * (R_UT - r - LAMBDA) / (R_UT - r) * (-1f64).exp();
        assert!((radial_profile(r + LAMBDA, r, R_UT, LAMBDA) - above).abs() < 1e-12);
    }

    #[test]
    fn profile_at_the_range_limit_has_no_far_branch() {
        assert_eq!(radial_profile(R_UT, R_UT, R_UT, LAMBDA), 1.0);
        assert_eq!(radial_profile(0.0, 0.0, R_UT, LAMBDA), 1.0);
    }

    proptest! {
        #[test]
        fn profile_stays_in_the_unit_interval(
            x in -1.0..5.0f64, r in 0.0..R_UT, lambda in 1e-4..2.0f64,
        ) {
            let f = radial_profile(x, r, R_UT, lambda);
            prop_assert!((0.0..=1.0).contains(&f), "f({x}; r={r}, λ={lambda}) = {f}");
        }

        #[test]
        fn profile_rises_to_the_reading_and_falls_after(r in 0.05..3.3f64, lambda in 1e-3..1.0f64, t in 0.0..1.0f64) {
            let x = t * r;
            prop_assert!(radial_profile(x, r, R_UT, lambda) <= radial_profile(r, r, R_UT, lambda));
            let y = r + t * (R_UT - r);
            prop_assert!(radial_profile(y, r, R_UT, lambda) >= 0.5 - 1e-15);
        }
    }

    #[test]
    fn zones_on_the_axis() {
        let m = models();
        let s = sonar_at_origin(Echo::Range(2.0));
        let on_axis = |x: f64| zone(&s, P2::new(x, 0.0), &m);
        assert_eq!(on_axis(0.0), Zone::Zone0);
        assert_eq!(on_axis(1.94), Zone::Zone0);
        assert_eq!(on_axis(1.96), Zone::Zone1);
        assert_eq!(on_axis(2.0), Zone::Zone1);
        assert_eq!(on_axis(2.04), Zone::Zone1);
        assert_eq!(on_axis(2.06), Zone::Unknown);
        assert_eq!(on_axis(-0.5), Zone::Unknown);
    }

    #[test]
    fn zones_off_the_axis_follow_the_beam_edge() {
        let m = models();
        let s = sonar_at_origin(Echo::Range(2.0));
        let at = |deg: f64, x: f64| {
            let a = deg.to_radians();
            zone(&s, P2::new(x * a.cos(), x * a.sin()), &m)
        };
        assert_eq!(at(12.0, 1.0), Zone::Zone0);
        assert_eq!(at(-12.0, 2.0), Zone::Zone1);
        assert_eq!(at(13.0, 1.0), Zone::Unknown);
        assert_eq!(at(-13.0, 2.0), Zone::Unknown);
        assert_eq!(at(90.0, 0.5), Zone::Unknown);
    }

    #[test]
    fn no_echo_makes_the_whole_beam_empty_and_not_fired_says_nothing() {
        let m = models();
        for echo in [Echo::None, Echo::Range(3.4), Echo::Range(5.0)] {
            let s = sonar_at_origin(echo);
            assert_eq!(zone(&s, P2::new(3.39, 0.0), &m), Zone::Zone0, "{echo:?}");
            assert_eq!(zone(&s, P2::new(3.41, 0.0), &m), Zone::Unknown, "{echo:?}");
        }
        let s = sonar_at_origin(Echo::NotFired);
        assert_eq!(zone(&s, P2::new(1.0, 0.0), &m), Zone::Unknown);
    }

    #[test]
    fn a_reading_nearer_than_delta_has_no_empty_zone() {
        let m = models();
        let s = sonar_at_origin(Echo::Range(0.03));
        assert_eq!(zone(&s, P2::new(0.0, 0.0), &m), Zone::Zone1);
        assert_eq!(zone(&s, P2::new(0.07, 0.0), &m), Zone::Zone1);
        assert_eq!(zone(&s, P2::new(0.09, 0.0), &m), Zone::Unknown);
    }

    #[test]
    fn sector_spans_cover_exactly_the_cells_inside() {
        let grid = Grid::new(P2::new(-4.0, -4.0), 0.05, 160, 160, 0.5);
        for heading in [0.0, 0.4, 1.0, 2.5, -2.0, std::f64::consts::FRAC_PI_2, std::f64::consts::PI] {
            for half in [0.02, 0.2, 1.2, 2.0] {
                let s = Sector::new(P2::new(0.013, -0.021), heading, half, 3.0);
                let mut in_spans = vec![false; grid.cells.len()];
                for (j, cols) in s.spans(&grid) {
                    cols.for_each(|i| in_spans[grid.index(i, j)] = true);
                }
                for j in 0..grid.height {
                    for i in 0..grid.width {
                        if s.contains(grid.center(i, j)) {
                            assert!(in_spans[grid.index(i, j)], "cell ({i}, {j}) h={heading} α={half}");
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn footprint_dilates_by_one_cell() {
        let mut f = Footprint::new(10);
        f.add(4, 3..5);
        f.add(4, 7..8);
        let mut g = Footprint::new(10);
        f.dilate_into(&mut g, 9);
        let rows: Vec<_> = g.rows().collect();
        assert_eq!(rows, vec![(3, 2..9), (4, 2..9), (5, 2..9)]);
        g.clear();
        assert!(g.is_empty() && g.rows().next().is_none());
        f.add(9, 0..1);
        f.dilate_into(&mut g, 9);
        assert_eq!(g.rows().filter(|(j, _)| *j == 8).collect::<Vec<_>>(), vec![(8, 0..2)]);
        assert_eq!(g.rows().filter(|(j, _)| *j == 9).count(), 1);
    }

    #[test]
    fn footprint_keeps_separate_spans_apart_and_merges_touching_ones() {
        let mut f = Footprint::new(3);
        f.add(1, 10..12);
        f.add(1, 2..4);
        f.add(1, 6..7);
        assert_eq!(f.rows().collect::<Vec<_>>(), vec![(1, 2..4), (1, 6..7), (1, 10..12)]);
        f.add(1, 4..6);
        assert_eq!(f.rows().collect::<Vec<_>>(), vec![(1, 2..7), (1, 10..12)]);
        f.add(1, 0..20);
        assert_eq!(f.rows().collect::<Vec<_>>(), vec![(1, 0..20)]);
    }

    #[test]
    fn sonar_map_marks_the_arc_and_clears_the_beam() {
        let m = models();
        let grid = Grid::new(P2::new(0.0, -1.0), 0.05, 80, 40, 0.5);
        let s = SonarReading { origin: P2::new(0.0, 0.0), heading: 0.0, echo: Echo::Range(2.0) };
        let map = sonar_map(&grid, &Scan { sonar: vec![s], ir: vec![] }, &m);
        let at = |x: f64, y: f64| {
            let (i, j) = map.cell_of(P2::new(x, y)).unwrap();
            map.get(i, j)
        };
        // The cell centred at (1.975, 0.025), 1.9752 m away, spans the reading: f(r) = 1. Its
        // neighbour at (2.025, 0.025) spans [2.0002, 2.0502]: the far branch just past the peak.
        assert_eq!(at(1.99, 0.01), 1.0);
        let next = radial_profile(2.025_f64.hypot(0.025) - 0.025, 2.0, 3.4, 0.01);
        assert!(next > 0.99 && next < 1.0);
        assert!((at(2.01, 0.01) - next).abs() < 1e-12, "{}", at(2.01, 0.01));
        assert!(at(1.0, 0.01) < 1e-12);
        assert!(at(2.2, 0.01) >= 0.5 && at(2.2, 0.01) < 0.5 + 1e-6);
        assert_eq!(at(1.0, 0.9), 0.5);
        assert_eq!(at(3.9, 0.01), 0.5);
    }

    #[test]
    fn overlapping_readings_keep_the_more_decided_value_and_ties_go_to_empty() {
        assert_eq!(combine_readings(0.5, 0.7), 0.7);
        assert_eq!(combine_readings(0.7, 0.2), 0.2);
        assert_eq!(combine_readings(0.1, 0.7), 0.1);
        assert_eq!(combine_readings(1.0, 0.0), 0.0);
        assert_eq!(combine_readings(0.0, 1.0), 0.0);
    }
}
