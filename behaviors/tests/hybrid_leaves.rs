//! The hybrid navigation leaves on the simulator: self-calibration at a landmark seen by the
//! simulated camera (rendered, with pixel noise), from a pose estimate that dead reckoning has
//! let drift.

use nalgebra::{Isometry2, Vector2};
use sparta_behaviors::{Leaf, Shared, Status};
use sparta_drivers::geometry::{Circle, P2, Shape, wrap_angle};
use sparta_drivers::sim::Sim;
use sparta_drivers::world::{Landmark, LandmarkGeometry, MissionSpec};
use sparta_drivers::{DriveBase, Profile, World};

mod common;

use common::*;

/// workspace_1's east half: a 10 × 8 m room, landmark L1 on the east wall at (9.95, 4) facing
/// west, the mission docking 1 m in front of it; the robot at `start`, its odometry exact (the
/// tests set the estimate's error themselves).
fn lab(start: (f64, f64, f64)) -> World {
    let mut world = room(10.0, 8.0, start, 0.0);
    world.landmarks.push(Landmark {
        id: "L1".into(),
        position: P2::new(9.95, 4.0),
        normal: std::f64::consts::PI,
        geometry: LandmarkGeometry::default(),
    });
    world.mission = Some(MissionSpec { goal_landmark: "L1".into(), via: vec![], dock_distance: 1.0 });
    world
}

/// Tick `leaf` on `sim` until it finishes (the simulator advancing 0.1 s a tick): the status,
/// the note and the ticks taken.
fn run(
    bench: &mut Bench,
    leaf: &mut dyn Leaf,
    sim: &mut Sim,
    shared: &mut Shared,
) -> (Status, Option<String>, usize) {
    run_every(bench, leaf, sim, shared, 0.1)
}

/// How far the pose estimate is from the truth: metres, degrees.
fn estimate_error(sim: &mut Sim, shared: &Shared) -> (f64, f64) {
    let estimate = shared.pose(&sim.odometry().unwrap().pose);
    let truth = sim.true_pose();
    (
        (estimate.translation.vector - truth.translation.vector).norm(),
        wrap_angle(estimate.rotation.angle() - truth.rotation.angle()).to_degrees().abs(),
    )
}

/// A pose estimate off the truth by (dx, dy) metres and `dtheta_deg`.
fn drifted(world: &World, sim: &mut Sim, dx: f64, dy: f64, dtheta_deg: f64) -> Shared {
    let mut shared = with_prior(world);
    let (truth, odometry) = (sim.true_pose(), sim.odometry().unwrap().pose);
    let estimate = Isometry2::new(
        truth.translation.vector + Vector2::new(dx, dy),
        truth.rotation.angle() + dtheta_deg.to_radians(),
    );
    shared.pose_correction = estimate * odometry.inverse();
    shared
}

#[test]
fn calibration_replaces_a_drifted_estimate_by_the_pose_the_landmark_gives() {
    // 2.5 m from L1, 20° off its axis, facing it roughly; the estimate 0.3 m and 4° off.
    for (start, seed) in [((7.6, 3.2, 0.35), 1), ((8.2, 5.0, -0.4), 2), ((6.9, 4.0, 0.0), 3)] {
        let world = lab(start);
        let mut sim = Sim::new(world.clone(), Profile::sparta(), seed);
        let mut shared = drifted(&world, &mut sim, 0.25, -0.18, 4.0);
        let before = estimate_error(&mut sim, &shared);
        let mut bench = Bench::new();
        let mut leaf = bench.leaf("calibrate", vec![]);
        let (status, note, _) = run(&mut bench, &mut *leaf, &mut sim, &mut shared);
        assert_eq!(status, Status::Success, "{start:?}: {note:?}");
        let (dp, dh) = estimate_error(&mut sim, &shared);
        assert!(before.0 > 0.25, "{before:?}");
        assert!(dp < 0.05 && dh < 1.0, "{start:?}: the estimate is {dp:.3} m and {dh:.2}° off");
        assert_eq!(shared.calibrations, 1);
        assert_eq!(shared.calibration.as_ref().unwrap().landmark, "L1");
    }
}

#[test]
fn a_landmark_outside_the_expected_view_is_found_by_scanning() {
    // The estimate's heading is 45° off: the camera, turned to where L1 should be, misses it,
    // and the scan either side finds it.
    let world = lab((7.5, 4.0, 0.0));
    let mut sim = Sim::new(world.clone(), Profile::sparta(), 4);
    let mut shared = drifted(&world, &mut sim, 0.0, 0.0, 45.0);
    let mut bench = Bench::new();
    let mut leaf = bench.leaf("calibrate", vec![]);
    let (status, note, ticks) = run(&mut bench, &mut *leaf, &mut sim, &mut shared);
    assert_eq!(status, Status::Success, "{note:?}");
    let (dp, dh) = estimate_error(&mut sim, &shared);
    assert!(dp < 0.05 && dh < 1.0, "{dp:.3} m, {dh:.2}°");
    assert!(ticks > 3, "it took a scan, not one look: {ticks} ticks");
}

#[test]
fn a_hidden_landmark_fails_the_calibration_saying_where_it_looked() {
    // A pillar between the robot and L1.
    let mut world = lab((7.5, 4.0, 0.0));
    world.unknown_obstacles.push(Shape::Circle(Circle { center: P2::new(8.7, 4.0), radius: 0.45 }));
    let mut sim = Sim::new(world.clone(), Profile::sparta(), 5);
    let mut shared = with_prior(&world);
    let mut bench = Bench::new();
    let mut leaf = bench.leaf("calibrate", vec![("scan_deg", float(40.0))]);
    let (status, note, _) = run(&mut bench, &mut *leaf, &mut sim, &mut shared);
    assert_eq!(status, Status::Failure);
    let note = note.unwrap_or_default();
    assert!(note.contains("L1 not found") && note.contains("40°"), "{note}");
    assert_eq!(shared.calibrations, 0);
    assert!(shared.calibration.is_none());
}

#[test]
fn calibrate_names_a_landmark_the_prior_map_does_not_have() {
    let world = lab((7.5, 4.0, 0.0));
    let mut sim = Sim::new(world.clone(), Profile::sparta(), 6);
    let mut shared = with_prior(&world);
    let mut bench = Bench::new();
    let mut leaf = bench.leaf("calibrate", vec![("landmark", text("L9"))]);
    let (status, note, _) = run(&mut bench, &mut *leaf, &mut sim, &mut shared);
    assert_eq!((status, note.as_deref()), (Status::Failure, Some("no landmark `L9` in the prior map")));
}

#[test]
fn a_sighting_metres_from_the_estimate_is_taken_when_the_estimate_is_that_uncertain_or_two_agree() {
    // 3.45 m from L1 on its axis; dead reckoning has put the robot 2.8 m on, 0.65 m from the
    // wall (a corridor's length with no wall across it to tell the distance). The sighting would
    // move the estimate 2.8 m: more than `max_jump_m` (2.5 m). One look, with the estimate
    // claiming σ = 0.5 m, is taken for a false sighting; at σ = 1.5 m (3 σ = 4.5 m) it is the
    // landmark; and a scan whose looks 20° apart both see it, agreeing on the pose, is too.
    for (sd, scan, calibrated) in [(0.5, 0.0, false), (1.5, 0.0, true), (0.5, 20.0, true)] {
        let world = lab((6.5, 4.0, 0.0));
        let mut sim = Sim::new(world.clone(), Profile::sparta(), 7);
        let mut shared = drifted(&world, &mut sim, 2.8, 0.0, 0.0);
        shared.position_sd_m = Some(sd);
        let mut bench = Bench::new();
        let mut leaf = bench.leaf("calibrate", vec![("scan_deg", float(scan))]);
        let (status, note, _) = run(&mut bench, &mut *leaf, &mut sim, &mut shared);
        let note = note.unwrap_or_default();
        let (dp, _) = estimate_error(&mut sim, &shared);
        let case = format!("σ = {sd} m, scan {scan}°");
        if calibrated {
            assert_eq!(status, Status::Success, "{case}: {note}");
            assert!(dp < 0.05, "{case}: the estimate is {dp:.3} m off");
        } else {
            assert_eq!(status, Status::Failure, "{case}: {note}");
            assert!(note.contains("(1 sightings refused: more than 2.50 m from the estimate)"), "{note}");
            assert!(dp > 2.7, "{case}: the estimate moved to {dp:.3} m off");
        }
    }
}

#[test]
fn agreeing_sightings_are_not_taken_when_a_landmark_like_it_explains_them_better() {
    // The robot at (6.5, 4) sees L1 ahead; its estimate is 2.8 m north, where a landmark of the
    // same look, L1b, hangs on the east wall 2.8 m north of L1. Seen as L1b, the sighting puts
    // the robot where the estimate says; seen as L1, 2.8 m away. So it is refused, however
    // many looks agree; without L1b it is taken.
    for twin in [true, false] {
        let mut world = lab((6.5, 4.0, 0.0));
        if twin {
            let mut l1b = world.landmarks[0].clone();
            l1b.id = "L1b".into();
            l1b.position.y += 2.8;
            world.landmarks.push(l1b);
        }
        let mut sim = Sim::new(world.clone(), Profile::sparta(), 8);
        let mut shared = drifted(&world, &mut sim, 0.0, 2.8, 0.0);
        shared.position_sd_m = Some(0.3);
        let mut bench = Bench::new();
        let mut leaf = bench.leaf("calibrate", vec![("landmark", text("L1")), ("scan_deg", float(40.0))]);
        let (status, note, _) = run(&mut bench, &mut *leaf, &mut sim, &mut shared);
        let note = note.unwrap_or_default();
        if twin {
            assert_eq!(status, Status::Failure, "with L1b: {note}");
            assert!(note.contains("(2 sightings refused"), "both looks saw it: {note}");
        } else {
            assert_eq!(status, Status::Success, "without L1b: {note}");
            let (dp, _) = estimate_error(&mut sim, &shared);
            assert!(dp < 0.05, "the estimate is {dp:.3} m off");
        }
    }
}

#[test]
fn over_poses_from_1_4_to_3_6_m_and_46_degrees_either_side_calibration_is_within_centimetres() {
    // 24 poses spread over the calibration region, each facing L1 to within ±6°, each with its own
    // pixel noise; the estimate 0.22 m and 3° off before. (Measured: median 2 mm and 0.06°,
    // worst 22 mm and 0.55°.)
    let (mut position, mut heading) = (vec![], vec![]);
    for i in 0..24u64 {
        let f = i as f64;
        let (d, theta) = (1.4 + (f * 0.37) % 2.4, ((f * 0.61) % 1.6) - 0.8);
        let start = (9.95 - d * theta.cos(), 4.0 - d * theta.sin(), theta + 0.1 * ((f * 0.7) % 2.0 - 1.0));
        let world = lab(start);
        let mut sim = Sim::new(world.clone(), Profile::sparta(), i);
        let mut shared = drifted(&world, &mut sim, 0.2, -0.1, 3.0);
        let mut bench = Bench::new();
        let mut leaf = bench.leaf("calibrate", vec![]);
        let (status, note, _) = run(&mut bench, &mut *leaf, &mut sim, &mut shared);
        assert_eq!(status, Status::Success, "D = {d:.2} m, θ = {:.1}°: {note:?}", theta.to_degrees());
        let (dp, dh) = estimate_error(&mut sim, &shared);
        position.push(dp);
        heading.push(dh);
    }
    position.sort_by(f64::total_cmp);
    heading.sort_by(f64::total_cmp);
    assert!(position[12] < 0.01 && heading[12] < 0.25, "medians {} m, {}°", position[12], heading[12]);
    assert!(position[23] < 0.04 && heading[23] < 1.0, "worst {} m, {}°", position[23], heading[23]);
}

/// Tick `leaf` on `sim` until it finishes, the simulator advancing `dt` a tick.
fn run_every(
    bench: &mut Bench,
    leaf: &mut dyn Leaf,
    sim: &mut Sim,
    shared: &mut Shared,
    dt: f64,
) -> (Status, Option<String>, usize) {
    let mut bb = bench.blackboard();
    for ticks in 1..=1000 {
        let (status, note) = tick(leaf, &mut bb, shared, Some(&mut *sim), dt, ticks > 1);
        if status != Status::Running {
            return (status, note, ticks);
        }
        sim.advance(dt);
    }
    panic!("still running after 1000 ticks");
}

/// The true pose's distance from L1's docking pose (1 m in front of it) and its heading error:
/// metres, degrees.
fn docking_error(sim: &Sim) -> (f64, f64) {
    let truth = sim.true_pose();
    let dock = Vector2::new(8.95, 4.0);
    ((truth.translation.vector - dock).norm(), wrap_angle(truth.rotation.angle()).to_degrees().abs())
}

#[test]
fn align_on_axis_takes_a_calibrated_robot_onto_the_landmark_s_axis_facing_it() {
    for (start, seed) in [((7.8, 3.0, 0.3), 7), ((7.4, 5.3, -0.6), 8)] {
        let world = lab(start);
        let mut sim = Sim::new(world.clone(), Profile::sparta(), seed);
        let mut shared = drifted(&world, &mut sim, 0.2, 0.1, -3.0);
        let mut bench = Bench::new();
        let mut calibrate = bench.leaf("calibrate", vec![]);
        let (status, note, _) = run(&mut bench, &mut *calibrate, &mut sim, &mut shared);
        assert_eq!(status, Status::Success, "{note:?}");
        let mut align = bench.leaf("align_on_axis", vec![]);
        let (status, note, _) = run_every(&mut bench, &mut *align, &mut sim, &mut shared, 0.1);
        assert_eq!(status, Status::Success, "{note:?}");
        let truth = sim.true_pose();
        let off_axis = (truth.translation.vector.y - 4.0).abs();
        let heading = wrap_angle(truth.rotation.angle()).to_degrees().abs();
        assert!(off_axis < 0.03 && heading < 1.0, "{start:?}: {off_axis:.3} m off the axis, {heading:.2}°");
        assert!(sim.speed() < 0.01);
    }
}

#[test]
fn the_servo_docks_from_an_8_degree_heading_error() {
    // The dissertation's fig. 5.14 case: on the axis 1.6 m out (0.6 m to go), heading 8° off,
    // either way; 3.2 frames a second. With θ_T = 0 (eq. 5.33 as printed, `aim_past_m` < 0) the
    // robot ends facing the disk's centre from just off the axis (measured: 1.2 cm and 0.6°);
    // aiming past the dock (the default) it ends nearer the axis, heading for the aim point,
    // and `face_axis` after a calibration squares it up on the camera.
    for (deg, seed, aim_past) in [(8.0, 9, -1.0), (-8.0, 10, -1.0), (8.0, 9, 0.1), (-8.0, 10, 0.1)] {
        let world = lab((8.35, 4.0, f64::to_radians(deg)));
        let mut sim = Sim::new(world.clone(), Profile::sparta(), seed);
        let mut shared = with_prior(&world);
        let mut bench = Bench::new();
        let mut calibrate = bench.leaf("calibrate", vec![]);
        assert_eq!(run(&mut bench, &mut *calibrate, &mut sim, &mut shared).0, Status::Success);
        let mut servo = bench.leaf("servo", vec![("aim_past_m", float(aim_past))]);
        let (status, note, frames) = run_every(&mut bench, &mut *servo, &mut sim, &mut shared, 1.0 / 3.2);
        assert_eq!(status, Status::Success, "{deg}°: {note:?}");
        let (dp, dh) = docking_error(&sim);
        let case = format!("{deg}°, aim {aim_past} m past: {dp:.3} m and {dh:.2}° after {frames} frames");
        assert!(dp < 0.02 && dh < 2.5, "{case}");
        if aim_past < 0.0 {
            assert!(dh < 1.0, "{case}");
            continue;
        }
        assert_eq!(run(&mut bench, &mut *calibrate, &mut sim, &mut shared).0, Status::Success);
        let mut face = bench.leaf("face_axis", vec![]);
        let (status, note, _) = run(&mut bench, &mut *face, &mut sim, &mut shared);
        assert_eq!(status, Status::Success, "{deg}°: {note:?}");
        let (dp2, dh2) = docking_error(&sim);
        assert!(dh2 < 0.3 && (dp2 - dp).abs() < 0.005, "{case}; squared up: {dp2:.3} m, {dh2:.2}°");
        assert!(sim.speed() < 0.01 && sim.stats().collisions == 0);
    }
}

#[test]
fn the_approach_leaves_refuse_to_start_without_a_calibration() {
    let world = lab((8.35, 4.0, 0.0));
    let mut sim = Sim::new(world.clone(), Profile::sparta(), 11);
    let mut shared = with_prior(&world);
    let mut bench = Bench::new();
    for name in ["align_on_axis", "servo"] {
        let mut leaf = bench.leaf(name, vec![]);
        let (status, note, _) = run_every(&mut bench, &mut *leaf, &mut sim, &mut shared, 0.1);
        assert_eq!(
            (status, note.as_deref()),
            (Status::Failure, Some("no calibration: run `calibrate` first")),
            "{name}"
        );
    }
}

#[test]
fn the_servo_stops_and_fails_when_the_disk_disappears() {
    // Calibrated, then someone steps in front of the landmark.
    let world = lab((8.35, 4.0, 0.0));
    let mut sim = Sim::new(world.clone(), Profile::sparta(), 12);
    let mut shared = with_prior(&world);
    let mut bench = Bench::new();
    let mut calibrate = bench.leaf("calibrate", vec![]);
    assert_eq!(run(&mut bench, &mut *calibrate, &mut sim, &mut shared).0, Status::Success);
    let mut blocked = world.clone();
    blocked.unknown_obstacles.push(Shape::Circle(Circle { center: P2::new(9.3, 4.0), radius: 0.4 }));
    let mut sim = Sim::new(blocked, Profile::sparta(), 12);
    let mut servo = bench.leaf("servo", vec![]);
    let (status, note, frames) = run_every(&mut bench, &mut *servo, &mut sim, &mut shared, 1.0 / 3.2);
    assert_eq!(status, Status::Failure);
    assert!(note.as_deref().unwrap_or_default().contains("L1"), "{note:?}");
    assert!(frames <= 4, "{frames}");
    assert!(sim.speed() < 0.01);
}

#[test]
fn next_leg_walks_the_via_landmarks_to_the_goal_and_refuses_to_go_past_it() {
    let mut world = lab((5.0, 4.0, 0.0));
    world.landmarks.push(Landmark {
        id: "V1".into(),
        position: P2::new(5.0, 7.95),
        normal: -std::f64::consts::FRAC_PI_2,
        geometry: LandmarkGeometry::default(),
    });
    world.mission.as_mut().unwrap().via = vec!["V1".into()];
    let mut shared = with_prior(&world);
    let mut bench = Bench::new();
    let leg = |s: &Shared| s.current_leg().map(|l| (l.landmark.clone(), l.pose.translation.vector));
    // Leg 1 goes to V1's docking pose, 1 m in front of it (south of it, facing north).
    let (id, at) = leg(&shared).unwrap();
    assert_eq!(id, "V1");
    assert!((at - Vector2::new(5.0, 6.95)).norm() < 1e-9);
    assert!(!shared.on_last_leg());
    let mut next = bench.leaf("next_leg", vec![]);
    let mut bb = bench.blackboard();
    let (status, note) = tick(&mut *next, &mut bb, &mut shared, None, 0.1, false);
    assert_eq!(status, Status::Success);
    assert_eq!(note.as_deref(), Some("leg 2 of 2: to landmark L1"));
    assert_eq!(leg(&shared).unwrap().0, "L1");
    assert!(shared.on_last_leg());
    let (status, note) = tick(&mut *next, &mut bb, &mut shared, None, 0.1, false);
    assert_eq!(status, Status::Failure);
    assert_eq!(note.as_deref(), Some("leg 2 of 2 is the last"));
    assert_eq!(leg(&shared).unwrap().0, "L1", "a refused next_leg leaves the leg as it was");
}
