//! Tracking things that move, from the echoes nothing settled explains (`Shared::movers`): the
//! echoes of one scan are grouped into blobs, each blob follows the nearest track (an α-β filter
//! on position and velocity), and a track's predicted positions over the next seconds are what
//! a planner keeps away from — so that the robot crosses behind a walking person, not in front.
//! A walker who goes unheard — behind a drip stand, which returns every beam pointed at them
//! first — walks on at their velocity for [`COAST_S`], and is found again where they walked to.
//!
//! A thing that stands still but was only just found (a bin, a crate) seems to move too: its
//! echo is placed on the beam's axis, which the robot carries along, and it passes from beam to
//! beam as the robot turns. What tells the two apart is what sonar measures sharply, the range:
//! a track whose every echo is the range, within [`STILL_FIT_M`], from one fixed round thing of
//! radius at most [`STILL_RADIUS_M`] inside the beam that heard it is taken to stand still
//! ([`still_fit`]). A walker coming nearer or going away, or passing from one beam to the next
//! while the robot stands, fits no such thing. A track taken for a mover is taken to stand after
//! all when what it heard over the last 3 s, from places a metre apart, fits closely.

use sparta_drivers::geometry::{P2, V2, wrap_angle};

/// One sonar echo nothing settled explains, as the tracker takes it.
#[derive(Debug, Clone, PartialEq)]
pub struct Heard {
    pub ping: Ping,
    /// Where on its arc the echo likely came from (points a grid cell or so apart).
    pub points: Vec<P2>,
}

/// What one sonar reading measured: from where, along which axis, how far.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ping {
    /// The transducer, world frame.
    pub origin: P2,
    /// The beam's axis, radians, world frame.
    pub heading: f64,
    /// Half the beam's opening angle, radians.
    pub half_angle: f64,
    /// The range heard, metres.
    pub range: f64,
}

impl Ping {
    /// The point on the beam's axis at the range heard: where a map places the echo.
    pub fn axis_point(&self) -> P2 {
        self.origin + V2::new(self.heading.cos(), self.heading.sin()) * self.range
    }
}

/// One moving thing.
#[derive(Debug, Clone, PartialEq)]
pub struct Track {
    pub position: P2,
    /// Metres per second.
    pub velocity: V2,
    /// Mission time of the last blob that updated it, seconds.
    pub last_seen: f64,
    /// Blobs that updated it.
    pub hits: u32,
    /// The blobs of the last [`HEADING_WINDOW_S`] (mission time, position): the line it walks.
    pub history: Vec<(f64, P2)>,
    /// The echoes of the last [`HEADING_WINDOW_S`] (mission time, echo).
    pub pings: Vec<(f64, Ping)>,
    /// Whether the track may stand still: its pings have fitted one thing standing still
    /// ([`still_fit`]) at every update so far. Once they do not, it has moved, and it stays a
    /// mover — a walker who stops may walk on (and one passing a robot that only turns keeps the
    /// range, like a big round thing would) — unless the pings of its window, heard from places
    /// [`STILL_AGAIN_APART_M`] apart, fit a still thing closely ([`STILL_AGAIN_FIT_M`]).
    pub still: bool,
}

impl Track {
    /// Seen often enough for its velocity to count, and moving: not fitting one thing standing
    /// still.
    pub fn is_walker(&self) -> bool {
        self.hits >= CONFIRM_HITS && !self.still && self.velocity.norm() > 0.1
    }

    /// The velocity fitted to [`Track::history`] by least squares: steadier than the α-β
    /// filter's, which swings with whichever side of the walker the echoes came from.
    pub fn fitted_velocity(&self) -> Option<V2> {
        self.fitted_since(f64::NEG_INFINITY)
    }

    /// The velocity fitted to the blobs of [`Track::history`] from mission time `from` on (at
    /// least 3 of them).
    pub fn fitted_since(&self, from: f64) -> Option<V2> {
        self.fit_since(from).map(|f| f.velocity)
    }

    /// The least-squares walk through the blobs of [`Track::history`] from mission time `from`
    /// on (at least 3 of them, spread in time).
    fn fit_since(&self, from: f64) -> Option<WalkFit<'_>> {
        let recent: Vec<&(f64, P2)> = self.history.iter().filter(|h| h.0 >= from).collect();
        let n = recent.len() as f64;
        if n < 3.0 {
            return None;
        }
        let t0 = recent.iter().map(|h| h.0).sum::<f64>() / n;
        let p0 = recent.iter().map(|h| h.1.coords).sum::<V2>() / n;
        let var: f64 = recent.iter().map(|h| (h.0 - t0).powi(2)).sum();
        (var > 1e-9).then(|| {
            let velocity = recent.iter().map(|h| (h.1.coords - p0) * (h.0 - t0)).sum::<V2>() / var;
            WalkFit { blobs: recent, t0, p0, var, velocity }
        })
    }
}

/// A walk at constant velocity fitted to a track's blobs by least squares ([`Track::fit_since`]).
struct WalkFit<'a> {
    blobs: Vec<&'a (f64, P2)>,
    /// Mean time and position of the blobs.
    t0: f64,
    p0: V2,
    /// Σ (t − t0)².
    var: f64,
    velocity: V2,
}

impl WalkFit<'_> {
    /// One standard error of the fitted heading, radians: the blobs' scatter across the fitted
    /// walk, over the spread of their times, over the speed.
    fn heading_sd(&self) -> f64 {
        let v = self.velocity;
        let n = self.blobs.len() as f64;
        let across = V2::new(-v.y, v.x) / v.norm();
        let misfit: f64 = self
            .blobs
            .iter()
            .map(|h| (h.1.coords - self.p0 - v * (h.0 - self.t0)).dot(&across).powi(2))
            .sum();
        (misfit / (n - 2.0).max(1.0) / self.var).sqrt() / v.norm()
    }
}

/// The tracks, and how blobs become and follow them.
#[derive(Debug, Clone, PartialEq)]
pub struct MoverTracker {
    pub tracks: Vec<Track>,
}

/// Echo points closer than this belong to one blob, metres.
const BLOB_LINK_M: f64 = 0.5;
/// A blob this near a track's predicted position updates it, metres.
const GATE_M: f64 = 0.8;
/// α-β gains (position, velocity).
const ALPHA: f64 = 0.5;
const BETA: f64 = 0.15;
/// A track unseen this long is dropped, seconds.
const FORGET_S: f64 = 1.5;
/// ... a walker's (a confirmed moving track): one that walks behind a drip stand is still there
/// while the stand returns every beam pointed at it, seconds.
const COAST_S: f64 = 4.0;
/// How much wider the gate grows per second a track goes unseen, metres (a walker's
/// velocity is known to a few tenths of a metre per second).
const GATE_GROWTH_MPS: f64 = 0.3;
/// Fastest believable mover, m/s (beyond: echo noise, not motion).
const MAX_SPEED_MPS: f64 = 1.0;
/// Blobs a track needs before its velocity counts.
const CONFIRM_HITS: u32 = 3;
/// A track counts as settled ([`MoverTracker::settled`]) only when heard this recently, seconds
/// (two scans, and one missed).
const SETTLED_HEARD_S: f64 = 0.6;
/// How far back a track's heading is fitted, seconds.
const HEADING_WINDOW_S: f64 = 3.0;
/// The largest range misfit, metres, with which a track's echoes still count as one thing
/// standing still: sonar's noise (1 cm) plus a square's corners (a 0.6 m crate is 0.3 m across
/// its faces, 0.42 m across its corners).
const STILL_FIT_M: f64 = 0.08;
/// A mover is taken to stand after all when the pings of its window, heard from places at least
/// this far apart (metres), fit one thing standing still within [`STILL_AGAIN_FIT_M`]: a pallet
/// first heard obliquely from afar, together with its near side, fits no disc for a scan or two,
/// and as a walker riding along beside the robot it closed the way out of a person's path
/// (workshop, hybrid seed 8). Heard from one place, the fit says little (a walker passing a
/// robot that only turns keeps the range); a walker who stopped fits too, and once it walks on
/// its echoes stop fitting within a scan or two and it is a mover again.
const STILL_AGAIN_APART_M: f64 = 1.0;
/// ... the fit that takes: half of [`STILL_FIT_M`], metres.
const STILL_AGAIN_FIT_M: f64 = 0.5 * STILL_FIT_M;
/// The largest round thing a still one is fitted as, metres.
const STILL_RADIUS_M: f64 = 0.5;

impl Default for MoverTracker {
    fn default() -> Self {
        Self::new()
    }
}

impl MoverTracker {
    /// No tracks.
    pub fn new() -> Self {
        Self { tracks: Vec::new() }
    }

    /// Take one scan's unexplained echoes at mission time `now`.
    pub fn update<'a>(&mut self, now: f64, heard: impl IntoIterator<Item = &'a Heard>) {
        let heard: Vec<&Heard> = heard.into_iter().collect();
        let mut taken = vec![false; self.tracks.len()];
        for (blob, members) in blobs(&heard) {
            let pings = members.iter().map(|&k| (now, heard[k].ping));
            let nearest = self
                .tracks
                .iter()
                .enumerate()
                .filter(|(k, _)| !taken.get(*k).copied().unwrap_or(true))
                .filter_map(|(k, t)| {
                    let unseen = now - t.last_seen;
                    let d = (t.position + t.velocity * unseen - blob).norm();
                    (d <= GATE_M + GATE_GROWTH_MPS * unseen).then_some((k, d))
                })
                .min_by(|a, b| a.1.total_cmp(&b.1));
            match nearest {
                Some((k, _)) => {
                    taken[k] = true;
                    let t = &mut self.tracks[k];
                    let dt = (now - t.last_seen).max(1e-3);
                    let predicted = t.position + t.velocity * dt;
                    let r = blob - predicted;
                    t.position = predicted + r * ALPHA;
                    t.velocity += r * (BETA / dt);
                    if t.velocity.norm() > MAX_SPEED_MPS {
                        t.velocity *= MAX_SPEED_MPS / t.velocity.norm();
                    }
                    t.last_seen = now;
                    t.hits += 1;
                    t.history.retain(|h| now - h.0 <= HEADING_WINDOW_S);
                    t.history.push((now, blob));
                    t.pings.retain(|h| now - h.0 <= HEADING_WINDOW_S);
                    t.pings.extend(pings);
                    let fits =
                        |bound: f64| still_fit(&t.pings.iter().map(|h| h.1).collect::<Vec<_>>()) <= bound;
                    t.still = if t.still {
                        fits(STILL_FIT_M)
                    } else {
                        heard_from_apart(&t.pings, STILL_AGAIN_APART_M) && fits(STILL_AGAIN_FIT_M)
                    };
                }
                None => {
                    // A new track is not matched again within the same scan.
                    self.tracks.push(Track {
                        position: blob,
                        velocity: V2::zeros(),
                        last_seen: now,
                        hits: 1,
                        history: vec![(now, blob)],
                        pings: pings.collect(),
                        still: true,
                    });
                    taken.push(true);
                }
            }
        }
        self.tracks.retain(|t| now - t.last_seen <= if t.is_walker() { COAST_S } else { FORGET_S });
    }

    /// Where the confirmed moving tracks will be over the next `horizon` seconds, every `step`
    /// seconds, from `now`: each of [`MoverTracker::walkers`] walking on at its velocity, one
    /// list per walker, in that order.
    pub fn predicted(&self, now: f64, horizon: f64, step: f64) -> Vec<Vec<P2>> {
        let n = (horizon / step.max(1e-3)).ceil() as usize;
        self.walkers(now)
            .into_iter()
            .map(|(from, v)| (1..=n).map(|k| from + v * (k as f64 * step)).collect())
            .collect()
    }

    /// The moving tracks as walkers: their velocity fitted over the last [`HEADING_WINDOW_S`] —
    /// or, while that fit hardly moves or disagrees with the α-β filter (a walker that just
    /// turned round, whom it still averages both ways), over the last half of it, and failing
    /// that the α-β filter's — and where each is at `now`, walked on at that velocity from its
    /// last blob (up to [`COAST_S`] ago, for one unheard behind something).
    pub fn walkers(&self, now: f64) -> Vec<(P2, V2)> {
        self.moving()
            .map(|t| {
                let agrees = |v: &V2| v.norm() > 0.1 && v.dot(&t.velocity) > 0.0;
                let v = t
                    .fitted_velocity()
                    .filter(agrees)
                    .or_else(|| t.fitted_since(now - 0.5 * HEADING_WINDOW_S).filter(agrees))
                    .unwrap_or(t.velocity);
                (t.position + v * (now - t.last_seen), v)
            })
            .collect()
    }

    /// The moving tracks followed for at least `span` seconds (by their blobs of the last
    /// [`HEADING_WINDOW_S`]) at a steady velocity: fitted over the window at `slowest` m/s or
    /// more, agreeing with the α-β filter's, and with a heading known to within `heading_sd`
    /// radians (one standard error of the fitted velocity across it, from how far the blobs
    /// stray from the fitted walk), and heard within [`SETTLED_HEARD_S`] of `now`: one walking on
    /// unheard, behind something, is where its velocity takes it, not where it was heard walk.
    /// Where each is at `now`, that velocity, and that standard error, radians.
    pub fn settled(&self, now: f64, span: f64, slowest: f64, heading_sd: f64) -> Vec<(P2, V2, f64)> {
        self.moving()
            .filter(|t| now - t.last_seen <= SETTLED_HEARD_S)
            .filter(|t| t.history.last().zip(t.history.first()).is_some_and(|(l, f)| l.0 - f.0 >= span))
            .filter_map(|t| {
                let fit = t
                    .fit_since(f64::NEG_INFINITY)
                    .filter(|f| f.velocity.norm() >= slowest && f.velocity.dot(&t.velocity) > 0.0)?;
                let sd = fit.heading_sd();
                (sd <= heading_sd).then(|| (t.position + t.velocity * (now - t.last_seen), fit.velocity, sd))
            })
            .collect()
    }

    /// The tracks seen often enough for their velocity to count, and moving: not fitting one
    /// thing standing still.
    fn moving(&self) -> impl Iterator<Item = &Track> + '_ {
        self.tracks.iter().filter(|t| t.is_walker())
    }
}

/// Whether two of `pings` were heard from transducers at least `apart` metres apart.
fn heard_from_apart(pings: &[(f64, Ping)], apart: f64) -> bool {
    pings
        .iter()
        .enumerate()
        .any(|(k, a)| pings[k + 1..].iter().any(|b| (a.1.origin - b.1.origin).norm() >= apart))
}

/// The groups of echoes whose points are linked by [`BLOB_LINK_M`]: each group's centroid and
/// the echoes in it.
fn blobs(heard: &[&Heard]) -> Vec<(P2, Vec<usize>)> {
    let owner: Vec<usize> =
        heard.iter().enumerate().flat_map(|(k, h)| h.points.iter().map(move |_| k)).collect();
    let points: Vec<P2> = heard.iter().flat_map(|h| h.points.iter().copied()).collect();
    let mut group: Vec<usize> = (0..points.len()).collect();
    fn root(g: &mut [usize], mut i: usize) -> usize {
        while g[i] != i {
            g[i] = g[g[i]];
            i = g[i];
        }
        i
    }
    for a in 0..points.len() {
        for b in a + 1..points.len() {
            if (points[a] - points[b]).norm() <= BLOB_LINK_M {
                let (ra, rb) = (root(&mut group, a), root(&mut group, b));
                group[ra] = rb;
            }
        }
    }
    let mut sums: std::collections::BTreeMap<usize, (V2, usize, Vec<usize>)> = Default::default();
    for (i, p) in points.iter().enumerate() {
        let r = root(&mut group, i);
        let e = sums.entry(r).or_insert((V2::zeros(), 0, Vec::new()));
        e.0 += p.coords;
        e.1 += 1;
        if e.2.last() != Some(&owner[i]) {
            e.2.push(owner[i]);
        }
    }
    sums.into_values().map(|(s, n, members)| (P2::from(s / n as f64), members)).collect()
}

/// How nearly `pings` fit one round thing standing still: the smallest, over discs (centre c,
/// radius r ≤ [`STILL_RADIUS_M`]), of the largest `|range heard − range the disc returns|`,
/// metres ([`disc_range`]; ∞ when some ping's beam misses every disc). Searched on a 0.1 m grid
/// of centres round where the echoes were with r in 0.1 m steps, then on a 0.02 m grid round the
/// best with r in 0.025 m steps.
pub fn still_fit(pings: &[Ping]) -> f64 {
    let (mut lo, mut hi) = (V2::repeat(f64::INFINITY), V2::repeat(f64::NEG_INFINITY));
    for p in pings {
        let a = p.axis_point().coords;
        let reach = V2::repeat(p.range * p.half_angle.tan() + STILL_RADIUS_M);
        lo = lo.inf(&(a - reach));
        hi = hi.sup(&(a + reach));
    }
    if pings.is_empty() {
        return 0.0;
    }
    // The largest misfit of one disc, given up on once it exceeds `bound`.
    let misfit = |c: P2, r: f64, bound: f64| {
        let mut worst = 0.0_f64;
        for p in pings {
            worst = worst.max((disc_range(p, c, r) - p.range).abs());
            if worst >= bound {
                break;
            }
        }
        worst
    };
    let search = |from: V2, to: V2, step: f64, radii: &[f64], best: (f64, P2, f64)| {
        let n = ((to - from) / step).map(|x| x.ceil().max(0.0) as usize);
        let mut best = best;
        for i in 0..=n.x {
            for j in 0..=n.y {
                let c = P2::from(from + V2::new(i as f64, j as f64) * step);
                for &r in radii {
                    let m = misfit(c, r, best.0);
                    if m < best.0 {
                        best = (m, c, r);
                    }
                }
            }
        }
        best
    };
    let radii: Vec<f64> = (0..=5).map(|k| (k as f64 * 0.1).min(STILL_RADIUS_M)).collect();
    let coarse = search(lo, hi, 0.1, &radii, (f64::INFINITY, P2::origin(), 0.0));
    if !coarse.0.is_finite() {
        return f64::INFINITY;
    }
    let radii: Vec<f64> =
        (-2..=2).map(|k| (coarse.2 + k as f64 * 0.025).clamp(0.0, STILL_RADIUS_M)).collect();
    let around = V2::repeat(0.1);
    search(coarse.1.coords - around, coarse.1.coords + around, 0.02, &radii, coarse).0
}

/// The range a still disc (centre `c`, radius `r`) returns to `ping`'s beam: the nearest point of
/// it along any ray within the beam — `|c − origin| − r` when c lies within the beam, farther
/// along the edge ray nearest c otherwise; ∞ when no ray meets it or the transducer is inside.
fn disc_range(ping: &Ping, c: P2, r: f64) -> f64 {
    let to = c - ping.origin;
    let d = to.norm();
    if d <= r {
        return f64::INFINITY;
    }
    let off = wrap_angle(to.y.atan2(to.x) - ping.heading).abs() - ping.half_angle;
    if off <= 0.0 {
        return d - r;
    }
    let across = d * off.sin();
    if off >= std::f64::consts::FRAC_PI_2 || across > r {
        return f64::INFINITY;
    }
    d * off.cos() - (r * r - across * across).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    const HALF: f64 = 12.5 * std::f64::consts::PI / 180.0;

    /// An echo heard from `origin` along `heading` at `range`, its arc narrowed to the axis point.
    fn ping(origin: P2, heading: f64, range: f64) -> Heard {
        let ping = Ping { origin, heading, half_angle: HALF, range };
        Heard { ping, points: vec![ping.axis_point()] }
    }

    /// An echo of whatever is at `at`, heard on the beam pointing straight at it.
    fn toward(origin: P2, at: P2) -> Heard {
        let to = at - origin;
        ping(origin, to.y.atan2(to.x), to.norm())
    }

    #[test]
    fn a_walker_is_tracked_and_its_path_predicted() {
        // A person walking +x at 0.4 m/s, seen by a robot at the origin as two echo points a
        // cycle apart 0.2 s.
        let mut tr = MoverTracker::new();
        let o = P2::origin();
        for k in 0..30 {
            let t = k as f64 * 0.2;
            let x = 5.0 + 0.4 * t;
            tr.update(t, &[toward(o, P2::new(x, 2.0)), toward(o, P2::new(x + 0.1, 2.05))]);
        }
        assert_eq!(tr.tracks.len(), 1);
        assert!(!tr.tracks[0].still, "its ranges grow while the robot stands");
        let v = tr.tracks[0].velocity;
        assert!((v.x - 0.4).abs() < 0.05 && v.y.abs() < 0.05, "{v:?}");
        let ahead = tr.predicted(5.8, 1.0, 0.5).concat();
        assert_eq!(ahead.len(), 2);
        assert!((ahead[1].x - (5.0 + 0.4 * 5.8 + 0.05 + 0.4)).abs() < 0.1, "{ahead:?}");
        let walkers = tr.walkers(5.8);
        assert_eq!(walkers.len(), 1);
        let (at, v) = walkers[0];
        assert!((at.y - 2.025).abs() < 0.05 && (v.x - 0.4).abs() < 0.02 && v.y.abs() < 0.02, "{walkers:?}");
    }

    #[test]
    fn a_walker_followed_two_seconds_along_a_line_is_settled() {
        // Walking +x at 0.4 m/s, 2 m from a standing robot, a blob every 0.2 s, alternately
        // 0.1 m either side of the line (echoes from either side of the person).
        let mut tr = MoverTracker::new();
        let o = P2::origin();
        let mut settled_at = None;
        for k in 0..16 {
            let t = k as f64 * 0.2;
            let y = 2.0 + if k % 2 == 0 { 0.1 } else { -0.1 };
            tr.update(t, &[toward(o, P2::new(1.0 + 0.4 * t, y))]);
            let settled: Vec<_> =
                tr.settled(t, 2.0, 0.2, 15f64.to_radians()).into_iter().map(|(p, v, _)| (p, v)).collect();
            if settled_at.is_none() && !settled.is_empty() {
                settled_at = Some((t, settled[0]));
            }
        }
        let (t, (_, v)) = settled_at.expect("settled");
        assert!((2.0..2.3).contains(&t), "after 2 s of blobs: {t}");
        assert!((v - V2::new(0.4, 0.0)).norm() < 0.1, "{v:?}");
        // Asked for a heading known to within 1°, the same walk is not settled.
        assert!(tr.settled(3.0, 2.0, 0.2, 1f64.to_radians()).is_empty());
        // Unheard since t = 3.0 (gone behind something): settled for two scans, not after.
        assert_eq!(tr.settled(3.0 + SETTLED_HEARD_S - 0.05, 2.0, 0.2, 15f64.to_radians()).len(), 1);
        assert!(tr.settled(3.0 + SETTLED_HEARD_S + 0.05, 2.0, 0.2, 15f64.to_radians()).is_empty());
    }

    #[test]
    fn a_walker_who_turns_round_stays_a_walker_going_the_new_way() {
        // Walking away down the beam at 0.4 m/s for 2 s, then back for 1.2 s: over the last 3 s
        // the fit averages both ways to next to nothing; over the last 1.5 s it walks back.
        let mut tr = MoverTracker::new();
        let mut t = 0.0;
        for k in 0..=16 {
            t = k as f64 * 0.2;
            let x = 2.0 + 0.4 * t.min(2.0) - 0.4 * (t - 2.0).max(0.0);
            tr.update(t, &[ping(P2::origin(), 0.0, x)]);
        }
        let fit = tr.tracks[0].fitted_velocity().unwrap();
        assert!(fit.norm() < 0.15, "{fit:?}");
        let walkers = tr.walkers(t);
        assert_eq!(walkers.len(), 1, "still a walker");
        let v = walkers[0].1;
        assert!(v.x < -0.3 && v.y.abs() < 1e-9, "going back: {v:?}");
    }

    #[test]
    fn two_new_blobs_in_one_scan_make_two_tracks() {
        let mut tr = MoverTracker::new();
        let o = P2::new(0.0, -1.0);
        tr.update(0.0, &[toward(o, P2::new(0.0, 0.0)), toward(o, P2::new(3.0, 0.0))]);
        tr.update(
            0.2,
            &[toward(o, P2::new(0.05, 0.0)), toward(o, P2::new(3.05, 0.0)), toward(o, P2::new(6.0, 0.0))],
        );
        assert_eq!(tr.tracks.len(), 3);
        assert!(tr.tracks.iter().take(2).all(|t| t.hits == 2 && t.pings.len() == 2));
    }

    #[test]
    fn a_still_thing_predicts_nothing_and_a_vanished_one_is_forgotten() {
        let mut tr = MoverTracker::new();
        for k in 0..10 {
            tr.update(k as f64 * 0.2, &[toward(P2::origin(), P2::new(1.0, 1.0))]);
        }
        assert!(tr.predicted(2.0, 2.0, 0.5).is_empty());
        assert!(tr.walkers(2.0).is_empty(), "a still thing is no walker");
        tr.update(4.0, &[]);
        assert!(tr.tracks.is_empty());
    }

    #[test]
    fn a_walker_gone_behind_something_is_still_walking_there_for_a_while() {
        // Walking +x at 0.4 m/s, 2 m from a standing robot, a blob every 0.2 s for 2 s; then a
        // drip stand returns every beam pointed at them.
        let mut tr = MoverTracker::new();
        let o = P2::origin();
        for k in 0..=10 {
            let t = k as f64 * 0.2;
            tr.update(t, &[toward(o, P2::new(1.0 + 0.4 * t, 2.0))]);
        }
        let last = tr.tracks[0].position.x;
        // Unheard for 3 s (beyond the 1.5 s a track nothing confirms is kept): still a walker,
        // carried on at its velocity, and its path ahead predicted from there.
        for k in 1..=15 {
            tr.update(2.0 + k as f64 * 0.2, &[]);
        }
        let walkers = tr.walkers(5.0);
        assert_eq!(walkers.len(), 1);
        let (at, v) = walkers[0];
        assert!((v - V2::new(0.4, 0.0)).norm() < 0.05, "{v:?}");
        assert!((at.x - (last + 3.0 * v.x)).abs() < 1e-9 && (at.y - 2.0).abs() < 0.05, "{at:?}");
        let ahead = tr.predicted(5.0, 1.0, 0.5).concat();
        assert!((ahead[1] - (at + v)).norm() < 1e-9, "{ahead:?}");
        // Seen again where it walked on (3 s × 0.4 m/s on: farther from its last blob than the
        // 0.8 m gate), it is the same track.
        tr.update(5.2, &[toward(o, P2::new(1.0 + 0.4 * 5.2, 2.0))]);
        assert_eq!(tr.tracks.len(), 1, "{:?}", tr.tracks);
        assert_eq!(tr.tracks[0].hits, 12);
        // Unheard for more than 4 s, it is forgotten.
        tr.update(9.3, &[]);
        assert!(tr.tracks.is_empty());
        // A blob seen once is forgotten after 1.5 s.
        tr.update(10.0, &[toward(o, P2::new(1.0, 2.0))]);
        tr.update(11.6, &[]);
        assert!(tr.tracks.is_empty());
    }

    #[test]
    fn the_range_a_disc_returns_is_to_its_nearest_point_within_the_beam() {
        let o = P2::origin();
        let beam = Ping { origin: o, heading: 0.0, half_angle: HALF, range: 0.0 };
        // On the axis: centre distance less the radius.
        assert!((disc_range(&beam, P2::new(2.0, 0.0), 0.5) - 1.5).abs() < 1e-12);
        // 20° off the axis, 7.5° beyond the beam's edge: met by the edge ray, at
        // D cos 7.5° − √(r² − (D sin 7.5°)²) with D = 2 / cos 20° (hand-computed 1.694426).
        let c = P2::new(2.0, 2.0 * 20f64.to_radians().tan());
        assert!((disc_range(&beam, c, 0.5) - 1.694426).abs() < 1e-6, "{}", disc_range(&beam, c, 0.5));
        // 45° off: no ray of the beam meets it; nor does a disc the transducer is inside.
        assert_eq!(disc_range(&beam, P2::new(2.0, 2.0), 0.5), f64::INFINITY);
        assert_eq!(disc_range(&beam, P2::new(0.2, 0.0), 0.5), f64::INFINITY);
    }

    #[test]
    fn a_bin_passed_by_seems_to_slide_but_fits_one_thing_standing_still() {
        // The robot drives +x at 0.5 m/s past a bin of radius 0.3 at (2, 1); its 45° sonar hears
        // the bin while the bin's centre is within the beam, at |c − s| − r, and the echo is placed
        // on the beam's axis — which the robot carries along.
        let (bin, r) = (P2::new(2.0, 1.0), 0.3);
        let beam = std::f64::consts::FRAC_PI_4;
        let mut tr = MoverTracker::new();
        let mut heard = 0;
        for k in 0..16 {
            let t = k as f64 * 0.2;
            let s = P2::new(0.5 * t, 0.0);
            let to = bin - s;
            if wrap_angle(to.y.atan2(to.x) - beam).abs() <= HALF {
                tr.update(t, &[ping(s, beam, to.norm() - r)]);
                heard += 1;
            }
        }
        assert!(heard >= 8, "{heard}");
        assert_eq!(tr.tracks.len(), 1);
        let track = &tr.tracks[0];
        assert!(track.velocity.norm() > 0.1, "the echo slides: {:?}", track.velocity);
        assert!(track.still, "fit {}", still_fit(&track.pings.iter().map(|h| h.1).collect::<Vec<_>>()));
        assert!(tr.walkers(3.0).is_empty() && tr.predicted(3.0, 1.0, 0.5).is_empty());
    }

    #[test]
    fn a_bin_taken_for_a_mover_stands_again_once_heard_well_from_a_metre_apart() {
        // The bin of the test above, heard on the 45° beam and then the 90° one; the first two
        // echoes come from farther off (0.2 m: a wall behind it, say), so no still thing fits
        // and the track is taken for a mover. Once they have left the 3 s window, the rest —
        // heard from places 1.5 m apart — fit the bin, and it stands again.
        let (bin, r) = (P2::new(2.0, 1.0), 0.3);
        let mut tr = MoverTracker::new();
        let (mut was_mover, mut heard) = (false, 0);
        for k in 0..24 {
            let t = k as f64 * 0.2;
            let s = P2::new(0.5 * t, 0.0);
            let to = bin - s;
            for beam in [std::f64::consts::FRAC_PI_4, std::f64::consts::FRAC_PI_2] {
                if wrap_angle(to.y.atan2(to.x) - beam).abs() <= HALF {
                    let off = if heard < 2 { 0.2 } else { 0.0 };
                    tr.update(t, &[ping(s, beam, to.norm() - r + off)]);
                    heard += 1;
                }
            }
            was_mover |= tr.tracks.first().is_some_and(|t| !t.still);
        }
        assert_eq!(tr.tracks.len(), 1);
        assert!(was_mover, "the first echoes fit nothing still");
        let pings: Vec<Ping> = tr.tracks[0].pings.iter().map(|h| h.1).collect();
        assert!(heard_from_apart(&tr.tracks[0].pings, 1.0), "{pings:?}");
        assert!(tr.tracks[0].still, "fit {}", still_fit(&pings));
        assert!(tr.walkers(4.6).is_empty());
    }

    #[test]
    fn a_walker_coming_head_on_fits_nothing_still_within_four_scans() {
        // The robot drives +x at 0.5 m/s; a walker of radius 0.25 comes the other way at 0.4 m/s,
        // 0.1 m off the robot's line: the range closes at 0.9 m/s, more than the robot's own motion
        // explains.
        let mut tr = MoverTracker::new();
        for k in 0..4 {
            let t = k as f64 * 0.25;
            let (s, w) = (P2::new(0.5 * t, 0.0), P2::new(4.0 - 0.4 * t, 0.1));
            tr.update(t, &[ping(s, 0.0, (w - s).norm() - 0.25)]);
        }
        assert_eq!(tr.tracks.len(), 1);
        assert!(!tr.tracks[0].still);
        let pings: Vec<Ping> = tr.tracks[0].pings.iter().map(|h| h.1).collect();
        assert!(still_fit(&pings) > STILL_FIT_M, "{}", still_fit(&pings));
        assert_eq!(tr.walkers(0.75).len(), 1);
    }

    #[test]
    fn a_track_that_moved_stays_a_mover_when_its_ranges_would_fit_a_still_thing_again() {
        let mut tr = MoverTracker::new();
        let o = P2::origin();
        // Walking away along the beam at 0.4 m/s, then standing.
        for k in 0..24 {
            let t = k as f64 * 0.25;
            tr.update(t, &[ping(o, 0.0, 1.0 + 0.4 * t.min(2.0))]);
        }
        let pings: Vec<Ping> = tr.tracks[0].pings.iter().map(|h| h.1).collect();
        assert!(pings.iter().all(|p| (p.range - 1.8).abs() < 1e-9), "the window holds only the standing");
        assert!(still_fit(&pings) < 0.25 * STILL_FIT_M, "they alone fit a still thing");
        assert!(!tr.tracks[0].still);
    }
}
