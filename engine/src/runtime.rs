//! The tick loop: one tick of the tree is one Sensing-Integration-Decision cycle.
//!
//! A [`Mission`] owns a fresh instance of every leaf of a [`Program`], the blackboard and the
//! bonsai-bt state. Each [`Mission::tick`] runs bonsai once and records a [`Trace`]: which leaves
//! ran, in order, with their statuses and notes, and which were halted.
//!
//! **Halting.** bonsai-bt has no halt (bonsai #40), so the engine closes the gap. After every
//! tick, a leaf that returned `Running` is halted — its `halt()` called exactly once, before it
//! is ticked again — when
//! 1. it was running at the previous tick and was not ticked at this one (a reactive parent
//!    switched branch, a `while` condition turned false, a sequence was re-entered elsewhere), or
//! 2. it ran at this tick but a `parallel` or `timeout` above it finished at this tick (the other
//!    branch won, or the deadline passed), or
//! 3. the whole tree finished at this tick, or the mission was stopped ([`Mission::halt_all`]).
//!
//! A halted leaf starts afresh the next time it is ticked (`TickCtx::resumed` is `false`).

use std::sync::Arc;

use bonsai_bt::{BT, Event, UpdateArgs};
use sparta_behaviors::{Blackboard, Leaf, Status, TickCtx};

use crate::tree::{LeafId, Program, Recipe, ShapeKind};

/// What happened during one tick.
#[derive(Debug, Clone, Default)]
pub struct Trace {
    /// Tick number, from 1.
    pub tick: u64,
    /// Seconds since the previous tick.
    pub dt: f64,
    /// Mission time at this tick.
    pub now: f64,
    /// Leaves in the order they were ticked, with what they returned.
    pub ticked: Vec<(LeafId, Status)>,
    /// Leaves halted at the end of this tick.
    pub halted: Vec<LeafId>,
    /// Notes leaves left (reasons for failures, log lines).
    pub notes: Vec<(LeafId, String)>,
    /// The root's status.
    pub status: Option<Status>,
}

/// What stands behind a leaf id: a leaf, or an island's own bonsai tree (taken out while it
/// ticks, so that its leaves — elsewhere in the table — can be ticked).
enum Body {
    Leaf(Box<dyn Leaf>),
    /// A leaf that declared itself constant ([`Leaf::constant`]): answered without a call.
    Constant(Status),
    Island(Option<Box<BT<LeafId, ()>>>),
}

impl Body {
    fn leaf(leaf: Box<dyn Leaf>) -> Self {
        match leaf.constant() {
            Some(s) => Body::Constant(s),
            None => Body::Leaf(leaf),
        }
    }
}

struct LeafState {
    body: Body,
    /// `tick << 2 | code`: the tick at which the leaf was last ticked and what it returned then
    /// (`code` 1 success, 2 failure, 3 running; 0 once halted). One word, so the hot path makes
    /// one store.
    mark: u64,
}

const RUNNING_CODE: u64 = 3;

#[inline]
fn code(status: Status) -> u64 {
    match status {
        Status::Success => 1,
        Status::Failure => 2,
        Status::Running => RUNNING_CODE,
    }
}

impl LeafState {
    /// Returned running at its last tick and was not halted since.
    #[inline]
    fn running(&self) -> bool {
        self.mark & 3 == RUNNING_CODE
    }

    #[inline]
    fn stamp(&self) -> u64 {
        self.mark >> 2
    }

    /// Whether it finished (succeeded or failed) at tick `tick`.
    fn finished_at(&self, tick: u64) -> bool {
        self.stamp() == tick && matches!(self.mark & 3, 1 | 2)
    }
}

/// A running instance of a program.
pub struct Mission {
    program: Arc<Program>,
    bt: BT<LeafId, ()>,
    leaves: Vec<LeafState>,
    bb: Blackboard,
    tick_no: u64,
    now: f64,
    trace: Trace,
    running: Vec<LeafId>,
    /// Leaves that returned running during the current tick (filled by the tick callback).
    ran_running: Vec<LeafId>,
    /// The note slot leaves write through `TickCtx::say`.
    note: Option<String>,
    /// Scans and maps shared by the sensing and mapping leaves.
    shared: sparta_behaviors::Shared,
    finished: Option<Status>,
}

impl Mission {
    /// A fresh mission: new leaf instances, the initial blackboard, nothing ticked.
    pub fn new(program: Arc<Program>) -> Result<Self, String> {
        Self::with_leaves(program, |_, _| None)
    }

    /// A fresh mission where `substitute(id, slot)` may replace any leaf (tests).
    pub fn with_leaves(
        program: Arc<Program>,
        mut substitute: impl FnMut(LeafId, &crate::tree::LeafSlot) -> Option<Box<dyn Leaf>>,
    ) -> Result<Self, String> {
        let mut leaves = Vec::with_capacity(program.leaves.len());
        for (i, slot) in program.leaves.iter().enumerate() {
            let id = LeafId(i as u32);
            let body = match (&slot.recipe, substitute(id, slot)) {
                (_, Some(l)) => Body::leaf(l),
                (Recipe::Island(b), None) => Body::Island(Some(Box::new(BT::new((**b).clone(), ())))),
                (r, None) => {
                    Body::leaf(r.build().map_err(|e| format!("{}: {e}", program.leaf_node(id).path))?)
                }
            };
            leaves.push(LeafState { body, mark: 0 });
        }
        let mut bb = Blackboard::new(program.layout.clone());
        for (k, v) in &program.initial {
            bb.set(*k, v.clone());
        }
        let bt = BT::new(program.behavior.clone(), ());
        Ok(Self {
            program,
            bt,
            leaves,
            bb,
            tick_no: 0,
            now: 0.0,
            trace: Trace::default(),
            running: vec![],
            ran_running: vec![],
            note: None,
            shared: Default::default(),
            finished: None,
        })
    }

    /// The program this mission runs.
    pub fn program(&self) -> &Arc<Program> {
        &self.program
    }

    /// The blackboard.
    pub fn blackboard(&self) -> &Blackboard {
        &self.bb
    }

    /// The blackboard, for drivers that publish readings into it between ticks.
    pub fn blackboard_mut(&mut self) -> &mut Blackboard {
        &mut self.bb
    }

    /// Scans and maps the leaves built.
    pub fn shared(&self) -> &sparta_behaviors::Shared {
        &self.shared
    }

    /// Shared state, for whoever starts the mission to hand it the prior map.
    pub fn shared_mut(&mut self) -> &mut sparta_behaviors::Shared {
        &mut self.shared
    }

    /// The last tick's trace.
    pub fn trace(&self) -> &Trace {
        &self.trace
    }

    /// Ticks done so far.
    pub fn ticks(&self) -> u64 {
        self.tick_no
    }

    /// Mission time (sum of the `dt`s given).
    pub fn now(&self) -> f64 {
        self.now
    }

    /// The final status once the tree has finished.
    pub fn finished(&self) -> Option<Status> {
        self.finished
    }

    /// One SID cycle: `dt` seconds have passed since the previous tick. Returns the root's status;
    /// after the tree has finished, returns the final status without ticking again.
    pub fn tick(&mut self, dt: f64) -> Status {
        self.tick_on(dt, None)
    }

    /// [`Mission::tick`] with a robot the leaves can drive and sense with.
    pub fn tick_on(&mut self, dt: f64, mut robot: Option<&mut dyn sparta_drivers::Robot>) -> Status {
        if let Some(s) = self.finished {
            return s;
        }
        let dt = if dt.is_finite() && dt > 0.0 { dt } else { 0.0 };
        self.tick_no += 1;
        self.now += dt;
        let trace = &mut self.trace;
        trace.tick = self.tick_no;
        trace.dt = dt;
        trace.now = self.now;
        trace.ticked.clear();
        trace.halted.clear();
        trace.notes.clear();
        let event: Event = UpdateArgs { dt }.into();
        self.ran_running.clear();
        let mut env = Env {
            leaves: &mut self.leaves,
            ctx: TickCtx {
                bb: &mut self.bb,
                dt,
                now: self.now,
                resumed: false,
                note: &mut self.note,
                robot: reborrow(&mut robot),
                shared: &mut self.shared,
            },
            trace: &mut self.trace,
            ran_running: &mut self.ran_running,
            stamp: self.tick_no << 2,
            dt,
        };
        let result = self.bt.tick(&event, &mut |args, _: &mut ()| env.tick_leaf(*args.action));
        let status = match result {
            Some((bonsai_bt::Status::Success, _)) => Status::Success,
            Some((bonsai_bt::Status::Failure, _)) => Status::Failure,
            _ => Status::Running,
        };
        self.trace.status = Some(status);
        self.halt_abandoned(status, &mut robot);
        if status.is_done() {
            self.finished = Some(status);
        }
        status
    }

    fn halt_abandoned(&mut self, root: Status, robot: &mut Option<&mut dyn sparta_drivers::Robot>) {
        // Rule 1: running last tick, not ticked now.
        let prev = std::mem::take(&mut self.running);
        for id in prev {
            let s = &self.leaves[id.0 as usize];
            if s.running() && s.stamp() != self.tick_no {
                self.halt(id, reborrow(robot));
            }
        }
        // Rules 2 and 3: ran now, but something above it finished.
        let mut statuses: Option<Vec<Option<Status>>> = None;
        for i in 0..self.ran_running.len() {
            let id = self.ran_running[i];
            let s = &self.leaves[id.0 as usize];
            if !s.running() || self.running.contains(&id) {
                continue;
            }
            let slot = &self.program.leaves[id.0 as usize];
            if slot.stateless {
                continue;
            }
            let abandoned =
                root.is_done() || (slot.under_race && self.race_finished_above(slot.node, &mut statuses));
            if abandoned {
                self.halt(id, reborrow(robot));
            } else {
                self.running.push(id);
            }
        }
    }

    /// Whether a `parallel` or race (`timeout`, reactive node) above `node` finished at this tick.
    /// A race that ticked `node`'s branch finishes only through a later sibling; when those are
    /// leaves (a timeout's deadline; nothing after a reactive node's acting child) their own
    /// result says it, so the whole tree's statuses are derived only when really needed.
    fn race_finished_above(&self, mut node: usize, statuses: &mut Option<Vec<Option<Status>>>) -> bool {
        let shape = &self.program.shape;
        while let Some(p) = shape[node].parent {
            let finished = match shape[p].kind {
                ShapeKind::Race => {
                    let later = shape[p].children.iter().skip_while(|&&c| c != node).skip(1);
                    let mut any = false;
                    for &c in later {
                        any |= match shape[c].kind {
                            ShapeKind::Leaf(l) => self.leaves[l.0 as usize].finished_at(self.tick_no),
                            _ => self.statuses(statuses)[c].is_some_and(Status::is_done),
                        };
                    }
                    any
                }
                ShapeKind::ParallelAll | ShapeKind::ParallelAny => {
                    self.statuses(statuses)[p].is_some_and(Status::is_done)
                }
                _ => false,
            };
            if finished {
                return true;
            }
            node = p;
        }
        false
    }

    fn statuses<'s>(&self, cache: &'s mut Option<Vec<Option<Status>>>) -> &'s [Option<Status>] {
        cache.get_or_insert_with(|| node_statuses(&self.program, &self.trace))
    }

    fn halt(&mut self, id: LeafId, robot: Option<&mut dyn sparta_drivers::Robot>) {
        let s = &mut self.leaves[id.0 as usize];
        if s.running() {
            match &mut s.body {
                Body::Leaf(leaf) => leaf.halt(robot),
                Body::Constant(_) => {}
                // Its running leaves are halted by the same rules; the tree restarts when next ticked.
                Body::Island(_) => {}
            }
            s.mark &= !3;
            self.trace.halted.push(id);
        }
    }

    /// Stop the mission: halt every running leaf (link loss, bumper, user abort).
    pub fn halt_all(&mut self) {
        self.halt_all_on(None);
    }

    /// [`Mission::halt_all`], letting the halted leaves stop what they commanded on `robot`.
    pub fn halt_all_on(&mut self, mut robot: Option<&mut dyn sparta_drivers::Robot>) {
        self.trace.halted.clear();
        for id in std::mem::take(&mut self.running) {
            self.halt(id, reborrow(&mut robot));
        }
    }

    /// The status of every node of the program's shape at the last tick (`None`: not ticked).
    pub fn node_statuses(&self) -> Vec<Option<Status>> {
        node_statuses(&self.program, &self.trace)
    }
}

/// A shorter-lived handle on the same robot (the match is the coercion that shortens the trait
/// object's lifetime, which `as_deref_mut` alone does not do).
#[allow(clippy::needless_match)]
fn reborrow<'s>(
    robot: &'s mut Option<&mut dyn sparta_drivers::Robot>,
) -> Option<&'s mut dyn sparta_drivers::Robot> {
    match robot {
        Some(r) => Some(&mut **r),
        None => None,
    }
}

/// Everything one tick needs, borrowed from the mission.
struct Env<'a> {
    leaves: &'a mut [LeafState],
    ctx: TickCtx<'a>,
    trace: &'a mut Trace,
    ran_running: &'a mut Vec<LeafId>,
    /// `tick << 2`, the high bits of every mark made at this tick.
    stamp: u64,
    dt: f64,
}

impl Env<'_> {
    /// bonsai's action callback: tick leaf `id` and record what it did. Inlined into bonsai's
    /// loop; islands, which recurse, go through [`Env::island_leaf`], kept out of line.
    #[inline(always)]
    fn tick_leaf(&mut self, id: LeafId) -> (bonsai_bt::Status, f64) {
        let i = id.0 as usize;
        let state = &mut self.leaves[i];
        let resumed = state.running();
        let status = match &mut state.body {
            Body::Constant(s) => *s,
            Body::Leaf(leaf) => {
                self.ctx.resumed = resumed;
                let status = leaf.tick(&mut self.ctx);
                if self.ctx.note.is_some() {
                    self.trace.notes.push((id, self.ctx.note.take().unwrap_or_default()));
                }
                status
            }
            Body::Island(_) => self.island_leaf(i, resumed),
        };
        self.leaves[i].mark = self.stamp | code(status);
        self.trace.ticked.push((id, status));
        match status {
            Status::Running => {
                self.ran_running.push(id);
                bonsai_bt::RUNNING
            }
            Status::Success => (bonsai_bt::Status::Success, self.dt),
            Status::Failure => (bonsai_bt::Status::Failure, self.dt),
        }
    }

    /// Tick the island behind leaf `i`: take its tree out of the table (so that its leaves can be
    /// ticked), tick it, put it back.
    #[inline(never)]
    fn island_leaf(&mut self, i: usize, resumed: bool) -> Status {
        let Body::Island(slot) = &mut self.leaves[i].body else { unreachable!("leaf {i} is an island") };
        let mut tree = slot.take().unwrap_or_else(|| unreachable!("an island cannot contain itself"));
        let status = self.tick_island(&mut tree, resumed);
        self.leaves[i].body = Body::Island(Some(tree));
        status
    }

    /// Tick an island's tree; a fresh start (not resuming) begins it from scratch.
    fn tick_island(&mut self, tree: &mut BT<LeafId, ()>, resumed: bool) -> Status {
        if !resumed || tree.is_finished() {
            tree.reset_bt();
        }
        let event: Event = UpdateArgs { dt: self.dt }.into();
        match tree.tick(&event, &mut |args, _: &mut ()| self.tick_leaf(*args.action)) {
            Some((bonsai_bt::Status::Success, _)) => Status::Success,
            Some((bonsai_bt::Status::Failure, _)) => Status::Failure,
            Some((bonsai_bt::Status::Running, _)) => Status::Running,
            None => unreachable!("a finished island is reset before it is ticked"),
        }
    }
}

/// Statuses of every node at tick `tick_no`, derived bottom-up from the leaves' results with
/// each composite's rule (the shape is in preorder, so children have larger indices).
fn node_statuses(program: &Program, trace: &Trace) -> Vec<Option<Status>> {
    let n = program.shape.len();
    // Each leaf's last status at this tick, and its place in the tick order (from 1).
    let mut leaf_last: Vec<Option<(Status, u32)>> = vec![None; program.leaves.len()];
    for (i, (id, s)) in trace.ticked.iter().enumerate() {
        leaf_last[id.0 as usize] = Some((*s, i as u32 + 1));
    }
    let mut status: Vec<Option<Status>> = vec![None; n];
    let mut order: Vec<u32> = vec![0; n];
    for i in (0..n).rev() {
        let node = &program.shape[i];
        let kids = &node.children;
        let last = || kids.iter().filter(|&&c| status[c].is_some()).max_by_key(|&&c| order[c]).copied();
        let (s, o) = match node.kind {
            _ if node.island.is_some() || matches!(node.kind, ShapeKind::Leaf(_)) => {
                let id = match node.kind {
                    ShapeKind::Leaf(id) => id,
                    _ => node.island.unwrap_or(LeafId(0)),
                };
                match leaf_last[id.0 as usize] {
                    Some((s, o)) => (Some(s), o),
                    None => (None, 0),
                }
            }
            _ => {
                let o = kids.iter().map(|&c| order[c]).max().unwrap_or(0);
                let any = |want: Status| kids.iter().any(|&c| status[c] == Some(want));
                let ticked = kids.iter().any(|&c| status[c].is_some());
                let s = if !ticked {
                    None
                } else {
                    Some(match node.kind {
                        ShapeKind::Sequence { .. } | ShapeKind::Fallback { .. } | ShapeKind::If => {
                            last().and_then(|c| status[c]).unwrap_or(Status::Running)
                        }
                        ShapeKind::While => match status[kids[0]] {
                            Some(s) if s.is_done() => s,
                            _ => {
                                let body = kids[1..]
                                    .iter()
                                    .filter(|&&c| status[c].is_some())
                                    .max_by_key(|&&c| order[c]);
                                body.and_then(|&c| status[c]).unwrap_or(Status::Running)
                            }
                        },
                        ShapeKind::Invert => match status[kids[0]] {
                            Some(Status::Success) => Status::Failure,
                            Some(Status::Failure) => Status::Success,
                            _ => Status::Running,
                        },
                        ShapeKind::ForceSuccess => match status[kids[0]] {
                            Some(Status::Running) => Status::Running,
                            _ => Status::Success,
                        },
                        ShapeKind::ForceFailure => match status[kids[0]] {
                            Some(Status::Running) => Status::Running,
                            _ => Status::Failure,
                        },
                        ShapeKind::ParallelAll if any(Status::Failure) => Status::Failure,
                        ShapeKind::ParallelAny if any(Status::Success) => Status::Success,
                        ShapeKind::ParallelAll | ShapeKind::ParallelAny if any(Status::Running) => {
                            Status::Running
                        }
                        ShapeKind::ParallelAll => Status::Success,
                        ShapeKind::ParallelAny => Status::Failure,
                        ShapeKind::Race => kids
                            .iter()
                            .filter_map(|&c| status[c].filter(|s| s.is_done()).map(|s| (order[c], s)))
                            .min_by_key(|x| x.0)
                            .map(|x| x.1)
                            .unwrap_or(Status::Running),
                        ShapeKind::Leaf(_) => unreachable!(),
                    })
                };
                (s, o)
            }
        };
        status[i] = s;
        order[i] = o;
    }
    status
}
