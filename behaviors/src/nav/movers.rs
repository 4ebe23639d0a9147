//! Tracking things that move, from the echoes nothing settled explains (`Shared::movers`): the
//! points of one scan are grouped into blobs, each blob follows the nearest track (an α-β filter
//! on position and velocity), and a track's predicted positions over the next seconds are what
//! a planner keeps away from — so that the robot crosses behind a walking person, not in front.

use sparta_drivers::geometry::{P2, V2};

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
}

impl Track {
    /// The velocity fitted to [`Track::history`] by least squares: steadier than the α-β
    /// filter's, which swings with whichever side of the walker the echoes came from.
    pub fn fitted_velocity(&self) -> Option<V2> {
        let n = self.history.len() as f64;
        if n < 3.0 {
            return None;
        }
        let t0 = self.history.iter().map(|h| h.0).sum::<f64>() / n;
        let p0 = self.history.iter().map(|h| h.1.coords).sum::<V2>() / n;
        let var: f64 = self.history.iter().map(|h| (h.0 - t0).powi(2)).sum();
        (var > 1e-9).then(|| self.history.iter().map(|h| (h.1.coords - p0) * (h.0 - t0)).sum::<V2>() / var)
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
/// Fastest believable mover, m/s (beyond: echo noise, not motion).
const MAX_SPEED_MPS: f64 = 1.0;
/// Blobs a track needs before its velocity counts.
const CONFIRM_HITS: u32 = 3;
/// How far back a track's heading is fitted, seconds.
const HEADING_WINDOW_S: f64 = 3.0;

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

    /// Take one scan's mover points at mission time `now`.
    pub fn update(&mut self, now: f64, points: &[P2]) {
        let mut taken = vec![false; self.tracks.len()];
        for blob in blobs(points) {
            let nearest = self
                .tracks
                .iter()
                .enumerate()
                .filter(|(k, _)| !taken.get(*k).copied().unwrap_or(true))
                .map(|(k, t)| (k, (t.position + t.velocity * (now - t.last_seen) - blob).norm()))
                .filter(|(_, d)| *d <= GATE_M)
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
                }
                None => {
                    // A new track is not matched again within the same scan.
                    self.tracks.push(Track {
                        position: blob,
                        velocity: V2::zeros(),
                        last_seen: now,
                        hits: 1,
                        history: vec![(now, blob)],
                    });
                    taken.push(true);
                }
            }
        }
        self.tracks.retain(|t| now - t.last_seen <= FORGET_S);
    }

    /// Where the confirmed moving tracks will be over the next `horizon` seconds, every `step`
    /// seconds, from `now`.
    pub fn predicted(&self, now: f64, horizon: f64, step: f64) -> Vec<P2> {
        let n = (horizon / step.max(1e-3)).ceil() as usize;
        self.moving()
            .flat_map(|t| {
                let from = t.position + t.velocity * (now - t.last_seen);
                (1..=n).map(move |k| from + t.velocity * (k as f64 * step))
            })
            .collect()
    }

    /// The moving tracks as walkers: where each is at `now`, and its velocity fitted over the
    /// last [`HEADING_WINDOW_S`] (the α-β filter's while the fit disagrees with it: a walker
    /// that just turned round, whom the fit still averages both ways). A track whose fit says it
    /// hardly moves is none.
    pub fn walkers(&self, now: f64) -> Vec<(P2, V2)> {
        self.moving()
            .filter_map(|t| {
                let fit = t.fitted_velocity().filter(|v| v.norm() > 0.1)?;
                let v = if fit.dot(&t.velocity) > 0.0 { fit } else { t.velocity };
                Some((t.position + t.velocity * (now - t.last_seen), v))
            })
            .collect()
    }

    /// The tracks seen often enough for their velocity to count, and moving.
    fn moving(&self) -> impl Iterator<Item = &Track> + '_ {
        self.tracks.iter().filter(|t| t.hits >= CONFIRM_HITS && t.velocity.norm() > 0.1)
    }
}

/// Centroids of the groups of `points` linked by [`BLOB_LINK_M`].
fn blobs(points: &[P2]) -> Vec<P2> {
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
    let mut sums: std::collections::BTreeMap<usize, (V2, usize)> = Default::default();
    for (i, p) in points.iter().enumerate() {
        let r = root(&mut group, i);
        let e = sums.entry(r).or_insert((V2::zeros(), 0));
        e.0 += p.coords;
        e.1 += 1;
    }
    sums.values().map(|(s, n)| P2::from(s / *n as f64)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_walker_is_tracked_and_its_path_predicted() {
        // A person walking +x at 0.4 m/s, seen as two echo points a cycle apart 0.2 s.
        let mut tr = MoverTracker::new();
        for k in 0..30 {
            let t = k as f64 * 0.2;
            let x = 5.0 + 0.4 * t;
            tr.update(t, &[P2::new(x, 2.0), P2::new(x + 0.1, 2.05)]);
        }
        assert_eq!(tr.tracks.len(), 1);
        let v = tr.tracks[0].velocity;
        assert!((v.x - 0.4).abs() < 0.05 && v.y.abs() < 0.05, "{v:?}");
        let ahead = tr.predicted(5.8, 1.0, 0.5);
        assert_eq!(ahead.len(), 2);
        assert!((ahead[1].x - (5.0 + 0.4 * 5.8 + 0.05 + 0.4)).abs() < 0.1, "{ahead:?}");
        let walkers = tr.walkers(5.8);
        assert_eq!(walkers.len(), 1);
        let (at, v) = walkers[0];
        assert!((at.y - 2.025).abs() < 0.05 && (v.x - 0.4).abs() < 0.02 && v.y.abs() < 0.02, "{walkers:?}");
    }

    #[test]
    fn two_new_blobs_in_one_scan_make_two_tracks() {
        let mut tr = MoverTracker::new();
        tr.update(0.0, &[P2::new(0.0, 0.0), P2::new(3.0, 0.0)]);
        tr.update(0.2, &[P2::new(0.05, 0.0), P2::new(3.05, 0.0), P2::new(6.0, 0.0)]);
        assert_eq!(tr.tracks.len(), 3);
        assert!(tr.tracks.iter().take(2).all(|t| t.hits == 2));
    }

    #[test]
    fn a_still_thing_predicts_nothing_and_a_vanished_one_is_forgotten() {
        let mut tr = MoverTracker::new();
        for k in 0..10 {
            tr.update(k as f64 * 0.2, &[P2::new(1.0, 1.0)]);
        }
        assert!(tr.predicted(2.0, 2.0, 0.5).is_empty());
        assert!(tr.walkers(2.0).is_empty(), "a still thing is no walker");
        tr.update(4.0, &[]);
        assert!(tr.tracks.is_empty());
    }
}
