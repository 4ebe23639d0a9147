//! Generic leaves: constants, blackboard writes, counters, logging and waiting.

use crate::blackboard::{Key, Value, ValueType};
use crate::leaf::{Input, KeySpec, Leaf, LeafKind, LeafSpec, Literal, ParamDir, ParamSpec, TickCtx};
use crate::status::Status;

const NO_KEYS: &[KeySpec] = &[];

/// The specs of every core leaf.
pub fn specs() -> Vec<LeafSpec> {
    vec![
        LeafSpec {
            name: "succeed",
            kind: LeafKind::Action,
            doc: "Succeeds at once. A placeholder while a tree is being written.",
            params: &[],
            reads: NO_KEYS,
            writes: NO_KEYS,
            factory: |_| Ok(Box::new(Constant(Status::Success))),
        },
        LeafSpec {
            name: "fail",
            kind: LeafKind::Action,
            doc: "Fails at once.",
            params: &[],
            reads: NO_KEYS,
            writes: NO_KEYS,
            factory: |_| Ok(Box::new(Constant(Status::Failure))),
        },
        LeafSpec {
            name: "running",
            kind: LeafKind::Action,
            doc: "Runs until halted. Stands in for a long action.",
            params: &[],
            reads: NO_KEYS,
            writes: NO_KEYS,
            factory: |_| Ok(Box::new(Constant(Status::Running))),
        },
        LeafSpec {
            name: "always",
            kind: LeafKind::Condition,
            doc: "A condition that always holds. A placeholder while a tree is being written.",
            params: &[],
            reads: NO_KEYS,
            writes: NO_KEYS,
            factory: |_| Ok(Box::new(Constant(Status::Success))),
        },
        LeafSpec {
            name: "never",
            kind: LeafKind::Condition,
            doc: "A condition that never holds.",
            params: &[],
            reads: NO_KEYS,
            writes: NO_KEYS,
            factory: |_| Ok(Box::new(Constant(Status::Failure))),
        },
        LeafSpec {
            name: "is_true",
            kind: LeafKind::Condition,
            doc: "Holds when the boolean `value` (usually `{key}`) is true; fails when it is false or \
                  not set.",
            params: &[ParamSpec {
                name: "value",
                dir: ParamDir::In,
                ty: ValueType::Bool,
                unit: "",
                default: None,
                doc: "the flag to test",
            }],
            reads: NO_KEYS,
            writes: NO_KEYS,
            factory: |args| Ok(Box::new(IsTrue { value: args.input("value")? })),
        },
        LeafSpec {
            name: "set",
            kind: LeafKind::Action,
            doc: "Writes `value` to the blackboard key `key` and succeeds; fails if `value` is a \
                  reference to a key that is not set.",
            params: &[
                ParamSpec {
                    name: "key",
                    dir: ParamDir::Out,
                    ty: ValueType::Any,
                    unit: "",
                    default: None,
                    doc: "key to write",
                },
                ParamSpec {
                    name: "value",
                    dir: ParamDir::In,
                    ty: ValueType::Any,
                    unit: "",
                    default: None,
                    doc: "value to write (a constant or `{other_key}`)",
                },
            ],
            reads: NO_KEYS,
            writes: NO_KEYS,
            factory: |args| Ok(Box::new(Set { key: args.output("key")?, value: args.input("value")? })),
        },
        LeafSpec {
            name: "increment",
            kind: LeafKind::Action,
            doc: "Adds `by` to the integer at `key` (an unset key counts as 0) and succeeds.",
            params: &[
                ParamSpec {
                    name: "key",
                    dir: ParamDir::Out,
                    ty: ValueType::Int,
                    unit: "",
                    default: None,
                    doc: "counter to change",
                },
                ParamSpec {
                    name: "by",
                    dir: ParamDir::In,
                    ty: ValueType::Int,
                    unit: "",
                    default: Some(Literal::Int(1)),
                    doc: "amount to add",
                },
            ],
            reads: NO_KEYS,
            writes: NO_KEYS,
            factory: |args| Ok(Box::new(Increment { key: args.output("key")?, by: args.input("by")? })),
        },
        LeafSpec {
            name: "log",
            kind: LeafKind::Action,
            doc: "Puts `message` in the trace and succeeds.",
            params: &[ParamSpec {
                name: "message",
                dir: ParamDir::In,
                ty: ValueType::Text,
                unit: "",
                default: None,
                doc: "text for the trace",
            }],
            reads: NO_KEYS,
            writes: NO_KEYS,
            factory: |args| Ok(Box::new(Log { message: args.input("message")? })),
        },
        LeafSpec {
            name: "wait",
            kind: LeafKind::Action,
            doc: "Runs until `seconds` of mission time have passed since its first tick, then \
                  succeeds. Keeps its progress under reactive parents; halting resets it.",
            params: &[ParamSpec {
                name: "seconds",
                dir: ParamDir::In,
                ty: ValueType::Float,
                unit: "s",
                default: None,
                doc: "how long to wait",
            }],
            reads: NO_KEYS,
            writes: NO_KEYS,
            factory: |args| Ok(Box::new(Wait { seconds: args.input("seconds")?, elapsed: 0.0 })),
        },
    ]
}

struct Constant(Status);

impl Leaf for Constant {
    #[inline]
    fn tick(&mut self, _ctx: &mut TickCtx<'_>) -> Status {
        self.0
    }

    fn constant(&self) -> Option<Status> {
        Some(self.0)
    }
}

struct IsTrue {
    value: Input,
}

impl Leaf for IsTrue {
    fn tick(&mut self, ctx: &mut TickCtx<'_>) -> Status {
        match self.value.get(ctx.bb) {
            Some(Value::Bool(true)) => Status::Success,
            Some(_) => Status::Failure,
            None => {
                ctx.say("`value` names a blackboard key that is not set");
                Status::Failure
            }
        }
    }
}

struct Set {
    key: Key,
    value: Input,
}

impl Leaf for Set {
    fn tick(&mut self, ctx: &mut TickCtx<'_>) -> Status {
        match self.value.get(ctx.bb).cloned() {
            Some(v) => {
                ctx.bb.set(self.key, v);
                Status::Success
            }
            None => {
                ctx.say("`value` names a blackboard key that is not set");
                Status::Failure
            }
        }
    }
}

struct Increment {
    key: Key,
    by: Input,
}

impl Leaf for Increment {
    fn tick(&mut self, ctx: &mut TickCtx<'_>) -> Status {
        let Some(by) = self.by.get(ctx.bb).and_then(Value::as_i64) else {
            ctx.say("`by` is not set to an integer");
            return Status::Failure;
        };
        let current = ctx.bb.get(self.key).and_then(Value::as_i64).unwrap_or(0);
        ctx.bb.set(self.key, Value::Int(current.saturating_add(by)));
        Status::Success
    }
}

struct Log {
    message: Input,
}

impl Leaf for Log {
    fn tick(&mut self, ctx: &mut TickCtx<'_>) -> Status {
        let text = match self.message.get(ctx.bb) {
            Some(Value::Text(s)) => s.clone(),
            Some(other) => other.to_string(),
            None => "<unset>".to_owned(),
        };
        ctx.say(text);
        Status::Success
    }
}

struct Wait {
    seconds: Input,
    elapsed: f64,
}

impl Leaf for Wait {
    fn tick(&mut self, ctx: &mut TickCtx<'_>) -> Status {
        let Some(seconds) = self.seconds.f64(ctx.bb) else {
            ctx.say("`seconds` is not set to a number");
            return Status::Failure;
        };
        // The first tick starts the wait; the time before it does not count.
        self.elapsed = if ctx.resumed { self.elapsed + ctx.dt } else { 0.0 };
        if self.elapsed >= seconds - crate::leaf::TIME_EPSILON {
            self.elapsed = 0.0;
            Status::Success
        } else {
            Status::Running
        }
    }

    fn halt(&mut self, _robot: Option<&mut dyn sparta_drivers::Robot>) {
        self.elapsed = 0.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::blackboard::{Blackboard, BlackboardLayout};
    use crate::leaf::{Args, Registry};

    fn ctx<'a>(bb: &'a mut Blackboard, dt: f64, resumed: bool) -> TickCtx<'a> {
        // Tests do not read notes except where they build their own context.
        TickCtx {
            bb,
            dt,
            now: 0.0,
            resumed,
            note: Box::leak(Box::new(None)),
            robot: None,
            shared: Box::leak(Box::default()),
        }
    }

    fn build(name: &str, args: &Args) -> Box<dyn Leaf> {
        let reg = Registry::with_core();
        (reg.get(name).unwrap().factory)(args).unwrap()
    }

    #[test]
    fn wait_runs_for_its_duration_after_the_first_tick() {
        let mut bb = Blackboard::new(BlackboardLayout::new());
        let args = Args::new().with_input("seconds", Input::Literal(Value::Float(0.3)));
        let mut w = build("wait", &args);
        assert_eq!(
            w.tick(&mut ctx(&mut bb, 5.0, false)),
            Status::Running,
            "time before the start is ignored"
        );
        assert_eq!(w.tick(&mut ctx(&mut bb, 0.1, true)), Status::Running);
        assert_eq!(w.tick(&mut ctx(&mut bb, 0.1, true)), Status::Running);
        assert_eq!(w.tick(&mut ctx(&mut bb, 0.1, true)), Status::Success);
    }

    #[test]
    fn wait_restarts_when_not_resumed() {
        let mut bb = Blackboard::new(BlackboardLayout::new());
        let args = Args::new().with_input("seconds", Input::Literal(Value::Float(0.15)));
        let mut w = build("wait", &args);
        w.tick(&mut ctx(&mut bb, 0.0, false));
        w.tick(&mut ctx(&mut bb, 0.1, true));
        w.halt(None);
        assert_eq!(w.tick(&mut ctx(&mut bb, 0.1, false)), Status::Running);
        assert_eq!(w.tick(&mut ctx(&mut bb, 0.1, true)), Status::Running);
        assert_eq!(w.tick(&mut ctx(&mut bb, 0.1, true)), Status::Success);
    }

    #[test]
    fn increment_counts_from_zero_and_set_copies_references() {
        let mut layout = BlackboardLayout::new();
        let n = layout.declare("n", ValueType::Int).unwrap();
        let m = layout.declare("m", ValueType::Int).unwrap();
        let mut bb = Blackboard::new(layout);
        let inc = Args::new().with_output("key", n).with_input("by", Input::Literal(Value::Int(2)));
        let mut leaf = build("increment", &inc);
        leaf.tick(&mut ctx(&mut bb, 0.0, false));
        leaf.tick(&mut ctx(&mut bb, 0.0, false));
        assert_eq!(bb.get(n), Some(&Value::Int(4)));

        let set = Args::new().with_output("key", m).with_input("value", Input::Key(n));
        assert_eq!(build("set", &set).tick(&mut ctx(&mut bb, 0.0, false)), Status::Success);
        assert_eq!(bb.get(m), Some(&Value::Int(4)));
    }

    #[test]
    fn set_fails_with_a_reason_when_its_source_is_unset() {
        let mut layout = BlackboardLayout::new();
        let a = layout.declare("a", ValueType::Int).unwrap();
        let b = layout.declare("b", ValueType::Int).unwrap();
        let mut bb = Blackboard::new(layout);
        let set = Args::new().with_output("key", a).with_input("value", Input::Key(b));
        let mut note = None;
        let mut shared = crate::shared::Shared::default();
        let mut c = TickCtx {
            bb: &mut bb,
            dt: 0.0,
            now: 0.0,
            resumed: false,
            note: &mut note,
            robot: None,
            shared: &mut shared,
        };
        assert_eq!(build("set", &set).tick(&mut c), Status::Failure);
        assert!(note.unwrap().contains("not set"));
    }

    #[test]
    fn reference_lists_every_leaf_with_its_parameters() {
        let md = Registry::with_core().reference_markdown();
        for name in
            ["succeed", "fail", "running", "always", "never", "is_true", "set", "increment", "log", "wait"]
        {
            assert!(md.contains(&format!("### `{name}`")), "{name} missing");
        }
        assert!(md.contains("| `seconds` | in | float | s | required |"));
    }
}
