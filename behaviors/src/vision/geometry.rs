//! The exact projection model of the landmark (SPEC §4, dissertation §5.6): what a pinhole
//! camera at the disk centre's height sees of a disk of radius R at distance D and aspect θ, and
//! the inverse formulas the pose comes from. All lengths in metres, image lengths in pixels,
//! angles in radians.

/// Width of the projection of a disk of radius `r` at distance `d` on the optical axis, aspect
/// `theta`, focal length `f` (eq. 5.18): w = 2fDR cos θ / (D² − R² sin² θ).
pub fn projected_width(f: f64, d: f64, r: f64, theta: f64) -> f64 {
    2.0 * f * d * r * theta.cos() / (d * d - (r * theta.sin()).powi(2))
}

/// Image length of the vertical diameter (the strip) at forward depth `d` (eq. 5.19, exact for
/// the strip): h = 2fR/D.
pub fn strip_height(f: f64, d: f64, r: f64) -> f64 {
    2.0 * f * r / d
}

/// Distance from the strip's image length (eq. 5.19 inverted): D = 2fR/h.
pub fn distance_from_strip(f: f64, h: f64, r: f64) -> f64 {
    2.0 * f * r / h
}

/// |θ| from the width `w` of the projection at distance `d` (eq. 5.20–5.21): cos θ is a root of
/// cos²θ − (2fD/(wR)) cos θ + (D²/R² − 1) = 0, the minus root when D ≥ √2·R (eq. 5.23), the plus
/// root when D < √2·R (eq. 5.26). The roots are cos θ and (D²/R² − 1)/cos θ, so the minus root
/// is always right from √2·R out; closer in, the plus root is right only while cos θ exceeds
/// √(D²/R² − 1) (near-frontal views — the case eq. 5.22 tests). A width wider than any disk at that distance gives 0; `None`
/// when the numbers have no real root (a width too narrow for the distance).
pub fn aspect_from_width(f: f64, d: f64, r: f64, w: f64) -> Option<f64> {
    if !(w > 0.0 && d > 0.0 && r > 0.0) {
        return None;
    }
    let p = 2.0 * f * d / (w * r);
    let q = (d / r).powi(2) - 1.0;
    let disc = p * p - 4.0 * q;
    if disc < 0.0 {
        return None;
    }
    let root =
        if d >= std::f64::consts::SQRT_2 * r { (p - disc.sqrt()) / 2.0 } else { (p + disc.sqrt()) / 2.0 };
    if root > 1.0 {
        // Wider than frontal (noise on a near-frontal view): frontal.
        return (root < 1.0 + 0.05).then_some(0.0);
    }
    (root >= 0.0).then(|| root.acos())
}

/// |θ| from the width and height of the projection alone, D = 2fR/h substituted (eq. 5.24 when
/// D ≥ √2·R, eq. 5.26 otherwise): θ(w, h) = acos[(2f² ∓ √(4f²(f² − w²) + w²h²)) / (wh)].
pub fn aspect_from_width_height(f: f64, w: f64, h: f64, r: f64) -> Option<f64> {
    aspect_from_width(f, distance_from_strip(f, h, r), r, w)
}

/// The approximation θ ≈ acos(a/b) of eq. 5.17, from the semi-axes.
pub fn aspect_approx(a: f64, b: f64) -> Option<f64> {
    let c = a / b;
    (b > 0.0 && (0.0..=1.0 + 1e-9).contains(&c)).then(|| c.min(1.0).acos())
}

/// Image offset of the true centre's projection from the middle of the projection's width, pixels
/// (eq. 5.30): c = fR² sin θ cos θ / (D² − R² sin² θ). The true centre lies towards the far
/// side of the disk.
pub fn centre_offset_px(f: f64, d: f64, r: f64, theta: f64) -> f64 {
    f * r * r * theta.sin() * theta.cos() / (d * d - (r * theta.sin()).powi(2))
}

/// The same offset in the world, across the line of sight at the centre's depth (eq. 5.31):
/// C_n = DR² sin θ cos θ / (D² − R² sin² θ).
pub fn centre_offset_normal_m(d: f64, r: f64, theta: f64) -> f64 {
    d * r * r * theta.sin() * theta.cos() / (d * d - (r * theta.sin()).powi(2))
}

/// The same offset along the disk's horizontal diameter: where the ray through the perceived
/// centre meets the disk plane, measured from the true centre towards the near side (eq. 5.32
/// with the factor D the print drops): u = D·C_n / (D cos θ + C_n sin θ), which is exactly
/// R² sin θ / D.
pub fn centre_offset_in_plane_m(d: f64, r: f64, theta: f64) -> f64 {
    let cn = centre_offset_normal_m(d, r, theta);
    d * cn / (d * theta.cos() + cn * theta.sin())
}

/// Image offset of the secondary disk's centre from the strip, pixels, positive when it appears
/// left of the strip (θ > 0, SPEC §4's sign convention), for a disk at distance `d` on the
/// optical axis whose secondary disk stands `offset` in front of it: f·offset·sin θ / (D −
/// offset·cos θ).
pub fn secondary_parallax_px(f: f64, d: f64, offset: f64, theta: f64) -> f64 {
    f * offset * theta.sin() / (d - offset * theta.cos())
}

/// θ from the secondary disk's parallax `p` pixels (as [`secondary_parallax_px`]), by fixed-point
/// iteration on sin θ = p (D − offset·cos θ) / (f·offset). `None` when no angle gives it.
pub fn aspect_from_parallax(f: f64, d: f64, offset: f64, p: f64) -> Option<f64> {
    if !(f > 0.0 && offset > 0.0 && d > offset) {
        return None;
    }
    let mut theta = 0.0f64;
    for _ in 0..30 {
        let s = p * (d - offset * theta.cos()) / (f * offset);
        if s.abs() > 1.0 {
            return None;
        }
        theta = s.asin();
    }
    Some(theta)
}

#[cfg(test)]
mod tests {
    use super::*;

    const F: f64 = 800.0;
    const R: f64 = 0.25;

    #[test]
    fn a_frontal_disk_is_as_wide_as_its_strip_is_tall() {
        // θ = 0: w = 2fR/D = 2·800·0.25/2 = 200 px, h the same.
        assert!((projected_width(F, 2.0, R, 0.0) - 200.0).abs() < 1e-12);
        assert!((strip_height(F, 2.0, R) - 200.0).abs() < 1e-12);
        assert!((distance_from_strip(F, 200.0, R) - 2.0).abs() < 1e-12);
        assert_eq!(aspect_from_width(F, 2.0, R, 200.0), Some(0.0));
    }

    #[test]
    fn width_at_sixty_degrees_by_hand() {
        // D = 1, θ = 60°: w = 2·800·1·0.25·0.5 / (1 − 0.0625·0.75) = 200 / 0.953125 = 209.836…
        let w = projected_width(F, 1.0, R, 60f64.to_radians());
        assert!((w - 200.0 / 0.953125).abs() < 1e-9, "{w}");
        // and the root rule gives the angle back (D = 1 ≥ √2·0.25: minus root).
        let t = aspect_from_width(F, 1.0, R, w).unwrap();
        assert!((t.to_degrees() - 60.0).abs() < 1e-9, "{}", t.to_degrees());
    }

    #[test]
    fn the_plus_root_applies_close_in() {
        // D = 0.3 < √2·0.25 = 0.354: the plus root (eq. 5.26) recovers θ while cos θ > √0.44.
        for deg in [10.0f64, 30.0, 45.0] {
            let w = projected_width(F, 0.3, R, deg.to_radians());
            let t = aspect_from_width(F, 0.3, R, w).unwrap();
            assert!((t.to_degrees() - deg).abs() < 1e-7, "{deg}: {}", t.to_degrees());
        }
        // Past it the other root is the true one: 50° reads as acos(0.44/cos 50°) = 46.8°.
        let w = projected_width(F, 0.3, R, 50f64.to_radians());
        let t = aspect_from_width(F, 0.3, R, w).unwrap().to_degrees();
        assert!((t - (0.44 / 50f64.to_radians().cos()).acos().to_degrees()).abs() < 1e-6, "{t}");
    }

    #[test]
    fn width_and_height_alone_give_the_angle() {
        let (d, theta) = (2.5, 40f64.to_radians());
        let (w, h) = (projected_width(F, d, R, theta), strip_height(F, d, R));
        let t = aspect_from_width_height(F, w, h, R).unwrap();
        assert!((t - theta).abs() < 1e-9);
        // acos(a/b) with b = h/2 is the biased approximation of eq. 5.17.
        let approx = aspect_approx(w / 2.0, h / 2.0).unwrap();
        assert!((approx - theta).abs() > 1e-4 && (approx - theta).abs() < 0.05);
    }

    #[test]
    fn centre_offsets_by_hand() {
        // D = 1, θ = 45°: c = 800·0.0625·0.5 / (1 − 0.0625·0.5) = 25 / 0.96875 = 25.806 px.
        let t = 45f64.to_radians();
        assert!((centre_offset_px(F, 1.0, R, t) - 25.0 / 0.96875).abs() < 1e-9);
        // In metres across the line of sight: the same over f, times D.
        assert!((centre_offset_normal_m(1.0, R, t) - 25.0 / 0.96875 / F).abs() < 1e-12);
        assert_eq!(centre_offset_px(F, 1.0, R, 0.0), 0.0);
    }

    #[test]
    fn the_in_plane_offset_is_where_the_perceived_centre_ray_meets_the_disk() {
        // Camera at the origin looking along +x (y to the left); disk centre at (D, 0), normal
        // (−cos θ, sin θ), so the near end of the horizontal diameter lies along
        // (−sin θ, −cos θ), to the right in the image. The perceived centre is c to the right of
        // the true one: its ray has slope −c/f. Intersect it with the diameter.
        let (d, t) = (1.5, 35f64.to_radians());
        let slope = -centre_offset_px(F, d, R, t) / F;
        let u = centre_offset_in_plane_m(d, R, t);
        let p = (d - u * t.sin(), -u * t.cos());
        assert!((p.1 / p.0 - slope).abs() < 1e-12, "{p:?} vs slope {slope}");
        assert!((u - R * R * t.sin() / d).abs() < 1e-12);
    }

    #[test]
    fn parallax_round_trip() {
        for deg in [-40.0f64, -5.0, 0.0, 3.0, 25.0] {
            let p = secondary_parallax_px(F, 3.0, 0.12, deg.to_radians());
            let t = aspect_from_parallax(F, 3.0, 0.12, p).unwrap();
            assert!((t.to_degrees() - deg).abs() < 1e-6, "{deg}: {}", t.to_degrees());
        }
        // 3 m, 25°: 800·0.12·sin 25° / (3 − 0.12·cos 25°) = 40.571 / 2.89124 = 14.03 px.
        let p = secondary_parallax_px(F, 3.0, 0.12, 25f64.to_radians());
        assert!(
            (p - 800.0 * 0.12 * 25f64.to_radians().sin() / (3.0 - 0.12 * 25f64.to_radians().cos())).abs()
                < 1e-12
        );
        assert!((p - 14.03).abs() < 0.01, "{p}");
    }
}
