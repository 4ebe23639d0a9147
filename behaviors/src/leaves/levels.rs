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
              ΔG ≤ `down` one level down). `fixed` ≥ 0 pins a level (the fixed-sensing \
              baselines). Succeeds; fails without a robot or a WODF.",
        params: &const {
            [
                param("rule", ValueType::Text, Literal::Text("band"), "`band` or `delta`"),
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
            ]
        },
        reads: &[KeySpec { name: "wodf", ty: ValueType::Float, doc: "written by `assess`" }],
        writes: &[
            KeySpec { name: "level", ty: ValueType::Int, doc: "sensor configuration level, 0 = sparsest" },
            KeySpec { name: "sonar_mask", ty: ValueType::Int, doc: "sonars the level fires" },
            KeySpec { name: "ir_mask", ty: ValueType::Int, doc: "infrared detectors the level fires" },
        ],
        factory: |args: &Args| {
            let rule = match args.literal("rule")? {
                Value::Text(t) if t == "band" => RuleKind::Band,
                Value::Text(t) if t == "delta" => RuleKind::Delta,
                Value::Text(t) => return Err(format!("unknown rule `{t}` (band or delta)")),
                _ => return Err("`rule` must be text".into()),
            };
            Ok(Box::new(SelectLevel {
                rule,
                busy_at: args.input("busy_at")?,
                cluttered_at: args.input("cluttered_at")?,
                hysteresis: args.input("hysteresis")?,
                up: args.input("up")?,
                down: args.input("down")?,
                fixed: args.input("fixed")?,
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

struct SelectLevel {
    rule: RuleKind,
    busy_at: Input,
    cluttered_at: Input,
    hysteresis: Input,
    up: Input,
    down: Input,
    fixed: Input,
    wodf: Key,
    keys: [Key; 3],
    levels: Option<Vec<Level>>,
    /// The level chosen last cycle and the G it was chosen from.
    current: Option<(usize, f64)>,
}

impl Leaf for SelectLevel {
    fn tick(&mut self, ctx: &mut TickCtx<'_>) -> Status {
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
            match (self.rule, self.current) {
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
