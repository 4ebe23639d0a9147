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
    let (mut seg, t) = nearest_on(path, robot);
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

/// The rest of `path` for a robot at `robot`: from the robot to the path's nearest point's
/// segment end, then on. A path of one point stays as it is.
pub fn rest_of(path: &[P2], robot: P2) -> Vec<P2> {
    if path.len() < 2 {
        return path.to_vec();
    }
    let (seg, _) = nearest_on(path, robot);
    std::iter::once(robot).chain(path[seg + 1..].iter().copied()).collect()
}

/// The segment of `path` (at least two points) nearest `robot`, and the fraction along it of the
/// nearest point.
fn nearest_on(path: &[P2], robot: P2) -> (usize, f64) {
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
    (best.1, best.2)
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
    fn the_rest_of_a_path_starts_at_the_robot() {
        let path = [P2::new(0.0, 0.0), P2::new(2.0, 0.0), P2::new(2.0, 2.0)];
        // Beside the first leg: from the robot to its end, then on.
        assert_eq!(
            rest_of(&path, P2::new(0.5, 0.2)),
            vec![P2::new(0.5, 0.2), P2::new(2.0, 0.0), P2::new(2.0, 2.0)]
        );
        // Beside the second: the first corner is behind.
        assert_eq!(rest_of(&path, P2::new(2.1, 1.0)), vec![P2::new(2.1, 1.0), P2::new(2.0, 2.0)]);
        assert_eq!(rest_of(&path[..1], P2::new(5.0, 5.0)), vec![P2::new(0.0, 0.0)]);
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
