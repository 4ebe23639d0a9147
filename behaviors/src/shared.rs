//! What leaves share besides blackboard values: sensor scans and maps, too large and too
//! structured for the blackboard. One per mission; leaves reach it through `TickCtx::shared`.

use crate::fusion::{MapBuilder, Scan};

/// Mission-wide state the sensing and mapping leaves hand to each other.
#[derive(Default)]
pub struct Shared {
    /// The latest scan `sense` took, in the world frame of the robot's pose estimate.
    pub scan: Option<Scan>,
    /// Scans taken so far.
    pub scans_taken: u64,
    /// Scans integrated into the map so far.
    pub scans_fused: u64,
    /// The navigation map `fuse` builds.
    pub map: Option<MapBuilder>,
}
