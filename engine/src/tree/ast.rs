//! The tree format after parsing: what a person wrote, with positions, before any name is
//! resolved. See `trees/README.md` for the format itself.

use sparta_behaviors::Value;

use crate::diag::Pos;

/// Index of a loaded file in [`super::TreeSet::sources`].
pub type FileId = usize;

/// A place in a loaded file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct At {
    pub file: FileId,
    pub pos: Pos,
}

/// A parameter value as written: a constant, or `"{key}"` naming a blackboard entry.
#[derive(Debug, Clone, PartialEq)]
pub enum Arg {
    Literal(Value),
    Ref(String),
}

/// One `name: value` argument of a leaf or subtree call.
#[derive(Debug, Clone, PartialEq)]
pub struct NamedArg {
    pub name: String,
    pub value: Arg,
    pub at: At,
}

/// How a `parallel` node decides.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Policy {
    /// Succeeds when every child has succeeded; fails as soon as one fails.
    All,
    /// Succeeds as soon as one child succeeds; fails when every child has failed.
    Any,
}

/// Which role a registered leaf is used in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    Action,
    Condition,
}

/// A node of a tree as written.
#[derive(Debug, Clone, PartialEq)]
pub struct Node {
    pub kind: NodeKind,
    /// The optional `name:` a person gave it (used in paths and substitutions).
    pub name: Option<String>,
    pub at: At,
}

/// Every node kind of the format.
#[derive(Debug, Clone, PartialEq)]
pub enum NodeKind {
    Sequence {
        reactive: bool,
        children: Vec<Node>,
    },
    Fallback {
        reactive: bool,
        children: Vec<Node>,
    },
    Parallel {
        policy: Policy,
        children: Vec<Node>,
    },
    If {
        condition: Box<Node>,
        then: Box<Node>,
        otherwise: Option<Box<Node>>,
    },
    While {
        condition: Box<Node>,
        body: Vec<Node>,
    },
    Invert(Box<Node>),
    ForceSuccess(Box<Node>),
    ForceFailure(Box<Node>),
    Timeout {
        seconds: f64,
        child: Box<Node>,
    },
    Retry {
        attempts: u32,
        child: Box<Node>,
    },
    /// `times: None` repeats forever.
    Repeat {
        times: Option<u32>,
        child: Box<Node>,
    },
    Wait {
        seconds: Arg,
    },
    WaitForever,
    Leaf {
        role: Role,
        leaf: String,
        args: Vec<NamedArg>,
    },
    Check {
        expr: String,
    },
    Subtree {
        tree: String,
        args: Vec<NamedArg>,
    },
}

impl NodeKind {
    /// The YAML key of this kind.
    pub fn keyword(&self) -> &'static str {
        match self {
            NodeKind::Sequence { reactive: false, .. } => "sequence",
            NodeKind::Sequence { reactive: true, .. } => "reactive_sequence",
            NodeKind::Fallback { reactive: false, .. } => "fallback",
            NodeKind::Fallback { reactive: true, .. } => "reactive_fallback",
            NodeKind::Parallel { .. } => "parallel",
            NodeKind::If { .. } => "if",
            NodeKind::While { .. } => "while",
            NodeKind::Invert(_) => "invert",
            NodeKind::ForceSuccess(_) => "force_success",
            NodeKind::ForceFailure(_) => "force_failure",
            NodeKind::Timeout { .. } => "timeout",
            NodeKind::Retry { .. } => "retry",
            NodeKind::Repeat { .. } => "repeat",
            NodeKind::Wait { .. } | NodeKind::WaitForever => "wait",
            NodeKind::Leaf { role: Role::Action, .. } => "action",
            NodeKind::Leaf { role: Role::Condition, .. } => "condition",
            NodeKind::Check { .. } => "check",
            NodeKind::Subtree { .. } => "subtree",
        }
    }
}

/// A named tree (the entry tree or a subtree).
#[derive(Debug, Clone, PartialEq)]
pub struct TreeDef {
    pub name: String,
    /// Declared parameters and their defaults (`None`: required).
    pub params: Vec<(String, Option<Arg>, At)>,
    pub body: Node,
    pub at: At,
}

/// One parsed file.
#[derive(Debug, Clone, PartialEq)]
pub struct TreeFile {
    pub includes: Vec<(String, At)>,
    pub blackboard: Vec<(String, Value, At)>,
    pub main: Option<(String, At)>,
    pub trees: Vec<TreeDef>,
}
