//! `next_leg`: a mission's legs (SPEC §5). A world's mission goes to each of its `via` landmarks
//! in turn and then to its goal landmark; the tick loop publishes the leg under way as
//! `leg_pose`, `leg_distance_m` and `last_leg`, and `calibrate` looks for that leg's landmark.

use crate::leaf::{Leaf, LeafKind, LeafSpec, TickCtx};
use crate::status::Status;

pub fn specs() -> Vec<LeafSpec> {
    vec![LeafSpec {
        name: "next_leg",
        kind: LeafKind::Action,
        doc: "Ends the mission leg under way and starts the next (to the next `via` landmark, or \
              the goal landmark after the last): `leg_pose`, `leg_distance_m`, `last_leg` and \
              `calibrate`'s default landmark follow from the next tick. Fails, saying so, on the \
              last leg or without a mission.",
        params: &[],
        reads: &[],
        writes: &[],
        factory: |_| Ok(Box::new(NextLeg)),
    }]
}

struct NextLeg;

impl Leaf for NextLeg {
    fn tick(&mut self, ctx: &mut TickCtx<'_>) -> Status {
        let legs = ctx.shared.prior.as_ref().map_or(0, |p| p.legs.len());
        if legs == 0 {
            ctx.say("the world has no mission, so no legs");
            return Status::Failure;
        }
        if ctx.shared.on_last_leg() {
            ctx.say(format!("leg {legs} of {legs} is the last"));
            return Status::Failure;
        }
        ctx.shared.leg += 1;
        if let Some(leg) = ctx.shared.current_leg() {
            let text = format!("leg {} of {legs}: to landmark {}", ctx.shared.leg + 1, leg.landmark);
            ctx.say(text);
        }
        Status::Success
    }
}
