//! The bottom layer of sparta: everything that touches a robot or pretends to.
//!
//! This crate knows nothing of behavior trees or YAML. It holds the hardware traits ([`hal`]),
//! robot profiles, the world model, the simulator ([`sim`]), scripted mocks ([`mock`]) and the
//! clocks every SID cycle is measured against.

// `!(x > 0.0)` is how the validators say "not a positive number, NaN included".
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod clock;
pub mod geometry;
pub mod hal;
pub mod kinematics;
pub mod mock;
pub mod profile;
pub mod protocol;
pub mod serial;
pub mod sim;
pub mod world;

pub use clock::{Clock, SimClock, WallClock};
pub use hal::{
    Bumpers, Camera, DriveBase, DriverError, DriverResult, Echo, InfraredArray, PanUnit, Robot, SonarRing,
};
pub use profile::Profile;
pub use world::World;
