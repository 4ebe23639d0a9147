//! Running on hardware: `sparta robot` (a tree on a robot that speaks PROTOCOL.md, on the wall
//! clock) and `sparta sim-board` (the simulator served as such a robot on a serial device or a
//! pseudo-terminal, so the hardware path runs end to end without hardware).

use std::sync::Arc;
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

use sparta_behaviors::Status;
use sparta_behaviors::nav::PriorMap;
use sparta_drivers::serial::board::{BoardControl, SimBoard};
use sparta_drivers::serial::link::Reopen;
use sparta_drivers::serial::{FrameSource, Link, LinkConfig, LinkStats, NoisyPort, Port, SerialRobot};
use sparta_drivers::sim::Sim;
use sparta_drivers::{Profile, Robot, World};

use crate::runtime::Mission;
use crate::sim_run::{apply_overrides, outcome, publish, reason};
use crate::tree::Program;

/// How a serial port is opened.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PortSpec {
    pub path: String,
    pub baud: u32,
    pub flow_control: bool,
}

impl PortSpec {
    /// PROTOCOL.md's defaults: 115200 baud, 8N1, no flow control.
    pub fn new(path: &str) -> Self {
        Self { path: path.to_owned(), baud: 115_200, flow_control: false }
    }

    /// Open the port, raw, 8N1.
    pub fn open(&self) -> Result<Box<dyn Port>, String> {
        let flow =
            if self.flow_control { serialport::FlowControl::Hardware } else { serialport::FlowControl::None };
        serialport::new(&self.path, self.baud)
            .data_bits(serialport::DataBits::Eight)
            .parity(serialport::Parity::None)
            .stop_bits(serialport::StopBits::One)
            .flow_control(flow)
            .timeout(Duration::from_millis(50))
            .open()
            .map(|p| Box::new(p) as Box<dyn Port>)
            .map_err(|e| format!("{}: {e}", self.path))
    }

    fn link(&self, config: LinkConfig) -> Result<Link, String> {
        let port = self.open()?;
        let spec = self.clone();
        let reopen: Reopen = Box::new(move || spec.open().map_err(std::io::Error::other));
        Ok(Link::new(self.path.clone(), port, config).with_reopen(reopen))
    }
}

/// What to run on.
pub struct RobotOptions {
    pub drive_port: PortSpec,
    /// The sensor board's port, when it is not the drive board.
    pub sensor_port: Option<PortSpec>,
    pub camera_dir: Option<std::path::PathBuf>,
    /// A Video4Linux device for the camera (a build with `--features v4l2`).
    pub camera_device: Option<String>,
    /// End with outcome "timeout" after this many seconds.
    pub max_time_s: f64,
    pub overrides: Vec<(String, sparta_behaviors::Value)>,
}

/// The hardware run's summary: the keys of `sparta run --json` that a robot knows (what only a
/// simulator knows — contacts, clearance, the true pose's error — is null), and the links'
/// counters.
#[derive(Debug, Clone, serde::Serialize)]
pub struct RobotReport {
    pub outcome: &'static str,
    /// Seconds from the first tick to the last (wall clock; the key keeps `run`'s name).
    pub sim_time_s: f64,
    pub sid_cycles: u64,
    /// By odometry.
    pub distance_m: f64,
    pub mean_speed_mps: f64,
    pub top_speed_mps: f64,
    /// Bumper stops the boards reported (contact events).
    pub collisions: u32,
    pub min_clearance_m: Option<f64>,
    pub final_position_error_m: Option<f64>,
    pub final_heading_error_deg: Option<f64>,
    pub calibrations: u32,
    pub wall_time_s: f64,
    pub speed_law: Option<&'static str>,
    pub reason: Option<String>,
    /// The pose estimate at the end, [x, y, heading_deg].
    pub final_pose_estimate: [f64; 3],
    /// The SID cycles' lengths (μ as it came out: sensing, the links' round trips and resends,
    /// deciding): the median and the longest, null before a second cycle. What to compare with
    /// the tree's `cycle_budget_s` on a slow or noisy line.
    pub median_cycle_s: Option<f64>,
    pub max_cycle_s: Option<f64>,
    pub links: Vec<LinkReport>,
}

/// One link's counters.
#[derive(Debug, Clone, serde::Serialize)]
pub struct LinkReport {
    pub port: String,
    pub requests: u64,
    pub resent: u64,
    pub ignored_replies: u64,
    pub bad_frames: u64,
    pub faults: u64,
    pub losses: u64,
    pub reconnects: u64,
}

impl LinkReport {
    fn of(port: &str, s: LinkStats) -> Self {
        Self {
            port: port.to_owned(),
            requests: s.requests,
            resent: s.resent,
            ignored_replies: s.ignored,
            bad_frames: s.bad_frames,
            faults: s.faults,
            losses: s.losses,
            reconnects: s.reconnects,
        }
    }
}

/// Why there is no robot to run on.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ConnectError {
    /// A port or the camera directory cannot be opened, or the profile does not fit the
    /// protocol: bad input.
    Setup(String),
    /// The ports opened but a board did not answer as it should.
    Board(String),
}

/// Connect to the robot described by `world` (its start pose) and `profile` on the ports of
/// `opts`. Errors are one line, naming the port.
pub fn connect(world: &World, profile: &Profile, opts: &RobotOptions) -> Result<SerialRobot, ConnectError> {
    let config = LinkConfig::default();
    let drive = opts.drive_port.link(config).map_err(ConnectError::Setup)?;
    let sensors =
        opts.sensor_port.as_ref().map(|p| p.link(config)).transpose().map_err(ConnectError::Setup)?;
    let camera = match (&opts.camera_dir, &opts.camera_device) {
        (Some(dir), _) => FrameSource::dir(dir).map_err(ConnectError::Setup)?,
        (None, Some(device)) => camera_device(device, profile).map_err(ConnectError::Setup)?,
        (None, None) => FrameSource::None,
    };
    let mut robot = SerialRobot::new(profile.clone(), world.robot.start, drive, sensors, camera)
        .map_err(ConnectError::Setup)?;
    robot.connect().map_err(|e| ConnectError::Board(e.to_string()))?;
    Ok(robot)
}

#[cfg(all(feature = "v4l2", target_os = "linux"))]
fn camera_device(device: &str, profile: &Profile) -> Result<FrameSource, String> {
    sparta_drivers::serial::v4l2::V4l2Camera::open(device, &profile.camera).map(FrameSource::V4l2)
}

#[cfg(not(all(feature = "v4l2", target_os = "linux")))]
fn camera_device(device: &str, _profile: &Profile) -> Result<FrameSource, String> {
    Err(format!(
        "{device}: this build has no Video4Linux camera: build with `--features v4l2` (Linux; needs libclang), or use --camera-dir"
    ))
}

/// Run `program` on `robot` until the tree finishes, a link is lost, or time runs out; the
/// robot is stopped at the end whatever happened.
pub fn run_robot(
    program: Arc<Program>,
    world: &World,
    robot: &mut SerialRobot,
    opts: &RobotOptions,
) -> Result<RobotReport, String> {
    let mut mission = Mission::new(program)?;
    apply_overrides(&mut mission, &opts.overrides)?;
    mission.shared_mut().prior = Some(PriorMap::from_world(world));
    let start = Instant::now();
    let mut last = start;
    let (mut dt, mut lost) = (0.0, None);
    let mut cycles = Vec::new();
    let status = loop {
        let now = start.elapsed().as_secs_f64();
        publish(&mut mission, robot, now, dt);
        let status = mission.tick_on(dt, Some(robot));
        if status.is_done() {
            break status;
        }
        // A mission never goes on with a lost link: its data would be stale.
        if let Some(why) = robot.link_lost() {
            mission.halt_all_on(Some(robot));
            lost = Some(format!("link lost: {why}"));
            break Status::Failure;
        }
        if now >= opts.max_time_s {
            mission.halt_all_on(Some(robot));
            break Status::Running;
        }
        // On hardware the cycle is paced by the sensors; never spin faster than 1 kHz.
        let since = last.elapsed();
        if since < Duration::from_millis(1) {
            std::thread::sleep(Duration::from_millis(1) - since);
        }
        dt = last.elapsed().as_secs_f64();
        last = Instant::now();
        cycles.push(dt);
    };
    let _ = robot.drive().stop();
    let t = start.elapsed().as_secs_f64();
    let reading = robot.drive().odometry().ok().or(robot.last_odometry());
    let distance = reading.map_or(0.0, |o| o.distance_m.abs());
    let pose = reading.map(|o| mission.shared().pose(&o.pose));
    let reason = lost.or_else(|| reason(&mission, status, opts.max_time_s));
    let links = robot.links().map(|l| LinkReport::of(l.name(), l.stats())).collect();
    Ok(RobotReport {
        outcome: outcome(status),
        sim_time_s: t,
        sid_cycles: mission.ticks(),
        distance_m: distance,
        mean_speed_mps: if t > 0.0 { distance / t } else { 0.0 },
        top_speed_mps: robot.top_speed(),
        collisions: robot.bumper_stops(),
        min_clearance_m: None,
        final_position_error_m: None,
        final_heading_error_deg: None,
        calibrations: mission.shared().calibrations,
        wall_time_s: t,
        speed_law: mission.shared().speed_law.map(|l| l.as_str()),
        reason,
        final_pose_estimate: pose.map_or([0.0; 3], |p| {
            [p.translation.vector.x, p.translation.vector.y, p.rotation.angle().to_degrees()]
        }),
        max_cycle_s: cycles.iter().copied().reduce(f64::max),
        median_cycle_s: crate::experiment::median(cycles),
        links,
    })
}

/// Where `sim-board` serves.
pub enum BoardPort {
    /// A device path.
    Device(PortSpec),
    /// A new pseudo-terminal pair: the board serves on its master side; the robot opens the
    /// returned path.
    Pty,
}

/// A running `sim-board`.
pub struct ServedBoard {
    pub control: Arc<BoardControl>,
    /// The device the robot should open.
    pub robot_path: String,
    thread: std::thread::JoinHandle<Result<SimBoard, String>>,
}

impl ServedBoard {
    /// Stop serving; the board, with its simulation (the truth a robot does not know).
    pub fn stop(self) -> Result<SimBoard, String> {
        self.control.stop.store(true, Ordering::Relaxed);
        self.join()
    }

    /// Wait until it stops (on `control.stop`, or a failing port).
    pub fn join(self) -> Result<SimBoard, String> {
        self.thread.join().map_err(|_| "the board thread panicked".to_owned())?
    }
}

/// Serve `world` (every obstacle, moving ones included: the board is the world) as a board, in
/// a thread. `noise` > 0 damages that fraction of bytes both ways (to test a noisy line).
pub fn serve_board(
    world: World,
    profile: Profile,
    seed: u64,
    port: BoardPort,
    noise: f64,
) -> Result<ServedBoard, String> {
    let (port, robot_path, keep): (Box<dyn Port>, String, Option<serialport::TTYPort>) = match port {
        BoardPort::Device(spec) => {
            let p = spec.open()?;
            (p, spec.path, None)
        }
        #[cfg(unix)]
        BoardPort::Pty => {
            let (master, slave) =
                serialport::TTYPort::pair().map_err(|e| format!("cannot make a pseudo-terminal: {e}"))?;
            let name = serialport::SerialPort::name(&slave).unwrap_or_default();
            (Box::new(master), name, Some(slave))
        }
        #[cfg(not(unix))]
        BoardPort::Pty => return Err("pseudo-terminals need a unix system: give a device".into()),
    };
    let mut port: Box<dyn Port> =
        if noise > 0.0 { Box::new(NoisyPort::new(port, noise, seed ^ 0x5EED)) } else { port };
    let control = Arc::new(BoardControl::default());
    let c = control.clone();
    let thread = std::thread::spawn(move || {
        // The slave side stays open so that the pseudo-terminal lives while robots come and go.
        let _keep = keep;
        let mut board = SimBoard::new(Sim::new(world, profile, seed));
        board.serve(&mut port, &c).map_err(|e| format!("the board's port failed: {e}"))?;
        Ok(board)
    });
    Ok(ServedBoard { control, robot_path, thread })
}

/// The truth at the end of a served run, for the operator: contacts, and how far the robot
/// really stands from the mission's docking pose.
pub fn board_summary(board: &SimBoard) -> String {
    let stats = board.stats();
    let sim = board.sim();
    let contacts = sim.stats().collisions;
    let dock = sim
        .world()
        .mission
        .as_ref()
        .and_then(|m| sim.world().landmark(&m.goal_landmark).map(|l| l.docking_pose(m.dock_distance)));
    let truth = sim.true_pose();
    let off = dock.map_or_else(String::new, |d| {
        format!(", {:.2} m from the docking pose", (truth.translation.vector - d.translation.vector).norm())
    });
    format!(
        "served {} requests ({} repeats), dropped {} bad frames, {} watchdog stops, {} bumper stops; {contacts} contacts{off}",
        stats.requests, stats.repeats, stats.bad_frames, stats.watchdog_stops, stats.bumper_stops
    )
}
