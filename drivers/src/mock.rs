//! Scripted drivers for unit tests of leaves: a [`MockRobot`] replays the readings a test gives it
//! and records every call a leaf makes, in order, for assertions.
//!
//! Each reading (sonar scans, infrared results, bumper states, frames, odometry, pan angles) is a
//! queue: each read takes the next value, and once the queue runs dry the last value repeats.
//! Before anything is scripted a device reads as idle: no echoes, no infrared detection, no
//! bumper pressed, a black frame of the profile's camera size, odometry at the origin, and the
//! pan angle last commanded (an ideal turntable). Failures can be injected per device, once or
//! until cleared.
//!
//! ```
//! use sparta_drivers::hal::{Echo, Robot};
//! use sparta_drivers::mock::{Call, Device, MockRobot};
//! use sparta_drivers::DriverError;
//!
//! let mut robot = MockRobot::new()
//!     .with_sonar_scan(vec![Echo::Range(1.0); 8])
//!     .failing_next(Device::Drive, DriverError::LinkLost("motor board".into()));
//! assert!(robot.drive().command(0.3, 0.0).is_err());
//! robot.drive().command(0.3, 0.0).unwrap();
//! assert_eq!(robot.sonar().fire(0b1).unwrap()[0], Echo::Range(1.0));
//! assert_eq!(robot.drive_commands(), vec![(0.3, 0.0)]);
//! assert_eq!(robot.events()[2].call, Call::FireSonar { mask: 0b1 });
//! ```

use std::collections::VecDeque;

use image::GrayImage;
use nalgebra::Isometry2;

use crate::hal::{
    BumperState, Bumpers, Camera, DriveBase, DriverError, DriverResult, Echo, InfraredArray, OdometryReading,
    PanUnit, Robot, SonarRing,
};
use crate::profile::{CameraModel, Profile};

/// A device of the robot, for failure injection.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Device {
    Drive,
    Sonar,
    Ir,
    Bumpers,
    Pan,
    Camera,
}

/// One call a leaf made.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Call {
    /// [`DriveBase::command`].
    Drive { v_mps: f64, omega_radps: f64 },
    /// [`DriveBase::stop`].
    Stop,
    /// [`DriveBase::odometry`].
    Odometry,
    /// [`SonarRing::fire`].
    FireSonar { mask: u32 },
    /// [`InfraredArray::fire`].
    FireIr { mask: u32 },
    /// [`Bumpers::pressed`].
    Bumpers,
    /// [`PanUnit::command`].
    Pan { angle_rad: f64 },
    /// [`PanUnit::angle`].
    PanAngle,
    /// [`Camera::grab`].
    Grab,
}

impl Call {
    /// The device the call went to.
    pub fn device(&self) -> Device {
        match self {
            Call::Drive { .. } | Call::Stop | Call::Odometry => Device::Drive,
            Call::FireSonar { .. } => Device::Sonar,
            Call::FireIr { .. } => Device::Ir,
            Call::Bumpers => Device::Bumpers,
            Call::Pan { .. } | Call::PanAngle => Device::Pan,
            Call::Grab => Device::Camera,
        }
    }

    /// Whether the call moves something (drive, stop, pan) rather than reads.
    pub fn is_motion(&self) -> bool {
        matches!(self, Call::Drive { .. } | Call::Stop | Call::Pan { .. })
    }
}

/// A recorded call: its place in the order of all calls, the mock's time when it was made, and
/// whether it succeeded.
#[derive(Debug, Clone, PartialEq)]
pub struct Event {
    /// 0 for the first call, then 1, 2, … across all devices.
    pub seq: usize,
    /// The mock's time ([`MockRobot::set_time`]), seconds.
    pub time_s: f64,
    pub call: Call,
    /// The injected error, if the call failed.
    pub error: Option<DriverError>,
}

/// A queue of scripted readings that repeats its last value once it runs dry.
#[derive(Debug, Clone)]
struct Script<T> {
    queue: VecDeque<T>,
    last: Option<T>,
}

impl<T: Clone> Script<T> {
    fn push(&mut self, v: T) {
        self.queue.push_back(v);
    }

    /// The next value, the last one again when the queue is dry, `None` if nothing was scripted.
    fn next(&mut self) -> Option<T> {
        if let Some(v) = self.queue.pop_front() {
            self.last = Some(v);
        }
        self.last.clone()
    }
}

impl<T> Default for Script<T> {
    fn default() -> Self {
        Self { queue: VecDeque::new(), last: None }
    }
}

/// A robot whose readings come from a script and whose every call is recorded (module doc).
#[derive(Debug, Clone)]
pub struct MockRobot {
    profile: Profile,
    sonar: Script<Vec<Echo>>,
    ir: Script<Vec<bool>>,
    bumpers: Script<BumperState>,
    frames: Script<GrayImage>,
    odometry: Script<OdometryReading>,
    pan_angles: Script<f64>,
    pan_target: f64,
    sonar_fired_together: usize,
    fail_next: Vec<(Device, DriverError)>,
    down: Vec<(Device, DriverError)>,
    time_s: f64,
    log: Vec<Event>,
}

impl Default for MockRobot {
    fn default() -> Self {
        Self::new()
    }
}

impl MockRobot {
    /// An idle mock of the built-in `sparta` profile.
    pub fn new() -> Self {
        Self {
            profile: Profile::sparta(),
            sonar: Script::default(),
            ir: Script::default(),
            bumpers: Script::default(),
            frames: Script::default(),
            odometry: Script::default(),
            pan_angles: Script::default(),
            pan_target: 0.0,
            sonar_fired_together: usize::MAX,
            fail_next: vec![],
            down: vec![],
            time_s: 0.0,
            log: vec![],
        }
    }

    /// Use `profile` (device counts, camera model) instead of `sparta`.
    pub fn with_profile(mut self, profile: Profile) -> Self {
        self.profile = profile;
        self
    }

    /// Say that the ring fires `n` sonars at a time ([`SonarRing::fired_together`]), as a board
    /// asked in chunks does.
    pub fn with_sonar_fired_together(mut self, n: usize) -> Self {
        self.sonar_fired_together = n;
        self
    }

    /// Queue a full sonar scan, one echo per transducer (builder form of [`Self::push_sonar_scan`]).
    pub fn with_sonar_scan(mut self, scan: Vec<Echo>) -> Self {
        self.push_sonar_scan(scan);
        self
    }

    /// Queue infrared results, one per detector.
    pub fn with_ir(mut self, seen: Vec<bool>) -> Self {
        self.push_ir(seen);
        self
    }

    /// Queue a bumper state.
    pub fn with_bumpers(mut self, state: BumperState) -> Self {
        self.push_bumpers(state);
        self
    }

    /// Queue a camera frame.
    pub fn with_frame(mut self, frame: GrayImage) -> Self {
        self.push_frame(frame);
        self
    }

    /// Queue an odometry reading.
    pub fn with_odometry(mut self, reading: OdometryReading) -> Self {
        self.push_odometry(reading);
        self
    }

    /// Queue a pan angle reading, radians (instead of the ideal turntable's commanded angle).
    pub fn with_pan_angle(mut self, angle_rad: f64) -> Self {
        self.push_pan_angle(angle_rad);
        self
    }

    /// Make the next call to `device` fail with `error` (builder form of [`Self::fail_next`]).
    pub fn failing_next(mut self, device: Device, error: DriverError) -> Self {
        self.fail_next(device, error);
        self
    }

    /// Queue a full sonar scan, one echo per transducer. A fire returns the scan's echo for each
    /// sensor in the mask and [`Echo::NotFired`] for the rest.
    pub fn push_sonar_scan(&mut self, scan: Vec<Echo>) {
        self.sonar.push(scan);
    }

    /// Queue infrared results, one per detector; a fire returns `Some` for the masked ones.
    pub fn push_ir(&mut self, seen: Vec<bool>) {
        self.ir.push(seen);
    }

    /// Queue a bumper state.
    pub fn push_bumpers(&mut self, state: BumperState) {
        self.bumpers.push(state);
    }

    /// Queue a camera frame.
    pub fn push_frame(&mut self, frame: GrayImage) {
        self.frames.push(frame);
    }

    /// Queue an odometry reading.
    pub fn push_odometry(&mut self, reading: OdometryReading) {
        self.odometry.push(reading);
    }

    /// Queue a pan angle reading, radians.
    pub fn push_pan_angle(&mut self, angle_rad: f64) {
        self.pan_angles.push(angle_rad);
    }

    /// Make the next call to `device` fail with `error`; several queue up, one call each. A
    /// failed call is recorded, moves nothing and takes no scripted reading.
    pub fn fail_next(&mut self, device: Device, error: DriverError) {
        self.fail_next.push((device, error));
    }

    /// Make every call to `device` fail with `error` until [`Self::restore`] (a lost link).
    pub fn take_down(&mut self, device: Device, error: DriverError) {
        self.restore(device);
        self.down.push((device, error));
    }

    /// Undo [`Self::take_down`] for `device`.
    pub fn restore(&mut self, device: Device) {
        self.down.retain(|(d, _)| *d != device);
    }

    /// Set the time stamped on the calls that follow, seconds.
    pub fn set_time(&mut self, time_s: f64) {
        self.time_s = time_s;
    }

    /// Move the time stamped on the calls that follow by `dt_s` seconds.
    pub fn advance(&mut self, dt_s: f64) {
        self.time_s += dt_s;
    }

    /// Every call so far, in the order made.
    pub fn events(&self) -> &[Event] {
        &self.log
    }

    /// The successful drive, stop and pan calls, in order.
    pub fn motions(&self) -> Vec<Call> {
        self.ok_calls().filter(Call::is_motion).collect()
    }

    /// The accepted drive commands (v m/s, ω rad/s), in order.
    pub fn drive_commands(&self) -> Vec<(f64, f64)> {
        self.ok_calls()
            .filter_map(|c| match c {
                Call::Drive { v_mps, omega_radps } => Some((v_mps, omega_radps)),
                _ => None,
            })
            .collect()
    }

    /// How many stops were accepted.
    pub fn stops(&self) -> usize {
        self.ok_calls().filter(|c| *c == Call::Stop).count()
    }

    /// The accepted pan commands, radians, in order.
    pub fn pan_commands(&self) -> Vec<f64> {
        self.ok_calls()
            .filter_map(|c| match c {
                Call::Pan { angle_rad } => Some(angle_rad),
                _ => None,
            })
            .collect()
    }

    /// The masks of the successful sonar fires, in order.
    pub fn sonar_masks(&self) -> Vec<u32> {
        self.ok_calls()
            .filter_map(|c| match c {
                Call::FireSonar { mask } => Some(mask),
                _ => None,
            })
            .collect()
    }

    /// The masks of the successful infrared fires, in order.
    pub fn ir_masks(&self) -> Vec<u32> {
        self.ok_calls()
            .filter_map(|c| match c {
                Call::FireIr { mask } => Some(mask),
                _ => None,
            })
            .collect()
    }

    /// Forget the recorded calls (the scripts stay).
    pub fn clear_log(&mut self) {
        self.log.clear();
    }

    fn ok_calls(&self) -> impl Iterator<Item = Call> + '_ {
        self.log.iter().filter(|e| e.error.is_none()).map(|e| e.call)
    }

    /// Record `call` and say whether an injected failure stops it.
    fn record(&mut self, call: Call) -> DriverResult<()> {
        let device = call.device();
        let error = match self.fail_next.iter().position(|(d, _)| *d == device) {
            Some(i) => Some(self.fail_next.remove(i).1),
            None => self.down.iter().find(|(d, _)| *d == device).map(|(_, e)| e.clone()),
        };
        self.log.push(Event { seq: self.log.len(), time_s: self.time_s, call, error: error.clone() });
        error.map_or(Ok(()), Err)
    }
}

/// Whether bit `i` of `mask` is set (bits past 31 never are).
fn fired(mask: u32, i: usize) -> bool {
    u32::try_from(i).ok().and_then(|i| mask.checked_shr(i)).is_some_and(|m| m & 1 == 1)
}

/// A scripted reading list must match the device count; a mismatch is a bug in the test.
fn check_len(what: &str, got: usize, count: usize) {
    assert_eq!(got, count, "scripted {what} has {got} values but the profile has {count} sensors");
}

impl DriveBase for MockRobot {
    fn command(&mut self, v_mps: f64, omega_radps: f64) -> DriverResult<()> {
        self.record(Call::Drive { v_mps, omega_radps })
    }

    fn stop(&mut self) -> DriverResult<()> {
        self.record(Call::Stop)
    }

    fn odometry(&mut self) -> DriverResult<OdometryReading> {
        self.record(Call::Odometry)?;
        Ok(self.odometry.next().unwrap_or(OdometryReading {
            pose: Isometry2::identity(),
            distance_m: 0.0,
            v_mps: 0.0,
            omega_radps: 0.0,
        }))
    }
}

impl SonarRing for MockRobot {
    fn count(&self) -> usize {
        self.profile.sonar.count
    }

    fn fire(&mut self, mask: u32) -> DriverResult<Vec<Echo>> {
        self.record(Call::FireSonar { mask })?;
        let n = self.profile.sonar.count;
        let scan = self.sonar.next().unwrap_or_else(|| vec![Echo::None; n]);
        check_len("sonar scan", scan.len(), n);
        Ok(scan
            .into_iter()
            .enumerate()
            .map(|(i, e)| if fired(mask, i) { e } else { Echo::NotFired })
            .collect())
    }

    fn fired_together(&self) -> usize {
        self.sonar_fired_together
    }
}

impl InfraredArray for MockRobot {
    fn count(&self) -> usize {
        self.profile.ir.count
    }

    fn fire(&mut self, mask: u32) -> DriverResult<Vec<Option<bool>>> {
        self.record(Call::FireIr { mask })?;
        let n = self.profile.ir.count;
        let seen = self.ir.next().unwrap_or_else(|| vec![false; n]);
        check_len("infrared result", seen.len(), n);
        Ok(seen.into_iter().enumerate().map(|(i, s)| fired(mask, i).then_some(s)).collect())
    }
}

impl Bumpers for MockRobot {
    fn pressed(&mut self) -> DriverResult<BumperState> {
        self.record(Call::Bumpers)?;
        Ok(self.bumpers.next().unwrap_or_default())
    }
}

impl PanUnit for MockRobot {
    fn command(&mut self, angle_rad: f64) -> DriverResult<()> {
        self.record(Call::Pan { angle_rad })?;
        self.pan_target = angle_rad;
        Ok(())
    }

    fn angle(&mut self) -> DriverResult<f64> {
        self.record(Call::PanAngle)?;
        Ok(self.pan_angles.next().unwrap_or(self.pan_target))
    }
}

impl Camera for MockRobot {
    fn grab(&mut self) -> DriverResult<GrayImage> {
        self.record(Call::Grab)?;
        let (w, h) = (self.profile.camera.width as u32, self.profile.camera.height as u32);
        Ok(self.frames.next().unwrap_or_else(|| GrayImage::new(w, h)))
    }

    fn model(&self) -> &CameraModel {
        &self.profile.camera
    }
}

impl Robot for MockRobot {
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

#[cfg(test)]
mod tests {
    use super::*;

    fn lost() -> DriverError {
        DriverError::LinkLost("motor board".into())
    }

    /// What a leaf sees: only the trait object.
    fn leaf_step(robot: &mut dyn Robot) -> DriverResult<Vec<Echo>> {
        robot.pan().command(0.5)?;
        robot.drive().command(0.4, 0.1)?;
        robot.sonar().fire(0b101)
    }

    #[test]
    fn scripted_readings_replay_in_order_then_the_last_repeats() {
        let scan = |r: f64| vec![Echo::Range(r); 8];
        let mut robot = MockRobot::new().with_sonar_scan(scan(1.0)).with_sonar_scan(scan(2.0));
        let first = robot.sonar().fire(0xff).unwrap();
        assert_eq!(first, scan(1.0));
        assert_eq!(robot.sonar().fire(0xff).unwrap(), scan(2.0));
        assert_eq!(robot.sonar().fire(0xff).unwrap(), scan(2.0));
        robot.push_sonar_scan(scan(3.0));
        assert_eq!(robot.sonar().fire(0xff).unwrap(), scan(3.0));

        let pressed = BumperState { front: true, back: false };
        let mut robot = MockRobot::new().with_bumpers(BumperState::default()).with_bumpers(pressed);
        let states: Vec<_> = (0..4).map(|_| robot.bumpers().pressed().unwrap()).collect();
        assert_eq!(states, vec![BumperState::default(), pressed, pressed, pressed]);
    }

    #[test]
    fn unfired_sensors_read_not_fired() {
        let scan = vec![Echo::Range(1.0), Echo::None, Echo::Range(3.0), Echo::Range(0.5)];
        let mut p = Profile::sparta();
        p.sonar.count = 4;
        p.ir.count = 3;
        let mut robot =
            MockRobot::new().with_profile(p).with_sonar_scan(scan).with_ir(vec![true, false, true]);
        assert_eq!(
            robot.sonar().fire(0b0101).unwrap(),
            vec![Echo::Range(1.0), Echo::NotFired, Echo::Range(3.0), Echo::NotFired]
        );
        assert_eq!(robot.ir().fire(0b110).unwrap(), vec![None, Some(false), Some(true)]);
        assert_eq!(robot.sonar_masks(), vec![0b0101]);
        assert_eq!(robot.ir_masks(), vec![0b110]);
    }

    #[test]
    fn an_unscripted_robot_reads_idle() {
        let mut robot = MockRobot::new();
        assert_eq!(robot.sonar().fire(0b1).unwrap()[0], Echo::None);
        assert_eq!(robot.sonar().fire(0b1).unwrap()[1], Echo::NotFired);
        assert_eq!(robot.ir().fire(0xff).unwrap(), vec![Some(false); 8]);
        assert!(!robot.bumpers().pressed().unwrap().any());
        assert_eq!(robot.drive().odometry().unwrap().pose, Isometry2::identity());
        let frame = robot.camera().grab().unwrap();
        assert_eq!(frame.dimensions(), (640, 480));
        assert!(frame.pixels().all(|p| p.0[0] == 0));
        robot.pan().command(1.0).unwrap();
        assert_eq!(robot.pan().angle().unwrap(), 1.0);
    }

    #[test]
    fn every_call_is_recorded_in_order_with_its_time() {
        let mut robot = MockRobot::new();
        leaf_step(&mut robot).unwrap();
        robot.advance(0.1);
        robot.drive().command(0.2, 0.0).unwrap();
        robot.set_time(0.5);
        robot.drive().stop().unwrap();
        let calls: Vec<(usize, f64, Call)> =
            robot.events().iter().map(|e| (e.seq, e.time_s, e.call)).collect();
        assert_eq!(
            calls,
            vec![
                (0, 0.0, Call::Pan { angle_rad: 0.5 }),
                (1, 0.0, Call::Drive { v_mps: 0.4, omega_radps: 0.1 }),
                (2, 0.0, Call::FireSonar { mask: 0b101 }),
                (3, 0.1, Call::Drive { v_mps: 0.2, omega_radps: 0.0 }),
                (4, 0.5, Call::Stop),
            ]
        );
        assert_eq!(robot.drive_commands(), vec![(0.4, 0.1), (0.2, 0.0)]);
        assert_eq!(robot.stops(), 1);
        assert_eq!(robot.pan_commands(), vec![0.5]);
        assert_eq!(robot.motions().last(), Some(&Call::Stop));
        robot.clear_log();
        assert!(robot.events().is_empty());
    }

    #[test]
    fn an_injected_failure_hits_the_next_call_of_that_device_only() {
        let mut robot = MockRobot::new()
            .with_odometry(OdometryReading {
                pose: Isometry2::new(nalgebra::Vector2::new(1.0, 0.0), 0.0),
                distance_m: 1.0,
                v_mps: 0.0,
                omega_radps: 0.0,
            })
            .failing_next(Device::Drive, lost());
        // Another device is unaffected.
        robot.pan().command(0.2).unwrap();
        assert_eq!(robot.drive().odometry(), Err(lost()));
        // The failed read took no scripted value.
        assert_eq!(robot.drive().odometry().unwrap().distance_m, 1.0);
        assert_eq!(robot.events()[1].error, Some(lost()));
        assert_eq!(robot.events()[2].error, None);
    }

    #[test]
    fn a_device_taken_down_fails_until_restored() {
        let mut robot = MockRobot::new();
        robot.take_down(Device::Drive, lost());
        assert!(leaf_step(&mut robot).is_err());
        assert_eq!(robot.drive().stop(), Err(lost()));
        assert!(robot.drive_commands().is_empty(), "rejected commands are not accepted ones");
        assert_eq!(robot.stops(), 0);
        robot.restore(Device::Drive);
        robot.drive().stop().unwrap();
        assert_eq!(robot.stops(), 1);
        assert_eq!(robot.pan_commands(), vec![0.5]);
    }

    #[test]
    fn the_profile_is_sparta_unless_given() {
        assert_eq!(MockRobot::new().profile(), &Profile::sparta());
        let mut p = Profile::sparta();
        p.name = "other".into();
        p.camera.width = 320;
        let mut robot = MockRobot::new().with_profile(p.clone());
        assert_eq!(robot.profile().name, "other");
        assert_eq!(robot.camera().model().width, 320);
        assert_eq!(SonarRing::count(&robot), 8);
    }

    #[test]
    fn scripted_frames_and_pan_angles_replay() {
        let frame = GrayImage::from_pixel(4, 3, image::Luma([200]));
        let mut robot = MockRobot::new().with_frame(frame.clone()).with_pan_angle(0.25);
        robot.pan().command(1.0).unwrap();
        assert_eq!(robot.pan().angle().unwrap(), 0.25);
        assert_eq!(robot.camera().grab().unwrap(), frame);
        assert_eq!(robot.camera().grab().unwrap(), frame);
    }

    #[test]
    #[should_panic(expected = "scripted sonar scan has 3 values")]
    fn a_scan_of_the_wrong_length_is_a_test_bug() {
        let mut robot = MockRobot::new().with_sonar_scan(vec![Echo::None; 3]);
        let _ = robot.sonar().fire(0xff);
    }
}
