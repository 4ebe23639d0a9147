//! The simulator: a 2-D world with a differential-drive robot, sonar, infrared, bumpers, a pan
//! unit, a camera and odometry, all behind the [`crate::hal`] traits.

pub mod bench_world;
pub mod camera;
pub mod infrared;
pub mod odometry;
pub mod scene;
pub mod simulator;
pub mod sonar;
pub mod vision_scenes;

pub use scene::{Scene, Surface};
pub use simulator::{Contact, CycleUsage, Sim, SimStats, Touched};
