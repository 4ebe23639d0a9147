//! Leaf behaviors: thin adapters from the blackboard to the library code.
//!
//! [`core`] holds the generic leaves every tree may use (set, increment, log, wait, …);
//! [`motion`] the drive-base leaves. Sensing, fusion, navigation, calibration and docking leaves
//! join as their algorithms land.

pub mod assess;
pub mod calibrate;
pub mod core;
pub mod docking;
pub mod give_way;
pub mod legs;
pub mod levels;
pub mod localize;
pub mod motion;
pub mod navigate;
pub mod sensing;

use crate::blackboard::ValueType;
use crate::leaf::{KeySpec, Registry};

/// What a leaf that needs the navigation map says when there is none.
pub(crate) const NO_MAP: &str = "no navigation map: run `sense` and `fuse` first";

/// Keys the tick loop writes before every tick when a robot is attached, so trees may read them
/// without a leaf writing them.
pub const PROVIDED_KEYS: &[KeySpec] = &[
    KeySpec { name: "robot_pose", ty: ValueType::Numbers, doc: "dead-reckoned pose [x m, y m, heading rad]" },
    KeySpec { name: "bumper", ty: ValueType::Bool, doc: "a bumper is pressed" },
    KeySpec { name: "time_s", ty: ValueType::Float, doc: "mission time, seconds" },
    KeySpec { name: "cycle_s", ty: ValueType::Float, doc: "length of the last SID cycle, seconds (μ)" },
    KeySpec {
        name: "goal_pose",
        ty: ValueType::Numbers,
        doc: "the mission's docking pose [x m, y m, heading rad], from the prior map",
    },
    KeySpec {
        name: "goal_distance_m",
        ty: ValueType::Float,
        doc: "how far the pose estimate is from the docking pose, metres",
    },
    KeySpec {
        name: "leg_pose",
        ty: ValueType::Numbers,
        doc: "the pose the mission's current leg drives to [x m, y m, heading rad]: on its landmark's axis at the docking distance, facing it (`next_leg` moves on; the last leg's is `goal_pose`)",
    },
    KeySpec {
        name: "leg_distance_m",
        ty: ValueType::Float,
        doc: "how far the pose estimate is from `leg_pose`, metres (rule 3: goal close → vision)",
    },
    KeySpec {
        name: "leg_zone_m",
        ty: ValueType::Float,
        doc: "the radius of the current leg's target zone round `leg_pose`, metres (ch. 6): where the robot is, with 95 % confidence, when the pose estimate is at `leg_pose`, no larger than the room from which the leg's landmark can be calibrated (rule 3: within it, vision)",
    },
    KeySpec {
        name: "last_leg",
        ty: ValueType::Bool,
        doc: "the current leg is the mission's last, to the goal landmark (earlier legs go to its `via` landmarks)",
    },
];

/// Register every core leaf into `registry`.
pub fn register_core(registry: &mut Registry) {
    for spec in core::specs()
        .into_iter()
        .chain(motion::specs())
        .chain(sensing::specs())
        .chain(assess::specs())
        .chain(calibrate::specs())
        .chain(docking::specs())
        .chain(give_way::specs())
        .chain(legs::specs())
        .chain(levels::specs())
        .chain(localize::specs())
        .chain(navigate::specs())
    {
        registry.register(spec);
    }
    for key in PROVIDED_KEYS {
        registry.provide(*key);
    }
}
