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

use crate::tree::{LeafId, Program, ShapeKind};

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

struct LeafState {
    leaf: Box<dyn Leaf>,
    running: bool,
    stamp: u64,
    order: u32,
    last: Status,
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
            let leaf = match substitute(id, slot) {
                Some(l) => l,
                None => slot.recipe.build().map_err(|e| format!("{}: {e}", program.leaf_node(id).path))?,
            };
            leaves.push(LeafState { leaf, running: false, stamp: 0, order: 0, last: Status::Failure });
        }
        let mut bb = Blackboard::new(program.layout.clone());
        for (k, v) in &program.initial {
            bb.set(*k, v.clone());
        }
        let bt = BT::new(program.behavior.clone(), ());
        Ok(Self { program, bt, leaves, bb, tick_no: 0, now: 0.0, trace: Trace::default(), running: vec![], finished: None })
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
        let (leaves, bb, tick_no, now) = (&mut self.leaves, &mut self.bb, self.tick_no, self.now);
        let mut order = 0u32;
        let result = self.bt.tick(&event, &mut |args, _: &mut ()| {
            let id = *args.action;
            let state = &mut leaves[id.0 as usize];
            let mut ctx = TickCtx { bb: &mut *bb, dt, now, resumed: state.running, note: None };
            let status = state.leaf.tick(&mut ctx);
            if let Some(note) = ctx.note.take() {
                trace.notes.push((id, note));
            }
            order += 1;
            state.running = status == Status::Running;
            state.stamp = tick_no;
            state.order = order;
            state.last = status;
            trace.ticked.push((id, status));
            match status {
                Status::Running => bonsai_bt::RUNNING,
                Status::Success => (bonsai_bt::Status::Success, args.dt),
                Status::Failure => (bonsai_bt::Status::Failure, args.dt),
            }
        });
        let status = match result {
            Some((bonsai_bt::Status::Success, _)) => Status::Success,
            Some((bonsai_bt::Status::Failure, _)) => Status::Failure,
            _ => Status::Running,
        };
        self.trace.status = Some(status);
        self.halt_abandoned(status);
        if status.is_done() {
            self.finished = Some(status);
        }
        status
    }

    fn halt_abandoned(&mut self, root: Status) {
        // Rule 1: running last tick, not ticked now.
        let prev = std::mem::take(&mut self.running);
        for id in prev {
            let s = &self.leaves[id.0 as usize];
            if s.running && s.stamp != self.tick_no {
                self.halt(id);
            }
        }
        // Rules 2 and 3: ran now, but something above it finished.
        let mut statuses: Option<Vec<Option<Status>>> = None;
        for i in 0..self.trace.ticked.len() {
            let (id, _) = self.trace.ticked[i];
            let s = &self.leaves[id.0 as usize];
            if !s.running || self.running.contains(&id) {
                continue;
            }
            let abandoned = root.is_done() || {
                let slot = &self.program.leaves[id.0 as usize];
                slot.under_race && {
                    let st = statuses.get_or_insert_with(|| node_statuses(&self.program, &self.leaves, self.tick_no));
                    race_finished_above(&self.program, st, slot.node)
                }
            };
            if abandoned {
                self.halt(id);
            } else {
                self.running.push(id);
            }
        }
    }

    fn halt(&mut self, id: LeafId) {
        let s = &mut self.leaves[id.0 as usize];
        if s.running {
            s.leaf.halt();
            s.running = false;
            self.trace.halted.push(id);
        }
    }

    /// Stop the mission: halt every running leaf (link loss, bumper, user abort).
    pub fn halt_all(&mut self) {
        self.trace.halted.clear();
        for id in std::mem::take(&mut self.running) {
            self.halt(id);
        }
    }

    /// The status of every node of the program's shape at the last tick (`None`: not ticked).
    pub fn node_statuses(&self) -> Vec<Option<Status>> {
        node_statuses(&self.program, &self.leaves, self.tick_no)
    }
}

fn race_finished_above(program: &Program, statuses: &[Option<Status>], mut node: usize) -> bool {
    while let Some(p) = program.shape[node].parent {
        if matches!(program.shape[p].kind, ShapeKind::ParallelAll | ShapeKind::ParallelAny | ShapeKind::Race)
            && statuses[p].is_some_and(Status::is_done)
        {
            return true;
        }
        node = p;
    }
    false
}

/// Statuses of every node at tick `tick_no`, derived bottom-up from the leaves' results with
/// each composite's rule (the shape is in preorder, so children have larger indices).
fn node_statuses(program: &Program, leaves: &[LeafState], tick_no: u64) -> Vec<Option<Status>> {
    let n = program.shape.len();
    let mut status: Vec<Option<Status>> = vec![None; n];
    let mut order: Vec<u32> = vec![0; n];
    for i in (0..n).rev() {
        let node = &program.shape[i];
        let kids = &node.children;
        let last = || kids.iter().filter(|&&c| status[c].is_some()).max_by_key(|&&c| order[c]).copied();
        let (s, o) = match node.kind {
            ShapeKind::Leaf(id) => {
                let l = &leaves[id.0 as usize];
                if l.stamp == tick_no && tick_no > 0 { (Some(l.last), l.order) } else { (None, 0) }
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
                                let body = kids[1..].iter().filter(|&&c| status[c].is_some()).max_by_key(|&&c| order[c]);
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
                        ShapeKind::ParallelAll | ShapeKind::ParallelAny if any(Status::Running) => Status::Running,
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
