//! The bottom layer of sparta: everything that touches a robot or pretends to.
//!
//! This crate knows nothing of behavior trees or YAML. It will hold the hardware traits (drive
//! base, sonar ring, IR array, bumpers, pan unit, camera), the simulator, scripted mocks and the
//! serial drivers; today it holds the time source every SID cycle is measured against.

pub mod clock;

pub use clock::{Clock, SimClock, WallClock};
