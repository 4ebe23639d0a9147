//! The simulated Polaroid sonar (SPEC §2): a cone of rays with specular echo loss, reporting the
//! first echo. Plain functions over a [`Scene`]; the robot simulation decides where sensors sit.
//!
//! # Model
//!
//! A transducer at `sensor_origin` whose acoustic axis points along `axis_heading` (world frame)
//! sends a beam of half-angle ω/2 = [`Sonar::beam_half_angle`]. The beam is sampled by rays at the
//! offsets of [`beam_offsets`]: the axis, every [`BEAM_RAY_STEP`] (1°) out to either side, and the
//! two beam edges ±ω/2 exactly. For each ray, the first surface it meets (walls and obstacles,
//! [`Scene::ray`]) returns an echo only if the angle of incidence — between the reversed ray and
//! the surface's outward normal n, `β = acos |d · n|` — is at most
//! [`Sonar::incidence_limit`]: sound meeting a smooth surface more obliquely is reflected away
//! (multipath echoes are not modelled, and the ray does not see past that surface). The true
//! range is the nearest valid return over all rays, because a Polaroid ranger reports the first
//! echo it hears:
//!
//! ```text
//! d = min { t_k : ray k hits at t_k with β_k ≤ incidence_limit }
//! ```
//!
//! The reading is `Echo::None` when no ray returns or `d > R_ut` ([`Sonar::max_range_m`]);
//! otherwise `Echo::Range(clamp(d + ε, min_range_m, max_range_m))` with ε ~ N(0, σ²),
//! σ = [`Sonar::range_noise_sd_m`], when a random source is given (ε = 0 without one). Readings
//! closer than the blanking distance [`Sonar::min_range_m`] read as that distance.
//!
//! A consequence worth knowing when reading tests: a wall whose normal is at angle θ to the axis
//! returns along the beam ray closest to the normal, at `p / cos(max(0, θ − ω/2))` for a wall at
//! perpendicular distance p, and is lost only when `θ − ω/2` exceeds the incidence limit.

use rand_distr::{Distribution, StandardNormal};

use crate::geometry::{P2, V2};
use crate::hal::Echo;
use crate::profile::Sonar;
use crate::sim::scene::Scene;

/// Angular spacing of the rays that sample a beam or an infrared envelope, radians (1°).
pub const BEAM_RAY_STEP: f64 = std::f64::consts::PI / 180.0;

/// Ray offsets from the axis that sample a fan of half-width `half_angle`: 0, ±step, ±2·step, …
/// while inside the fan, and the edges ±`half_angle` themselves. A non-positive `half_angle`
/// gives the axis alone.
pub fn beam_offsets(half_angle: f64, step: f64) -> Vec<f64> {
    let mut out = vec![0.0];
    if !(half_angle > 0.0) {
        return out;
    }
    // Offsets this close to the edge would duplicate it.
    let edge_guard = 1e-9;
    let mut k = 1;
    while step > 0.0 && k as f64 * step < half_angle - edge_guard {
        out.extend([k as f64 * step, -(k as f64) * step]);
        k += 1;
    }
    out.extend([half_angle, -half_angle]);
    out
}

/// The unit direction at `heading` radians in the world frame.
pub(crate) fn direction(heading: f64) -> V2 {
    V2::new(heading.cos(), heading.sin())
}

/// The noise-free distance to the first valid echo inside the beam (module doc: nearest return
/// over the beam's rays whose angle of incidence is within the limit), before the range limits
/// and the blanking distance apply. `None` when no ray returns an echo.
pub fn sonar_true_range(scene: &Scene, sensor_origin: P2, axis_heading: f64, s: &Sonar) -> Option<f64> {
    let cos_limit = s.incidence_limit.cos();
    beam_offsets(s.beam_half_angle, BEAM_RAY_STEP)
        .into_iter()
        .filter_map(|offset| {
            let dir = direction(axis_heading + offset);
            let (hit, _) = scene.ray(sensor_origin, dir)?;
            // |d · n| ≥ cos(limit) ⇔ β ≤ limit; the tolerance keeps a hit exactly at the limit.
            (hit.normal.dot(&dir).abs() >= cos_limit - 1e-12).then_some(hit.distance)
        })
        .min_by(f64::total_cmp)
}

/// What sonar `s` at `sensor_origin`, axis along `axis_heading` (world frame, radians), reads in
/// `scene` (SPEC §2; the cone model of the module doc): the nearest echo within the beam whose
/// incidence is within the limit, plus Gaussian range noise when `rng` is given, clamped to
/// `[min_range_m, max_range_m]`; `Echo::None` when nothing returns within R_ut.
pub fn sonar_range(
    scene: &Scene,
    sensor_origin: P2,
    axis_heading: f64,
    s: &Sonar,
    rng: Option<&mut impl rand::Rng>,
) -> Echo {
    let Some(d) = sonar_true_range(scene, sensor_origin, axis_heading, s) else {
        return Echo::None;
    };
    if d > s.max_range_m {
        return Echo::None;
    }
    let noise = match rng {
        Some(rng) => s.range_noise_sd_m * <StandardNormal as Distribution<f64>>::sample(&StandardNormal, rng),
        None => 0.0,
    };
    Echo::Range((d + noise).max(s.min_range_m).min(s.max_range_m))
}

#[cfg(test)]
pub(crate) mod tests {
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    use super::*;
    use crate::geometry::{Circle, Polygon, Shape};
    use crate::profile::Profile;

    /// An axis-aligned room: its walls are what rays hit from inside.
    pub(crate) fn room(min: (f64, f64), max: (f64, f64), shapes: Vec<Shape>) -> Scene {
        let walls = Polygon {
            vertices: vec![
                P2::new(min.0, min.1),
                P2::new(max.0, min.1),
                P2::new(max.0, max.1),
                P2::new(min.0, max.1),
            ],
        };
        Scene { walls, shapes }
    }

    pub(crate) fn disc(center: P2, radius: f64) -> Shape {
        Shape::Circle(Circle { center, radius })
    }

    fn sonar() -> Sonar {
        Profile::sparta().sonar
    }

    fn exact(scene: &Scene, origin: P2, heading: f64, s: &Sonar) -> Echo {
        sonar_range(scene, origin, heading, s, None::<&mut ChaCha8Rng>)
    }

    fn assert_range(e: Echo, expected: f64) {
        match e {
            Echo::Range(r) => assert!((r - expected).abs() < 1e-9, "read {r}, expected {expected}"),
            other => panic!("expected a range of {expected}, got {other:?}"),
        }
    }

    /// The robot centre at the origin looking along +x; sonar 0 sits on the ring, 0.2 m ahead of
    /// the centre along its axis, so every range below is measured from x = 0.2.
    fn origin_on_ring(s: &Sonar) -> P2 {
        let centre = P2::origin();
        let axis = 0.0_f64;
        centre + direction(axis) * s.ring_radius_m
    }

    /// Everything in this file sits at x ≤ 2, y within ±10: a wall x = 2 facing the sensor.
    fn wall_at_x2() -> Scene {
        room((-10.0, -10.0), (2.0, 10.0), vec![])
    }

    #[test]
    fn a_box_corner_met_at_45_degrees_returns_no_echo_and_the_infrared_sees_it() {
        // A 0.6 m box whose corner (1, 0) points at the sensor along the beam's axis: every
        // ray of the ±12.5° beam meets a face whose normal is 45° ± 12.5° off it, each beyond
        // the 40° incidence limit on one side or the other (`print_shop` seed 53: an unmapped
        // trolley met so at 0.83 m/s on the three front sonars, README).
        let s = sonar();
        let box_at = |c: P2| {
            let r = std::f64::consts::FRAC_1_SQRT_2;
            let v = [V2::new(0.0, 0.0), V2::new(r, -r), V2::new(2.0 * r, 0.0), V2::new(r, r)];
            Shape::Polygon(Polygon { vertices: v.iter().map(|d| c + d * 0.6).collect() })
        };
        let o = P2::origin();
        for d in [0.3, 0.6, 1.0, 2.0] {
            let scene = room((-10.0, -10.0), (10.0, 10.0), vec![box_at(P2::new(d, 0.0))]);
            assert_eq!(exact(&scene, o, 0.0, &s), Echo::None, "corner {d} m ahead");
            // The diffuse infrared (no incidence limit) sees it within its range.
            let ir = Profile::sparta().ir;
            assert_eq!(crate::sim::infrared::ir_detect(&scene, o, 0.0, &ir), d <= ir.range_m, "{d} m");
        }
        // Square on to the sensor, the same box returns its face's range.
        let face = Shape::Polygon(Polygon {
            vertices: vec![P2::new(1.0, -0.3), P2::new(1.6, -0.3), P2::new(1.6, 0.3), P2::new(1.0, 0.3)],
        });
        assert_range(exact(&room((-10.0, -10.0), (10.0, 10.0), vec![face]), o, 0.0, &s), 1.0);
    }

    #[test]
    fn beam_offsets_cover_the_axis_whole_degrees_and_both_edges() {
        let o = beam_offsets(12.5_f64.to_radians(), BEAM_RAY_STEP);
        assert_eq!(o.len(), 1 + 2 * 12 + 2);
        assert!(o.iter().any(|a| (a - 12.5_f64.to_radians()).abs() < 1e-15));
        assert!(o.iter().any(|a| (a + 8_f64.to_radians()).abs() < 1e-12));
        assert_eq!(beam_offsets(0.0, BEAM_RAY_STEP), vec![0.0]);
        // An edge on a whole degree is not cast twice.
        assert_eq!(beam_offsets(5_f64.to_radians(), BEAM_RAY_STEP).len(), 11);
    }

    #[test]
    fn sonar_facing_a_wall_reads_the_distance_from_the_transducer() {
        let s = sonar();
        let o = origin_on_ring(&s);
        assert_eq!(o, P2::new(0.2, 0.0));
        // Wall at x = 2, transducer at x = 0.2: 1.8 m along the axis, the nearest beam ray.
        assert_range(exact(&wall_at_x2(), o, 0.0, &s), 1.8);
    }

    #[test]
    fn sonar_at_30_degrees_hears_the_beam_edge_nearest_the_normal() {
        let s = sonar();
        let o = P2::new(0.2, 0.0);
        let p = 1.8; // perpendicular distance to the wall x = 2
        let axis = 30_f64.to_radians();
        // A thin beam (axis only): incidence 30° ≤ 40°, so the echo returns at p / cos 30°.
        let thin = Sonar { beam_half_angle: 0.0, ..s.clone() };
        assert_range(exact(&wall_at_x2(), o, axis, &thin), p / 30_f64.to_radians().cos());
        // The 12.5° cone spans incidences 17.5°..42.5°; the first echo is the lower edge ray, at
        // p / cos 17.5° = 1.8874 m (it is also valid: 17.5° ≤ 40°).
        assert_range(exact(&wall_at_x2(), o, axis, &s), p / 17.5_f64.to_radians().cos());
    }

    #[test]
    fn sonar_at_45_degrees_still_hears_the_part_of_the_cone_within_the_limit() {
        let s = sonar();
        // The cone spans incidences 32.5°..57.5°; rays up to 40° return, the nearest at 32.5°.
        let r = exact(&wall_at_x2(), P2::new(0.2, 0.0), 45_f64.to_radians(), &s);
        assert_range(r, 1.8 / 32.5_f64.to_radians().cos());
    }

    #[test]
    fn sonar_at_60_degrees_loses_the_echo() {
        let s = sonar();
        assert_eq!(s.incidence_limit, 40_f64.to_radians());
        // The cone spans incidences 47.5°..72.5°, all beyond the 40° limit, so the wall x = 2 is
        // silent; the other walls are ≥ 10 m away, beyond R_ut = 3.4 m.
        assert_eq!(exact(&wall_at_x2(), P2::new(0.2, 0.0), 60_f64.to_radians(), &s), Echo::None);
        // A thin beam is lost just past the limit and heard just inside it.
        let thin = Sonar { beam_half_angle: 0.0, ..s.clone() };
        assert_eq!(exact(&wall_at_x2(), P2::new(0.2, 0.0), 41_f64.to_radians(), &thin), Echo::None);
        assert!(matches!(
            exact(&wall_at_x2(), P2::new(0.2, 0.0), 39_f64.to_radians(), &thin),
            Echo::Range(_)
        ));
    }

    #[test]
    fn a_circle_straight_ahead_reads_centre_distance_minus_radius() {
        let s = sonar();
        let o = P2::new(0.2, 0.0);
        // Centre 2.0 m from the transducer, radius 0.3: the nearest point is on the axis, 1.7 m.
        let scene = room((-10.0, -10.0), (10.0, 10.0), vec![disc(P2::new(2.2, 0.0), 0.3)]);
        assert_range(exact(&scene, o, 0.0, &s), 1.7);
    }

    #[test]
    fn an_off_axis_circle_inside_the_beam_is_the_first_echo() {
        let s = sonar();
        let o = P2::new(0.2, 0.0);
        // Circle centre 2.0 m away at 8° off the axis (a beam ray lies on that bearing), radius
        // 0.3: its nearest point is on that ray, 2.0 − 0.3 = 1.7 m, at normal incidence. The wall
        // x = 3 ahead would read 2.8 m on the axis; the first echo is the circle.
        let b = 8_f64.to_radians();
        let c = o + direction(b) * 2.0;
        let scene = room((-10.0, -10.0), (3.0, 10.0), vec![disc(c, 0.3)]);
        assert_range(exact(&scene, o, 0.0, &s), 1.7);
        // A post 2 m away at 20° (it spans 17.1°..22.9°) is outside the 12.5° beam: the wall.
        let post = o + direction(20_f64.to_radians()) * 2.0;
        let scene = room((-10.0, -10.0), (3.0, 10.0), vec![disc(post, 0.1)]);
        assert_range(exact(&scene, o, 0.0, &s), 2.8);
    }

    #[test]
    fn nothing_within_range_reads_no_echo_and_the_limit_is_r_ut() {
        let s = sonar();
        let o = P2::new(0.2, 0.0);
        assert_eq!(exact(&room((-10.0, -10.0), (10.0, 10.0), vec![]), o, 0.0, &s), Echo::None);
        let at = |x: f64| exact(&room((-10.0, -10.0), (x, 10.0), vec![]), o, 0.0, &s);
        assert_range(at(0.2 + 3.39), 3.39);
        assert_eq!(at(0.2 + 3.41), Echo::None);
    }

    #[test]
    fn returns_inside_the_blanking_distance_read_the_minimum_range() {
        let s = sonar();
        // Wall 0.1 m from the transducer, closer than the 0.15 m blanking distance.
        let r = exact(&room((-10.0, -10.0), (0.3, 10.0), vec![]), P2::new(0.2, 0.0), 0.0, &s);
        assert_range(r, s.min_range_m);
    }

    #[test]
    fn range_noise_is_gaussian_with_the_profile_sd_and_seeded() {
        let s = sonar();
        let scene = wall_at_x2();
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let n = 4000;
        let reads: Vec<f64> = (0..n)
            .map(|_| match sonar_range(&scene, P2::new(0.2, 0.0), 0.0, &s, Some(&mut rng)) {
                Echo::Range(r) => r,
                e => panic!("{e:?}"),
            })
            .collect();
        let mean = reads.iter().sum::<f64>() / n as f64;
        let sd = (reads.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt();
        // Standard error of the mean: 0.01 / √4000 = 0.00016 m.
        assert!((mean - 1.8).abs() < 0.0008, "mean {mean}");
        assert!((sd / s.range_noise_sd_m - 1.0).abs() < 0.1, "sd {sd}");
        let mut again = ChaCha8Rng::seed_from_u64(3);
        assert_eq!(sonar_range(&scene, P2::new(0.2, 0.0), 0.0, &s, Some(&mut again)), Echo::Range(reads[0]));
    }
}
