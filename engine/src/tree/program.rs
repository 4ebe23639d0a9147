//! A compiled tree: the bonsai-bt behavior, the leaf table behind its actions, a mirror of its
//! shape (for traces, halting and DOT), and the blackboard layout.

use std::sync::Arc;

use bonsai_bt::Behavior;
use sparta_behaviors::{Args, BlackboardLayout, Key, Leaf, LeafFactory, Status, Value};

use super::ast::At;
use crate::diag::Source;
use crate::expr::{CheckLeaf, Expr};

/// Index of a leaf in [`Program::leaves`]; the action type of the bonsai tree.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct LeafId(pub u32);

/// Index of a node in [`Program::shape`] (preorder: children come after their parent).
pub type NodeId = usize;

/// What a node of the compiled tree is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShapeKind {
    Sequence {
        reactive: bool,
    },
    Fallback {
        reactive: bool,
    },
    ParallelAll,
    ParallelAny,
    If,
    While,
    Invert,
    ForceSuccess,
    ForceFailure,
    /// First child to finish decides (how `timeout` is built).
    Race,
    Leaf(LeafId),
}

/// One node of the compiled tree's mirror.
#[derive(Debug, Clone)]
pub struct ShapeNode {
    pub kind: ShapeKind,
    /// What a person would call it: the kind word, or the leaf and its arguments.
    pub label: String,
    /// `main/sequence/approach/move_to`: node names or kinds from the root.
    pub path: String,
    pub parent: Option<NodeId>,
    pub children: Vec<NodeId>,
    pub at: Option<At>,
    /// Set when this subtree runs as an island (its own bonsai tree behind a hidden leaf, so that
    /// a reactive parent cannot rebuild its state): the island's leaf.
    pub island: Option<LeafId>,
}

/// How to build a fresh instance of a leaf.
#[derive(Clone)]
pub enum Recipe {
    /// A registered leaf kind with its checked arguments.
    Registered { factory: LeafFactory, args: Args },
    /// `check:` expression.
    Check(Arc<Expr>),
    /// Turns a condition into a loop guard: success → running, failure → success.
    Guard(Box<Recipe>),
    /// Fails after `seconds` of running (the clock behind `timeout`).
    Deadline(f64),
    /// Returns running once, then success: ends each `while` iteration at a tick boundary.
    Yield,
    /// Always returns this status (`wait: forever`, a missing `else`).
    Constant(Status),
    /// A subtree run as a bonsai tree of its own (see `ShapeNode::island`). The runtime ticks
    /// the tree itself; the leaf built here only stands in the table.
    Island(Arc<Behavior<LeafId>>),
}

impl Recipe {
    /// A fresh leaf.
    pub fn build(&self) -> Result<Box<dyn Leaf>, String> {
        Ok(match self {
            Recipe::Registered { factory, args } => factory(args)?,
            Recipe::Check(e) => Box::new(CheckLeaf::new(e.clone())),
            Recipe::Guard(inner) => Box::new(crate::internal::Guard(inner.build()?)),
            Recipe::Deadline(s) => Box::new(crate::internal::Deadline::new(*s)),
            Recipe::Yield => Box::new(crate::internal::Yield),
            Recipe::Constant(s) => Box::new(crate::internal::Constant(*s)),
            Recipe::Island(_) => Box::new(crate::internal::Constant(Status::Failure)),
        })
    }
}

/// A leaf of the compiled tree.
#[derive(Clone)]
pub struct LeafSlot {
    /// The registered kind (`set`, `wait`, …), `check`, or an internal name (`yield`, `deadline`).
    pub kind: String,
    pub node: NodeId,
    pub recipe: Recipe,
    /// Keys this leaf may write (its outputs and fixed writes): a substitute may write only these.
    pub writes: Vec<Key>,
    /// Internal plumbing the author did not write (yield, deadline, guard of `repeat: forever`);
    /// never matched by substitutions.
    pub hidden: bool,
    /// Whether a `parallel`, `timeout` or reactive node above it may finish while it runs.
    pub under_race: bool,
    /// Internal and stateless (a constant): halting it would mean nothing, so it is not tracked.
    pub stateless: bool,
}

/// A tree ready to run.
pub struct Program {
    pub sources: Vec<Source>,
    pub main: String,
    pub behavior: Behavior<LeafId>,
    pub shape: Vec<ShapeNode>,
    pub leaves: Vec<LeafSlot>,
    pub layout: BlackboardLayout,
    pub initial: Vec<(Key, Value)>,
}

impl Program {
    /// The shape node of leaf `id`.
    pub fn leaf_node(&self, id: LeafId) -> &ShapeNode {
        &self.shape[self.leaves[id.0 as usize].node]
    }
}
