//! Leaf behaviors: thin adapters from the blackboard to the library code.
//!
//! [`core`] holds the generic leaves every tree may use (set, increment, log, wait, …). Robot
//! leaves (sense, fuse, navigate, calibrate, dock) join as their algorithms land.

pub mod core;

use crate::leaf::Registry;

/// Register every core leaf into `registry`.
pub fn register_core(registry: &mut Registry) {
    for spec in core::specs() {
        registry.register(spec);
    }
}
