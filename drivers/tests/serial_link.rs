//! The serial robot against the simulated board over pseudo-terminal pairs (serialport's
//! `TTYPort::pair`), as on hardware: connecting, odometry from wheel ticks, sensing, and every
//! fault the host must handle — a noisy line, a board gone silent, the watchdog, a bumper.

#![cfg(unix)]

use std::sync::Arc;
use std::sync::atomic::Ordering;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use nalgebra::{Isometry2, Vector2};
use serialport::TTYPort;
use sparta_drivers::serial::board::{BoardControl, BoardStats, SimBoard};
use sparta_drivers::serial::{FrameSource, Link, LinkConfig, NoisyPort, Port, SerialRobot};
use sparta_drivers::sim::Sim;
use sparta_drivers::{DriverError, Echo, Profile, Robot, World};

/// A 6 × 4 m room, the robot at (1, 2) facing +x: the east wall is 5 m ahead.
fn room() -> World {
    let mut w = World::room("serial_test_room", 6.0, 4.0, Isometry2::new(Vector2::new(1.0, 2.0), 0.0));
    w.robot.odometry_error = Some(0.0);
    w
}

/// The room with SPARTA's dead-reckoning error (15 % of distance).
fn room_with_drift() -> World {
    let mut w = room();
    w.robot.odometry_error = Some(0.15);
    w
}

/// A board serving `world` on one end of a pseudo-terminal pair, in a thread.
struct Board {
    control: Arc<BoardControl>,
    thread: Option<JoinHandle<(SimBoard, BoardStats)>>,
}

impl Board {
    fn stop(mut self) -> (SimBoard, BoardStats) {
        self.control.stop.store(true, Ordering::Relaxed);
        self.thread.take().unwrap().join().unwrap()
    }
}

impl Drop for Board {
    fn drop(&mut self) {
        self.control.stop.store(true, Ordering::Relaxed);
    }
}

/// The host's end of the pair, and the board on the other.
fn board(world: World) -> (TTYPort, Board) {
    let (mut master, slave) = TTYPort::pair().expect("a pseudo-terminal pair");
    let control = Arc::new(BoardControl::default());
    let c = control.clone();
    let thread = std::thread::spawn(move || {
        let mut board = SimBoard::new(Sim::new(world, Profile::sparta(), 1));
        board.serve(&mut master, &c).expect("the board's port works");
        let stats = board.stats();
        (board, stats)
    });
    (slave, Board { control, thread: Some(thread) })
}

fn robot(port: Box<dyn Port>, world: &World) -> SerialRobot {
    let link = Link::new("test board", port, LinkConfig::default());
    let mut robot =
        SerialRobot::new(Profile::sparta(), world.robot.start, link, None, FrameSource::None).unwrap();
    robot.connect().expect("the board answers");
    robot
}

#[test]
fn odometry_from_wheel_ticks_follows_the_drive_and_the_sonar_hears_the_wall() {
    let world = room();
    let (port, board) = board(world.clone());
    let mut robot = robot(Box::new(port), &world);
    // Sonar 0 looks straight ahead: the east wall 5 m off is beyond its 3.4 m range; the west
    // wall behind (sensor 4) is 1 m from the centre, 0.8 m from the ring.
    let echoes = robot.sonar().fire(0b1_0001).unwrap();
    assert_eq!(echoes[0], Echo::None);
    match echoes[4] {
        Echo::Range(r) => assert!((r - 0.8).abs() < 0.05, "{r}"),
        e => panic!("{e:?}"),
    }
    assert_eq!(echoes[1], Echo::NotFired);
    // Drive at 0.3 m/s for about 1.5 s, commanding every 50 ms as a tree would.
    let t0 = Instant::now();
    while t0.elapsed() < Duration::from_millis(1500) {
        robot.drive().command(0.3, 0.0).unwrap();
        std::thread::sleep(Duration::from_millis(50));
    }
    robot.drive().stop().unwrap();
    std::thread::sleep(Duration::from_millis(600));
    let reading = robot.drive().odometry().unwrap();
    let (board, stats) = board.stop();
    // Exact odometry: the ticks' dead reckoning is the simulator's true pose, to a tick or two.
    let truth = board.sim().true_pose();
    let error = (reading.pose.translation.vector - truth.translation.vector).norm();
    assert!(error < 1e-3, "odometry {:?} vs truth {:?}", reading.pose, truth);
    let moved = truth.translation.x - 1.0;
    assert!(moved > 0.3 && moved < 0.5, "moved {moved} m");
    assert!((reading.distance_m - moved).abs() < 1e-3);
    assert_eq!(stats.bad_frames, 0);
    assert_eq!(stats.watchdog_stops, 0);
}

#[test]
fn a_noisy_line_damaging_one_byte_in_a_hundred_both_ways_costs_resends_not_the_link() {
    let world = room();
    let (port, board) = board(world.clone());
    let noisy = NoisyPort::new(port, 0.01, 7);
    let mut robot = robot(Box::new(noisy), &world);
    for _ in 0..100 {
        robot.sonar().fire(0x11).unwrap();
        robot.ir().fire(0xFF).unwrap();
        robot.drive().odometry().unwrap();
        robot.drive().command(0.0, 0.0).unwrap();
    }
    let link = robot.links().next().unwrap().stats();
    let (_, board_stats) = board.stop();
    assert_eq!(link.losses, 0);
    assert!(link.bad_frames > 20, "damaged replies are dropped and counted: {link:?}");
    assert!(board_stats.bad_frames > 10, "damaged requests too: {board_stats:?}");
    assert!(link.resent > 30, "{link:?}");
    assert!(board_stats.repeats > 0, "a resent request is answered again, not done twice: {board_stats:?}");
}

#[test]
fn a_silent_board_loses_the_link_within_the_retries_and_motion_commands_stop() {
    let world = room();
    let (port, board) = board(world.clone());
    let mut robot = robot(Box::new(port), &world);
    robot.drive().command(0.2, 0.0).unwrap();
    board.control.mute.store(true, Ordering::Relaxed);
    let t0 = Instant::now();
    let err = robot.drive().command(0.2, 0.0).unwrap_err();
    let took = t0.elapsed();
    assert!(matches!(&err, DriverError::LinkLost(why) if why.contains("silent")), "{err}");
    // Four tries of 50 ms, well within PROTOCOL.md's retries.
    assert!(took < Duration::from_millis(400), "{took:?}");
    assert!(robot.link_lost().is_some());
    // While it is down, further commands fail at once without being sent.
    for _ in 0..20 {
        assert!(matches!(robot.drive().command(0.2, 0.0), Err(DriverError::LinkLost(_))));
    }
    std::thread::sleep(Duration::from_millis(400));
    let (board, stats) = board.stop();
    assert_eq!(stats.drives_while_muted, 4, "the one DRIVE and its three resends: {stats:?}");
    // And the board's watchdog stopped the robot it no longer hears from.
    assert_eq!(board.sim().speed(), 0.0);
    assert_eq!(stats.watchdog_stops, 1);
}

#[test]
fn the_link_comes_back_when_the_board_answers_again() {
    let world = room();
    let (port, board) = board(world.clone());
    let mut robot = robot(Box::new(port), &world);
    board.control.mute.store(true, Ordering::Relaxed);
    assert!(matches!(robot.drive().odometry(), Err(DriverError::LinkLost(_))));
    board.control.mute.store(false, Ordering::Relaxed);
    std::thread::sleep(LinkConfig::default().reconnect_every);
    robot.drive().odometry().expect("reconnected");
    assert_eq!(robot.links().next().unwrap().stats().reconnects, 1);
    board.stop();
}

#[test]
fn the_watchdog_stops_a_robot_left_without_commands_and_the_host_reports_it() {
    let world = room();
    let (port, board) = board(world.clone());
    let mut robot = robot(Box::new(port), &world);
    robot.drive().command(0.3, 0.0).unwrap();
    std::thread::sleep(Duration::from_millis(700));
    let err = robot.drive().command(0.3, 0.0).unwrap_err();
    assert_eq!(err, DriverError::Fault("the board reported: watchdog stop (no command for 300 ms)".into()));
    // Reported once; the next DRIVE moves it again.
    robot.drive().command(0.3, 0.0).unwrap();
    let (_, stats) = board.stop();
    assert_eq!(stats.watchdog_stops, 1);
}

#[test]
fn a_bumper_stop_is_reported_and_driving_on_into_it_is_refused() {
    // The east wall 0.6 m ahead of the robot's front (radius 0.38 m).
    let mut world = room();
    world.robot.start = Isometry2::new(Vector2::new(5.0, 2.0), 0.0);
    let (port, board) = board(world.clone());
    let mut robot = robot(Box::new(port), &world);
    let t0 = Instant::now();
    let err = loop {
        match robot.drive().command(0.3, 0.0) {
            Ok(()) => std::thread::sleep(Duration::from_millis(50)),
            Err(e) => break e,
        }
        assert!(t0.elapsed() < Duration::from_secs(5), "never reached the wall");
    };
    assert_eq!(err, DriverError::Fault("the board reported: bumper stop".into()));
    assert!(robot.bumpers().pressed().unwrap().front);
    assert!(matches!(robot.drive().command(0.3, 0.0), Err(DriverError::Busy(_))));
    // Backing off is allowed.
    robot.drive().command(-0.1, 0.0).unwrap();
    let (_, stats) = board.stop();
    assert_eq!(stats.bumper_stops, 1);
}

#[test]
fn the_speed_from_the_wheel_counters_is_the_base_s_not_noise() {
    // Dead reckoning drifts (15 % of distance), but encoders count wheel turns: the speed the
    // host measures from them follows the base. Turning on the spot at 0.3 rad/s the base does
    // not move forward, so a navigation leaf waiting for the robot to settle sees it settle.
    let world = room_with_drift();
    let (port, board) = board(world.clone());
    let mut robot = robot(Box::new(port), &world);
    let t0 = Instant::now();
    let mut worst: f64 = 0.0;
    while t0.elapsed() < Duration::from_millis(1500) {
        robot.drive().command(0.0, 0.3).unwrap();
        std::thread::sleep(Duration::from_millis(60));
        let r = robot.drive().odometry().unwrap();
        if t0.elapsed() > Duration::from_millis(300) {
            worst = worst.max(r.v_mps.abs());
            assert!((r.omega_radps - 0.3).abs() < 0.1, "turning at {} rad/s", r.omega_radps);
        }
    }
    robot.drive().stop().unwrap();
    board.stop();
    assert!(worst < 0.02, "forward speed {worst:.3} m/s while turning on the spot");
}

/// What a [`ScriptedBoard`] does with one frame it is sent.
#[derive(Debug, Clone, Copy)]
enum Answer {
    /// Reply PONG.
    Pong,
    /// Reply PONG with one byte damaged.
    Damaged,
    /// Nothing (the request was lost on its way).
    Silent,
}

/// A board that answers PINGs as scripted, one answer per request frame it receives, and
/// records what the host wrote.
struct ScriptedBoard {
    script: std::collections::VecDeque<Answer>,
    decoder: sparta_drivers::protocol::FrameDecoder,
    inbox: Vec<u8>,
    written: Arc<std::sync::Mutex<Vec<Vec<u8>>>>,
}

impl Port for ScriptedBoard {
    fn send(&mut self, bytes: &[u8]) -> std::io::Result<()> {
        use sparta_drivers::protocol::{Frame, MAX_WIRE, Reply, encode};
        self.written.lock().unwrap().push(bytes.to_vec());
        for &b in bytes {
            let Some(Ok(frame)) = self.decoder.push(b) else { continue };
            let mut wire = [0u8; MAX_WIRE];
            let reply = encode(&Frame::reply(frame.seq, Reply::Pong { version: 1, caps: 0x0F }), &mut wire);
            match self.script.pop_front().unwrap_or(Answer::Pong) {
                Answer::Pong => self.inbox.extend_from_slice(reply),
                Answer::Damaged => {
                    let mut bad = reply.to_vec();
                    bad[1] ^= 0x40;
                    self.inbox.extend_from_slice(&bad);
                }
                Answer::Silent => {}
            }
        }
        Ok(())
    }

    fn receive(&mut self, buf: &mut [u8], timeout: Duration) -> std::io::Result<usize> {
        if self.inbox.is_empty() {
            std::thread::sleep(timeout.min(Duration::from_millis(1)));
            return Ok(0);
        }
        let n = self.inbox.len().min(buf.len());
        buf[..n].copy_from_slice(&self.inbox[..n]);
        self.inbox.drain(..n);
        Ok(n)
    }
}

fn scripted(script: &[Answer]) -> (Link, Arc<std::sync::Mutex<Vec<Vec<u8>>>>) {
    let written = Arc::new(std::sync::Mutex::new(Vec::new()));
    let board = ScriptedBoard {
        script: script.iter().copied().collect(),
        decoder: sparta_drivers::protocol::FrameDecoder::new(),
        inbox: Vec::new(),
        written: written.clone(),
    };
    (Link::new("scripted", Box::new(board), LinkConfig::default()), written)
}

#[test]
fn a_resend_starts_with_a_delimiter_and_a_first_send_does_not() {
    use sparta_drivers::protocol::Request;
    let (mut link, written) = scripted(&[Answer::Silent]);
    link.request(Request::Ping, Duration::ZERO).unwrap();
    let written = written.lock().unwrap();
    // The first frame, then the flush and the same frame again (its `seq` too).
    assert_eq!(written.len(), 3, "{written:?}");
    assert_ne!(written[0][0], 0);
    assert_eq!(written[1], [0]);
    assert_eq!(written[2], written[0]);
    assert_eq!(link.stats().resent, 1);
}

#[test]
fn on_a_noisy_line_silence_is_a_damaged_request_and_is_retried_past_the_three_retries() {
    use Answer::*;
    use sparta_drivers::protocol::Request;
    // A damaged reply shows the line is noisy; then five requests in a row are lost on their way.
    let (mut link, _) = scripted(&[Damaged, Pong, Silent, Silent, Silent, Silent, Silent, Pong]);
    link.request(Request::Ping, Duration::ZERO).unwrap();
    link.request(Request::Ping, Duration::ZERO).expect("the board is there: keep asking");
    assert_eq!(link.stats().resent, 1 + 5);
    assert_eq!(link.stats().losses, 0);
    // On a clean line the same silence is a board gone: lost after PROTOCOL.md's 3 retries.
    let (mut link, _) = scripted(&[Silent, Silent, Silent, Silent, Pong]);
    let err = link.request(Request::Ping, Duration::ZERO).unwrap_err();
    assert!(err.to_string().contains("the board is silent"), "{err}");
    assert_eq!(link.stats().resent, 3);
    assert_eq!(link.stats().losses, 1);
}
