//! The Adaptive Navigation Strategy (SPEC §3, dissertation ch. 4): obstacle density of the map
//! around the robot, SID cycle length of a sensor configuration, the speed it allows, and the
//! rules that switch configuration as the density changes.
//!
//! - [`odf`]: ODF (eq. 4.9/4.10), WODF (Def. 4.4, eq. 4.11) and the critical region (Def. 4.3);
//! - [`timing`]: Φ and μ (§4.1, eq. 4.2/4.12), the default ladder of levels;
//! - [`speed`]: γ_s and v_max (Prop. 4.1, eq. 4.3/4.13) and a braking-aware bound;
//! - [`switching`]: the ΔG rule of Table 4.1 and a band rule with hysteresis.

pub mod odf;
pub mod speed;
pub mod switching;
pub mod timing;

pub use odf::{WodfKernel, critical_odf, free_range, odf, wodf};
pub use speed::{SpeedLaw, braking_speed, gamma_s, seed_speed};
pub use switching::{BandRule, DeltaRule};
pub use timing::{Level, SensorConfig, cycle_time, default_levels};
