//! The tree format: loading (with includes), reading, checking and compiling to bonsai-bt.

pub mod ast;
pub mod compile;
pub mod load;
pub mod program;
pub mod syntax;

use std::path::Path;

pub use compile::{compile, compile_entry};
pub use load::{TreeSet, load};
pub use program::{LeafId, LeafSlot, NodeId, Program, Recipe, ShapeKind, ShapeNode};

use crate::diag::Diagnostic;
use sparta_behaviors::Registry;

/// Load and compile the tree at `path`.
pub fn load_program(path: &Path, registry: &Registry) -> Result<Program, Vec<Diagnostic>> {
    let set = load(path).map_err(|d| vec![d])?;
    compile(&set, registry)
}

/// Check the tree file at `path`: its entry tree, or — for a library of subtrees without an
/// entry — every tree it defines. Returns the number of trees compiled.
pub fn check_file(path: &Path, registry: &Registry) -> Result<Vec<Program>, Vec<Diagnostic>> {
    check_set(load(path).map_err(|d| vec![d])?, registry)
}

/// [`check_file`] on text already in memory (includes resolve against `path`'s folder).
pub fn check_str(path: &Path, text: &str, registry: &Registry) -> Result<Vec<Program>, Vec<Diagnostic>> {
    check_set(load::load_str(path, text).map_err(|d| vec![d])?, registry)
}

fn check_set(set: TreeSet, registry: &Registry) -> Result<Vec<Program>, Vec<Diagnostic>> {
    if set.main.is_some() {
        return compile(&set, registry).map(|p| vec![p]);
    }
    let mut programs = vec![];
    let mut diags = vec![];
    for name in set.own_trees() {
        match compile_entry(&set, registry, name) {
            Ok(p) => programs.push(p),
            Err(ds) => diags.extend(ds),
        }
    }
    if diags.is_empty() { Ok(programs) } else { Err(diags) }
}

/// Load and compile a tree from text (includes resolve against `path`'s folder).
pub fn program_from_str(path: &Path, text: &str, registry: &Registry) -> Result<Program, Vec<Diagnostic>> {
    let set = load::load_str(path, text).map_err(|d| vec![d])?;
    compile(&set, registry)
}
