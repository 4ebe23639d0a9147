//! The simulated Banner infrared detector (SPEC §2, eq. 3.2–3.3): binary, short range, diffuse.
//! A plain function over a [`Scene`]; the robot simulation decides where detectors sit.
//!
//! # Model
//!
//! Detector j at `origin` with its axis along `axis_heading` (world frame) sees anything inside
//! its envelope: the sector of half-width δφ = [`Infrared::envelope_half_angle`] around the axis,
//! out to R_ir = [`Infrared::range_m`]. The envelope is sampled by rays at the offsets of
//! [`beam_offsets`] — the axis, every 1°, and both edges ±δφ — and the output is
//!
//! ```text
//! O_j = 1  if some ray's first surface lies at distance ≤ R_ir,  else 0.
//! ```
//!
//! Infrared light scatters diffusely, so unlike the sonar there is no incidence limit: a wall
//! met at a grazing angle is seen as well as one met head on. The detector has no noise; an
//! object thinner than the 1° ray spacing between two rays can be missed, which is the price of
//! sampling (about 1.4 cm at the 0.8 m default range).

use crate::geometry::P2;
use crate::profile::Infrared;
use crate::sim::scene::Scene;
use crate::sim::sonar::{BEAM_RAY_STEP, beam_offsets, direction};

/// Whether detector `ir` at `origin`, axis along `axis_heading` (radians, world frame), sees a
/// surface in `scene`: O_j of SPEC eq. 3.2, true when any ray of the ±δφ envelope meets a surface
/// within R_ir (module doc).
pub fn ir_detect(scene: &Scene, origin: P2, axis_heading: f64, ir: &Infrared) -> bool {
    beam_offsets(ir.envelope_half_angle, BEAM_RAY_STEP).into_iter().any(|offset| {
        scene.ray(origin, direction(axis_heading + offset)).is_some_and(|(hit, _)| hit.distance <= ir.range_m)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::profile::Profile;
    use crate::sim::sonar::tests::{disc, room};

    fn ir() -> Infrared {
        Profile::sparta().ir
    }

    /// Detector on the ring of a robot centred at the origin, axis along +x: x = 0.2.
    fn origin(ir: &Infrared) -> P2 {
        P2::origin() + direction(0.0) * ir.ring_radius_m
    }

    #[test]
    fn a_wall_just_inside_the_range_is_seen_and_just_outside_is_not() {
        let ir = ir();
        let o = origin(&ir);
        assert_eq!(o, P2::new(0.2, 0.0));
        let eps = 1e-3;
        let wall = |d: f64| room((-10.0, -10.0), (0.2 + d, 10.0), vec![]);
        assert!(ir_detect(&wall(ir.range_m - eps), o, 0.0, &ir));
        // The edge rays meet this wall at (R_ir + ε) / cos 5° — farther still.
        assert!(!ir_detect(&wall(ir.range_m + eps), o, 0.0, &ir));
    }

    #[test]
    fn a_post_outside_the_envelope_is_not_seen() {
        let ir = ir();
        let o = origin(&ir);
        // A 1 cm post 0.5 m away at 8°: it subtends asin(0.01/0.5) = 1.15°, so 6.85°..9.15°,
        // outside the ±5° envelope.
        let post = o + direction(8_f64.to_radians()) * 0.5;
        assert!(!ir_detect(&room((-10.0, -10.0), (10.0, 10.0), vec![disc(post, 0.01)]), o, 0.0, &ir));
    }

    #[test]
    fn a_post_at_the_envelope_edge_is_seen() {
        let ir = ir();
        let o = origin(&ir);
        // A 5 mm post centred on the 5° edge 0.5 m away: only the edge ray meets it (the 4° ray
        // passes 0.5 · sin 1° = 8.7 mm from its centre).
        let post = o + direction(5_f64.to_radians()) * 0.5;
        let scene = room((-10.0, -10.0), (10.0, 10.0), vec![disc(post, 0.005)]);
        assert!(ir_detect(&scene, o, 0.0, &ir));
        // The same post beyond R_ir is not seen.
        let far = o + direction(5_f64.to_radians()) * (ir.range_m + 0.05);
        assert!(!ir_detect(&room((-10.0, -10.0), (10.0, 10.0), vec![disc(far, 0.005)]), o, 0.0, &ir));
    }

    #[test]
    fn infrared_sees_a_wall_at_grazing_incidence() {
        let ir = ir();
        let o = origin(&ir);
        // Wall x = 0.3 met at 80° incidence: the axis ray reaches it at 0.1 / cos 80° = 0.58 m,
        // within R_ir — a sonar would lose this echo, the diffuse detector does not.
        let axis = 80_f64.to_radians();
        assert!(ir_detect(&room((-10.0, -10.0), (0.3, 10.0), vec![]), o, axis, &ir));
    }
}
