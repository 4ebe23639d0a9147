//! Compiling a [`TreeSet`] into a [`Program`]: resolving leaves, parameters, blackboard keys and
//! subtrees, checking everything a tree can get wrong before a robot moves, and lowering the
//! format onto bonsai-bt.
//!
//! Lowering, node by node (bonsai's own `Wait` and `Timeout` keep their clocks inside bonsai's
//! state, which a reactive parent rebuilds every tick; sparta keeps them in leaves instead):
//! - `sequence`/`fallback` → `Sequence`/`Select`.
//! - `reactive_sequence`/`reactive_fallback` → `Sequence`/`Select` with `.memory(false)`. bonsai
//!   rebuilds every child of a memoryless composite from scratch at each tick, which would make a
//!   `sequence`, `while` or `retry` under a reactive parent forget its place. So each child that
//!   keeps state (any composite but a reactive one) becomes an *island*: a hidden leaf that runs
//!   the child as a bonsai tree of its own, whose state lives in the leaf and so survives the
//!   rebuild. Running children keep their progress, as in BehaviorTree.CPP; finished ones start
//!   afresh when ticked again.
//! - `parallel` → `WhenAll` (policy all) or `WhenAny` (policy any).
//! - `if` → `If` (a missing `else` fails); `invert` → `Invert`; `force_success` →
//!   `AlwaysSucceed`; `force_failure` → `Invert(AlwaysSucceed)`.
//! - `while` → `While(guard, body + [yield])`: the guard runs while the condition holds; the
//!   yield makes every iteration end at a tick boundary, so a body that succeeds at once cannot
//!   spin forever inside one tick (bonsai #49).
//! - `timeout` → `Race([child, deadline])`; `retry: n` → `Select` of n copies; `repeat: n` →
//!   `Sequence` of n copies; `repeat: forever` → `While(always, [child, yield])`.
//! - `wait: s` → the `wait` leaf; `wait: forever` → a leaf that runs until halted.
//! - `subtree` → the subtree's body, inlined with its parameters bound.

use std::collections::{HashMap, HashSet};
use std::sync::Arc;

use bonsai_bt::Behavior;
use sparta_behaviors::{
    Args, BlackboardLayout, Input, Key, LeafKind, ParamDir, Registry, Status, Value, ValueType,
};

use super::ast::{self, Arg, At, NamedArg, NodeKind, Policy, Role};
use super::load::TreeSet;
use super::program::{LeafId, LeafSlot, NodeId, Program, Recipe, ShapeKind, ShapeNode};
use crate::diag::{Diagnostic, did_you_mean};
use crate::expr::{self, Expr, VarSource};

/// Most nodes a compiled tree may have (after `retry`/`repeat` copies and subtree inlining).
pub const MAX_NODES: usize = 100_000;
/// Deepest chain of subtree calls.
pub const MAX_SUBTREE_DEPTH: usize = 32;
/// Most diagnostics reported for one tree.
pub const MAX_DIAGNOSTICS: usize = 20;

/// What a name inside a subtree stands for.
#[derive(Debug, Clone)]
enum Binding {
    Key(String),
    Literal(Value),
}

#[derive(Default, Clone)]
struct Scope {
    bindings: HashMap<String, Binding>,
}

impl Scope {
    fn resolve(&self, name: &str) -> Binding {
        self.bindings.get(name).cloned().unwrap_or_else(|| Binding::Key(name.to_owned()))
    }
}

struct Compiler<'a> {
    set: &'a TreeSet,
    registry: &'a Registry,
    diags: Vec<Diagnostic>,
    layout: BlackboardLayout,
    /// Where each key was first given its type, for clash messages.
    key_origin: HashMap<Key, At>,
    reads: Vec<(Key, At)>,
    writes: HashSet<Key>,
    shape: Vec<ShapeNode>,
    leaves: Vec<LeafSlot>,
    checks: Vec<(Arc<Expr>, At)>,
    call_stack: Vec<String>,
    too_big: bool,
}

/// Compile `set`'s entry tree against the leaves in `registry`. Every problem found is returned,
/// up to [`MAX_DIAGNOSTICS`].
pub fn compile(set: &TreeSet, registry: &Registry) -> Result<Program, Vec<Diagnostic>> {
    let entry = set.entry().map_err(|d| vec![d])?;
    compile_entry(set, registry, entry)
}

/// Compile `set` with tree `entry` as the root (a library file has no single entry: each of its
/// trees is checked this way).
pub fn compile_entry(set: &TreeSet, registry: &Registry, entry: &str) -> Result<Program, Vec<Diagnostic>> {
    let mut c = Compiler {
        set,
        registry,
        diags: vec![],
        layout: BlackboardLayout::new(),
        key_origin: HashMap::new(),
        reads: vec![],
        writes: HashSet::new(),
        shape: vec![],
        leaves: vec![],
        checks: vec![],
        call_stack: vec![],
        too_big: false,
    };
    // Initial values first: they give keys their types. The entry file wins over includes.
    let mut initial: Vec<(Key, Value)> = vec![];
    let mut initialised: HashSet<Key> = HashSet::new();
    // Keys the tick loop provides count as written; declare them only when the tree uses them.
    let provided: Vec<_> = registry.provided().to_vec();
    for file in &set.files {
        for (name, value, at) in &file.blackboard {
            if let Some(key) = c.declare(name, value.value_type(), *at)
                && initialised.insert(key)
            {
                initial.push((key, value.clone()));
            }
        }
    }
    let Some(main_def) = set.tree(entry) else {
        return Err(vec![Diagnostic::file(&set.sources[0].path, format!("no tree called `{entry}`"))]);
    };
    // An entry tree's parameters are its inputs: defaults are constants, required ones are keys of
    // the same name that whoever starts the tree provides.
    let mut scope = Scope::default();
    for (name, default, at) in &main_def.params {
        let binding = match default {
            Some(Arg::Literal(v)) => Binding::Literal(v.clone()),
            Some(Arg::Ref(r)) => Binding::Key(r.clone()),
            None => {
                if let Some(key) = c.declare(name, ValueType::Any, *at) {
                    initialised.insert(key);
                }
                Binding::Key(name.clone())
            }
        };
        scope.bindings.insert(name.clone(), binding);
    }
    c.call_stack.push(entry.to_owned());
    let behavior = c.def_body(main_def, &scope, None, entry.to_owned());
    c.call_stack.pop();

    for k in &provided {
        if let Some(key) = c.layout.key(k.name) {
            // A provided key only an expression reads has no type yet: it has the tick loop's.
            if c.layout.value_type(key) == ValueType::Any {
                let _ = c.layout.declare(k.name, k.ty);
            }
            if c.layout.value_type(key).accepts(k.ty) && k.ty.accepts(c.layout.value_type(key)) {
                c.writes.insert(key);
            } else {
                let at = c.key_origin.get(&key).copied().unwrap_or(At { file: 0, pos: Default::default() });
                c.push(set.diag(
                    at,
                    format!(
                        "`{}` is provided by the tick loop as {}, but used as {} here",
                        k.name,
                        k.ty,
                        c.layout.value_type(key)
                    ),
                ));
            }
        }
    }
    // Every key read somewhere must be written or initialised somewhere.
    let mut reported = HashSet::new();
    for (key, at) in std::mem::take(&mut c.reads) {
        if !c.writes.contains(&key) && !initialised.contains(&key) && reported.insert(key) {
            let name = c.layout.name(key).to_owned();
            let known: Vec<&str> = c.writes.iter().chain(&initialised).map(|k| c.layout.name(*k)).collect();
            let d = set
                .diag(at, format!("blackboard key `{name}` is read here but never written or initialised"));
            let d = match did_you_mean(&name, known) {
                Some(h) => d.with_help(h),
                None => d.with_help(format!("add `{name}: …` under `blackboard:`")),
            };
            c.push(d);
        }
    }
    // Type-check expressions now that every key has its type.
    for (e, at) in std::mem::take(&mut c.checks) {
        if let Err(msg) = e.trial(|k| c.layout.value_type(k)) {
            c.push(set.diag(at, msg));
        }
    }
    for slot in &mut c.leaves {
        slot.under_race = has_race_ancestor(&c.shape, slot.node);
    }
    match behavior {
        Some(behavior) if c.diags.is_empty() => Ok(Program {
            sources: set.sources.clone(),
            main: entry.to_owned(),
            behavior,
            shape: c.shape,
            leaves: c.leaves,
            layout: c.layout,
            initial,
        }),
        _ => Err(c.diags),
    }
}

fn has_race_ancestor(shape: &[ShapeNode], mut node: NodeId) -> bool {
    while let Some(p) = shape[node].parent {
        if matches!(shape[p].kind, ShapeKind::ParallelAll | ShapeKind::ParallelAny | ShapeKind::Race) {
            return true;
        }
        node = p;
    }
    false
}

impl Compiler<'_> {
    fn push(&mut self, d: Diagnostic) {
        if self.diags.len() < MAX_DIAGNOSTICS {
            self.diags.push(d);
        }
    }

    fn declare(&mut self, name: &str, ty: ValueType, at: At) -> Option<Key> {
        match self.layout.declare(name, ty) {
            Ok(key) => {
                self.key_origin.entry(key).or_insert(at);
                Some(key)
            }
            Err(existing) => {
                let origin = self.layout.key(name).and_then(|k| self.key_origin.get(&k)).copied();
                let whence = origin
                    .map(|o| {
                        format!(" (given that type at {}:{})", self.set.sources[o.file].path, o.pos.line)
                    })
                    .unwrap_or_default();
                self.push(self.set.diag(
                    at,
                    format!("blackboard key `{name}` is {existing}{whence}, but {ty} is used here"),
                ));
                None
            }
        }
    }

    fn new_node(
        &mut self,
        kind: ShapeKind,
        label: String,
        path: String,
        parent: Option<NodeId>,
        at: Option<At>,
    ) -> Option<NodeId> {
        let island = None;
        if self.shape.len() >= MAX_NODES {
            if !self.too_big {
                self.too_big = true;
                let at = at.unwrap_or(At { file: 0, pos: Default::default() });
                self.push(self.set.diag(at, format!("the compiled tree has more than {MAX_NODES} nodes (check `retry`/`repeat` counts and subtree use)")));
            }
            return None;
        }
        let id = self.shape.len();
        self.shape.push(ShapeNode { kind, label, path, parent, children: vec![], at, island });
        if let Some(p) = parent {
            self.shape[p].children.push(id);
        }
        Some(id)
    }

    #[allow(clippy::too_many_arguments)]
    fn add_leaf(
        &mut self,
        kind: &str,
        label: String,
        recipe: Recipe,
        writes: Vec<Key>,
        hidden: bool,
        path: String,
        parent: Option<NodeId>,
        at: Option<At>,
    ) -> Option<Behavior<LeafId>> {
        let id = LeafId(self.leaves.len() as u32);
        let node = self.new_node(ShapeKind::Leaf(id), label, path, parent, at)?;
        let stateless = hidden && matches!(recipe, Recipe::Constant(_));
        self.leaves.push(LeafSlot {
            kind: kind.to_owned(),
            node,
            recipe,
            writes,
            hidden,
            under_race: false,
            stateless,
        });
        Some(Behavior::Action(id))
    }

    fn hidden(&mut self, kind: &str, recipe: Recipe, parent: NodeId) -> Option<Behavior<LeafId>> {
        let path = format!("{}/{kind}", self.shape[parent].path);
        self.add_leaf(kind, kind.to_owned(), recipe, vec![], true, path, Some(parent), None)
    }

    fn def_body(
        &mut self,
        def: &ast::TreeDef,
        scope: &Scope,
        parent: Option<NodeId>,
        path: String,
    ) -> Option<Behavior<LeafId>> {
        self.node(&def.body, scope, parent, path)
    }

    /// Children with their path segments (name or kind; repeats get `#2`, `#3`, …).
    fn children(
        &mut self,
        children: &[ast::Node],
        scope: &Scope,
        parent: NodeId,
    ) -> Option<Vec<Behavior<LeafId>>> {
        let base = self.shape[parent].path.clone();
        let parents = vec![parent; children.len()];
        self.children_under(children, scope, &parents, &base)
    }

    /// Children, each under its own shape parent, with segments deduplicated across all of them.
    fn children_under(
        &mut self,
        children: &[ast::Node],
        scope: &Scope,
        parents: &[NodeId],
        base: &str,
    ) -> Option<Vec<Behavior<LeafId>>> {
        let mut counts: HashMap<String, usize> = HashMap::new();
        let mut out = Vec::with_capacity(children.len());
        let mut ok = true;
        for (child, &parent) in children.iter().zip(parents) {
            let seg = segment(child);
            let n = counts.entry(seg.clone()).or_insert(0);
            *n += 1;
            let seg = if *n == 1 { seg } else { format!("{seg}#{n}") };
            match self.node(child, scope, Some(parent), format!("{base}/{seg}")) {
                Some(b) => out.push(b),
                None => ok = false,
            }
        }
        ok.then_some(out)
    }

    /// `reactive_sequence` / `reactive_fallback`: bonsai's memoryless composite over children
    /// that keep their state across ticks (see the module doc).
    fn reactive(
        &mut self,
        select: bool,
        n: &ast::Node,
        children: &[ast::Node],
        scope: &Scope,
        parent: Option<NodeId>,
        path: String,
    ) -> Option<Behavior<LeafId>> {
        let kind = if select {
            ShapeKind::Fallback { reactive: true }
        } else {
            ShapeKind::Sequence { reactive: true }
        };
        let id = self.composite(kind, n.kind.keyword(), n, path, parent)?;
        let base = self.shape[id].path.clone();
        let mut counts: HashMap<String, usize> = HashMap::new();
        let mut kids = Vec::with_capacity(children.len());
        let mut ok = true;
        for child in children {
            let seg = segment(child);
            let k = counts.entry(seg.clone()).or_insert(0);
            *k += 1;
            let seg = if *k == 1 { seg } else { format!("{seg}#{k}") };
            let root = self.shape.len();
            match self.node(child, scope, Some(id), format!("{base}/{seg}")) {
                Some(b) if is_stateless(&b) => kids.push(b),
                Some(b) => kids.push(self.island(b, root)),
                None => ok = false,
            }
        }
        if !ok {
            return None;
        }
        let b = if select { Behavior::Select(kids) } else { Behavior::Sequence(kids) };
        Some(b.memory(false))
    }

    /// Wrap the compiled subtree `b` (whose shape root is `root`) into an island: a hidden leaf
    /// that runs `b` as a bonsai tree of its own, so that a memoryless parent cannot rebuild it.
    fn island(&mut self, b: Behavior<LeafId>, root: NodeId) -> Behavior<LeafId> {
        let id = LeafId(self.leaves.len() as u32);
        self.leaves.push(LeafSlot {
            kind: format!("island:{}", self.shape[root].label),
            node: root,
            recipe: Recipe::Island(Arc::new(b)),
            writes: vec![],
            hidden: true,
            under_race: false,
            stateless: false,
        });
        self.shape[root].island = Some(id);
        Behavior::Action(id)
    }

    fn composite(
        &mut self,
        kind: ShapeKind,
        word: &str,
        n: &ast::Node,
        path: String,
        parent: Option<NodeId>,
    ) -> Option<NodeId> {
        self.new_node(kind, word.to_owned(), path, parent, Some(n.at))
    }

    fn node(
        &mut self,
        n: &ast::Node,
        scope: &Scope,
        parent: Option<NodeId>,
        path: String,
    ) -> Option<Behavior<LeafId>> {
        match &n.kind {
            NodeKind::Sequence { reactive: true, children } => {
                self.reactive(false, n, children, scope, parent, path)
            }
            NodeKind::Fallback { reactive: true, children } => {
                self.reactive(true, n, children, scope, parent, path)
            }
            NodeKind::Sequence { reactive: false, children } => {
                let id = self.composite(
                    ShapeKind::Sequence { reactive: false },
                    n.kind.keyword(),
                    n,
                    path,
                    parent,
                )?;
                Some(Behavior::Sequence(self.children(children, scope, id)?))
            }
            NodeKind::Fallback { reactive: false, children } => {
                let id = self.composite(
                    ShapeKind::Fallback { reactive: false },
                    n.kind.keyword(),
                    n,
                    path,
                    parent,
                )?;
                Some(Behavior::Select(self.children(children, scope, id)?))
            }
            NodeKind::Parallel { policy, children } => {
                let (kind, label) = match policy {
                    Policy::All => (ShapeKind::ParallelAll, "parallel (all)"),
                    Policy::Any => (ShapeKind::ParallelAny, "parallel (any)"),
                };
                let id = self.composite(kind, label, n, path, parent)?;
                let kids = self.children(children, scope, id)?;
                Some(match policy {
                    Policy::All => Behavior::WhenAll(kids),
                    Policy::Any => Behavior::WhenAny(kids),
                })
            }
            NodeKind::If { condition, then, otherwise } => {
                let id = self.composite(ShapeKind::If, "if", n, path.clone(), parent)?;
                let c = self.node(condition, scope, Some(id), format!("{path}/{}", segment(condition)));
                let t = self.node(then, scope, Some(id), format!("{path}/then"));
                let e = match otherwise {
                    Some(e) => self.node(e, scope, Some(id), format!("{path}/else")),
                    None => self.hidden("else", Recipe::Constant(Status::Failure), id),
                };
                Some(Behavior::If(Box::new(c?), Box::new(t?), Box::new(e?)))
            }
            NodeKind::While { condition, body } => {
                let id = self.composite(ShapeKind::While, "while", n, path.clone(), parent)?;
                let guard = self.guard(condition, scope, id, format!("{path}/{}", segment(condition)));
                let mut kids = self.children(body, scope, id);
                if let Some(k) = kids.as_mut() {
                    k.push(self.hidden("yield", Recipe::Yield, id)?);
                }
                Some(Behavior::While(Box::new(guard?), kids?))
            }
            NodeKind::Invert(child) | NodeKind::ForceSuccess(child) | NodeKind::ForceFailure(child) => {
                let kind = match n.kind {
                    NodeKind::Invert(_) => ShapeKind::Invert,
                    NodeKind::ForceSuccess(_) => ShapeKind::ForceSuccess,
                    _ => ShapeKind::ForceFailure,
                };
                let id = self.composite(kind, n.kind.keyword(), n, path.clone(), parent)?;
                let c = Box::new(self.node(child, scope, Some(id), format!("{path}/{}", segment(child)))?);
                Some(match kind {
                    ShapeKind::Invert => Behavior::Invert(c),
                    ShapeKind::ForceSuccess => Behavior::AlwaysSucceed(c),
                    _ => Behavior::Invert(Box::new(Behavior::AlwaysSucceed(c))),
                })
            }
            NodeKind::Timeout { seconds, child } => {
                let id = self.new_node(
                    ShapeKind::Race,
                    format!("timeout {seconds} s"),
                    path.clone(),
                    parent,
                    Some(n.at),
                )?;
                let c = self.node(child, scope, Some(id), format!("{path}/{}", segment(child)));
                let d = self.hidden("deadline", Recipe::Deadline(*seconds), id);
                Some(Behavior::Race(vec![c?, d?]))
            }
            NodeKind::Retry { attempts, child } => {
                let id = self.new_node(
                    ShapeKind::Fallback { reactive: false },
                    format!("retry ×{attempts}"),
                    path,
                    parent,
                    Some(n.at),
                )?;
                let copies = vec![(**child).clone(); *attempts as usize];
                Some(Behavior::Select(self.children(&copies, scope, id)?))
            }
            NodeKind::Repeat { times: Some(times), child } => {
                let id = self.new_node(
                    ShapeKind::Sequence { reactive: false },
                    format!("repeat ×{times}"),
                    path,
                    parent,
                    Some(n.at),
                )?;
                let copies = vec![(**child).clone(); *times as usize];
                Some(Behavior::Sequence(self.children(&copies, scope, id)?))
            }
            NodeKind::Repeat { times: None, child } => {
                let id = self.new_node(
                    ShapeKind::While,
                    "repeat forever".into(),
                    path.clone(),
                    parent,
                    Some(n.at),
                )?;
                let always = self.hidden("forever", Recipe::Constant(Status::Running), id)?;
                let c = self.node(child, scope, Some(id), format!("{path}/{}", segment(child)))?;
                let y = self.hidden("yield", Recipe::Yield, id)?;
                Some(Behavior::While(Box::new(always), vec![c, y]))
            }
            NodeKind::Wait { seconds } => {
                let args = vec![NamedArg { name: "seconds".into(), value: seconds.clone(), at: n.at }];
                self.registered(Role::Action, "wait", &args, scope, parent, path, n.at)
            }
            NodeKind::WaitForever => self.add_leaf(
                "wait",
                "wait forever".into(),
                Recipe::Constant(Status::Running),
                vec![],
                false,
                path,
                parent,
                Some(n.at),
            ),
            NodeKind::Leaf { role, leaf, args } => {
                self.registered(*role, leaf, args, scope, parent, path, n.at)
            }
            NodeKind::Check { expr } => {
                let recipe = self.check(expr, scope, n.at)?;
                self.add_leaf(
                    "check",
                    format!("check {expr}"),
                    recipe,
                    vec![],
                    false,
                    path,
                    parent,
                    Some(n.at),
                )
            }
            NodeKind::Subtree { tree, args } => self.subtree(tree, args, scope, parent, path, n.at),
        }
    }

    /// The condition of a `while`, as a guard leaf.
    fn guard(
        &mut self,
        cond: &ast::Node,
        scope: &Scope,
        parent: NodeId,
        path: String,
    ) -> Option<Behavior<LeafId>> {
        let inner =
            match &cond.kind {
                NodeKind::Check { .. } | NodeKind::Leaf { role: Role::Condition, .. } => {
                    self.node(cond, scope, Some(parent), path)?
                }
                _ => {
                    self.push(self.set.diag(
                        cond.at,
                        "the condition of `while` must be an expression or a `condition:` leaf",
                    ));
                    return None;
                }
            };
        let Behavior::Action(id) = inner else { return None };
        let slot = &mut self.leaves[id.0 as usize];
        slot.recipe = Recipe::Guard(Box::new(slot.recipe.clone()));
        Some(inner)
    }

    fn check(&mut self, text: &str, scope: &Scope, at: At) -> Option<Recipe> {
        let (tree, names) = match expr::parse(text) {
            Ok(x) => x,
            Err(e) => {
                self.push(self.set.diag(at, e));
                return None;
            }
        };
        let mut vars = Vec::with_capacity(names.len());
        for name in names {
            let src = match scope.resolve(&name) {
                Binding::Literal(v) => VarSource::Const(v),
                Binding::Key(k) => {
                    let key = self.declare(&k, ValueType::Any, at)?;
                    self.reads.push((key, at));
                    VarSource::Key(key)
                }
            };
            vars.push((name, src));
        }
        let e = Arc::new(Expr::new(text, tree, vars));
        self.checks.push((e.clone(), at));
        Some(Recipe::Check(e))
    }

    #[allow(clippy::too_many_arguments)]
    fn registered(
        &mut self,
        role: Role,
        name: &str,
        args: &[NamedArg],
        scope: &Scope,
        parent: Option<NodeId>,
        path: String,
        at: At,
    ) -> Option<Behavior<LeafId>> {
        let registry = self.registry;
        let Some(spec) = registry.get(name) else {
            let kind = match role {
                Role::Action => LeafKind::Action,
                Role::Condition => LeafKind::Condition,
            };
            let d = self.set.diag(at, format!("unknown {} `{name}`", kind.as_str()));
            let all: Vec<&str> = registry.specs().map(|s| s.name).collect();
            let d = match did_you_mean(name, all) {
                Some(h) => d.with_help(h),
                None => d.with_help("`sparta leaves` lists them all"),
            };
            self.push(d);
            return None;
        };
        let expected = match role {
            Role::Action => LeafKind::Action,
            Role::Condition => LeafKind::Condition,
        };
        if spec.kind != expected {
            self.push(self.set.diag(
                at,
                format!(
                    "`{name}` is {} {}, so write `{}: {name}`",
                    if spec.kind == LeafKind::Action { "an" } else { "a" },
                    spec.kind.as_str(),
                    spec.kind.as_str()
                ),
            ));
            return None;
        }
        let mut ok = true;
        let mut built = Args::new();
        let mut writes = vec![];
        let mut label = name.to_owned();
        for a in args {
            if spec.param(&a.name).is_none() {
                let d = if spec.params.is_empty() {
                    self.set.diag(a.at, format!("`{name}` takes no parameters, but `{}` is given", a.name))
                } else {
                    let d = self.set.diag(a.at, format!("`{name}` has no parameter `{}`", a.name));
                    match did_you_mean(&a.name, spec.params.iter().map(|p| p.name)) {
                        Some(h) => d.with_help(h),
                        None => d.with_help(format!(
                            "its parameters: {}",
                            spec.params.iter().map(|p| p.name).collect::<Vec<_>>().join(", ")
                        )),
                    }
                };
                self.push(d);
                ok = false;
            }
        }
        for p in spec.params {
            let given = args.iter().find(|a| a.name == p.name);
            let (value, at) = match (given, p.default) {
                (Some(a), _) => (a.value.clone(), a.at),
                (None, Some(d)) => (Arg::Literal(d.to_value()), at),
                (None, None) => {
                    let unit = if p.unit.is_empty() { String::new() } else { format!(", {}", p.unit) };
                    self.push(self.set.diag(
                        at,
                        format!("`{name}` needs parameter `{}` ({}{unit}: {})", p.name, p.ty, p.doc),
                    ));
                    ok = false;
                    continue;
                }
            };
            if given.is_some() {
                label.push_str(&format!(" {}={}", p.name, show_arg(&value)));
            }
            match p.dir {
                ParamDir::In => {
                    let resolved = match &value {
                        Arg::Literal(v) => Binding::Literal(v.clone()),
                        Arg::Ref(r) => scope.resolve(r),
                    };
                    match resolved {
                        Binding::Literal(v) => {
                            if !p.ty.accepts(v.value_type()) {
                                let unit =
                                    if p.unit.is_empty() { String::new() } else { format!(" ({})", p.unit) };
                                self.push(self.set.diag(
                                    at,
                                    format!(
                                        "`{}` of `{name}` is {}{unit}, but {} is given",
                                        p.name,
                                        p.ty,
                                        v.value_type()
                                    ),
                                ));
                                ok = false;
                                continue;
                            }
                            let v = match (p.ty, v) {
                                (ValueType::Float, Value::Int(i)) => Value::Float(i as f64),
                                (_, v) => v,
                            };
                            built = built.with_input(p.name, Input::Literal(v));
                        }
                        Binding::Key(k) => match self.declare(&k, p.ty, at) {
                            Some(key) => {
                                self.reads.push((key, at));
                                built = built.with_input(p.name, Input::Key(key));
                            }
                            None => ok = false,
                        },
                    }
                }
                ParamDir::Out => {
                    let target = match &value {
                        Arg::Ref(r) => Some(scope.resolve(r)),
                        Arg::Literal(Value::Text(t)) if super::syntax::is_ident(t) => Some(scope.resolve(t)),
                        _ => None,
                    };
                    match target {
                        Some(Binding::Key(k)) => match self.declare(&k, p.ty, at) {
                            Some(key) => {
                                self.writes.insert(key);
                                writes.push(key);
                                built = built.with_output(p.name, key);
                            }
                            None => ok = false,
                        },
                        Some(Binding::Literal(_)) => {
                            self.push(self.set.diag(at, format!("`{}` of `{name}` must name a blackboard key to write, but it is bound to a constant here", p.name)));
                            ok = false;
                        }
                        None => {
                            self.push(self.set.diag(
                                at,
                                format!(
                                    "`{}` of `{name}` names the blackboard key it writes (e.g. `{}: my_key`)",
                                    p.name, p.name
                                ),
                            ));
                            ok = false;
                        }
                    }
                }
            }
        }
        for k in spec.reads {
            match self.declare(k.name, k.ty, at) {
                Some(key) => {
                    self.reads.push((key, at));
                    built = built.with_fixed_key(k.name, key);
                }
                None => ok = false,
            }
        }
        for k in spec.writes {
            match self.declare(k.name, k.ty, at) {
                Some(key) => {
                    self.writes.insert(key);
                    writes.push(key);
                    built = built.with_fixed_key(k.name, key);
                }
                None => ok = false,
            }
        }
        if !ok {
            return None;
        }
        let recipe = Recipe::Registered { factory: spec.factory, args: built };
        // Build once now so that a leaf refusing its arguments is a load-time error.
        if let Err(e) = recipe.build() {
            self.push(self.set.diag(at, format!("`{name}`: {e}")));
            return None;
        }
        self.add_leaf(name, label, recipe, writes, false, path, parent, Some(at))
    }

    fn subtree(
        &mut self,
        tree: &str,
        args: &[NamedArg],
        scope: &Scope,
        parent: Option<NodeId>,
        path: String,
        at: At,
    ) -> Option<Behavior<LeafId>> {
        let set = self.set;
        let Some(def) = set.tree(tree) else {
            let d = set.diag(at, format!("unknown subtree `{tree}`"));
            let d = match did_you_mean(tree, set.tree_names()) {
                Some(h) => d.with_help(h),
                None => d.with_help(format!("defined trees: {}", set.tree_names().join(", "))),
            };
            self.push(d);
            return None;
        };
        if self.call_stack.iter().any(|t| t == tree) {
            let mut cycle = self.call_stack.clone();
            cycle.push(tree.to_owned());
            let start = cycle.iter().position(|t| t == tree).unwrap_or(0);
            self.push(set.diag(at, format!("subtree cycle: {}", cycle[start..].join(" → "))));
            return None;
        }
        if self.call_stack.len() >= MAX_SUBTREE_DEPTH {
            self.push(set.diag(at, format!("subtrees nest deeper than {MAX_SUBTREE_DEPTH} levels")));
            return None;
        }
        let mut inner = Scope::default();
        let mut ok = true;
        for a in args {
            if !def.params.iter().any(|(p, _, _)| *p == a.name) {
                let d = set.diag(a.at, format!("subtree `{tree}` has no parameter `{}`", a.name));
                let d = match did_you_mean(&a.name, def.params.iter().map(|p| p.0.as_str())) {
                    Some(h) => d.with_help(h),
                    None if def.params.is_empty() => d.with_help(format!("`{tree}` declares no `params`")),
                    None => d,
                };
                self.push(d);
                ok = false;
            }
        }
        for (p, default, _) in &def.params {
            let value = match (args.iter().find(|a| a.name == *p), default) {
                // A caller's value is resolved in the caller's scope…
                (Some(a), _) => match &a.value {
                    Arg::Literal(v) => Binding::Literal(v.clone()),
                    Arg::Ref(r) => scope.resolve(r),
                },
                // …a default in the global scope.
                (None, Some(Arg::Literal(v))) => Binding::Literal(v.clone()),
                (None, Some(Arg::Ref(r))) => Binding::Key(r.clone()),
                (None, None) => {
                    self.push(set.diag(at, format!("subtree `{tree}` needs parameter `{p}`")));
                    ok = false;
                    continue;
                }
            };
            inner.bindings.insert(p.clone(), value);
        }
        if !ok {
            return None;
        }
        self.call_stack.push(tree.to_owned());
        let b = self.def_body(def, &inner, parent, path);
        self.call_stack.pop();
        b
    }
}

/// Whether a compiled subtree keeps no state of its own across ticks (a leaf, a reactive
/// composite, or inversions of those), so a memoryless parent may rebuild it freely.
fn is_stateless(b: &Behavior<LeafId>) -> bool {
    match b {
        Behavior::Action(_) => true,
        Behavior::Invert(c) | Behavior::AlwaysSucceed(c) => is_stateless(c),
        Behavior::MemorylessSequence(_) | Behavior::MemorylessSelector(_) => true,
        _ => false,
    }
}

/// The default path segment of a node: its name, else its leaf, subtree or kind.
fn segment(n: &ast::Node) -> String {
    if let Some(name) = &n.name {
        return name.clone();
    }
    match &n.kind {
        NodeKind::Leaf { leaf, .. } => leaf.clone(),
        NodeKind::Subtree { tree, .. } => tree.clone(),
        other => other.keyword().to_owned(),
    }
}

fn show_arg(a: &Arg) -> String {
    match a {
        Arg::Literal(v) => v.to_string(),
        Arg::Ref(r) => format!("{{{r}}}"),
    }
}
