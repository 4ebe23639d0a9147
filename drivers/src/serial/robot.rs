//! A robot whose boards speak PROTOCOL.md: the driver traits over one link, or two (the drive
//! controller and the proximity-sensor board). Odometry is integrated from the wheel counters
//! with the profile's wheel base and ticks per metre; speeds go out in mm/s and mrad/s. A lost
//! link or a board's FAULT fails the call that meets it, with the reason, so the running leaf
//! fails and says why; while the drive link is down nothing commands motion.

use std::time::Duration;

use image::GrayImage;

use crate::hal::{
    BumperState, Bumpers, Camera, DriveBase, DriverError, DriverResult, Echo, InfraredArray, OdometryReading,
    PanUnit, Robot, SonarRing,
};
use crate::profile::{CameraModel, Profile};
use crate::protocol::{
    FaultCode, NakReason, Odom, Reply, Request, SCAN_SENSORS, SONAR_NO_ECHO, SONAR_NOT_FIRED, Scan,
};
use crate::serial::camera::FrameSource;
use crate::serial::link::{Link, LinkError};
use crate::sim::odometry::DeadReckoning;

/// The wheel counters as last read, to take differences from.
#[derive(Debug, Clone, Copy)]
struct Counters {
    t_ms: u32,
    left: i32,
    right: i32,
}

/// A PROTOCOL.md robot.
pub struct SerialRobot {
    profile: Profile,
    drive: Link,
    sensors: Option<Link>,
    camera: FrameSource,
    dead_reckoning: DeadReckoning,
    counters: Option<Counters>,
    /// The counters the speed is measured from (at least [`SPEED_WINDOW_MS`] back).
    speed_from: Option<Counters>,
    speed: (f64, f64),
    /// The fastest forward speed measured so far, m/s.
    top_speed: f64,
    pan_mrad: i16,
    bumpers: BumperState,
    bumper_stops: u32,
    last_reading: Option<OdometryReading>,
    /// When the last ODOM reply came ([`ODOM_FRESH`]).
    odom_at: Option<std::time::Instant>,
}

/// Speeds are measured over at least this long: two readings a millisecond apart differ by a
/// tick or none, and a tick per millisecond is 25 mm/s on SPARTA.
const SPEED_WINDOW_MS: u32 = 50;

/// Keep the board's watchdog (300 ms) fed while the robot drives: a request that may end later
/// than this after the last DRIVE, STOP or PING is preceded by a PING ([`Link::set_keepalive`]).
const FEED_WITHIN: Duration = Duration::from_millis(150);
/// A SENSE asks for at most this much acquisition time: a full SPARTA ring (0.2 s) goes as
/// several requests, so that a request lost on a noisy line costs a short wait, not a ring.
const SENSE_CHUNK_S: f64 = 0.06;
/// The turntable angle read this soon after an ODOM exchange is that exchange's (a leaf reads the
/// pose and then the pan angle back to back): SPARTA's turntable turns under 0.2° in it.
const ODOM_FRESH: Duration = Duration::from_millis(2);

impl SerialRobot {
    /// A robot at `start` (the world's start pose) on `drive` and, when the sensors are on a
    /// board of their own, `sensors`. Refuses a profile the protocol cannot carry.
    pub fn new(
        profile: Profile,
        start: nalgebra::Isometry2<f64>,
        drive: Link,
        sensors: Option<Link>,
        camera: FrameSource,
    ) -> Result<Self, String> {
        if profile.sonar.count > SCAN_SENSORS || profile.ir.count > SCAN_SENSORS {
            return Err(format!(
                "PROTOCOL.md carries at most {SCAN_SENSORS} sonars and {SCAN_SENSORS} infrared detectors; the \
                 profile has {} and {}",
                profile.sonar.count, profile.ir.count
            ));
        }
        if !(profile.drive.ticks_per_m > 0.0 && profile.drive.wheel_base_m > 0.0) {
            return Err("the profile needs positive drive.ticks_per_m and drive.wheel_base_m".into());
        }
        Ok(Self {
            profile,
            drive,
            sensors,
            camera,
            dead_reckoning: DeadReckoning::new(start),
            counters: None,
            speed_from: None,
            speed: (0.0, 0.0),
            top_speed: 0.0,
            pan_mrad: 0,
            bumpers: BumperState::default(),
            bumper_stops: 0,
            last_reading: None,
            odom_at: None,
        })
    }

    /// Check that each board answers PING with protocol version 1 and the capabilities this
    /// robot needs of it; read the wheel counters to start odometry from.
    pub fn connect(&mut self) -> DriverResult<()> {
        use crate::protocol::caps;
        let split = self.sensors.is_some();
        let drive_needs = caps::DRIVE | caps::PAN | if split { 0 } else { caps::SONAR | caps::IR };
        check_pong(&mut self.drive, drive_needs)?;
        if let Some(sensors) = self.sensors.as_mut() {
            check_pong(sensors, caps::SONAR | caps::IR)?;
        }
        let odom = self.read_odom()?;
        self.counters = Some(Counters { t_ms: odom.t_ms, left: odom.left_ticks, right: odom.right_ticks });
        Ok(())
    }

    /// The links, for their statistics.
    pub fn links(&self) -> impl Iterator<Item = &Link> {
        std::iter::once(&self.drive).chain(self.sensors.as_ref())
    }

    /// The fastest forward speed the wheel counters showed so far, m/s.
    pub fn top_speed(&self) -> f64 {
        self.top_speed
    }

    /// Bumper stops the boards reported so far (contact events).
    pub fn bumper_stops(&self) -> u32 {
        self.bumper_stops
    }

    /// The last odometry read (what is known of the robot's motion once a link is lost).
    pub fn last_odometry(&self) -> Option<OdometryReading> {
        self.last_reading
    }

    /// Why a link is down, if one is.
    pub fn link_lost(&self) -> Option<String> {
        self.links().find_map(|l| l.lost().map(str::to_owned))
    }

    fn sensor_link(&mut self) -> &mut Link {
        match &mut self.sensors {
            Some(link) => link,
            None => &mut self.drive,
        }
    }

    /// Ask the drive board (`sensors` false) or the sensor board: FAULTs that came before the
    /// reply fail the call, whatever the reply.
    fn call(&mut self, sensors: bool, request: Request, extra: Duration) -> DriverResult<Reply> {
        self.poll_faults()?;
        if sensors && self.sensors.is_some() {
            // The drive board's watchdog while the sensor board works.
            self.drive.keep_fed(extra).map_err(driver_error)?;
        }
        let link = if sensors { self.sensor_link() } else { &mut self.drive };
        let reply = link.request(request, extra);
        if let (Request::Drive { v_mm_s, omega_mrad_s }, Ok(_)) = (request, &reply) {
            let driving = v_mm_s != 0 || omega_mrad_s != 0;
            self.drive.set_keepalive(driving.then_some(FEED_WITHIN));
        }
        // The request read everything up to its reply: what came is collected already.
        self.pending_fault()?;
        reply.map_err(driver_error)
    }

    /// [`SerialRobot::pending_fault`] after reading what has arrived since the last request.
    fn poll_faults(&mut self) -> DriverResult<()> {
        self.drive.poll();
        if let Some(s) = self.sensors.as_mut() {
            s.poll();
        }
        self.pending_fault()
    }

    /// A FAULT the links collected since the last call, as the error this call fails with.
    fn pending_fault(&mut self) -> DriverResult<()> {
        let mut faults = self.drive.take_faults();
        if let Some(s) = self.sensors.as_mut() {
            faults.extend(s.take_faults());
        }
        self.bumper_stops += faults.iter().filter(|&&f| f == FaultCode::BumperStop).count() as u32;
        match faults.first() {
            Some(f) => Err(DriverError::Fault(format!("the board reported: {f}"))),
            None => Ok(()),
        }
    }

    fn read_odom(&mut self) -> DriverResult<Odom> {
        match self.call(false, Request::Odom, Duration::ZERO)? {
            Reply::Odom(o) => {
                self.pan_mrad = o.pan_mrad;
                self.odom_at = Some(std::time::Instant::now());
                Ok(o)
            }
            other => Err(unexpected("ODOM", &other)),
        }
    }

    /// Sonars asked for in one SENSE: at most SENSE_CHUNK_S of acquisition, one at the least.
    fn sonars_per_sense(&self) -> u32 {
        (SENSE_CHUNK_S / self.profile.sonar.timing.acquisition_s).floor().clamp(1.0, 8.0) as u32
    }

    /// Fire the sensors in the masks; the board takes their acquisition time to answer.
    fn sense(&mut self, sonar_mask: u8, ir_mask: u8) -> DriverResult<Scan> {
        // Sonars in chunks of sonars_per_sense, the detectors with the first; the replies merged.
        let per = self.sonars_per_sense();
        let mut chunks: Vec<u8> = vec![];
        for i in (0..8).filter(|i| sonar_mask & (1 << i) != 0) {
            match chunks.last_mut() {
                Some(c) if c.count_ones() < per => *c |= 1 << i,
                _ => chunks.push(1 << i),
            }
        }
        if chunks.is_empty() {
            chunks.push(0);
        }
        let mut merged = Scan::default();
        for (k, &chunk) in chunks.iter().enumerate() {
            let scan = self.sense_once(chunk, if k == 0 { ir_mask } else { 0 })?;
            for i in (0..8).filter(|i| chunk & (1 << i) != 0) {
                merged.sonar_mm[i] = scan.sonar_mm[i];
            }
            if k == 0 {
                (merged.ir_bits, merged.ir_fired) = (scan.ir_bits, scan.ir_fired);
            }
            (merged.t_ms, merged.bumper_bits) = (scan.t_ms, scan.bumper_bits);
        }
        Ok(merged)
    }

    /// How far the base centre went (Δs) and turned (Δθ) between two readings of the counters,
    /// which wrap (their difference does not).
    fn motion(&self, from: Counters, to: Counters) -> (f64, f64) {
        let d = &self.profile.drive;
        let left = to.left.wrapping_sub(from.left) as f64 / d.ticks_per_m;
        let right = to.right.wrapping_sub(from.right) as f64 / d.ticks_per_m;
        ((left + right) / 2.0, (right - left) / d.wheel_base_m)
    }

    /// One SENSE request.
    fn sense_once(&mut self, sonar_mask: u8, ir_mask: u8) -> DriverResult<Scan> {
        let busy = sonar_mask.count_ones() as f64 * self.profile.sonar.timing.acquisition_s
            + ir_mask.count_ones() as f64 * self.profile.ir.timing.acquisition_s;
        match self.call(true, Request::Sense { sonar_mask, ir_mask }, Duration::from_secs_f64(busy))? {
            Reply::Scan(scan) => {
                self.bumpers =
                    BumperState { front: scan.bumper_bits & 1 != 0, back: scan.bumper_bits & 2 != 0 };
                Ok(scan)
            }
            other => Err(unexpected("SENSE", &other)),
        }
    }
}

/// PING `link`; the board must speak version 1 and have `needs`.
fn check_pong(link: &mut Link, needs: u8) -> DriverResult<()> {
    match link.request(Request::Ping, Duration::ZERO).map_err(driver_error)? {
        Reply::Pong { version, caps } => {
            if version != crate::protocol::PROTOCOL_VERSION {
                return Err(DriverError::NotSupported("a board speaking another protocol version"));
            }
            if caps & needs != needs {
                return Err(DriverError::Fault(format!(
                    "{}: the board lacks capabilities 0x{:02X} (it has 0x{caps:02X})",
                    link.name(),
                    needs & !caps
                )));
            }
            Ok(())
        }
        other => Err(unexpected("PING", &other)),
    }
}

fn driver_error(e: LinkError) -> DriverError {
    match e {
        LinkError::Lost(why) => DriverError::LinkLost(why),
        LinkError::Nak(NakReason::Busy) => {
            DriverError::Busy("the board is busy (a bumper is pressed)".into())
        }
        LinkError::Nak(NakReason::NotSupported) => {
            DriverError::NotSupported("a request this board does not implement")
        }
        LinkError::Nak(r) => DriverError::Fault(format!("the board refused: {r}")),
    }
}

fn unexpected(what: &str, reply: &Reply) -> DriverError {
    DriverError::Fault(format!("the board answered {what} with {reply:?}"))
}

/// Clamp to the i16 the protocol carries.
fn to_i16(x: f64) -> i16 {
    x.round().clamp(i16::MIN as f64, i16::MAX as f64) as i16
}

impl DriveBase for SerialRobot {
    fn command(&mut self, v_mps: f64, omega_radps: f64) -> DriverResult<()> {
        if !(v_mps.is_finite() && omega_radps.is_finite()) {
            return Err(DriverError::Busy("a drive command must be finite".into()));
        }
        let request =
            Request::Drive { v_mm_s: to_i16(v_mps * 1000.0), omega_mrad_s: to_i16(omega_radps * 1000.0) };
        match self.call(false, request, Duration::ZERO)? {
            Reply::Ack => Ok(()),
            other => Err(unexpected("DRIVE", &other)),
        }
    }

    fn stop(&mut self) -> DriverResult<()> {
        // A STOP goes out whatever faults are pending: stopping is always right.
        let reply = self.drive.request(Request::Stop, Duration::ZERO).map_err(driver_error);
        self.drive.set_keepalive(None);
        self.pending_fault()?;
        match reply? {
            Reply::Ack => Ok(()),
            other => Err(unexpected("STOP", &other)),
        }
    }

    fn odometry(&mut self) -> DriverResult<OdometryReading> {
        let odom = self.read_odom()?;
        let now = Counters { t_ms: odom.t_ms, left: odom.left_ticks, right: odom.right_ticks };
        if let Some(before) = self.counters {
            let (ds, dtheta) = self.motion(before, now);
            self.dead_reckoning.integrate(ds, dtheta);
        }
        match self.speed_from {
            Some(from) if now.t_ms.wrapping_sub(from.t_ms) >= SPEED_WINDOW_MS => {
                let (ds, dtheta) = self.motion(from, now);
                let dt = now.t_ms.wrapping_sub(from.t_ms) as f64 / 1000.0;
                self.speed = (ds / dt, dtheta / dt);
                self.top_speed = self.top_speed.max(self.speed.0.abs());
                self.speed_from = Some(now);
            }
            Some(_) => {}
            None => self.speed_from = Some(now),
        }
        self.counters = Some(now);
        let reading = OdometryReading {
            pose: self.dead_reckoning.pose(),
            distance_m: self.dead_reckoning.distance_m(),
            v_mps: self.speed.0,
            omega_radps: self.speed.1,
        };
        self.last_reading = Some(reading);
        Ok(reading)
    }
}

impl SonarRing for SerialRobot {
    fn count(&self) -> usize {
        self.profile.sonar.count
    }

    fn fire(&mut self, mask: u32) -> DriverResult<Vec<Echo>> {
        let n = self.profile.sonar.count;
        let mask = (mask & ((1u32 << n) - 1)) as u8;
        let scan = self.sense(mask, 0)?;
        Ok((0..n)
            .map(|i| match scan.sonar_mm[i] {
                _ if mask & (1 << i) == 0 => Echo::NotFired,
                SONAR_NOT_FIRED => Echo::NotFired,
                SONAR_NO_ECHO => Echo::None,
                mm => Echo::Range(mm as f64 / 1000.0),
            })
            .collect())
    }

    fn fired_together(&self) -> usize {
        self.sonars_per_sense() as usize
    }
}

impl InfraredArray for SerialRobot {
    fn count(&self) -> usize {
        self.profile.ir.count
    }

    fn fire(&mut self, mask: u32) -> DriverResult<Vec<Option<bool>>> {
        let n = self.profile.ir.count;
        let mask = (mask & ((1u32 << n) - 1)) as u8;
        let scan = self.sense(0, mask)?;
        Ok((0..n)
            .map(|i| (mask & scan.ir_fired & (1 << i) != 0).then_some(scan.ir_bits & (1 << i) != 0))
            .collect())
    }
}

impl Bumpers for SerialRobot {
    fn pressed(&mut self) -> DriverResult<BumperState> {
        self.sense(0, 0)?;
        Ok(self.bumpers)
    }
}

impl PanUnit for SerialRobot {
    fn command(&mut self, angle_rad: f64) -> DriverResult<()> {
        if !angle_rad.is_finite() {
            return Err(DriverError::Busy("pan angle must be finite".into()));
        }
        let angle = angle_rad.clamp(self.profile.pan.min_angle, self.profile.pan.max_angle);
        match self.call(false, Request::Pan { angle_mrad: to_i16(angle * 1000.0) }, Duration::ZERO)? {
            Reply::Ack => Ok(()),
            other => Err(unexpected("PAN", &other)),
        }
    }

    fn angle(&mut self) -> DriverResult<f64> {
        let fresh = self.odom_at.is_some_and(|at| at.elapsed() < ODOM_FRESH);
        if !fresh {
            self.read_odom()?;
        }
        Ok(self.pan_mrad as f64 / 1000.0)
    }
}

impl Camera for SerialRobot {
    fn grab(&mut self) -> DriverResult<GrayImage> {
        self.camera.grab()
    }

    fn model(&self) -> &CameraModel {
        &self.profile.camera
    }
}

impl Robot for SerialRobot {
    fn profile(&self) -> &Profile {
        &self.profile
    }

    fn drive(&mut self) -> &mut dyn DriveBase {
        self
    }

    fn sonar(&mut self) -> &mut dyn SonarRing {
        self
    }

    fn ir(&mut self) -> &mut dyn InfraredArray {
        self
    }

    fn bumpers(&mut self) -> &mut dyn Bumpers {
        self
    }

    fn pan(&mut self) -> &mut dyn PanUnit {
        self
    }

    fn camera(&mut self) -> &mut dyn Camera {
        self
    }
}
