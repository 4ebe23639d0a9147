//! The middle layer of sparta: algorithms as plain functions over plain data, and leaf behaviors
//! that adapt them to the blackboard.
//!
//! This crate knows nothing of YAML or of bonsai-bt. A leaf declares its interface
//! ([`leaf::LeafSpec`]: parameters, units, defaults, blackboard keys) so that the engine can
//! check a tree before a robot moves and generate the leaf reference from the declarations.

// `!(x > 0.0)` is how the models say "not a positive number, NaN included".
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod ans;
pub mod blackboard;
pub mod fusion;
pub mod hybrid;
pub mod leaf;
pub mod leaves;
pub mod nav;
pub mod placement;
pub mod shared;
pub mod status;
pub mod vision;

pub use blackboard::{Blackboard, BlackboardLayout, Key, Value, ValueType};
pub use leaf::{
    Args, Input, KeySpec, Leaf, LeafFactory, LeafKind, LeafSpec, Literal, ParamDir, ParamSpec, Registry,
    TickCtx,
};
pub use shared::Shared;
pub use status::Status;
