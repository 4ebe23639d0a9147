//! Leaf behaviors: thin adapters from the blackboard to the library code.
//!
//! [`core`] holds the generic leaves every tree may use (set, increment, log, wait, …);
//! [`motion`] the drive-base leaves. Sensing, fusion, navigation, calibration and docking leaves
//! join as their algorithms land.

pub mod assess;
pub mod core;
pub mod motion;
pub mod sensing;

use crate::blackboard::ValueType;
use crate::leaf::{KeySpec, Registry};

/// Keys the tick loop writes before every tick when a robot is attached, so trees may read them
/// without a leaf writing them.
pub const PROVIDED_KEYS: &[KeySpec] = &[
    KeySpec { name: "robot_pose", ty: ValueType::Numbers, doc: "dead-reckoned pose [x m, y m, heading rad]" },
    KeySpec { name: "bumper", ty: ValueType::Bool, doc: "a bumper is pressed" },
    KeySpec { name: "time_s", ty: ValueType::Float, doc: "mission time, seconds" },
];

/// Register every core leaf into `registry`.
pub fn register_core(registry: &mut Registry) {
    for spec in
        core::specs().into_iter().chain(motion::specs()).chain(sensing::specs()).chain(assess::specs())
    {
        registry.register(spec);
    }
    for key in PROVIDED_KEYS {
        registry.provide(*key);
    }
}
