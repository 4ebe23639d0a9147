//! Real hardware: the PROTOCOL.md link on a serial port ([`link`]), the driver traits over it
//! ([`robot`]), a hardware run's camera frames ([`camera`]), and the simulator served as a board
//! ([`board`]) so that the whole path runs without hardware.

pub mod board;
pub mod camera;
pub mod link;
pub mod noisy;
pub mod robot;
#[cfg(all(feature = "v4l2", target_os = "linux"))]
pub mod v4l2;

pub use camera::FrameSource;
pub use link::{Link, LinkConfig, LinkError, LinkStats, Port};
pub use noisy::NoisyPort;
pub use robot::SerialRobot;
