//! Leaves and their declared interfaces.
//!
//! A leaf kind is registered once as a [`LeafSpec`]: its name, whether it is an action or a
//! condition, every parameter (type, unit, default, doc, direction) and the fixed blackboard keys
//! it reads and writes — the way BehaviorTree.CPP nodes declare their ports. The engine checks a
//! tree against these declarations at load time, and the leaf reference in `trees/README.md` is
//! generated from them.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use crate::blackboard::{Blackboard, Key, Value, ValueType};
use crate::status::Status;

/// Tolerance for comparing accumulated mission time against a duration: sums of tick lengths
/// carry rounding error (ten ticks of 0.1 s add up to 0.9999999999999999 s).
pub const TIME_EPSILON: f64 = 1e-9;

/// What a leaf sees during one tick.
pub struct TickCtx<'a> {
    /// The tree's blackboard.
    pub bb: &'a mut Blackboard,
    /// Seconds since the previous tick (the length of the last SID cycle).
    pub dt: f64,
    /// Seconds since the mission started.
    pub now: f64,
    /// `true` when this leaf returned `Running` on its previous tick and was not halted since:
    /// the leaf is resuming work, not starting it.
    pub resumed: bool,
    /// Where a leaf leaves a short note for the trace (e.g. why it failed); see [`TickCtx::say`].
    pub note: &'a mut Option<String>,
    /// The robot, when the tree runs on one (simulated or real); `None` in pure tree tests.
    pub robot: Option<&'a mut dyn sparta_drivers::Robot>,
    /// Scans and maps the sensing and mapping leaves share.
    pub shared: &'a mut crate::shared::Shared,
}

impl TickCtx<'_> {
    /// Leave a note for the trace, typically the reason for a failure.
    pub fn say(&mut self, note: impl Into<String>) {
        *self.note = Some(note.into());
    }

    /// The robot, or a note saying there is none (the leaf should then fail).
    pub fn robot(&mut self) -> Option<&mut dyn sparta_drivers::Robot> {
        if self.robot.is_none() {
            *self.note = Some("no robot is attached to this run".into());
        }
        match &mut self.robot {
            Some(r) => Some(&mut **r),
            None => None,
        }
    }
}

/// A leaf behavior: one action or condition instance in a tree.
///
/// `tick` is called once per SID cycle while the leaf is part of the active branch. When a
/// leaf that returned `Running` is abandoned (a reactive parent switched branch, a timeout fired,
/// a parallel node finished, the mission ended), the engine calls `halt` exactly once, before the
/// next tick; the leaf must then stop whatever it started and forget its progress.
pub trait Leaf: Send {
    /// Do one cycle of work.
    fn tick(&mut self, ctx: &mut TickCtx<'_>) -> Status;

    /// Stop and reset after being abandoned while running. `robot` is the robot the tree runs on,
    /// so that a leaf can stop what it commanded (a drive, a pan).
    fn halt(&mut self, _robot: Option<&mut dyn sparta_drivers::Robot>) {}

    /// `Some(status)` for a leaf that has no state and always answers `status`: the engine then
    /// answers for it without calling it (as bonsai-bt users match constant actions inline).
    fn constant(&self) -> Option<Status> {
        None
    }
}

/// Whether a leaf acts or only checks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LeafKind {
    /// May take several ticks (returns `Running`) and may change the world.
    Action,
    /// Answers success or failure at once and changes nothing but the trace.
    Condition,
}

impl LeafKind {
    /// The YAML word (`action` or `condition`).
    pub fn as_str(self) -> &'static str {
        match self {
            LeafKind::Action => "action",
            LeafKind::Condition => "condition",
        }
    }
}

/// A constant default, usable in `static` declarations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Literal {
    Bool(bool),
    Int(i64),
    Float(f64),
    Text(&'static str),
}

impl Literal {
    /// The literal as a blackboard value.
    pub fn to_value(self) -> Value {
        match self {
            Literal::Bool(b) => Value::Bool(b),
            Literal::Int(i) => Value::Int(i),
            Literal::Float(x) => Value::Float(x),
            Literal::Text(s) => Value::Text(s.to_owned()),
        }
    }
}

/// Which way a parameter moves data.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ParamDir {
    /// A value given in the tree, or `"{key}"` to read it from the blackboard each tick.
    In,
    /// The name of a blackboard key the leaf writes.
    Out,
}

/// One declared parameter of a leaf kind.
#[derive(Debug, Clone, Copy)]
pub struct ParamSpec {
    pub name: &'static str,
    pub dir: ParamDir,
    pub ty: ValueType,
    /// Unit of the value (SI), or `""` for none.
    pub unit: &'static str,
    /// `None` makes the parameter required.
    pub default: Option<Literal>,
    pub doc: &'static str,
}

/// A fixed blackboard key a leaf reads or writes whatever its parameters say.
#[derive(Debug, Clone, Copy)]
pub struct KeySpec {
    pub name: &'static str,
    pub ty: ValueType,
    pub doc: &'static str,
}

/// Builds one leaf instance from its checked arguments.
pub type LeafFactory = fn(&Args) -> Result<Box<dyn Leaf>, String>;

/// The declaration of a leaf kind.
#[derive(Clone)]
pub struct LeafSpec {
    pub name: &'static str,
    pub kind: LeafKind,
    /// One or two sentences: what the leaf does, and when it succeeds, fails and runs.
    pub doc: &'static str,
    pub params: &'static [ParamSpec],
    pub reads: &'static [KeySpec],
    pub writes: &'static [KeySpec],
    pub factory: LeafFactory,
}

impl LeafSpec {
    /// The declared parameter called `name`.
    pub fn param(&self, name: &str) -> Option<&ParamSpec> {
        self.params.iter().find(|p| p.name == name)
    }
}

impl std::fmt::Debug for LeafSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LeafSpec").field("name", &self.name).field("kind", &self.kind).finish()
    }
}

/// An input parameter after loading: a constant, or a blackboard key read each tick.
#[derive(Debug, Clone, PartialEq)]
pub enum Input {
    Literal(Value),
    Key(Key),
}

impl Input {
    /// The current value (`None` when it names a key that is not set yet).
    #[inline]
    pub fn get<'a>(&'a self, bb: &'a Blackboard) -> Option<&'a Value> {
        match self {
            Input::Literal(v) => Some(v),
            Input::Key(k) => bb.get(*k),
        }
    }

    /// The current value as a float.
    pub fn f64(&self, bb: &Blackboard) -> Option<f64> {
        self.get(bb).and_then(Value::as_f64)
    }
}

/// The arguments of one leaf instance, checked against its [`LeafSpec`] by the engine.
#[derive(Debug, Clone, Default)]
pub struct Args {
    inputs: BTreeMap<&'static str, Input>,
    outputs: BTreeMap<&'static str, Key>,
    fixed: BTreeMap<&'static str, Key>,
}

impl Args {
    /// Empty arguments (for leaves without parameters).
    pub fn new() -> Self {
        Self::default()
    }

    /// Set input `name`.
    pub fn with_input(mut self, name: &'static str, input: Input) -> Self {
        self.inputs.insert(name, input);
        self
    }

    /// Set output `name` to write `key`.
    pub fn with_output(mut self, name: &'static str, key: Key) -> Self {
        self.outputs.insert(name, key);
        self
    }

    /// Record the resolved key of a fixed read or write named `name`.
    pub fn with_fixed_key(mut self, name: &'static str, key: Key) -> Self {
        self.fixed.insert(name, key);
        self
    }

    /// The input `name`; an error names it when the engine did not supply it.
    pub fn input(&self, name: &str) -> Result<Input, String> {
        self.inputs.get(name).cloned().ok_or_else(|| format!("missing input `{name}`"))
    }

    /// A constant input; an error when it is given as a blackboard reference.
    pub fn literal(&self, name: &str) -> Result<Value, String> {
        match self.input(name)? {
            Input::Literal(v) => Ok(v),
            Input::Key(_) => Err(format!("`{name}` must be a constant, not a blackboard reference")),
        }
    }

    /// The key output `name` writes.
    pub fn output(&self, name: &str) -> Result<Key, String> {
        self.outputs.get(name).copied().ok_or_else(|| format!("missing output `{name}`"))
    }

    /// The resolved key of fixed read or write `name`.
    pub fn fixed_key(&self, name: &str) -> Result<Key, String> {
        self.fixed.get(name).copied().ok_or_else(|| format!("missing blackboard key `{name}`"))
    }
}

/// Every leaf kind a tree may use, by name.
#[derive(Debug, Clone, Default)]
pub struct Registry {
    specs: BTreeMap<&'static str, LeafSpec>,
    provided: Vec<KeySpec>,
}

impl Registry {
    /// An empty registry.
    pub fn new() -> Self {
        Self::default()
    }

    /// A registry with the core leaves of [`crate::leaves`].
    pub fn with_core() -> Self {
        let mut r = Self::new();
        crate::leaves::register_core(&mut r);
        r
    }

    /// Add `spec`; a later spec of the same name replaces the earlier one.
    pub fn register(&mut self, spec: LeafSpec) {
        self.specs.insert(spec.name, spec);
    }

    /// Declare a blackboard key the tick loop itself writes (trees may read it unwritten).
    pub fn provide(&mut self, key: KeySpec) {
        self.provided.retain(|k| k.name != key.name);
        self.provided.push(key);
    }

    /// The keys the tick loop writes.
    pub fn provided(&self) -> &[KeySpec] {
        &self.provided
    }

    /// The spec named `name`.
    pub fn get(&self, name: &str) -> Option<&LeafSpec> {
        self.specs.get(name)
    }

    /// All specs, sorted by name.
    pub fn specs(&self) -> impl Iterator<Item = &LeafSpec> {
        self.specs.values()
    }

    /// The names of all specs of `kind`, sorted.
    pub fn names(&self, kind: LeafKind) -> Vec<&'static str> {
        self.specs.values().filter(|s| s.kind == kind).map(|s| s.name).collect()
    }

    /// The leaf reference as Markdown, generated from the declarations.
    pub fn reference_markdown(&self) -> String {
        let mut out = String::new();
        if !self.provided.is_empty() {
            out.push_str("Keys the tick loop writes before every tick when a robot is attached:\n\n");
            for k in &self.provided {
                let _ = writeln!(out, "- `{}` ({}): {}", k.name, k.ty, k.doc);
            }
            out.push('\n');
        }
        for spec in self.specs.values() {
            let _ = writeln!(out, "### `{}` ({})\n\n{}\n", spec.name, spec.kind.as_str(), spec.doc);
            if !spec.params.is_empty() {
                out.push_str("| parameter | direction | type | unit | default | meaning |\n");
                out.push_str("| --- | --- | --- | --- | --- | --- |\n");
                for p in spec.params {
                    let dir = match p.dir {
                        ParamDir::In => "in",
                        ParamDir::Out => "out (key)",
                    };
                    let default = match p.default {
                        None => "required".to_owned(),
                        Some(l) => format!("`{}`", l.to_value()),
                    };
                    let unit = if p.unit.is_empty() { "—" } else { p.unit };
                    let _ =
                        writeln!(out, "| `{}` | {dir} | {} | {unit} | {default} | {} |", p.name, p.ty, p.doc);
                }
                out.push('\n');
            }
            for (label, keys) in [("Reads", spec.reads), ("Writes", spec.writes)] {
                if !keys.is_empty() {
                    let _ = writeln!(out, "{label} blackboard keys:\n");
                    for k in keys {
                        let _ = writeln!(out, "- `{}` ({}): {}", k.name, k.ty, k.doc);
                    }
                    out.push('\n');
                }
            }
        }
        out
    }
}
