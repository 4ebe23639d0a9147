//! The lanes people walk, remembered for the whole mission: a person seen walking the length of
//! a ward walks it again, back the other way.
//!
//! Sonar gives a walker's heading late and badly. A track's first velocities come from two or
//! three blobs, each on the side of the person the beam happened to hear, and swing 40–60° off
//! the way the person walks; a robot that dodges along such a heading steps into the person's
//! path. Once the robot has followed a walker for [`SETTLED_S`] along a straight line, heard
//! it just now, and it stands on the prior map's floor, that line is the lane: it is remembered
//! as points [`SPACING_M`] apart, each with the lane's axis (a line, not a direction — the walker
//! comes back), where the walker is and on along the line only as far as the line is known
//! across to [`KNOWN_ACROSS_M`] (at most [`EXTEND_M`]). A walker coasting unheard behind
//! something, or a heading a few degrees off carried on for metres, left lanes where nobody
//! walks: over seeds 0–9 of five worlds with walkers, 26 % of the points remembered lay on a
//! path something walked; 35 % now (`lanes` in `sparta run --json`; README, Hybrid navigation).
//! A walker tracked later within [`NEAR_M`] of a remembered point, moving within [`STEER_DEG`]
//! of its axis, is taken to walk the lane: along its axis, the way it was going, at the speed it
//! was tracked at ([`Lanes::steer`]). A walker crossing a lane (at more than [`STEER_DEG`] to
//! it) keeps its own heading.

use sparta_drivers::geometry::{P2, V2};

use crate::fusion::Grid;
use crate::nav::costmap::OCCUPIED;
use crate::nav::movers::MoverTracker;

/// How long a track must have been followed along a straight line before its line is a lane,
/// seconds.
pub const SETTLED_S: f64 = 2.0;
/// The slowest walk remembered, m/s (slower: a person standing about, or echo noise).
const SLOWEST_MPS: f64 = 0.2;
/// How far a lane is taken to go on beyond where its walker was seen, metres.
pub const EXTEND_M: f64 = 4.0;
/// A lane goes on beyond where its walker was seen only as far as its line is known across to
/// within this (one standard error of the heading), metres.
const KNOWN_ACROSS_M: f64 = 0.3;
/// The largest uncertainty (one standard error) of a settled track's heading, degrees.
const HEADING_SD_DEG: f64 = 15.0;
/// A lane is remembered as points at least this far apart: a point nearer one already
/// remembered (along the same way) is not added, metres.
pub const SPACING_M: f64 = 0.5;
/// ... nearer than this, to within rounding: the steps along a line are [`SPACING_M`] apart.
const NEW_POINT_M: f64 = 0.99 * SPACING_M;
/// A walker this near a remembered point walks its lane (if its heading agrees), metres.
pub const NEAR_M: f64 = 0.8;
/// The most a walker's tracked heading may be off a lane's axis for it to walk the lane, degrees.
pub const STEER_DEG: f64 = 65.0;

/// One remembered point of a lane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LanePoint {
    pub at: P2,
    /// The lane's axis there: a unit vector, either way along the lane.
    pub axis: V2,
}

/// The lanes remembered so far.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Lanes {
    pub points: Vec<LanePoint>,
}

impl Lanes {
    /// Remember the lanes of the walkers `tracker` has followed along a straight line for
    /// [`SETTLED_S`] by mission time `now` and heard just now ([`MoverTracker::settled`]), each
    /// standing where `prior` (the prior map, 1 = obstacle) has floor: where each walks, and on
    /// along its line either way — a person walking a ward's length was seen along only part of
    /// it — as far as the heading's standard error keeps the line within [`KNOWN_ACROSS_M`]
    /// across, [`EXTEND_M`] at most, up to where `prior` stops it.
    pub fn learn(&mut self, tracker: &MoverTracker, now: f64, prior: Option<&Grid>) {
        let blocked = |p: P2| prior.is_some_and(|g| g.index_of(p).is_none_or(|c| g.cells[c] >= 0.5));
        for (at, v, sd) in tracker.settled(now, SETTLED_S, SLOWEST_MPS, HEADING_SD_DEG.to_radians()) {
            if blocked(at) {
                continue;
            }
            let axis = v.normalize();
            self.remember(at, axis);
            let extend = EXTEND_M.min(KNOWN_ACROSS_M / sd.tan().max(1e-6));
            for way in [1.0, -1.0] {
                let steps = (extend / SPACING_M).round() as usize;
                for k in 1..=steps {
                    let p = at + axis * (way * SPACING_M * k as f64);
                    if blocked(p) {
                        break;
                    }
                    self.remember(p, axis);
                }
            }
        }
    }

    /// Add a point of a lane along `axis` at `at`, unless one of the same lane is near.
    fn remember(&mut self, at: P2, axis: V2) {
        let known =
            self.points.iter().any(|p| (p.at - at).norm() < NEW_POINT_M && p.axis.dot(&axis).abs() > 0.9);
        if !known {
            self.points.push(LanePoint { at, axis });
        }
    }

    /// The remembered point whose lane `p` stands in: within `band` of its line across it, and
    /// within [`SPACING_M`] of it along it.
    pub fn lane_at(&self, p: P2, band: f64) -> Option<&LanePoint> {
        self.points.iter().find(|q| {
            let r = p - q.at;
            let along = r.dot(&q.axis);
            along.abs() <= SPACING_M && (r - q.axis * along).norm() <= band
        })
    }

    /// The axis of the remembered lane a walker at `at` moving at `v` walks: of the points within
    /// [`NEAR_M`], the one whose axis is nearest `v`'s heading, if within [`STEER_DEG`].
    pub fn axis_for(&self, at: P2, v: V2) -> Option<V2> {
        let heading = v.try_normalize(1e-6)?;
        let cos_max = STEER_DEG.to_radians().cos();
        self.points
            .iter()
            .filter(|p| (p.at - at).norm() <= NEAR_M)
            .map(|p| (p.axis, p.axis.dot(&heading).abs()))
            .filter(|(_, c)| *c >= cos_max)
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(axis, _)| axis)
    }

    /// Turn each of `walkers` (position, velocity) that walks a remembered lane to walk along
    /// it: the lane's axis, the way it was tracked going, at its tracked speed
    /// ([`Lanes::axis_for`]). Which were turned.
    pub fn steer(&self, walkers: &mut [(P2, V2)]) -> Vec<bool> {
        walkers
            .iter_mut()
            .map(|(at, v)| match self.axis_for(*at, *v) {
                Some(axis) => {
                    *v = axis * v.norm() * v.dot(&axis).signum();
                    true
                }
                None => false,
            })
            .collect()
    }
}

/// Where a path enters a remembered lane, and what of the lane a walker could come from to meet
/// the robot while it is in it ([`crossing_ahead`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Crossing {
    /// How far along the path the lane begins, metres.
    pub entry_m: f64,
    /// Where.
    pub entry: P2,
    /// How far the path runs inside lanes from there, metres.
    pub inside_m: f64,
    /// The path's points inside, a tenth of a metre apart.
    pub inside: Vec<P2>,
    /// The remembered points of the lanes within `reach` of the path's stretch inside them.
    pub watch: Vec<P2>,
}

/// The first lane `path` enters (a path point within `band` of a remembered lane,
/// [`Lanes::lane_at`]) within `look_m` along it, when the path starts outside every lane: how
/// far, how long it stays inside, and the lane points within `reach(inside_m)` of that stretch —
/// where a walker who would meet the robot in the lane is now.
pub fn crossing_ahead(
    lanes: &Lanes,
    path: &[P2],
    band: f64,
    look_m: f64,
    reach: impl Fn(f64) -> f64,
) -> Option<Crossing> {
    let first = *path.first()?;
    if lanes.lane_at(first, band).is_some() {
        return None;
    }
    // The path, walked in steps of at most a tenth of a metre.
    let mut walked = vec![(0.0, first)];
    for w in path.windows(2) {
        let d = (w[1] - w[0]).norm();
        let n = (d / 0.1).ceil().max(1.0) as usize;
        let s0 = walked.last().map_or(0.0, |l| l.0);
        walked.extend(
            (1..=n).map(|k| (s0 + d * k as f64 / n as f64, w[0] + (w[1] - w[0]) * (k as f64 / n as f64))),
        );
    }
    let k_in = walked.iter().position(|(_, p)| lanes.lane_at(*p, band).is_some())?;
    let (entry_m, entry) = walked[k_in];
    if entry_m > look_m {
        return None;
    }
    let k_out = walked[k_in..]
        .iter()
        .position(|(_, p)| lanes.lane_at(*p, band).is_none())
        .map_or(walked.len(), |k| k_in + k);
    let inside: Vec<P2> = walked[k_in..k_out].iter().map(|w| w.1).collect();
    let inside_m = walked[k_out - 1].0 - entry_m;
    let r = reach(inside_m);
    let watch =
        lanes.points.iter().filter(|q| inside.iter().any(|p| (p - q.at).norm() <= r)).map(|q| q.at).collect();
    Some(Crossing { entry_m, entry, inside_m, inside, watch })
}

impl Crossing {
    /// The point of the path's stretch inside the lane nearest `at`.
    fn nearest_inside(&self, at: P2) -> P2 {
        self.inside
            .iter()
            .copied()
            .min_by(|p, q| (p - at).norm().total_cmp(&(q - at).norm()))
            .unwrap_or(self.entry)
    }

    /// For a walker at `at` moving at `v` on the lanes watched (within [`NEAR_M`] of a point of
    /// [`Crossing::watch`]): whether it is coming towards the stretch the robot would be in.
    /// `None` off them.
    fn comes(&self, at: P2, v: V2) -> Option<bool> {
        let on_watch = self.watch.iter().any(|q| (q - at).norm() <= NEAR_M);
        on_watch.then(|| v.dot(&(self.nearest_inside(at) - at)) > 0.0)
    }

    /// Whether one of `walkers` (position, velocity) on the lanes watched is coming towards the
    /// stretch the robot would be in.
    pub fn coming(&self, walkers: &[(P2, V2)]) -> bool {
        walkers.iter().any(|&(at, v)| self.comes(at, v) == Some(true))
    }

    /// Whether one of `walkers` on the lanes watched is walking away from that stretch: it has
    /// just walked by, and the way it came is clear of it.
    pub fn walked_away(&self, walkers: &[(P2, V2)]) -> bool {
        walkers.iter().any(|&(at, v)| self.comes(at, v) == Some(false))
    }

    /// Whether some point of [`Crossing::watch`] cannot be heard from `from` ([`heard_from`]).
    /// The obstacles within `range` are gathered once for all the points.
    pub fn unheard(&self, map: &Grid, from: P2, range: f64, half_angle: f64, margin: f64) -> bool {
        // A point beyond range is unheard whatever stands: no need to gather the obstacles.
        if self.watch.iter().any(|q| (q - from).norm() > range) {
            return true;
        }
        let obstacles = obstacles_within(map, from, range);
        self.watch.iter().any(|q| !heard_among(&obstacles, from, *q, range, half_angle, margin))
    }
}

/// Whether sonar at `from` would hear something at `to`: within `range`, and no obstacle of
/// `map` (at least [`OCCUPIED`]) inside a beam of half-angle `half_angle` pointed at `to` and
/// nearer than `to` by `margin` — a sonar reports the nearest echo in its cone, so a drip stand
/// in front of a lane hides whoever walks it behind.
pub fn heard_from(map: &Grid, from: P2, to: P2, range: f64, half_angle: f64, margin: f64) -> bool {
    heard_among(&obstacles_within(map, from, range), from, to, range, half_angle, margin)
}

/// The cells of `map` at least [`OCCUPIED`] within `radius` of `from`, as offsets from it.
fn obstacles_within(map: &Grid, from: P2, radius: f64) -> Vec<V2> {
    map.cells_within(from, radius)
        .filter(|&k| map.cells[k] >= OCCUPIED)
        .map(|k| map.center(k % map.width, k / map.width) - from)
        .collect()
}

/// [`heard_from`] against `obstacles`, offsets from `from` of every obstacle within `range`
/// ([`obstacles_within`]).
fn heard_among(obstacles: &[V2], from: P2, to: P2, range: f64, half_angle: f64, margin: f64) -> bool {
    let d = (to - from).norm();
    if d > range {
        return false;
    }
    if d <= margin {
        return true;
    }
    let u = (to - from) / d;
    let cos = half_angle.cos();
    obstacles.iter().all(|c| {
        let n = c.norm();
        n > d - margin || n < 1e-9 || c.dot(&u) / n < cos
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nav::movers::Track;

    /// A lane along y = 4, remembered from x = 2 to 8.
    fn lanes_along_x() -> Lanes {
        Lanes {
            points: (0..13)
                .map(|k| LanePoint { at: P2::new(2.0 + 0.5 * k as f64, 4.0), axis: V2::new(1.0, 0.0) })
                .collect(),
        }
    }

    #[test]
    fn a_walker_on_a_lane_walks_along_it_the_way_it_was_going() {
        let lanes = lanes_along_x();
        // Tracked 50° off the lane, coming west-north-west at 0.5 m/s: west along y = 4.
        let (c, s) = (50f64.to_radians().cos(), 50f64.to_radians().sin());
        let mut walkers = [(P2::new(5.1, 3.6), V2::new(-0.5 * c, 0.5 * s))];
        assert_eq!(lanes.steer(&mut walkers), [true]);
        assert_eq!(walkers[0].0, P2::new(5.1, 3.6));
        assert!((walkers[0].1 - V2::new(-0.5, 0.0)).norm() < 1e-12, "{walkers:?}");
    }

    #[test]
    fn a_walker_crossing_a_lane_or_off_it_keeps_its_heading() {
        let lanes = lanes_along_x();
        let across = V2::new(80f64.to_radians().cos(), 80f64.to_radians().sin()) * 0.3;
        let along = V2::new(0.4, 0.0);
        // Crossing at 80°; a metre off the lane; beyond its end.
        let mut walkers =
            [(P2::new(5.0, 4.0), across), (P2::new(5.0, 5.0), along), (P2::new(9.0, 4.0), along)];
        let before = walkers;
        assert_eq!(lanes.steer(&mut walkers), [false, false, false]);
        assert_eq!(walkers, before);
    }

    /// A tracker following one walker at `v` from `from` for `seconds`, a blob every 0.1 s, each
    /// `wobble` metres off the line alternately either side.
    fn tracker_of(from: P2, v: V2, seconds: f64, wobble: f64) -> MoverTracker {
        let n = (seconds / 0.1).round() as usize;
        let across = V2::new(-v.y, v.x).normalize();
        let history: Vec<(f64, P2)> = (0..=n)
            .map(|k| {
                let t = k as f64 * 0.1;
                (t, from + v * t + across * (wobble * if k % 2 == 0 { 1.0 } else { -1.0 }))
            })
            .collect();
        let t = history.last().unwrap().0;
        MoverTracker {
            tracks: vec![Track {
                position: from + v * t,
                velocity: v,
                last_seen: t,
                hits: history.len() as u32,
                history,
                pings: Vec::new(),
                still: false,
            }],
        }
    }

    /// A prior map 18 m × 8 m of 0.5 m cells, its `columns` of cells standing (1) top to bottom.
    fn prior_standing_in_columns(columns: std::ops::Range<usize>) -> Grid {
        let mut prior = Grid::new(P2::new(0.0, 0.0), 0.5, 36, 16, 0.0);
        for j in 0..16 {
            for i in columns.clone() {
                prior.set(i, j, 1.0);
            }
        }
        prior
    }

    /// The x of every point of `lanes`, the least and the greatest.
    fn xs_of(lanes: &Lanes) -> (Vec<f64>, f64, f64) {
        let xs: Vec<f64> = lanes.points.iter().map(|p| p.at.x).collect();
        let (lo, hi) = xs.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
        (xs, lo, hi)
    }

    #[test]
    fn a_walk_followed_for_two_seconds_is_remembered_on_along_its_line_up_to_what_stops_it() {
        // West along y = 4 at 0.45 m/s from x = 6, followed 2.5 s; a wall of the prior map at
        // x ≤ 1 (cells of 0.5 m: the first cell free of it is x ∈ [1, 1.5]).
        // Blobs 5 cm either side of the line: the heading is known well enough to go on 4 m.
        let tracker = tracker_of(P2::new(6.0, 4.0), V2::new(-0.45, 0.0), 2.5, 0.05);
        let prior = prior_standing_in_columns(0..2);
        let mut lanes = Lanes::default();
        lanes.learn(&tracker, 2.5, Some(&prior));
        let (xs, lo, hi) = xs_of(&lanes);
        // Seen last at x = 4.875; on 4 m east, and west up to the wall.
        assert!((hi - (4.875 + EXTEND_M)).abs() < 0.01, "{xs:?}");
        assert!((1.0..1.5).contains(&lo), "{xs:?}");
        let mut sorted = xs.clone();
        sorted.sort_by(f64::total_cmp);
        // SPACING_M apart.
        assert!(sorted.windows(2).all(|w| (w[1] - w[0] - SPACING_M).abs() < 0.01), "{sorted:?}");
        // Along the line (the fit of a wobbly walk is off by a few degrees).
        assert!(
            lanes.points.iter().all(|p| (p.at.y - 4.0).abs() < 0.2 && p.axis.x.abs() > 0.99),
            "{:?}",
            lanes.points
        );
        // Learning the same walk again adds nothing.
        let n = lanes.points.len();
        lanes.learn(&tracker, 2.5, Some(&prior));
        assert_eq!(lanes.points.len(), n);
    }

    #[test]
    fn a_walk_followed_briefly_or_heard_too_scattered_is_not_a_lane() {
        let mut lanes = Lanes::default();
        // 1.5 s is not long enough.
        lanes.learn(&tracker_of(P2::new(6.0, 4.0), V2::new(-0.45, 0.0), 1.5, 0.2), 1.5, None);
        assert!(lanes.points.is_empty());
        // Blobs 1 m either side of the line leave the heading uncertain by more than 15°.
        lanes.learn(&tracker_of(P2::new(6.0, 4.0), V2::new(-0.45, 0.0), 2.5, 1.0), 2.5, None);
        assert!(lanes.points.is_empty());
    }

    #[test]
    fn a_lane_goes_on_beyond_its_walk_only_as_far_as_its_line_is_known_across() {
        // The same walk west along y = 4, its blobs 0.3 m either side of the line: the heading
        // is known to ten degrees or so, not to one or two.
        let tracker = tracker_of(P2::new(6.0, 4.0), V2::new(-0.45, 0.0), 2.5, 0.3);
        let settled = tracker.settled(2.5, SETTLED_S, SLOWEST_MPS, HEADING_SD_DEG.to_radians());
        let sd = settled[0].2;
        let reach = KNOWN_ACROSS_M / sd.tan();
        assert!((0.5..EXTEND_M - 1.0).contains(&reach), "σ {:.2}°: {reach:.2} m", sd.to_degrees());
        let mut lanes = Lanes::default();
        lanes.learn(&tracker, 2.5, None);
        let (xs, lo, hi) = xs_of(&lanes);
        // Steps of SPACING_M, as many as the reach rounds to, either side of x = 4.875.
        let last = (reach / SPACING_M).round() * SPACING_M;
        assert!((hi - 4.875 - last).abs() < 0.05, "reach {reach:.2}: {xs:?}");
        assert!((4.875 - lo - last).abs() < 0.05, "reach {reach:.2}: {xs:?}");
    }

    #[test]
    fn a_walker_tracked_inside_what_the_prior_map_has_standing_leaves_no_lane() {
        // The walk of the first test, ending inside a block of the prior map at x ∈ [4.5, 5.5].
        let tracker = tracker_of(P2::new(6.0, 4.0), V2::new(-0.45, 0.0), 2.5, 0.2);
        let prior = prior_standing_in_columns(9..11);
        let mut lanes = Lanes::default();
        lanes.learn(&tracker, 2.5, Some(&prior));
        assert!(lanes.points.is_empty(), "{:?}", lanes.points);
    }

    /// A straight path from `a` to `b`.
    fn path(a: (f64, f64), b: (f64, f64)) -> Vec<P2> {
        vec![P2::new(a.0, a.1), P2::new(b.0, b.1)]
    }

    #[test]
    fn a_path_across_a_lane_enters_it_where_its_band_begins() {
        let lanes = lanes_along_x();
        // North across y = 4 at x = 5; the band is 0.8 m either side.
        let c = crossing_ahead(&lanes, &path((5.0, 2.0), (5.0, 6.0)), 0.8, 2.0, |_| 1.0).unwrap();
        assert!((c.entry_m - 1.2).abs() < 0.1 + 1e-9 && (c.entry.y - 3.2).abs() < 0.1 + 1e-9, "{c:?}");
        assert!((c.inside_m - 1.6).abs() < 0.2 + 1e-9, "{c:?}");
        // Watched: the lane's points within 1 m of the stretch inside, x = 4 .. 6.
        let mut xs: Vec<f64> = c.watch.iter().map(|q| q.x).collect();
        xs.sort_by(f64::total_cmp);
        assert_eq!(xs, [4.0, 4.5, 5.0, 5.5, 6.0]);
        // Too far ahead to decide yet; or starting inside the lane.
        assert_eq!(crossing_ahead(&lanes, &path((5.0, 2.0), (5.0, 6.0)), 0.8, 1.0, |_| 1.0), None);
        assert_eq!(crossing_ahead(&lanes, &path((5.0, 3.5), (5.0, 6.0)), 0.8, 2.0, |_| 1.0), None);
        // Beside the lane, never in it.
        assert_eq!(crossing_ahead(&lanes, &path((5.0, 2.0), (9.0, 2.0)), 0.8, 9.0, |_| 1.0), None);
    }

    #[test]
    fn who_comes_along_the_lane_and_who_has_walked_by() {
        let lanes = lanes_along_x();
        let c = crossing_ahead(&lanes, &path((5.0, 2.0), (5.0, 6.0)), 0.8, 2.0, |_| 1.0).unwrap();
        let coming = (P2::new(6.0, 4.0), V2::new(-0.4, 0.0));
        let going = (P2::new(4.0, 4.0), V2::new(-0.4, 0.0));
        let elsewhere = (P2::new(8.0, 4.0), V2::new(-0.4, 0.0));
        assert!(c.coming(&[coming]) && !c.walked_away(&[coming]));
        assert!(!c.coming(&[going]) && c.walked_away(&[going]));
        assert!(!c.coming(&[elsewhere]) && !c.walked_away(&[elsewhere]), "off the watched stretch");
    }

    #[test]
    fn a_drip_stand_hides_the_lane_behind_it_from_sonar() {
        // Open floor, 0.1 m cells, a drip stand at (6, 3).
        let mut map = Grid::new(P2::new(0.0, 0.0), 0.1, 100, 60, 0.0);
        let (i, j) = map.cell_of(P2::new(6.0, 3.0)).unwrap();
        map.set(i, j, 1.0);
        let half = 12.5f64.to_radians();
        let from = P2::new(4.0, 3.0);
        assert!(!heard_from(&map, from, P2::new(7.0, 3.2), 3.4, half, 0.5), "behind it, in the beam");
        assert!(heard_from(&map, from, P2::new(6.3, 4.5), 3.4, half, 0.5), "45° off it");
        assert!(
            heard_from(&map, from, P2::new(6.3, 3.0), 3.4, half, 0.5),
            "just behind it: within the margin"
        );
        assert!(!heard_from(&map, from, P2::new(4.0, 6.5), 3.4, half, 0.5), "beyond the sonar's range");
        let c = Crossing {
            entry_m: 0.0,
            entry: from,
            inside_m: 0.0,
            inside: vec![from],
            watch: vec![P2::new(6.3, 4.5)],
        };
        assert!(!c.unheard(&map, from, 3.4, half, 0.5));
        let hidden = Crossing { watch: vec![P2::new(6.3, 4.5), P2::new(7.0, 3.2)], ..c };
        assert!(hidden.unheard(&map, from, 3.4, half, 0.5));
    }
}
