//! The level-switching leaf of the Adaptive Navigation Strategy (Table 4.1): the WODF decides
//! which sensor configuration the next cycle fires.

use crate::ans::{BandRule, DeltaRule, Level, default_levels};
use crate::blackboard::{Key, Value, ValueType};
use crate::leaf::{Args, Input, KeySpec, Leaf, LeafKind, LeafSpec, Literal, ParamDir, ParamSpec, TickCtx};
use crate::status::Status;

const fn param(name: &'static str, ty: ValueType, default: Literal, doc: &'static str) -> ParamSpec {
    ParamSpec { name, dir: ParamDir::In, ty, unit: "", default: Some(default), doc }
}

/// The specs of the level-switching leaves.
pub fn specs() -> Vec<LeafSpec> {
    vec![LeafSpec {
        name: "select_level",
        kind: LeafKind::Action,
        doc: "Chooses the sensor configuration level for the next SID cycle from the WODF `wodf` \
              (written by `assess`) and writes it with its sonar and infrared masks. Levels come \
              from the robot profile (0 `front-sonar`, 1 `half-ring`, 2 `full-ring` on SPARTA). \
              `rule: band` (the default) partitions G at `busy_at` and `cluttered_at` with \
              `hysteresis`; `rule: delta` is Table 4.1 as printed (ΔG ≥ `up` one level up, \
              ΔG ≤ `down` one level down); like every input it may be read from the blackboard \
              (`rule: \"{switching_rule}\"`). `at_least` puts a floor under the adaptive choice; `fixed` ≥ 0 pins a level (the fixed-sensing \
              baselines). Succeeds; fails without a robot or a WODF, or on an unknown rule.",
        params: &const {
            [
                param("rule", ValueType::Text, Literal::Text("band"), RuleKind::ALLOWED),
                param(
                    "busy_at",
                    ValueType::Float,
                    Literal::Float(0.04),
                    "band rule: G from which level 1 is used",
                ),
                param(
                    "cluttered_at",
                    ValueType::Float,
                    Literal::Float(0.12),
                    "band rule: G from which level 2 is used",
                ),
                param("hysteresis", ValueType::Float, Literal::Float(0.01), "band rule: margin past an edge"),
                param("up", ValueType::Float, Literal::Float(0.02), "delta rule: Λ⁺"),
                param("down", ValueType::Float, Literal::Float(-0.02), "delta rule: Λ⁻ (signed)"),
                param("fixed", ValueType::Int, Literal::Int(-1), "≥ 0: always this level; −1: adapt"),
                param("at_least", ValueType::Int, Literal::Int(0), "adapting, never below this level"),
            ]
        },
        reads: &[KeySpec { name: "wodf", ty: ValueType::Float, doc: "written by `assess`" }],
        writes: &[
            KeySpec { name: "level", ty: ValueType::Int, doc: "sensor configuration level, 0 = sparsest" },
            KeySpec { name: "sonar_mask", ty: ValueType::Int, doc: "sonars the level fires" },
            KeySpec { name: "ir_mask", ty: ValueType::Int, doc: "infrared detectors the level fires" },
        ],
        factory: |args: &Args| {
            let rule = args.input("rule")?;
            // A constant rule is checked now, so that `sparta check` rejects a typo.
            if let Input::Literal(v) = &rule {
                RuleKind::from_value(v)?;
            }
            Ok(Box::new(SelectLevel {
                rule,
                busy_at: args.input("busy_at")?,
                cluttered_at: args.input("cluttered_at")?,
                hysteresis: args.input("hysteresis")?,
                up: args.input("up")?,
                down: args.input("down")?,
                fixed: args.input("fixed")?,
                at_least: args.input("at_least")?,
                wodf: args.fixed_key("wodf")?,
                keys: [args.fixed_key("level")?, args.fixed_key("sonar_mask")?, args.fixed_key("ir_mask")?],
                levels: None,
                current: None,
            }))
        },
    }]
}

#[derive(Clone, Copy)]
enum RuleKind {
    Band,
    Delta,
}

impl RuleKind {
    /// The allowed values, as the parameter's doc and the error messages name them.
    const ALLOWED: &'static str = "`band` or `delta`";

    /// The rule `v` names; an error naming the allowed values otherwise.
    fn from_value(v: &Value) -> Result<Self, String> {
        match v.as_text() {
            Some("band") => Ok(RuleKind::Band),
            Some("delta") => Ok(RuleKind::Delta),
            Some(t) => Err(format!("unknown rule `{t}` ({})", Self::ALLOWED)),
            None => Err(format!("`rule` must be text: {}, not `{v}`", Self::ALLOWED)),
        }
    }
}

struct SelectLevel {
    rule: Input,
    busy_at: Input,
    cluttered_at: Input,
    hysteresis: Input,
    up: Input,
    down: Input,
    fixed: Input,
    at_least: Input,
    wodf: Key,
    keys: [Key; 3],
    levels: Option<Vec<Level>>,
    /// The level chosen last cycle and the G it was chosen from.
    current: Option<(usize, f64)>,
}

impl Leaf for SelectLevel {
    fn tick(&mut self, ctx: &mut TickCtx<'_>) -> Status {
        let rule = match self.rule.get(ctx.bb).map(RuleKind::from_value) {
            Some(Ok(rule)) => rule,
            Some(Err(e)) => {
                ctx.say(e);
                return Status::Failure;
            }
            None => {
                ctx.say(format!("`rule` is not set: {}", RuleKind::ALLOWED));
                return Status::Failure;
            }
        };
        let num = |i: &Input, ctx: &TickCtx<'_>| i.f64(ctx.bb).filter(|x| x.is_finite());
        let (Some(busy), Some(cluttered), Some(h), Some(up), Some(down)) = (
            num(&self.busy_at, ctx),
            num(&self.cluttered_at, ctx),
            num(&self.hysteresis, ctx),
            num(&self.up, ctx),
            num(&self.down, ctx),
        ) else {
            ctx.say("`busy_at`, `cluttered_at`, `hysteresis`, `up` and `down` must be numbers");
            return Status::Failure;
        };
        if !(busy <= cluttered) || h < 0.0 {
            ctx.say("the band rule needs busy_at ≤ cluttered_at and hysteresis ≥ 0");
            return Status::Failure;
        }
        let Some(fixed) = self.fixed.get(ctx.bb).and_then(Value::as_i64) else {
            ctx.say("`fixed` must be a whole number");
            return Status::Failure;
        };
        let Some(g) = ctx.bb.get(self.wodf).and_then(Value::as_f64) else {
            ctx.say("no `wodf` yet: run `assess` first");
            return Status::Failure;
        };
        if self.levels.is_none() {
            let Some(robot) = ctx.robot() else { return Status::Failure };
            self.levels = Some(default_levels(robot.profile()));
        }
        let levels = self.levels.as_deref().unwrap_or_default();
        let Some(top) = levels.len().checked_sub(1) else {
            ctx.say("the profile has no sensor configuration levels");
            return Status::Failure;
        };
        let level = if fixed >= 0 {
            (fixed as usize).min(top)
        } else {
            match (rule, self.current) {
                (RuleKind::Band, current) => {
                    let rule = BandRule { edges: vec![busy, cluttered], hysteresis: h };
                    // The first cycle takes G's band as it is.
                    current.map_or(rule.band(g), |(l, _)| rule.next(l, g)).min(top)
                }
                // Table 4.1 starts at the sparsest level.
                (RuleKind::Delta, None) => 0,
                (RuleKind::Delta, Some((l, g_prev))) => DeltaRule { up, down }.next(l, top + 1, g_prev, g),
            }
        };
        self.current = Some((level, g));
        // A floor set by the tree (a sign of danger) raises the adaptive choice; the rule keeps
        // its own level, so its hysteresis carries on from there.
        let floor =
            self.at_least.get(ctx.bb).and_then(Value::as_i64).unwrap_or(0).clamp(0, top as i64) as usize;
        let level = if fixed >= 0 { level } else { level.max(floor) };
        let config = levels[level].config;
        for (k, v) in self.keys.iter().zip([level as i64, config.sonar_mask as i64, config.ir_mask as i64]) {
            ctx.bb.set(*k, Value::Int(v));
        }
        Status::Success
    }

    fn halt(&mut self, _robot: Option<&mut dyn sparta_drivers::Robot>) {
        self.current = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::blackboard::{Blackboard, BlackboardLayout};

    /// `select_level`'s arguments with `rule` bound to `rule` and every other input at its default.
    fn args(layout: &mut BlackboardLayout, rule: Input) -> Args {
        let spec = &specs()[0];
        let mut a = Args::new().with_input("rule", rule);
        for p in spec.params.iter().filter(|p| p.name != "rule") {
            a = a.with_input(p.name, Input::Literal(p.default.unwrap().to_value()));
        }
        for k in spec.reads.iter().chain(spec.writes) {
            a = a.with_fixed_key(k.name, layout.declare(k.name, k.ty).unwrap());
        }
        a
    }

    #[test]
    fn select_level_rejects_an_unknown_literal_rule_at_load_time() {
        let mut layout = BlackboardLayout::new();
        let a = args(&mut layout, Input::Literal(Value::Text("bands".into())));
        let Err(e) = (specs()[0].factory)(&a) else { panic!("an unknown rule was accepted") };
        assert!(e.contains("bands") && e.contains("`band` or `delta`"), "{e}");
    }

    #[test]
    fn select_level_fails_on_an_unknown_rule_read_from_the_blackboard() {
        let mut layout = BlackboardLayout::new();
        let rule = layout.declare("switching_rule", ValueType::Text).unwrap();
        let a = args(&mut layout, Input::Key(rule));
        let mut leaf = (specs()[0].factory)(&a).expect("a rule read each tick is checked at tick time");
        let mut bb = Blackboard::new(layout);
        bb.set(rule, Value::Text("triangle".into()));
        let (mut note, mut shared) = (None, crate::shared::Shared::default());
        let mut ctx = TickCtx {
            bb: &mut bb,
            dt: 0.0,
            now: 0.0,
            resumed: false,
            note: &mut note,
            robot: None,
            shared: &mut shared,
        };
        assert_eq!(leaf.tick(&mut ctx), Status::Failure);
        let note = note.unwrap_or_default();
        assert!(note.contains("triangle") && note.contains("`band` or `delta`"), "{note}");
    }
}
