//! The top layer of sparta: YAML mission trees compiled to bonsai-bt behaviors, the tick loop
//! (one tick = one Sensing-Integration-Decision cycle), tree tests, and the `sparta` command.

pub mod diag;
pub mod yaml;
