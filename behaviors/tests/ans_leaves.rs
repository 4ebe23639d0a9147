//! The Adaptive Navigation Strategy's leaves driven directly, as the tick loop drives them: built
//! through the registry from their declarations, ticked with a blackboard, the shared scans and
//! maps, and a robot — a [`MockRobot`] where a leaf only needs the profile and odometry, the
//! simulator where it needs the world. Expectations are hand-computed from the SPARTA profile
//! (radius 0.38 m, V_obs 0.5 m/s, a_max 1 m/s², v_top 0.85 m/s; a sonar costs 0.028 s, an
//! infrared detector 0.0032 s, Δ + κ = 0.006 s).

use nalgebra::{Isometry2, Vector2};
use sparta_behaviors::fusion::{Grid, MapBuilder, Method, SensorModels};
use sparta_behaviors::{Blackboard, Input, Key, Leaf, Shared, Status, Value, ValueType};
use sparta_drivers::geometry::{Circle, P2, Shape, wrap_angle};
use sparta_drivers::mock::{Call, MockRobot};
use sparta_drivers::sim::Sim;
use sparta_drivers::world::MovingObstacle;
use sparta_drivers::{DriveBase, Profile, Robot, World};

mod common;

use Status::{Failure, Running, Success};
use common::*;

// ---------------------------------------------------------------------------------------------
// abort
// ---------------------------------------------------------------------------------------------

#[test]
fn abort_stops_the_base_fails_and_leaves_its_reason_as_the_note() {
    let mut bench = Bench::new();
    let mut leaf = bench.leaf("abort", vec![("reason", text("bumper contact: stopped"))]);
    let mut bb = bench.blackboard();
    let mut shared = Shared::default();

    let mut robot = MockRobot::new();
    robot.drive().command(0.4, 0.1).unwrap();
    let (status, note) = tick(&mut *leaf, &mut bb, &mut shared, Some(&mut robot), 0.1, false);
    assert_eq!(status, Failure);
    assert_eq!(note.as_deref(), Some("bumper contact: stopped"));
    assert_eq!(robot.stops(), 1);
    assert_eq!(robot.motions().last(), Some(&Call::Stop), "the last motion is the stop");

    // Without a robot (a tree test) it still fails with its reason.
    let (status, note) = tick(&mut *leaf, &mut bb, &mut shared, None, 0.1, false);
    assert_eq!((status, note.as_deref()), (Failure, Some("bumper contact: stopped")));
}

#[test]
fn abort_brings_a_driving_simulated_robot_to_rest() {
    let mut bench = Bench::new();
    let mut leaf = bench.leaf("abort", vec![("reason", text("SID cycle overran its budget: stopped"))]);
    let mut bb = bench.blackboard();
    let mut shared = Shared::default();
    let mut sim = Sim::new(room(8.0, 6.0, (1.0, 3.0, 0.0), 0.0), Profile::sparta(), 1);
    sim.command(0.5, 0.0).unwrap();
    sim.advance(1.0);
    assert!(sim.speed() > 0.4, "driving before the abort: {} m/s", sim.speed());
    let (status, note) = tick(&mut *leaf, &mut bb, &mut shared, Some(&mut sim), 0.1, false);
    assert_eq!((status, note.as_deref()), (Failure, Some("SID cycle overran its budget: stopped")));
    // Braking at 1 m/s² from ≤ 0.85 m/s takes under a second.
    let (v0, x0) = (sim.speed(), sim.true_pose().translation.vector.x);
    sim.advance(1.0);
    assert_eq!(sim.speed(), 0.0);
    let x1 = sim.true_pose().translation.vector.x;
    // Braked at a_max = 1 m/s²: v0²/2a, not the v0 · 1 s it would have coasted.
    assert!(x1 - x0 <= v0 * v0 / 2.0 + 0.01, "{:.3} m from {v0:.2} m/s", x1 - x0);
    sim.advance(1.0);
    assert_eq!(sim.true_pose().translation.vector.x, x1, "at rest");
    assert_eq!(sim.stats().collisions, 0);
}

// ---------------------------------------------------------------------------------------------
// select_level
// ---------------------------------------------------------------------------------------------

/// The SPARTA ladder: (level, sonar mask, infrared mask).
const LEVEL_0: (i64, i64, i64) = (0, 0b1000_0011, 0);
const LEVEL_1: (i64, i64, i64) = (1, 0b1100_0111, 0b1000_0011);
const LEVEL_2: (i64, i64, i64) = (2, 0xFF, 0xFF);

/// A `select_level` leaf with `inputs`, its blackboard, and the `wodf` key.
fn select_level(inputs: Vec<(&'static str, Input)>) -> (Box<dyn Leaf>, Blackboard, Key) {
    let mut bench = Bench::new();
    let leaf = bench.leaf("select_level", inputs);
    let wodf = bench.key("wodf", ValueType::Float);
    (leaf, bench.blackboard(), wodf)
}

/// Feed `gs` to the leaf one per tick; the (level, sonar mask, ir mask) written after each.
fn levels_for(leaf: &mut dyn Leaf, bb: &mut Blackboard, wodf: Key, gs: &[f64]) -> Vec<(i64, i64, i64)> {
    let mut robot = MockRobot::new();
    let mut shared = Shared::default();
    gs.iter()
        .map(|&g| {
            bb.set(wodf, Value::Float(g));
            let (status, note) = tick(leaf, bb, &mut shared, Some(&mut robot), 0.1, false);
            assert_eq!(status, Success, "G = {g}: {note:?}");
            (int_at(bb, "level"), int_at(bb, "sonar_mask"), int_at(bb, "ir_mask"))
        })
        .collect()
}

#[test]
fn select_level_band_rule_takes_the_band_of_g_on_the_first_tick() {
    // Edges at the defaults 0.04 and 0.12: G = 0.039 → 0, 0.041 → 1, 0.119 → 1, 0.121 → 2.
    for (g, want) in [(0.0, LEVEL_0), (0.039, LEVEL_0), (0.041, LEVEL_1), (0.119, LEVEL_1), (0.121, LEVEL_2)]
    {
        let (mut leaf, mut bb, wodf) = select_level(vec![("rule", text("band"))]);
        assert_eq!(levels_for(&mut *leaf, &mut bb, wodf, &[g]), vec![want], "G = {g}");
    }
    // `band` is also the default rule.
    let (mut leaf, mut bb, wodf) = select_level(vec![]);
    assert_eq!(levels_for(&mut *leaf, &mut bb, wodf, &[0.5]), vec![LEVEL_2]);
}

#[test]
fn select_level_band_rule_does_not_flip_flop_within_the_hysteresis() {
    // G hovers ±0.005 around the 0.04 edge, inside the 0.01 margin: from level 0 (first G 0.035)
    // it never reaches 0.05, from level 1 (first G 0.045) never drops below 0.03.
    let hover: Vec<f64> = (0..20).map(|k| if k % 2 == 0 { 0.035 } else { 0.045 }).collect();
    let (mut leaf, mut bb, wodf) = select_level(vec![("rule", text("band"))]);
    assert_eq!(levels_for(&mut *leaf, &mut bb, wodf, &hover), vec![LEVEL_0; 20]);
    let (mut leaf, mut bb, wodf) = select_level(vec![("rule", text("band"))]);
    let from_above: Vec<f64> = hover.iter().map(|g| 0.08 - g).collect(); // 0.045, 0.035, …
    assert_eq!(levels_for(&mut *leaf, &mut bb, wodf, &from_above), vec![LEVEL_1; 20]);

    // Past the margin it switches, both ways, and may jump two levels at once.
    let (mut leaf, mut bb, wodf) = select_level(vec![("rule", text("band"))]);
    let gs = [0.035, 0.049, 0.051, 0.031, 0.029, 0.2, 0.111, 0.109, 0.0];
    let want = [LEVEL_0, LEVEL_0, LEVEL_1, LEVEL_1, LEVEL_0, LEVEL_2, LEVEL_2, LEVEL_1, LEVEL_0];
    assert_eq!(levels_for(&mut *leaf, &mut bb, wodf, &gs), want);
}

#[test]
fn select_level_band_rule_starts_afresh_after_a_halt() {
    // Level 1 from G = 0.06; after a halt, G = 0.035 (inside level 1's margin) is taken as its
    // own band, level 0, as on a first tick.
    let (mut leaf, mut bb, wodf) = select_level(vec![("rule", text("band"))]);
    assert_eq!(levels_for(&mut *leaf, &mut bb, wodf, &[0.06, 0.035]), vec![LEVEL_1, LEVEL_1]);
    leaf.halt(None);
    assert_eq!(levels_for(&mut *leaf, &mut bb, wodf, &[0.035]), vec![LEVEL_0]);
}

#[test]
fn select_level_fixed_pins_a_level_and_clamps_to_the_top() {
    let (mut leaf, mut bb, wodf) = select_level(vec![("rule", text("band")), ("fixed", int(1))]);
    assert_eq!(levels_for(&mut *leaf, &mut bb, wodf, &[0.0, 0.9, 0.05]), vec![LEVEL_1; 3]);
    let (mut leaf, mut bb, wodf) = select_level(vec![("rule", text("delta")), ("fixed", int(0))]);
    assert_eq!(levels_for(&mut *leaf, &mut bb, wodf, &[0.0, 0.9]), vec![LEVEL_0; 2]);
    let (mut leaf, mut bb, wodf) = select_level(vec![("rule", text("band")), ("fixed", int(7))]);
    assert_eq!(levels_for(&mut *leaf, &mut bb, wodf, &[0.0]), vec![LEVEL_2], "7 is clamped to 2");

    // `fixed` read from the blackboard, as trees/adaptive_nav.yaml does with `{fixed_level}`.
    let mut bench = Bench::new();
    let fixed = bench.key("fixed_level", ValueType::Int);
    let mut leaf = bench.leaf("select_level", vec![("rule", text("band")), ("fixed", Input::Key(fixed))]);
    let wodf = bench.key("wodf", ValueType::Float);
    let mut bb = bench.blackboard();
    bb.set(fixed, Value::Int(2));
    assert_eq!(levels_for(&mut *leaf, &mut bb, wodf, &[0.0]), vec![LEVEL_2]);
    bb.set(fixed, Value::Int(-1));
    assert_eq!(levels_for(&mut *leaf, &mut bb, wodf, &[0.0]), vec![LEVEL_0], "−1 adapts again");
}

#[test]
fn select_level_at_least_raises_the_adaptive_choice_but_not_a_pinned_one() {
    let mut bench = Bench::new();
    let floor = bench.key("at_least", ValueType::Int);
    let mut leaf = bench.leaf("select_level", vec![("rule", text("band")), ("at_least", Input::Key(floor))]);
    let wodf = bench.key("wodf", ValueType::Float);
    let mut bb = bench.blackboard();
    bb.set(floor, Value::Int(2));
    // Open floor (band 0) with a floor of 2: the full ring.
    assert_eq!(levels_for(&mut *leaf, &mut bb, wodf, &[0.0]), vec![LEVEL_2]);
    // The floor lifted, the rule's own level (0) shows again: no hysteresis was built up at 2.
    bb.set(floor, Value::Int(0));
    assert_eq!(levels_for(&mut *leaf, &mut bb, wodf, &[0.0]), vec![LEVEL_0]);
    // A pinned level ignores the floor (the fixed-sensing baselines stay fixed).
    let (mut leaf, mut bb, wodf) =
        select_level(vec![("rule", text("band")), ("fixed", int(0)), ("at_least", int(2))]);
    assert_eq!(levels_for(&mut *leaf, &mut bb, wodf, &[0.0]), vec![LEVEL_0]);
}

#[test]
fn select_level_delta_rule_starts_sparsest_and_steps_one_level_per_change() {
    // Λ⁺ = 0.02, Λ⁻ = −0.02 (defaults). G: 0.5 (first: level 0 whatever G is), +0.03 → 1,
    // +0.03 → 2, +0.03 → 2 (top), +0.01 → 2, −0.11 → 1 (one step only), −0.01 → 1, −0.03 → 0,
    // −0.3 → 0 (bottom), +0.5 → 1 (one step only).
    let (mut leaf, mut bb, wodf) = select_level(vec![("rule", text("delta"))]);
    let gs = [0.5, 0.53, 0.56, 0.59, 0.6, 0.49, 0.48, 0.45, 0.15, 0.65];
    let want = [LEVEL_0, LEVEL_1, LEVEL_2, LEVEL_2, LEVEL_2, LEVEL_1, LEVEL_1, LEVEL_0, LEVEL_0, LEVEL_1];
    assert_eq!(levels_for(&mut *leaf, &mut bb, wodf, &gs), want);

    // A slow drift (ΔG = 0.01 < Λ⁺ each cycle) never leaves level 0, even far above the bands.
    let (mut leaf, mut bb, wodf) = select_level(vec![("rule", text("delta"))]);
    let drift: Vec<f64> = (0..30).map(|k| k as f64 * 0.01).collect();
    assert_eq!(levels_for(&mut *leaf, &mut bb, wodf, &drift), vec![LEVEL_0; 30]);
}

#[test]
fn select_level_fails_with_a_note_without_a_wodf_or_a_robot() {
    let (mut leaf, mut bb, wodf) = select_level(vec![("rule", text("band"))]);
    let mut shared = Shared::default();
    let mut robot = MockRobot::new();
    let (status, note) = tick(&mut *leaf, &mut bb, &mut shared, Some(&mut robot), 0.1, false);
    assert_eq!(status, Failure);
    let note = note.unwrap_or_default();
    assert!(note.contains("wodf") && note.contains("assess"), "{note}");
    assert!(bb.get_by_name("level").is_none(), "nothing written");

    bb.set(wodf, Value::Float(0.1));
    let (status, note) = tick(&mut *leaf, &mut bb, &mut shared, None, 0.1, false);
    assert_eq!((status, note.as_deref()), (Failure, Some("no robot is attached to this run")));
}

// ---------------------------------------------------------------------------------------------
// assess
// ---------------------------------------------------------------------------------------------

/// A 10 × 10 m prior map with a known 1 × 2 m box whose near face is at x = 2.0 (y 4–6), and
/// a navigation map over it with nothing fused yet (so it equals the rasterized prior).
fn assess_world() -> Shared {
    let mut world = room(10.0, 10.0, (1.0, 5.0, 0.0), 0.0);
    world.obstacles.push(rect(2.0, 4.0, 3.0, 6.0));
    let blank = Grid::covering(P2::new(0.0, 0.0), P2::new(10.0, 10.0), 0.05, 0.5);
    let models = SensorModels::from_profile(&Profile::sparta(), 0.05);
    let mut shared = with_prior(&world);
    shared.map = Some(MapBuilder::new(Method::UtIr, blank, models));
    shared
}

/// Tick `assess` with `inputs` once at odometry pose (x, y, heading); the blackboard after.
fn assess_at(
    shared: &mut Shared,
    inputs: Vec<(&'static str, Input)>,
    (x, y, heading): (f64, f64, f64),
) -> Blackboard {
    let mut bench = Bench::new();
    let mut leaf = bench.leaf("assess", inputs);
    let mut bb = bench.blackboard();
    let mut robot = MockRobot::new().with_odometry(odometry_at(x, y, heading));
    let (status, note) = tick(&mut *leaf, &mut bb, shared, Some(&mut robot), 0.1, false);
    assert_eq!(status, Success, "{note:?}");
    bb
}

/// Level 0's masks as inputs.
fn level_0_masks() -> Vec<(&'static str, Input)> {
    vec![("sonar_mask", int(LEVEL_0.1)), ("ir_mask", int(LEVEL_0.2))]
}

#[test]
fn assess_free_range_and_braking_speed_in_front_of_a_box() {
    // Robot at (1.01, 5.01) heading 0: cell (20, 100) of 5 cm cells. The box face at x = 2.0
    // marks the cells whose centre is within half a diagonal (0.035 m) of it: the first column
    // is i = 39 (centre 1.975). Straight ahead (no lateral offset) the disc of radius 0.38
    // touches it after 19 cells · 0.05 − 0.38 = 0.57 m; off-axis rows touch later. γ_s =
    // min(R_s = 1.5, 0.57) = 0.57 m.
    let mut shared = assess_world();
    let bb = assess_at(&mut shared, level_0_masks(), (1.01, 5.01, 0.0));
    let gamma = float_at(&bb, "gamma_s_m");
    assert!(close(gamma, 0.57, 1e-9), "γ_s = {gamma}");
    // μ of level 0: 3 sonars · 0.028 + 0.006 = 0.090 s.
    assert!(close(float_at(&bb, "mu_s"), 0.090, 1e-12));
    // Braking law: b = a μ + V_obs = 0.59, slack = γ_s − V_obs μ = 0.525, c = 2 a slack = 1.05,
    // v = −0.59 + √(0.59² + 1.05) = −0.59 + √1.3981 = 0.592413…
    let v = float_at(&bb, "v_max_mps");
    assert!(close(v, -0.59 + 1.3981f64.sqrt(), 1e-9), "v_max = {v}");
    assert!(close(v, 0.592413, 1e-6), "v_max = {v}");
    // It satisfies v μ + v²/2a + V_obs (μ + v/a) = γ_s.
    assert!(close(v * 0.09 + v * v / 2.0 + 0.5 * (0.09 + v), 0.57, 1e-9));

    // The full ring costs 8 · 0.028 + 8 · 0.0032 + 0.006 = 0.2556 s: b = 0.7556, slack =
    // 0.57 − 0.1278 = 0.4422, c = 0.8844, v = −0.7556 + √(0.7556² + 0.8844) = 0.450777…
    let bb = assess_at(&mut shared, vec![], (1.01, 5.01, 0.0));
    assert!(close(float_at(&bb, "mu_s"), 0.2556, 1e-12));
    let v = float_at(&bb, "v_max_mps");
    assert!(close(v, -0.7556 + (0.7556f64.powi(2) + 0.8844).sqrt(), 1e-9), "v_max = {v}");

    // The seed law (Prop. 4.1): 0.57 / 0.09 − 0.5 = 5.83 m/s, clamped to v_top = 0.85.
    let mut inputs = level_0_masks();
    inputs.push(("law", text("seed")));
    let bb = assess_at(&mut shared, inputs, (1.01, 5.01, 0.0));
    assert_eq!(float_at(&bb, "v_max_mps"), 0.85);
    // ... and with γ_s = 0.57 over the full ring: 0.57 / 0.2556 − 0.5 = 1.73 → 0.85 too; at
    // R_s = 0.3 (γ_s = min(0.3, 0.57) = 0.3): 0.3 / 0.2556 − 0.5 = 0.67371…
    let bb = assess_at(&mut shared, vec![("law", text("seed")), ("radius_m", float(0.3))], (1.01, 5.01, 0.0));
    assert!(close(float_at(&bb, "gamma_s_m"), 0.3, 1e-12));
    assert!(close(float_at(&bb, "v_max_mps"), 0.3 / 0.2556 - 0.5, 1e-9));
}

#[test]
fn assess_sees_the_box_ahead_not_behind_and_not_in_open_floor() {
    let mut shared = assess_world();
    // Facing the box: G is the printed eq. 4.11 over the navigation map (the leaf uses the
    // trigonometry-free kernel), and more than when the box is behind (heading π).
    let ahead = assess_at(&mut shared, level_0_masks(), (1.01, 5.01, 0.0));
    let map = shared.last_nav_map().expect("assess built the navigation map").clone();
    let g_ahead = float_at(&ahead, "wodf");
    let printed = sparta_behaviors::ans::wodf(&map, P2::new(1.01, 5.01), 0.0, 1.5);
    assert!(close(g_ahead, printed, 1e-9), "{g_ahead} vs eq. 4.11 {printed}");
    let behind = assess_at(&mut shared, level_0_masks(), (1.01, 5.01, std::f64::consts::PI));
    let g_behind = float_at(&behind, "wodf");
    assert!(g_ahead > 0.05 && g_behind > 0.0 && g_ahead > 2.0 * g_behind, "{g_ahead} vs {g_behind}");
    // Facing away, the box does not count; the wall x = 0 does: column 0 (centre 0.025) lies
    // inside the walls' half-diagonal band, 20 cells behind: γ_s = 20 · 0.05 − 0.38 = 0.62 m, and
    // at level 0 b = 0.59, slack = 0.62 − 0.045 = 0.575, c = 1.15: v = −0.59 + √1.4981.
    assert!(close(float_at(&behind, "gamma_s_m"), 0.62, 1e-9), "{}", float_at(&behind, "gamma_s_m"));
    assert!(close(float_at(&behind, "v_max_mps"), -0.59 + 1.4981f64.sqrt(), 1e-9));
    // Heading 90°, the box (0.965 m to the side, beyond the radius) and the walls (5 m ahead)
    // leave the range at R_s = 1.5 m; the braking law at level 0 (slack = 1.5 − 0.045, c = 2.91:
    // −0.59 + √3.2581 = 1.215 m/s) is clamped to v_top.
    let up = assess_at(&mut shared, level_0_masks(), (1.01, 5.01, std::f64::consts::FRAC_PI_2));
    assert_eq!(float_at(&up, "gamma_s_m"), 1.5);
    assert_eq!(float_at(&up, "v_max_mps"), 0.85);

    // In open floor (more than R_s from the box and the walls) every cell of the disc is 0.
    let open = assess_at(&mut shared, level_0_masks(), (7.01, 2.01, 0.3));
    assert_eq!(float_at(&open, "wodf"), 0.0);
    assert_eq!(float_at(&open, "gamma_s_m"), 1.5);
}

#[test]
fn the_navigation_map_marks_what_an_infrared_detector_sees_and_nothing_explains() {
    use sparta_behaviors::fusion::scan::{IrReading, Scan};
    let mut shared = assess_world();
    let ir = |x: f64, heading: f64, seen: bool| IrReading { origin: P2::new(x, 5.0), heading, seen };
    shared.scan = Some(Scan {
        sonar: vec![],
        ir: vec![
            // North over open floor: seen, nothing there in the map.
            ir(1.2, std::f64::consts::FRAC_PI_2, true),
            // East towards the box (face at x = 2.0, within R_ir = 0.8 of x = 1.3): explained.
            ir(1.3, 0.0, true),
            // South over open floor, clear.
            ir(1.1, -std::f64::consts::FRAC_PI_2, false),
        ],
    });
    let map = shared.nav_map().expect("a map").clone();
    let at = |x: f64, y: f64| map.cell_of(P2::new(x, y)).map(|(i, j)| map.get(i, j)).unwrap();
    // The far half of the north detector's axis, R_ir/2 = 0.4 to 0.8 m out, is marked; nearer is
    // mostly the robot and is left alone.
    for y in [5.42, 5.6, 5.78] {
        assert_eq!(at(1.2, y), 1.0, "y = {y}");
    }
    assert_eq!(at(1.2, 5.3), 0.0);
    // The box explains the east detector: the floor before the box stays free; so does the floor
    // the clear detector looks over.
    assert_eq!(at(1.75, 5.0), 0.0);
    assert_eq!(at(1.1, 4.4), 0.0);
}

#[test]
fn assess_holds_the_danger_sign_for_danger_hold_s_after_the_last_unexplained_echo() {
    use sparta_behaviors::fusion::scan::{Scan, SonarReading};
    // Open floor at (7.01, 2.01); one sonar facing north hears something 1 m off, where the
    // prior has floor and nothing has settled: an echo nothing known explains, within the
    // danger radius (2.5 m). A cycle every 0.25 s; the echo is heard at t = 0 only.
    let heard_at_0 = |hold: Option<f64>, times: &[f64]| -> Vec<i64> {
        let mut shared = assess_world();
        let mut bench = Bench::new();
        let inputs = hold.map(|h| vec![("danger_hold_s", float(h))]).unwrap_or_default();
        let mut leaf = bench.leaf("assess", inputs);
        let mut bb = bench.blackboard();
        let mut robot = MockRobot::new().with_odometry(odometry_at(7.01, 2.01, 0.0));
        let mut near = Vec::new();
        for &now in times {
            let echo = sparta_drivers::Echo::Range(1.0);
            let heard =
                SonarReading { origin: P2::new(7.01, 2.01), heading: std::f64::consts::FRAC_PI_2, echo };
            shared.scan = Some(Scan { sonar: if now == 0.0 { vec![heard] } else { vec![] }, ir: vec![] });
            shared.scans_fused += 1;
            let (status, note) =
                tick_at(&mut *leaf, &mut bb, &mut shared, Some(&mut robot), 0.25, false, now);
            assert_eq!(status, Success, "{note:?}");
            near.push(int_at(&bb, "movers_near"));
        }
        near
    };
    // The echo is remembered for 4 scans (t = 0 … 0.75); from t = 1.0 nothing is heard.
    let times = [0.0, 0.25, 0.5, 0.75, 1.0, 2.0, 2.75, 3.0, 4.0];
    let without = heard_at_0(None, &times);
    assert!(without[..4].iter().all(|&n| n >= 1), "{without:?}");
    assert_eq!(without[4..], [0, 0, 0, 0, 0], "no hold by default: {without:?}");
    // Held 3 s after the last cycle that counted it (t = 0.75): 1 up to t = 3.0, none at 4.0.
    let held = heard_at_0(Some(3.0), &times);
    assert_eq!(held[..4], without[..4]);
    assert_eq!(held[4..], [1, 1, 1, 1, 0], "{held:?}");
}

#[test]
fn assess_refuses_a_negative_danger_hold_with_a_note() {
    let mut shared = assess_world();
    let mut bench = Bench::new();
    let mut leaf = bench.leaf("assess", vec![("danger_hold_s", float(-1.0))]);
    let mut bb = bench.blackboard();
    let mut robot = MockRobot::new().with_odometry(odometry_at(7.01, 2.01, 0.0));
    let (status, note) = tick(&mut *leaf, &mut bb, &mut shared, Some(&mut robot), 0.1, false);
    assert_eq!(status, Failure);
    assert!(note.unwrap_or_default().contains("danger_hold_s"));
}

#[test]
fn assess_fails_with_a_note_without_a_map() {
    let mut bench = Bench::new();
    let mut leaf = bench.leaf("assess", vec![]);
    let mut bb = bench.blackboard();
    let mut shared = Shared::default();
    let mut robot = MockRobot::new();
    let (status, note) = tick(&mut *leaf, &mut bb, &mut shared, Some(&mut robot), 0.1, false);
    assert_eq!(status, Failure);
    assert!(note.unwrap_or_default().contains("no navigation map"));
    assert!(bb.get_by_name("v_max_mps").is_none());
}

// ---------------------------------------------------------------------------------------------
// localize
// ---------------------------------------------------------------------------------------------

/// A localizing run: a 6 × 4 m room with a known pillar (x 3.0–3.4, y 3.2–4.0), the robot at
/// (1, 2) heading 0 with 5 % odometry error, its estimate put 0.2 m off in x (a deliberate error
/// in the correction). Every cycle commands `speed_mps` straight on, then ticks sense (the full
/// ring) and localize.
struct Localizing {
    sim: Sim,
    shared: Shared,
    sense: Box<dyn Leaf>,
    localize: Box<dyn Leaf>,
    bb: Blackboard,
    dt: f64,
}

impl Localizing {
    fn new() -> Self {
        let mut world = room(6.0, 4.0, (1.0, 2.0, 0.0), 0.05);
        world.obstacles.push(rect(3.0, 3.2, 3.4, 4.0));
        let mut shared = with_prior(&world);
        shared.pose_correction = Isometry2::new(Vector2::new(0.2, 0.0), 0.0);
        let mut bench = Bench::new();
        let (sense, localize) = (bench.leaf("sense", vec![]), bench.leaf("localize", vec![]));
        let sim = Sim::new(world, Profile::sparta(), 3);
        Self { sim, shared, sense, localize, bb: bench.blackboard(), dt: 0.0 }
    }

    /// `n` cycles at `speed_mps`: per cycle the readings that matched and the σ written.
    fn cycles(&mut self, n: usize, speed_mps: f64) -> Vec<(i64, f64)> {
        (0..n)
            .map(|_| {
                self.sim.command(speed_mps, 0.0).unwrap();
                for leaf in [&mut self.sense, &mut self.localize] {
                    let (status, note) = tick(
                        &mut **leaf,
                        &mut self.bb,
                        &mut self.shared,
                        Some(&mut self.sim),
                        self.dt,
                        false,
                    );
                    assert_eq!(status, Success, "{note:?}");
                }
                self.dt = self.sim.end_cycle();
                (int_at(&self.bb, "localize_matches"), float_at(&self.bb, "pose_sd_m"))
            })
            .collect()
    }

    /// The position error of the pose estimate against the simulator's truth, metres.
    fn error(&mut self) -> f64 {
        let odometry = self.sim.odometry().unwrap().pose;
        (self.shared.pose(&odometry).translation.vector - self.sim.true_pose().translation.vector).norm()
    }
}

#[test]
fn localize_pulls_a_displaced_estimate_back_onto_the_walls() {
    // The filter starts certain of the start pose, so it corrects only once driving has made it
    // uncertain; 40 cycles at 0.3 m/s drive about 2.9 m.
    let mut run = Localizing::new();
    let before = run.error();
    assert!(close(before, 0.2, 1e-9), "{before}");
    let cycles = run.cycles(40, 0.3);
    let after = run.error();
    let driven = run.sim.stats().distance_m;
    assert!(driven > 2.0, "drove {driven} m");
    assert!(cycles.iter().all(|(matches, _)| *matches > 0), "a scan matched nothing: {cycles:?}");
    assert!(after < 0.03, "error {before:.3} m → {after:.3} m after {driven:.2} m");
    let sd = cycles.last().unwrap().1;
    assert!(sd > 0.0 && sd < 0.1, "σ = {sd}");
}

#[test]
fn localize_does_not_claim_more_certainty_than_a_cycle_of_readings_gives() {
    // The drive above. σ may drop sharply (halve in one cycle) only when more surfaces match
    // (at least two more readings than the cycle before: the end wall coming within the sonar's
    // 3.4 m); otherwise it changes little from one cycle to the next. With the default 3.5σ gate
    // the end wall matches from cycle 5 (3 → 4 → 7 readings) and σ stays within 5–19 mm; with
    // 2.5σ it matched only at cycle 21, after σ had grown to 0.09 m, and dropped 4× there.
    // (Sonar 3 (135°) grazing the pillar's corner (3.4, 3.2) once made σ drop 9× for one cycle:
    // its predicted range jumped 1.26 → 2.21 m within the ±1 cm finite-difference step, which the
    // filter took for a far sharper measurement. Such a beam is not used.)
    let cycles = Localizing::new().cycles(40, 0.3);
    for (t, w) in cycles.windows(2).enumerate() {
        if w[1].1 < 0.5 * w[0].1 {
            assert!(w[1].0 >= w[0].0 + 2, "cycle {}: σ halved, no new surface matched: {cycles:?}", t + 1);
        }
    }
    let most = cycles.iter().map(|c| c.1).fold(0.0, f64::max);
    assert!(most < 0.03, "σ grew to {most:.3} m between matches: {cycles:?}");
}

#[test]
fn localize_trusts_the_start_pose_until_the_robot_drives() {
    // P starts at 0 and grows only with distance driven: a robot that stands keeps whatever
    // error its estimate has, however many walls it sees.
    let mut run = Localizing::new();
    let cycles = run.cycles(10, 0.0);
    assert!(close(run.error(), 0.2, 1e-9), "{}", run.error());
    assert!(cycles.iter().all(|&(_, sd)| sd == 0.0), "{cycles:?}");
}

#[test]
fn localize_takes_back_an_estimate_it_was_sure_of_once_told_to_doubt_it() {
    // The drive above, 30 cycles, with the estimate 1 m off: the side walls keep σ at about a
    // centimetre, so the end wall's readings, 0.9 m off what the estimate predicts, are refused
    // as an obstacle nobody mapped, and the error stays (0.9 m, then 0.76 m after 5 more
    // cycles). Told the estimate is worth 1 m (what `navigate` does when the goal turns out
    // walled off), the next cycle lets them in: 1.6 cm.
    let displaced = || {
        let mut run = Localizing::new();
        run.shared.pose_correction = Isometry2::new(Vector2::new(1.0, 0.0), 0.0);
        run.cycles(30, 0.3);
        run
    };
    let mut run = displaced();
    let stuck = run.error();
    run.cycles(5, 0.0);
    assert!(run.error() > 0.5, "error {stuck:.3} m → {:.3} m undoubted", run.error());
    let mut run = displaced();
    run.shared.pose_doubt_m = Some(1.0);
    let (_, sd) = run.cycles(1, 0.0)[0];
    assert!(run.shared.pose_doubt_m.is_none(), "the doubt is taken once");
    assert!(run.error() < 0.05, "error {stuck:.3} m → {:.3} m doubted (σ {sd:.3} m)", run.error());
}

#[test]
fn localize_fails_with_a_note_without_a_prior_map_or_a_scan() {
    let world = room(6.0, 4.0, (1.0, 2.0, 0.0), 0.0);
    let mut sim = Sim::new(world.clone(), Profile::sparta(), 3);
    let mut bench = Bench::new();
    let mut sense = bench.leaf("sense", vec![]);
    let mut localize = bench.leaf("localize", vec![]);
    let mut bb = bench.blackboard();

    let mut shared = Shared::default();
    assert_eq!(tick(&mut *sense, &mut bb, &mut shared, Some(&mut sim), 0.0, false).0, Success);
    let (status, note) = tick(&mut *localize, &mut bb, &mut shared, Some(&mut sim), 0.0, false);
    assert_eq!((status, note.as_deref()), (Failure, Some("no prior map to localize against")));
    assert_eq!(shared.pose_correction, Isometry2::identity());

    let mut shared = with_prior(&world);
    let (status, note) = tick(&mut *localize, &mut bb, &mut shared, Some(&mut sim), 0.0, false);
    assert_eq!(status, Failure);
    assert!(note.unwrap_or_default().contains("no scan"));
}

// ---------------------------------------------------------------------------------------------
// sense
// ---------------------------------------------------------------------------------------------

#[test]
fn a_ring_fired_in_groups_places_each_group_from_the_turntable_angle_read_before_it() {
    // A board asked in chunks of 3: the turntable moves on between them (it reads 0°, then 10°,
    // then 20°), and the IR detectors fire last (at 30°).
    let mut bench = Bench::new();
    let mut sense = bench.leaf("sense", vec![]);
    let mut bb = bench.blackboard();
    let mut shared = Shared::default();
    let mut robot = MockRobot::new().with_sonar_fired_together(3);
    for deg in [0.0, 10.0, 20.0, 30.0] {
        robot.push_pan_angle(f64::to_radians(deg));
    }
    let (status, note) = tick(&mut *sense, &mut bb, &mut shared, Some(&mut robot), 0.0, false);
    assert_eq!(status, Success, "{note:?}");
    let scan = shared.scan.clone().unwrap();
    let p = Profile::sparta();
    assert_eq!(scan.sonar.len(), 8);
    for (i, r) in scan.sonar.iter().enumerate() {
        let pan = f64::to_radians(10.0 * (i / 3) as f64);
        assert!(close(r.heading, p.sonar_angle(i) + pan, 1e-12), "sonar {i}");
    }
    assert!(close(scan.ir[0].heading, p.ir_angle(0) + 30f64.to_radians(), 1e-12));
    let fired: Vec<u32> = robot
        .events()
        .iter()
        .filter_map(|e| match e.call {
            sparta_drivers::mock::Call::FireSonar { mask } => Some(mask),
            _ => None,
        })
        .collect();
    assert_eq!(fired, [0b111, 0b111000, 0b11000000]);
}

#[test]
fn sense_dithers_the_turntable_so_that_every_other_scan_hears_between_the_beams() {
    let mut bench = Bench::new();
    let mut sense = bench.leaf("sense", vec![("dither_deg", float(22.5))]);
    let mut bb = bench.blackboard();
    let mut shared = Shared::default();
    // The mock's turntable is where it was last sent by the next scan.
    let mut robot = MockRobot::new();
    let mut headings = vec![];
    for _ in 0..3 {
        let (status, note) = tick(&mut *sense, &mut bb, &mut shared, Some(&mut robot), 0.0, false);
        assert_eq!(status, Success, "{note:?}");
        headings.push(shared.scan.as_ref().unwrap().sonar[0].heading);
    }
    let half = 11.25f64.to_radians();
    let sent = robot.pan_commands();
    assert_eq!(sent.len(), 3);
    assert!(
        close(sent[0], half, 1e-12) && close(sent[1], -half, 1e-12) && close(sent[2], half, 1e-12),
        "{sent:?}"
    );
    // Each scan is placed by the angle the turntable was at when it fired.
    let first = Profile::sparta().sonar_angle(0);
    for (h, want) in headings.iter().zip([first, first + half, first - half]) {
        assert!(close(*h, want, 1e-12), "{headings:?}");
    }

    // Without a dither the turntable is left alone; a dither out of range is refused.
    let mut still = bench.leaf("sense", vec![]);
    let mut robot = MockRobot::new();
    assert_eq!(tick(&mut *still, &mut bb, &mut shared, Some(&mut robot), 0.0, false).0, Success);
    assert!(robot.pan_commands().is_empty());
    let mut bad = bench.leaf("sense", vec![("dither_deg", float(-5.0))]);
    let mut robot = MockRobot::new();
    let (status, note) = tick(&mut *bad, &mut bb, &mut shared, Some(&mut robot), 0.0, false);
    assert_eq!(
        (status, note.as_deref()),
        (Failure, Some("`dither_deg` must be a number of degrees from 0 to 180"))
    );
    assert!(robot.sonar_masks().is_empty(), "nothing fired");
}

// ---------------------------------------------------------------------------------------------
// navigate, end to end on the simulator
// ---------------------------------------------------------------------------------------------

/// The result of a simulated drive.
struct Drive {
    status: Status,
    note: Option<String>,
    ticks: usize,
    sim: Sim,
    shared: Shared,
    bb: Blackboard,
}

/// Run sense → fuse → assess → navigate (to `goal`, at assess's safe speed, with `extra` inputs)
/// in `world` as the tick loop does, until navigate finishes or `max_ticks` pass.
fn drive(world: World, goal: [f64; 3], extra: Vec<(&'static str, Input)>, max_ticks: usize) -> Drive {
    let mut bench = Bench::new();
    let mut sense = bench.leaf("sense", vec![]);
    let mut fuse = bench.leaf("fuse", vec![]);
    let mut assess = bench.leaf("assess", vec![]);
    let v_max = bench.key("v_max_mps", ValueType::Float);
    let mut inputs =
        vec![("goal", Input::Literal(Value::Numbers(goal.to_vec()))), ("speed_mps", Input::Key(v_max))];
    inputs.extend(extra);
    let mut navigate = bench.leaf("navigate", inputs);
    let mut bb = bench.blackboard();
    let mut shared = with_prior(&world);
    let mut sim = Sim::new(world, Profile::sparta(), 11);
    let (mut dt, mut resumed) = (0.0, false);
    for ticks in 1..=max_ticks {
        let now = sim.time();
        for leaf in [&mut sense, &mut fuse, &mut assess] {
            let (status, note) = tick_at(&mut **leaf, &mut bb, &mut shared, Some(&mut sim), dt, false, now);
            assert_eq!(status, Success, "tick {ticks}: {note:?}");
        }
        let (status, note) = tick_at(&mut *navigate, &mut bb, &mut shared, Some(&mut sim), dt, resumed, now);
        if status.is_done() {
            return Drive { status, note, ticks, sim, shared, bb };
        }
        resumed = true;
        dt = sim.end_cycle();
    }
    panic!("navigate still running after {max_ticks} ticks at {:?}", sim.true_pose());
}

/// 8 × 6 m, from (1, 3) heading 0; a 1 × 1 m box the prior map does not know sits on the
/// straight line to (7, 3), at x 3.5–4.5. Exact odometry.
fn box_room() -> World {
    let mut world = room(8.0, 6.0, (1.0, 3.0, 0.0), 0.0);
    world.unknown_obstacles.push(rect(3.5, 2.5, 4.5, 3.5));
    world
}

/// Distance of `pose` from the goal's position, metres, and its heading error, degrees.
fn off_goal(pose: Isometry2<f64>, goal: [f64; 3]) -> (f64, f64) {
    let off = (pose.translation.vector - Vector2::new(goal[0], goal[1])).norm();
    (off, wrap_angle(pose.rotation.angle() - goal[2]).abs().to_degrees())
}

#[test]
fn navigate_drives_round_an_unknown_box_to_the_goal_without_touching_it() {
    let goal = [7.0, 3.0, std::f64::consts::FRAC_PI_2];
    let mut d = drive(box_room(), goal, vec![], 400);
    assert_eq!(d.status, Success, "{:?}", d.note);
    let truth = d.sim.true_pose();
    let estimate = d.shared.pose(&d.sim.odometry().unwrap().pose);
    assert!((truth.translation.vector - estimate.translation.vector).norm() < 1e-3, "exact odometry");
    for (what, pose) in [("true", truth), ("estimated", estimate)] {
        let (off, heading) = off_goal(pose, goal);
        assert!(off <= 0.1 + 1e-9, "{what} pose {off:.3} m from the goal (tolerance 0.1 m)");
        assert!(heading <= 2.0 + 1e-6, "{what} heading {heading:.2}° off");
    }
    let stats = d.sim.stats();
    assert_eq!(stats.collisions, 0, "touched something: min clearance {:.3} m", stats.min_clearance_m);
    assert!(stats.min_clearance_m > 0.0);
    // It went round the box: more than the 6 m straight line, and not absurdly more.
    assert!(stats.distance_m > 6.05 && stats.distance_m < 9.0, "drove {:.2} m", stats.distance_m);
    assert_eq!(d.bb.get_by_name("goal_blocked"), Some(&Value::Bool(false)));
    // It stopped the base at the end.
    d.sim.advance(1.0);
    assert_eq!(d.sim.speed(), 0.0);
}

#[test]
fn navigate_comes_to_rest_within_its_tolerance() {
    // The doc: "Within `tolerance_m` it turns to the goal heading and succeeds." On success the
    // written distance and, once the base has braked, the true pose must be within 0.1 m.
    for heading in [0.0, std::f64::consts::FRAC_PI_2] {
        let goal = [7.0, 3.0, heading];
        let mut d = drive(box_room(), goal, vec![], 400);
        assert_eq!(d.status, Success, "{:?}", d.note);
        let written = float_at(&d.bb, "goal_distance_m");
        d.sim.advance(2.0);
        let (off, _) = off_goal(d.sim.true_pose(), goal);
        assert!(
            written <= 0.1 && off <= 0.1,
            "goal heading {heading}: succeeded {written:.3} m from the goal, came to rest {off:.3} m from it"
        );
    }
}

#[test]
fn navigate_gives_up_with_a_note_on_an_enclosed_goal_after_its_patience() {
    // The goal (6, 3) sits in a closed pen of four known walls (inside 4.8–7.2 × 1.8–4.2): no
    // path exists. With exact odometry σ = 0, so there is no target zone to stop in either.
    let mut world = room(8.0, 6.0, (1.0, 3.0, 0.0), 0.0);
    world.obstacles.extend([
        rect(4.6, 1.6, 7.4, 1.8),
        rect(4.6, 4.2, 7.4, 4.4),
        rect(4.6, 1.8, 4.8, 4.2),
        rect(7.2, 1.8, 7.4, 4.2),
    ]);
    let d = drive(world, [6.0, 3.0, 0.0], vec![("patience_s", float(2.0))], 100);
    assert_eq!(d.status, Failure);
    let note = d.note.unwrap_or_default();
    assert!(note.starts_with("no path to the goal for"), "{note}");
    // Each cycle fires the full ring, μ = 0.2556 s; the leaf fails at the first tick whose
    // accumulated dt exceeds 2 s. The first tick has dt = 0, so that is tick 1 + ⌈2 / 0.2556⌉
    // = tick 9 (8 · 0.2556 = 2.04 s).
    assert_eq!(d.ticks, 9, "{note}");
    assert!(note.contains("2.0 s"), "{note}");
    let stats = d.sim.stats();
    assert!(stats.distance_m < 1e-9, "it waited in place, drove {} m", stats.distance_m);
    assert_eq!(stats.collisions, 0);
    assert_eq!(d.bb.get_by_name("path_length_m"), Some(&Value::Float(-1.0)));
}

#[test]
fn navigate_doubts_the_pose_estimate_when_the_goal_turns_out_inside_a_wall() {
    // A 10 × 4 m corridor; the robot at (5, 2) heading east, its estimate 1.2 m short (a
    // localizer sure of it to 5 cm), bound for (8.8, 2), 1.2 m from the east wall. From 3.4 m
    // off the end wall is heard where the estimate puts the goal. The prior map has floor there:
    // navigate says the estimate is as uncertain as dead reckoning (15 % of the distance driven),
    // for `localize` to widen to, and stands that cycle.
    let world = room(10.0, 4.0, (5.0, 2.0, 0.0), 0.15);
    let mut bench = Bench::new();
    let mut leaves: Vec<Box<dyn Leaf>> = ["sense", "fuse", "assess"].map(|n| bench.leaf(n, vec![])).into();
    let v_max = bench.key("v_max_mps", ValueType::Float);
    let goal = Input::Literal(Value::Numbers(vec![8.8, 2.0, 0.0]));
    let mut navigate = bench.leaf("navigate", vec![("goal", goal), ("speed_mps", Input::Key(v_max))]);
    let mut bb = bench.blackboard();
    let mut shared = with_prior(&world);
    shared.pose_correction = Isometry2::new(Vector2::new(-1.2, 0.0), 0.0);
    shared.position_sd_m = Some(0.05);
    let mut sim = Sim::new(world, Profile::sparta(), 5);
    let mut dt = 0.0;
    for tick in 0..60 {
        let now = sim.time();
        for leaf in &mut leaves {
            assert_eq!(tick_at(&mut **leaf, &mut bb, &mut shared, Some(&mut sim), dt, false, now).0, Success);
        }
        let (status, note) = tick_at(&mut *navigate, &mut bb, &mut shared, Some(&mut sim), dt, tick > 0, now);
        assert_eq!(status, Running, "tick {tick}: {note:?}");
        if let Some(sd) = shared.pose_doubt_m {
            let note = note.unwrap_or_default();
            assert!(note.contains("lies in something sensed where the prior map has floor"), "{note}");
            let driven = sim.odometry().unwrap().distance_m;
            assert!(close(sd, 0.15 * driven, 1e-9) && driven > 0.5, "σ {sd:.3} m after {driven:.2} m");
            assert!(sim.true_pose().translation.x > 10.0 - 3.4 - 0.2, "it doubted before hearing the wall");
            return;
        }
        dt = sim.end_cycle();
    }
    panic!("never doubted the estimate; the robot is at {:?}", sim.true_pose());
}

#[test]
fn navigate_steps_out_of_the_way_of_a_walker_coming_straight_at_it() {
    // A person walks west along y = 2 at 0.4 m/s, straight at the robot standing at (1.5, 2) in
    // an empty 10 × 5 m hall, bound for (8.5, 2). Nothing hides the walker, but it is tracked
    // only once it is already near, and then the robot must get 0.63 m off its line (the two
    // radii) before it arrives. It makes way at the guard's speed, faster than the walker: at
    // 0.3 m/s it was caught with the walker starting 3 m away.
    for start_x in [4.5, 5.0, 6.0, 7.0] {
        let mut world = room(10.0, 5.0, (1.5, 2.0, 0.0), 0.0);
        world.moving_obstacles.push(MovingObstacle {
            shape: Shape::Circle(Circle { center: P2::new(start_x, 2.0), radius: 0.25 }),
            waypoints: vec![P2::new(start_x, 2.0), P2::new(0.5, 2.0)],
            speed: 0.4,
            phase_s: 0.0,
        });
        let d = drive(world, [8.5, 2.0, 0.0], vec![], 600);
        let stats = d.sim.stats();
        assert_eq!(
            (d.status, stats.collisions),
            (Success, 0),
            "walker from x = {start_x}: {:?}, first contact {:?}",
            d.note,
            stats.first_contact
        );
    }
}

// ---------------------------------------------------------------------------------------------
// give_way
// ---------------------------------------------------------------------------------------------

/// A person walking west along y = 2 at 0.4 m/s from x = 8 to x = 0.6, straight through a robot
/// standing at (5, 2) facing north (calibrating, say), in an empty 10 × 5 m hall. Each cycle runs
/// sense → fuse and, when `guarded`, give_way, as `find_landmark` in hybrid_mission.yaml does; the
/// base is otherwise left standing. Returns the sim, give_way's statuses, and its notes.
fn stand_in_a_walkers_way(guarded: bool) -> (Sim, Vec<Status>, Vec<String>) {
    let mut world = room(10.0, 5.0, (5.0, 2.0, std::f64::consts::FRAC_PI_2), 0.0);
    world.moving_obstacles.push(MovingObstacle {
        shape: Shape::Circle(Circle { center: P2::new(8.0, 2.0), radius: 0.25 }),
        waypoints: vec![P2::new(8.0, 2.0), P2::new(0.6, 2.0)],
        speed: 0.4,
        phase_s: 0.0,
    });
    let mut bench = Bench::new();
    let mut sense = bench.leaf("sense", vec![]);
    let mut fuse = bench.leaf("fuse", vec![]);
    let mut give_way = bench.leaf("give_way", vec![]);
    let mut bb = bench.blackboard();
    let mut shared = with_prior(&world);
    let mut sim = Sim::new(world, Profile::sparta(), 5);
    let (mut dt, mut resumed, mut statuses, mut notes) = (0.0, false, Vec::new(), Vec::new());
    // 7.4 m at 0.4 m/s: the walker is at its west end after 18.5 s.
    while sim.time() < 18.0 && sim.stats().collisions == 0 {
        let now = sim.time();
        for leaf in [&mut sense, &mut fuse] {
            let (status, note) = tick_at(&mut **leaf, &mut bb, &mut shared, Some(&mut sim), dt, false, now);
            assert_eq!(status, Success, "{note:?}");
        }
        if guarded {
            let (status, note) =
                tick_at(&mut *give_way, &mut bb, &mut shared, Some(&mut sim), dt, resumed, now);
            assert_ne!(status, Failure, "{note:?}");
            resumed = status == Status::Running;
            statuses.push(status);
            notes.extend(note);
        }
        dt = sim.end_cycle();
    }
    (sim, statuses, notes)
}

#[test]
fn give_way_steps_out_of_a_walkers_lane_and_lets_the_work_go_on_once_it_has_passed() {
    // Standing still, the robot is walked into.
    let (sim, _, _) = stand_in_a_walkers_way(false);
    assert!(sim.stats().collisions > 0, "the case needs a walker who walks into a standing robot");

    let (sim, statuses, notes) = stand_in_a_walkers_way(true);
    let stats = sim.stats();
    assert_eq!(stats.collisions, 0, "walked into: first contact {:?}", stats.first_contact);
    // Clear at first (the walker 3 m off), then out of the way, then clear again once it passed.
    assert_eq!(statuses.first(), Some(&Success));
    let first_running = statuses.iter().position(|s| *s == Status::Running).expect("it gave way");
    assert!(statuses[first_running..].contains(&Success), "never let the work go on: {statuses:?}");
    assert_eq!(statuses.last(), Some(&Success), "the walker is past: {statuses:?}");
    assert!(notes.iter().any(|n| n.starts_with("giving way to someone walking by")), "{notes:?}");
    // It stood still again once clear: give_way stopped what it commanded.
    assert_eq!(sim.speed(), 0.0);
    // Off the lane: the two radii (0.63 m) from y = 2, with the guard's keep of 0.15 m.
    let y = sim.true_pose().translation.y;
    assert!((y - 2.0).abs() >= 0.63, "still in the lane at y = {y:.2}");
}
