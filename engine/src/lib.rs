//! The top layer of sparta: YAML mission trees compiled to bonsai-bt behaviors, the tick loop
//! (one tick = one Sensing-Integration-Decision cycle), tree tests, and the `sparta` command.
//!
//! This is the only crate that wires the others together: `drivers` knows nothing of trees,
//! `behaviors` nothing of YAML.

pub mod bench;
pub mod diag;
pub mod dot;
pub mod error_surface;
pub mod experiment;
pub mod expr;
pub mod hardware;
pub mod hybrid_experiment;
mod internal;
pub mod landmarks;
pub mod map_eval;
pub mod mcap_log;
pub mod plot;
pub mod profile_file;
pub mod report;
pub mod runtime;
pub mod sim_run;
pub mod testing;
pub mod tree;
pub mod vision_cli;
pub mod vision_suite;
pub mod walker_tracking;
pub mod world_file;
pub mod yaml;

/// The leaves every tree can use: the core set from `sparta-behaviors`.
pub fn default_registry() -> sparta_behaviors::Registry {
    sparta_behaviors::Registry::with_core()
}
