//! Pure pursuit: steer towards the point of the path one lookahead distance ahead.

use nalgebra::Isometry2;
use sparta_drivers::geometry::{P2, V2, wrap_angle};

/// The point of `path` at distance `lookahead` ahead of the path point nearest the robot (the
/// path's end when it is closer).
pub fn lookahead_point(path: &[P2], robot: P2, lookahead: f64) -> Option<P2> {
    let (&first, rest) = path.split_first()?;
    if rest.is_empty() {
        return Some(first);
    }
    // Nearest point on the polyline.
    let mut best = (f64::INFINITY, 0usize, 0.0f64);
    for (s, w) in path.windows(2).enumerate() {
        let e = w[1] - w[0];
        let len2 = e.norm_squared();
        let t = if len2 > 0.0 { ((robot - w[0]).dot(&e) / len2).clamp(0.0, 1.0) } else { 0.0 };
        let d = (robot - (w[0] + e * t)).norm();
        if d < best.0 {
            best = (d, s, t);
        }
    }
    let (_, mut seg, t) = best;
    let mut remaining = lookahead;
    let mut from = path[seg] + (path[seg + 1] - path[seg]) * t;
    loop {
        let to = path[seg + 1];
        let len = (to - from).norm();
        if len >= remaining {
            return Some(from + (to - from) * (remaining / len.max(1e-12)));
        }
        remaining -= len;
        seg += 1;
        if seg + 1 >= path.len() {
            return Some(to);
        }
        from = to;
    }
}

/// Turn rate for speed `v` to reach `target` on an arc (curvature 2 sin α / L, α the bearing of
/// the target, L its distance). A target behind the robot turns it on the spot towards it
/// (returns `None` for v, meaning "turn first").
pub fn steer(pose: &Isometry2<f64>, target: P2, v: f64, max_omega: f64) -> (Option<f64>, f64) {
    let here = P2::from(pose.translation.vector);
    let d: V2 = target - here;
    let l = d.norm();
    if l < 1e-9 {
        return (Some(0.0), 0.0);
    }
    let alpha = wrap_angle(d.y.atan2(d.x) - pose.rotation.angle());
    if alpha.abs() > std::f64::consts::FRAC_PI_2 {
        return (None, max_omega.copysign(alpha));
    }
    let omega = (v * 2.0 * alpha.sin() / l).clamp(-max_omega, max_omega);
    (Some(v), omega)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lookahead_walks_along_the_path() {
        let path = [P2::new(0.0, 0.0), P2::new(2.0, 0.0), P2::new(2.0, 2.0)];
        let p = lookahead_point(&path, P2::new(0.5, 0.1), 1.0).unwrap();
        assert!((p - P2::new(1.5, 0.0)).norm() < 1e-12);
        let p = lookahead_point(&path, P2::new(1.8, 0.0), 1.0).unwrap();
        assert!((p - P2::new(2.0, 0.8)).norm() < 1e-12, "{p:?}");
        let p = lookahead_point(&path, P2::new(2.0, 1.9), 1.0).unwrap();
        assert_eq!(p, P2::new(2.0, 2.0));
    }

    #[test]
    fn steering_follows_the_arc_formula() {
        let pose = Isometry2::identity();
        // Target at 45°, 1 m away: κ = 2 sin 45° / 1 = √2, ω = v κ.
        let t = P2::new(0.5f64.sqrt(), 0.5f64.sqrt());
        let (v, w) = steer(&pose, t, 0.5, 10.0);
        assert_eq!(v, Some(0.5));
        assert!((w - 0.5 * std::f64::consts::SQRT_2).abs() < 1e-12);
        // Behind: turn on the spot towards it.
        let (v, w) = steer(&pose, P2::new(-1.0, 0.1), 0.5, 1.0);
        assert_eq!((v, w), (None, 1.0));
    }
}
