//! Leaves the compiler inserts to build the tree format's semantics on bonsai-bt.

use sparta_behaviors::{Leaf, Status, TickCtx};

/// Always returns its status.
pub struct Constant(pub Status);

impl Leaf for Constant {
    #[inline]
    fn tick(&mut self, _ctx: &mut TickCtx<'_>) -> Status {
        self.0
    }

    fn constant(&self) -> Option<Status> {
        Some(self.0)
    }
}

/// A condition turned into a `while` guard: runs while the condition holds, succeeds when it
/// stops holding.
pub struct Guard(pub Box<dyn Leaf>);

impl Leaf for Guard {
    fn tick(&mut self, ctx: &mut TickCtx<'_>) -> Status {
        match self.0.tick(ctx) {
            Status::Success | Status::Running => Status::Running,
            Status::Failure => Status::Success,
        }
    }

    fn halt(&mut self, robot: Option<&mut dyn sparta_drivers::Robot>) {
        self.0.halt(robot);
    }
}

/// Returns running on its first tick and success on the next: placed at the end of a `while`
/// body so that one iteration takes at least one tick (bonsai would otherwise loop forever inside
/// one tick when the body succeeds at once — bonsai issue #49).
#[derive(Default)]
pub struct Yield;

impl Leaf for Yield {
    fn tick(&mut self, ctx: &mut TickCtx<'_>) -> Status {
        if ctx.resumed { Status::Success } else { Status::Running }
    }
}

/// Runs for `seconds` of mission time after its first tick, then fails: raced against a child,
/// it is a timeout that keeps counting under reactive parents.
pub struct Deadline {
    seconds: f64,
    elapsed: f64,
}

impl Deadline {
    /// A deadline `seconds` after the first tick.
    pub fn new(seconds: f64) -> Self {
        Self { seconds, elapsed: 0.0 }
    }
}

impl Leaf for Deadline {
    fn tick(&mut self, ctx: &mut TickCtx<'_>) -> Status {
        self.elapsed = if ctx.resumed { self.elapsed + ctx.dt } else { 0.0 };
        if self.elapsed >= self.seconds - sparta_behaviors::leaf::TIME_EPSILON {
            self.elapsed = 0.0;
            ctx.say(format!("timed out after {} s", self.seconds));
            Status::Failure
        } else {
            Status::Running
        }
    }

    fn halt(&mut self, _robot: Option<&mut dyn sparta_drivers::Robot>) {
        self.elapsed = 0.0;
    }
}
