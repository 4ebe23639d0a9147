//! The simulator: a 2-D world with a differential-drive robot, sonar, infrared, bumpers, a pan
//! unit, a camera and odometry, all behind the [`crate::hal`] traits.

pub mod scene;

pub use scene::{Scene, Surface};
