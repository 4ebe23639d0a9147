//! The tree format: loading (with includes), reading, checking and compiling to bonsai-bt.

pub mod ast;
pub mod compile;
pub mod load;
pub mod program;
pub mod syntax;

use std::path::Path;

pub use compile::compile;
pub use load::{TreeSet, load};
pub use program::{LeafId, LeafSlot, NodeId, Program, Recipe, ShapeKind, ShapeNode};

use crate::diag::Diagnostic;
use sparta_behaviors::Registry;

/// Load and compile the tree at `path`.
pub fn load_program(path: &Path, registry: &Registry) -> Result<Program, Vec<Diagnostic>> {
    let set = load(path).map_err(|d| vec![d])?;
    compile(&set, registry)
}

/// Load and compile a tree from text (includes resolve against `path`'s folder).
pub fn program_from_str(path: &Path, text: &str, registry: &Registry) -> Result<Program, Vec<Diagnostic>> {
    let set = load::load_str(path, text).map_err(|d| vec![d])?;
    compile(&set, registry)
}
