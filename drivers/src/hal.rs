//! The hardware traits: what a leaf may ask of a robot. The simulator, the scripted mocks and
//! the serial drivers all implement them; leaves in `behaviors` see nothing else.

use image::GrayImage;
use nalgebra::Isometry2;

use crate::profile::{CameraModel, Profile};

/// Why a driver could not do what was asked.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DriverError {
    /// The link to the board is gone (no reply after the retries).
    #[error("link lost: {0}")]
    LinkLost(String),
    /// The board reported a fault (watchdog stop, bumper stop, motor fault).
    #[error("fault: {0}")]
    Fault(String),
    /// This robot has no such device.
    #[error("not supported: {0}")]
    NotSupported(&'static str),
    /// The device refused for now (e.g. driving into a pressed bumper).
    #[error("busy: {0}")]
    Busy(String),
}

/// Result of a driver call.
pub type DriverResult<T> = Result<T, DriverError>;

/// Dead-reckoned state of the base.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OdometryReading {
    /// Estimated pose in the world frame (the start pose composed with integrated wheel motion).
    pub pose: Isometry2<f64>,
    /// Signed distance the base centre travelled since start, from the wheels (forward positive,
    /// reversing subtracts), metres.
    pub distance_m: f64,
    /// Measured forward speed, m/s.
    pub v_mps: f64,
    /// Measured turn rate, rad/s.
    pub omega_radps: f64,
}

impl OdometryReading {
    /// The measured speeds, as the motion model takes them ([`crate::kinematics`]).
    pub fn motion(&self) -> crate::kinematics::Motion {
        crate::kinematics::Motion { v: self.v_mps, omega: self.omega_radps }
    }
}

/// A differential drive base.
pub trait DriveBase {
    /// Command a forward speed and a turn rate; the base ramps to them within its limits.
    fn command(&mut self, v_mps: f64, omega_radps: f64) -> DriverResult<()>;
    /// Brake to zero.
    fn stop(&mut self) -> DriverResult<()>;
    /// The current dead-reckoning estimate.
    fn odometry(&mut self) -> DriverResult<OdometryReading>;
}

/// What one sonar heard.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Echo {
    /// The sensor was not fired.
    NotFired,
    /// Fired, and no echo came back within range.
    None,
    /// Range to the first echo, metres.
    Range(f64),
}

/// The ultrasonic ring.
pub trait SonarRing {
    /// Number of transducers.
    fn count(&self) -> usize;
    /// Fire the sensors whose bit is set in `mask` (bit i = sensor i); one result per sensor.
    fn fire(&mut self, mask: u32) -> DriverResult<Vec<Echo>>;
    /// How many sensors one [`SonarRing::fire`] fires at the same moment. A ring that takes
    /// longer to fire more (a board asked in chunks, while the robot and its turntable move)
    /// says so, and the caller fires it in groups of this many, each placed from the pose and
    /// turntable angle it was heard from. Default: all of them at once.
    fn fired_together(&self) -> usize {
        usize::MAX
    }
}

/// The binary infrared detectors.
pub trait InfraredArray {
    /// Number of detectors.
    fn count(&self) -> usize;
    /// Fire the detectors in `mask`; `Some(seen)` for each fired one, `None` for the rest.
    fn fire(&mut self, mask: u32) -> DriverResult<Vec<Option<bool>>>;
}

/// Contact switches.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct BumperState {
    pub front: bool,
    pub back: bool,
}

impl BumperState {
    /// Any bumper pressed.
    pub fn any(&self) -> bool {
        self.front || self.back
    }
}

/// The bumpers.
pub trait Bumpers {
    /// Which bumpers are pressed now.
    fn pressed(&mut self) -> DriverResult<BumperState>;
}

/// The pan turntable (camera and sensor ring), angles in the robot frame.
pub trait PanUnit {
    /// Start turning towards `angle` (radians); the unit moves at its rate limit.
    fn command(&mut self, angle_rad: f64) -> DriverResult<()>;
    /// The current angle.
    fn angle(&mut self) -> DriverResult<f64>;
}

/// The camera on the turntable.
pub trait Camera {
    /// Grab one grayscale frame.
    fn grab(&mut self) -> DriverResult<GrayImage>;
    /// Pinhole intrinsics.
    fn model(&self) -> &CameraModel;
}

/// A whole robot: one handle that leaves can ask for each device.
pub trait Robot {
    fn profile(&self) -> &Profile;
    fn drive(&mut self) -> &mut dyn DriveBase;
    fn sonar(&mut self) -> &mut dyn SonarRing;
    fn ir(&mut self) -> &mut dyn InfraredArray;
    fn bumpers(&mut self) -> &mut dyn Bumpers;
    fn pan(&mut self) -> &mut dyn PanUnit;
    fn camera(&mut self) -> &mut dyn Camera;
}
