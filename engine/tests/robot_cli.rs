//! `sparta robot` against the simulator served as a board (`sparta sim-board`'s library side)
//! on a pseudo-terminal: the hardware path end to end — serial driver, link duties, the tree on
//! the wall clock — and what a user sees when the board is missing or goes away.

#![cfg(unix)]

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

use sparta_drivers::serial::board::SimBoard;
use sparta_engine::hardware::{BoardPort, ServedBoard, serve_board};
use sparta_engine::world_file::load_world;

fn repo(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..").join(rel)
}

fn sparta() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_sparta"));
    c.current_dir(repo(""));
    c
}

/// Serve `world` (a path from the repository's root, or absolute) as a board with `seed` and
/// `noise`, and run `sparta robot trees/adaptive_nav.yaml --json` with `extra` options on it to
/// the end: what it printed, and the board (with the truth).
fn adaptive_nav_on_a_board(world: &Path, seed: u64, noise: f64, extra: &[&str]) -> (Output, SimBoard) {
    let (child, board) = start_on_a_board(world, seed, noise, extra);
    let out = child.wait_with_output().unwrap();
    (out, board.stop().unwrap())
}

/// [`adaptive_nav_on_a_board`], returning as soon as `sparta robot` has started (its output
/// piped), so that a test can do things to the board meanwhile.
fn start_on_a_board(world: &Path, seed: u64, noise: f64, extra: &[&str]) -> (Child, ServedBoard) {
    let world = repo("").join(world);
    let loaded = load_world(&world).unwrap();
    let board = serve_board(loaded.world, loaded.profile, seed, BoardPort::Pty, noise).unwrap();
    let child = sparta()
        .args(["robot", "trees/adaptive_nav.yaml", "--json"])
        .args(extra)
        .arg("--world")
        .arg(&world)
        .arg("--port")
        .arg(&board.robot_path)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    (child, board)
}

/// How far the board's robot really stands from the mission's docking pose, metres.
fn off_the_dock(board: &SimBoard) -> f64 {
    let sim = board.sim();
    let m = sim.world().mission.clone().unwrap();
    let dock = sim.world().landmark(&m.goal_landmark).unwrap().docking_pose(m.dock_distance);
    (sim.true_pose().translation.vector - dock.translation.vector).norm()
}

#[test]
fn adaptive_nav_reaches_the_dock_in_workspace_1_over_the_serial_link() {
    let (out, board) = adaptive_nav_on_a_board(Path::new("worlds/workspace_1.yaml"), 3, 0.0, &[]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    let r: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
    assert_eq!(r["outcome"], "success", "{r}");
    assert_eq!(r["collisions"], 0);
    assert!(r["sid_cycles"].as_u64().unwrap() > 20);
    assert_eq!(r["links"][0]["losses"], 0);
    assert_eq!(r["links"][0]["bad_frames"], 0);
    // The truth, which only the board knows: no contact, and the robot stands at the dock as
    // well as dead reckoning gets it there (the tree's own target zone, within a metre).
    assert_eq!(board.sim().stats().collisions, 0);
    let off = off_the_dock(&board);
    assert!(off < 1.0, "{off:.2} m from the docking pose");
    assert_eq!(board.stats().watchdog_stops, 0);
}

#[test]
fn adaptive_nav_reaches_the_dock_in_l_corridor_while_the_turntable_dithers_between_chunks() {
    // On the wall clock the turntable turns while the ring is heard, chunk by chunk, and the
    // whole hardware path must still bring the robot down both legs to the dock. (Before chunks
    // were placed from the angle each was heard at, this seed wandered until the time limit,
    // 9.8 m short. That placement itself is checked exactly by `ans_leaves::a_ring_fired_in_
    // groups_places_each_group_from_the_turntable_angle_read_before_it`: reading the angle once
    // per scan fails that test, and no longer stops this run from docking.) Without the
    // corridor's walker: on the wall clock, where the robot meets it depends on how the machine
    // schedules the cycles, and once in a local run it walked into the robot (a bumper stop).
    let world = without_walkers("worlds/l_corridor.yaml", "dither");
    let (out, board) = adaptive_nav_on_a_board(&world, 0, 0.0, &[]);
    let _ = std::fs::remove_file(&world);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert_eq!(board.sim().stats().collisions, 0);
    let off = off_the_dock(&board);
    assert!(off < 1.0, "{off:.2} m from the docking pose");
}

#[test]
fn a_board_that_never_answers_ends_the_run_with_exit_1_and_a_reason() {
    // A pseudo-terminal with nothing behind it: the PING goes unanswered.
    let (_master, slave) = serialport::TTYPort::pair().unwrap();
    let path = serialport::SerialPort::name(&slave).unwrap();
    let t0 = Instant::now();
    let out = sparta()
        .args(["robot", "trees/adaptive_nav.yaml", "--world", "worlds/workspace_1.yaml", "--port", &path])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(t0.elapsed() < Duration::from_secs(5));
    assert!(stderr.contains("cannot start") && stderr.contains("silent"), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "one line: {stderr}");
}

#[test]
fn a_port_that_does_not_exist_is_bad_input() {
    let out = sparta()
        .args([
            "robot",
            "trees/adaptive_nav.yaml",
            "--world",
            "worlds/workspace_1.yaml",
            "--port",
            "/dev/no-such-tty",
        ])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.starts_with("error: /dev/no-such-tty"), "{stderr}");
}

#[test]
fn a_board_that_goes_silent_mid_run_stops_the_mission_within_5_s() {
    let (child, board) = start_on_a_board(Path::new("worlds/workspace_1.yaml"), 3, 0.0, &[]);
    std::thread::sleep(Duration::from_secs(3));
    board.control.mute.store(true, std::sync::atomic::Ordering::Relaxed);
    let muted = Instant::now();
    let out = child.wait_with_output().unwrap();
    let took = muted.elapsed();
    // The board's watchdog (300 ms) has had its time, and the brakes (0.7 s from 0.7 m/s).
    std::thread::sleep(Duration::from_millis(1200));
    let board = board.stop().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(took < Duration::from_secs(5), "{took:?}");
    let reason = stderr.lines().last().unwrap();
    assert!(reason.contains("link lost") && reason.contains("silent"), "{stderr}");
    // Motion commands stopped: at most the one DRIVE and its resends reached the muted board,
    // and its watchdog has the robot standing.
    assert!(board.stats().drives_while_muted <= 4, "{:?}", board.stats());
    assert_eq!(board.stats().watchdog_stops, 1);
    assert_eq!(board.sim().speed(), 0.0);
}

/// `world` (from the repository's root) without its walkers, as a [`temp_world`].
fn without_walkers(world: &str, tag: &str) -> PathBuf {
    let text = std::fs::read_to_string(repo(world)).unwrap();
    let (from, to) = (text.find("moving_obstacles:"), text.find("landmarks:"));
    let (Some(from), Some(to)) = (from, to) else { panic!("{world} has no walkers before its landmarks") };
    assert!(from < to, "{world}: walkers listed after the landmarks: update this test");
    let path = temp_world(tag, &format!("{}{}", &text[..from], &text[to..]));
    let loaded = load_world(&path).unwrap();
    assert!(loaded.world.moving_obstacles.is_empty(), "the walkers are gone");
    path
}

/// workspace_1 with the robot starting 3 m from the dock, north of the unknown crate: a short
/// mission, as a [`temp_world`].
fn short_workspace(tag: &str) -> PathBuf {
    let text = std::fs::read_to_string(repo("worlds/workspace_1.yaml")).unwrap();
    let start = "start: { x: 1.0, y: 1.0, heading_deg: 0 }";
    assert!(text.contains(start), "workspace_1's start pose moved: update this test");
    temp_world(tag, &text.replace(start, "start: { x: 6.0, y: 5.0, heading_deg: -15 }"))
}

/// Write the world `text` where the board and `sparta robot` can both read it (one file per
/// test `tag` and process).
fn temp_world(tag: &str, text: &str) -> PathBuf {
    let path = std::env::temp_dir().join(format!("sparta-robot-{tag}-{}.yaml", std::process::id()));
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn a_mission_completes_on_a_line_that_damages_1_percent_of_the_bytes_both_ways() {
    let world = short_workspace("noisy");
    // Resends lengthen the cycles past the tree's 0.3 s budget (README, "On a robot").
    let (out, board) = adaptive_nav_on_a_board(&world, 3, 0.01, &["--set", "cycle_budget_s=1.5"]);
    let _ = std::fs::remove_file(&world);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    let r: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
    assert_eq!(r["outcome"], "success", "{r}");
    let link = &r["links"][0];
    // Damage both ways, counted at both ends, survived without losing the link.
    assert!(link["bad_frames"].as_u64().unwrap() > 10, "{link}");
    assert!(link["resent"].as_u64().unwrap() > 10, "{link}");
    assert_eq!(link["losses"], 0, "{link}");
    assert!(board.stats().bad_frames > 10, "{:?}", board.stats());
    assert!(r["max_cycle_s"].as_f64().unwrap() > r["median_cycle_s"].as_f64().unwrap());
    assert_eq!(board.sim().stats().collisions, 0);
    let off = off_the_dock(&board);
    assert!(off < 1.0, "{off:.2} m from the docking pose");
}

/// Wait for a run that must fail: exit 1, its reason (the last line on stderr) mentioning
/// `word`, outcome "failure". The board is stopped once the brakes have had their time (0.7 s
/// from 0.7 m/s), and the temporary world removed. The JSON summary, and the board.
fn failed_saying(
    child: Child,
    board: ServedBoard,
    world: &Path,
    word: &str,
) -> (serde_json::Value, SimBoard) {
    let out = child.wait_with_output().unwrap();
    std::thread::sleep(Duration::from_millis(1200));
    let board = board.stop().unwrap();
    let _ = std::fs::remove_file(world);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    let reason = stderr.lines().last().unwrap();
    assert!(reason.contains(word), "{stderr}");
    let r: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
    assert_eq!(r["outcome"], "failure", "{r}");
    (r, board)
}

#[test]
fn a_bumper_pressed_mid_run_stops_the_robot_and_fails_the_run_with_the_reason() {
    let world = short_workspace("bumper");
    let (child, board) = start_on_a_board(&world, 3, 0.0, &[]);
    std::thread::sleep(Duration::from_secs(2));
    board.control.press_front.store(true, std::sync::atomic::Ordering::Relaxed);
    let (r, board) = failed_saying(child, board, &world, "bumper");
    assert_eq!(r["collisions"], 1, "the contact is reported: {r}");
    assert_eq!(r["links"][0]["faults"], 1, "{r}");
    // The board stopped the motors; the robot stands, and the run never drove it on.
    assert_eq!(board.stats().bumper_stops, 1);
    assert_eq!(board.sim().speed(), 0.0);
}

#[test]
fn a_host_that_stalls_past_the_watchdog_finds_the_robot_stopped_and_says_so() {
    let world = short_workspace("watchdog");
    let (child, board) = start_on_a_board(&world, 3, 0.0, &[]);
    std::thread::sleep(Duration::from_secs(2));
    // The host freezes (an overloaded computer) while the robot drives: no DRIVE, STOP or PING
    // reaches the board for 0.6 s.
    let pid = child.id().to_string();
    let signal = |s: &str| assert!(Command::new("kill").args([s, &pid]).status().unwrap().success());
    signal("-STOP");
    std::thread::sleep(Duration::from_millis(600));
    signal("-CONT");
    let (_, board) = failed_saying(child, board, &world, "watchdog");
    assert_eq!(board.stats().watchdog_stops, 1, "{:?}", board.stats());
    assert_eq!(board.sim().speed(), 0.0);
}

#[test]
fn camera_options_that_cannot_work_are_bad_input_naming_what() {
    // A port that opens (nothing need answer: the camera is set up first).
    let (_master, slave) = serialport::TTYPort::pair().unwrap();
    let path = serialport::SerialPort::name(&slave).unwrap();
    let robot = |extra: &[&str]| {
        let out = sparta()
            .args(["robot", "trees/adaptive_nav.yaml", "--world", "worlds/workspace_1.yaml"])
            .args(["--port", &path])
            .args(extra)
            .output()
            .unwrap();
        (out.status.code(), String::from_utf8_lossy(&out.stderr).into_owned())
    };
    let (code, stderr) = robot(&["--camera-dir", "/no/such/frames"]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.starts_with("error: /no/such/frames"), "{stderr}");
    let (code, stderr) = robot(&["--camera-dir", "worlds", "--camera-device", "/dev/video0"]);
    assert_eq!(code, Some(2), "both at once: {stderr}");
    if !cfg!(feature = "v4l2") {
        let (code, stderr) = robot(&["--camera-device", "/dev/video0"]);
        assert_eq!(code, Some(2), "{stderr}");
        assert!(stderr.contains("/dev/video0") && stderr.contains("--features v4l2"), "{stderr}");
    }
}
