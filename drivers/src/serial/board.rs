//! The simulator served as a PROTOCOL.md board (drive controller and sensor board in one), in
//! real time: what `sparta sim-board` runs, so that the hardware path — serial driver, link
//! duties, fault handling — can be exercised end to end without hardware.
//!
//! It does what PROTOCOL.md asks of a board: answers every request with its `seq`, answers a
//! request sent again (same `seq` and type) with the same reply without doing it twice, drops
//! and counts bad frames, takes the sensors' acquisition time to answer a SENSE, stops the motors
//! and sends FAULT 1 when moving without a DRIVE, STOP or PING for 300 ms (moving again only on
//! a new DRIVE), sends FAULT 2 when a bumper closes (the simulator stops the robot), and refuses
//! with NAK 4 a DRIVE into a pressed bumper.

use std::io;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use crate::hal::{Bumpers, DriveBase, DriverError, Echo, InfraredArray, PanUnit, Robot, SonarRing};
use crate::protocol::{
    FaultCode, Frame, FrameDecoder, MAX_WIRE, Message, NakReason, Odom, PROTOCOL_VERSION, Reply, Request,
    SCAN_SENSORS, SONAR_NO_ECHO, SONAR_NOT_FIRED, Scan, caps, encode,
};
use crate::serial::link::Port;
use crate::sim::Sim;

/// The board's watchdog: moving with no DRIVE, STOP or PING for this long stops the motors.
pub const WATCHDOG: Duration = Duration::from_millis(300);
/// The errno a pseudo-terminal's master reads while no slave is open.
const EIO: i32 = 5;
/// How often the board steps the simulation while idle.
const TICK: Duration = Duration::from_millis(5);

/// Switches a test (or the operator) flips while the board serves.
#[derive(Debug, Default)]
pub struct BoardControl {
    /// Stop serving.
    pub stop: AtomicBool,
    /// Read and count requests, answer nothing (a board gone silent).
    pub mute: AtomicBool,
    /// Hold the front bumper pressed (an obstacle the simulation does not have, or a hand):
    /// the board stops the motors, sends FAULT 2 and refuses DRIVEs forward while it is held.
    pub press_front: AtomicBool,
}

/// What the board saw.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct BoardStats {
    /// Requests answered.
    pub requests: u64,
    /// Requests sent again, answered from the last reply.
    pub repeats: u64,
    /// Frames dropped (bad CRC, framing, length or type) or not requests.
    pub bad_frames: u64,
    /// DRIVE requests read while muted.
    pub drives_while_muted: u64,
    pub watchdog_stops: u64,
    pub bumper_stops: u64,
}

/// A simulated robot behind a PROTOCOL.md board.
pub struct SimBoard {
    sim: Sim,
    decoder: FrameDecoder,
    started: Instant,
    /// The last DRIVE, STOP or PING.
    alive: Instant,
    /// The last request answered: its seq, type and reply.
    last: Option<(u8, u8, Reply)>,
    bumped: bool,
    /// The front bumper held pressed from outside ([`BoardControl::press_front`]).
    held_front: bool,
    /// Whether the motors are commanded to move (a DRIVE other than zero, since the last STOP
    /// or safety stop): what the watchdog guards.
    driving: bool,
    /// FAULTs to send.
    faults: Vec<FaultCode>,
    stats: BoardStats,
}

impl SimBoard {
    pub fn new(sim: Sim) -> Self {
        let now = Instant::now();
        Self {
            sim,
            decoder: FrameDecoder::new(),
            started: now,
            alive: now,
            last: None,
            bumped: false,
            held_front: false,
            driving: false,
            faults: Vec::new(),
            stats: BoardStats::default(),
        }
    }

    pub fn sim(&self) -> &Sim {
        &self.sim
    }

    pub fn stats(&self) -> BoardStats {
        BoardStats { bad_frames: self.stats.bad_frames + self.decoder.stats().dropped(), ..self.stats }
    }

    /// Serve on `port` until `control.stop` is set; an error only when the port fails.
    pub fn serve(&mut self, port: &mut dyn Port, control: &BoardControl) -> io::Result<()> {
        self.started = Instant::now();
        self.alive = self.started;
        let mut buf = [0u8; 256];
        while !control.stop.load(Ordering::Relaxed) {
            self.held_front = control.press_front.load(Ordering::Relaxed);
            let n = match port.receive(&mut buf, TICK) {
                Ok(n) => n,
                // No one on the other end (yet): a pseudo-terminal without its slave open.
                Err(e) if e.raw_os_error() == Some(EIO) => {
                    std::thread::sleep(TICK);
                    0
                }
                Err(e) => return Err(e),
            };
            for &b in &buf[..n] {
                let Some(Ok(frame)) = self.decoder.push(b) else { continue };
                if control.mute.load(Ordering::Relaxed) {
                    if matches!(frame.message, Message::Request(Request::Drive { .. })) {
                        self.stats.drives_while_muted += 1;
                    }
                    continue;
                }
                if let Some(reply) = self.handle(frame) {
                    send(port, &reply)?;
                }
            }
            self.step();
            for fault in self.take_faults() {
                if !control.mute.load(Ordering::Relaxed) {
                    send(port, &Frame::reply(0, Reply::Fault(fault)))?;
                }
            }
        }
        Ok(())
    }

    /// FAULTs raised since the last call, to send.
    pub fn take_faults(&mut self) -> Vec<FaultCode> {
        std::mem::take(&mut self.faults)
    }

    /// Bring the simulation up to the wall clock and do the board's safety duties (the FAULTs
    /// they raise wait in [`SimBoard::take_faults`]).
    pub fn step(&mut self) {
        let target = self.started.elapsed().as_secs_f64();
        self.sim.advance(target - self.sim.time());
        if self.driving && self.alive.elapsed() > WATCHDOG {
            // Once: it moves again only on a new DRIVE.
            let _ = self.sim.stop();
            self.driving = false;
            self.stats.watchdog_stops += 1;
            self.faults.push(FaultCode::WatchdogStop);
        }
        let pressed = self.bumpers().any();
        if pressed && !self.bumped {
            let _ = self.sim.stop();
            self.driving = false;
            self.stats.bumper_stops += 1;
            self.faults.push(FaultCode::BumperStop);
        }
        self.bumped = pressed;
    }

    /// The reply to `frame` (none to what is not a request).
    pub fn handle(&mut self, frame: Frame) -> Option<Frame> {
        let Message::Request(request) = frame.message else {
            self.stats.bad_frames += 1;
            return None;
        };
        let kind = frame.message.kind();
        if let Some((seq, k, reply)) = self.last
            && seq == frame.seq
            && k == kind
        {
            self.stats.repeats += 1;
            return Some(Frame::reply(seq, reply));
        }
        let reply = self.execute(request);
        self.stats.requests += 1;
        self.last = Some((frame.seq, kind, reply));
        Some(Frame::reply(frame.seq, reply))
    }

    fn clock_ms(&self) -> u32 {
        // The board's clock wraps, as PROTOCOL.md says.
        (self.started.elapsed().as_millis() % (1u128 << 32)) as u32
    }

    fn execute(&mut self, request: Request) -> Reply {
        match request {
            Request::Ping => {
                self.alive = Instant::now();
                Reply::Pong {
                    version: PROTOCOL_VERSION,
                    caps: caps::DRIVE | caps::SONAR | caps::IR | caps::PAN,
                }
            }
            Request::Drive { v_mm_s, omega_mrad_s } => {
                self.alive = Instant::now();
                if self.held_front && v_mm_s > 0 {
                    return Reply::Nak(NakReason::Busy);
                }
                match DriveBase::command(&mut self.sim, v_mm_s as f64 / 1000.0, omega_mrad_s as f64 / 1000.0)
                {
                    Ok(()) => {
                        self.driving = v_mm_s != 0 || omega_mrad_s != 0;
                        Reply::Ack
                    }
                    Err(DriverError::Busy(_)) => Reply::Nak(NakReason::Busy),
                    Err(_) => Reply::Nak(NakReason::NotSupported),
                }
            }
            Request::Stop => {
                self.alive = Instant::now();
                let _ = self.sim.stop();
                self.driving = false;
                Reply::Ack
            }
            Request::Pan { angle_mrad } => {
                match PanUnit::command(&mut self.sim, angle_mrad as f64 / 1000.0) {
                    Ok(()) => Reply::Ack,
                    Err(_) => Reply::Nak(NakReason::NotSupported),
                }
            }
            Request::Odom => {
                let (left, right) = self.sim.wheel_travel_m();
                let tpm = Robot::profile(&self.sim).drive.ticks_per_m;
                // Counters of a real board: whole ticks, wrapping.
                let ticks = |m: f64| ((m * tpm).round() as i64) as i32;
                Reply::Odom(Odom {
                    t_ms: self.clock_ms(),
                    left_ticks: ticks(left),
                    right_ticks: ticks(right),
                    pan_mrad: (PanUnit::angle(&mut self.sim).unwrap_or(0.0) * 1000.0).round() as i16,
                })
            }
            Request::Sense { sonar_mask, ir_mask } => self.sense(sonar_mask, ir_mask),
        }
    }

    /// Fire the sensors at this moment, then take their acquisition time (the robot moving on
    /// meanwhile) before answering.
    fn sense(&mut self, sonar_mask: u8, ir_mask: u8) -> Reply {
        let t_ms = self.clock_ms();
        let mut scan = Scan { t_ms, ..Scan::default() };
        let profile = Robot::profile(&self.sim);
        let (sonar_n, ir_n) = (profile.sonar.count.min(SCAN_SENSORS), profile.ir.count.min(SCAN_SENSORS));
        let busy = sonar_mask.count_ones() as f64 * profile.sonar.timing.acquisition_s
            + ir_mask.count_ones() as f64 * profile.ir.timing.acquisition_s;
        let sonar_mask = sonar_mask & low_bits(sonar_n);
        if sonar_mask != 0
            && let Ok(echoes) = SonarRing::fire(&mut self.sim, sonar_mask as u32)
        {
            for (i, e) in echoes.iter().enumerate().take(SCAN_SENSORS) {
                scan.sonar_mm[i] = match e {
                    Echo::NotFired => SONAR_NOT_FIRED,
                    Echo::None => SONAR_NO_ECHO,
                    // 1 mm at the least: 0 means not fired.
                    Echo::Range(r) => (r * 1000.0).round().clamp(1.0, (SONAR_NO_ECHO - 1) as f64) as u16,
                };
            }
        }
        let ir_mask = ir_mask & low_bits(ir_n);
        if ir_mask != 0
            && let Ok(seen) = InfraredArray::fire(&mut self.sim, ir_mask as u32)
        {
            for (i, s) in seen.iter().enumerate().take(SCAN_SENSORS) {
                if let Some(s) = s {
                    scan.ir_fired |= 1 << i;
                    scan.ir_bits |= (*s as u8) << i;
                }
            }
        }
        let b = self.bumpers();
        scan.bumper_bits = b.front as u8 | (b.back as u8) << 1;
        let until = Instant::now() + Duration::from_secs_f64(busy);
        while Instant::now() < until {
            std::thread::sleep(TICK.min(until.saturating_duration_since(Instant::now())));
            self.step();
        }
        Reply::Scan(scan)
    }
}

impl SimBoard {
    /// The bumpers as the board's switches read them: the simulation's contact, or a held one.
    fn bumpers(&mut self) -> crate::hal::BumperState {
        let mut b = self.sim.pressed().unwrap_or_default();
        b.front |= self.held_front;
        b
    }
}

fn low_bits(n: usize) -> u8 {
    if n >= 8 { 0xFF } else { (1u8 << n) - 1 }
}

fn send(port: &mut dyn Port, frame: &Frame) -> io::Result<()> {
    let mut wire = [0u8; MAX_WIRE];
    port.send(encode(frame, &mut wire))
}
