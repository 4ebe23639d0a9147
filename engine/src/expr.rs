//! Condition expressions over the blackboard (`check: "battery > 0.2 && !bumper"`), on the
//! evalexpr crate: parsed once at load time, their variables resolved to blackboard keys, and
//! type-checked by a trial evaluation before the tree may run.

use std::sync::Arc;

use evalexpr::{Context, EvalexprError, EvalexprResult, Value as EValue};
use sparta_behaviors::{Blackboard, Key, Leaf, Status, TickCtx, Value, ValueType};

/// Where an expression variable gets its value.
#[derive(Debug, Clone)]
pub enum VarSource {
    Key(Key),
    Const(Value),
}

/// A parsed, resolved expression.
#[derive(Debug)]
pub struct Expr {
    pub text: String,
    tree: evalexpr::Node,
    vars: Vec<(String, VarSource)>,
}

/// The evalexpr builtins a check may call: all of them but the shifts (which panic on overflow
/// in evalexpr 11) and those behind features sparta does not enable (regex, random).
pub const FUNCTIONS: &[&str] = &[
    "min",
    "max",
    "floor",
    "round",
    "ceil",
    "if",
    "contains",
    "contains_any",
    "len",
    "typeof",
    "math::abs",
    "math::sqrt",
    "math::cbrt",
    "math::hypot",
    "math::pow",
    "math::exp",
    "math::ln",
    "math::log",
    "math::sin",
    "math::cos",
    "math::tan",
    "math::asin",
    "math::acos",
    "math::atan",
    "math::sinh",
    "math::cosh",
    "math::tanh",
    "math::asinh",
    "math::acosh",
    "math::atanh",
    "math::is_nan",
    "math::is_finite",
    "math::is_infinite",
    "math::is_normal",
    "str::to_lowercase",
    "str::to_uppercase",
    "str::trim",
    "str::from",
    "str::substring",
    "bitand",
    "bitor",
    "bitxor",
    "bitnot",
];

/// Parse `text`; returns the expression and the names of its variables (in order, unique).
pub fn parse(text: &str) -> Result<(evalexpr::Node, Vec<String>), String> {
    let tree =
        evalexpr::build_operator_tree(text).map_err(|e| format!("cannot parse expression `{text}`: {e}"))?;
    if let Some(f) = tree.iter_function_identifiers().find(|f| !FUNCTIONS.contains(f)) {
        return Err(match f {
            "shl" | "shr" => format!("`{text}` calls `{f}`, which checks may not use: it panics on overflow"),
            _ => match crate::diag::did_you_mean(f, FUNCTIONS.iter().copied()) {
                Some(hint) => format!("`{text}` calls `{f}`, which is not a known function ({hint})"),
                None => format!("`{text}` calls `{f}`, which is not a known function"),
            },
        });
    }
    let mut names: Vec<String> = vec![];
    for v in tree.iter_variable_identifiers() {
        if !names.iter().any(|n| n == v) {
            names.push(v.to_owned());
        }
    }
    Ok((tree, names))
}

impl Expr {
    /// An expression whose variables have been resolved.
    pub fn new(text: &str, tree: evalexpr::Node, vars: Vec<(String, VarSource)>) -> Self {
        Self { text: text.to_owned(), tree, vars }
    }

    /// Evaluate with placeholder values of the variables' declared types, to catch type errors
    /// and non-boolean results before the tree runs.
    pub fn trial(&self, type_of: impl Fn(Key) -> ValueType) -> Result<(), String> {
        let values = self
            .vars
            .iter()
            .map(|(n, src)| {
                let v = match src {
                    VarSource::Const(v) => to_evalexpr(v),
                    VarSource::Key(k) => placeholder(type_of(*k)),
                };
                (n.clone(), v)
            })
            .collect::<Vec<_>>();
        match self.tree.eval_with_context(&Vars(&values)) {
            Ok(EValue::Boolean(_)) => Ok(()),
            Ok(other) => {
                Err(format!("`{}` must be true or false, but gives {}", self.text, describe(&other)))
            }
            // Arithmetic on placeholder zeros may divide by zero; that is not a type error.
            Err(EvalexprError::DivisionError { .. } | EvalexprError::ModulationError { .. }) => Ok(()),
            Err(EvalexprError::ContextNotMutable) => {
                Err(format!("`{}` assigns a value; a check may only read the blackboard", self.text))
            }
            Err(e) => {
                let types: Vec<String> = self
                    .vars
                    .iter()
                    .map(|(n, src)| match src {
                        VarSource::Const(v) => format!("{n}: {}", v.value_type()),
                        VarSource::Key(k) => format!("{n}: {}", type_of(*k)),
                    })
                    .collect();
                let types =
                    if types.is_empty() { String::new() } else { format!(" (with {})", types.join(", ")) };
                Err(format!("`{}` {}{types}", self.text, explain(&e)))
            }
        }
    }

    /// Evaluate against the blackboard.
    pub fn eval(&self, bb: &Blackboard, scratch: &mut Vec<(String, EValue)>) -> Result<bool, String> {
        scratch.clear();
        for (name, src) in &self.vars {
            let v = match src {
                VarSource::Const(v) => to_evalexpr(v),
                VarSource::Key(k) => match bb.get(*k) {
                    Some(v) => to_evalexpr(v),
                    None => return Err(format!("`{name}` is not set")),
                },
            };
            scratch.push((name.clone(), v));
        }
        self.tree.eval_boolean_with_context(&Vars(scratch)).map_err(|e| format!("`{}`: {e}", self.text))
    }
}

/// evalexpr's error in words for the person who wrote the expression.
fn explain(e: &EvalexprError) -> String {
    use EvalexprError as E;
    match e {
        E::ExpectedNumber { actual } | E::ExpectedFloat { actual } | E::ExpectedInt { actual } => {
            format!("needs a number where it has {}", describe(actual))
        }
        E::ExpectedBoolean { actual } => format!("needs true or false where it has {}", describe(actual)),
        E::ExpectedTuple { .. }
        | E::ExpectedFixedLengthTuple { .. }
        | E::ExpectedRangedLengthTuple { .. } => "gives a function the wrong number of arguments".to_owned(),
        E::WrongFunctionArgumentAmount { expected, actual } => {
            format!(
                "gives a function {actual} arguments where it takes {} to {}",
                expected.start(),
                expected.end()
            )
        }
        E::ExpectedString { actual } => format!("needs text where it has {}", describe(actual)),
        E::ExpectedNumberOrString { actual } => {
            format!("needs a number or text where it has {}", describe(actual))
        }
        E::WrongOperatorArgumentAmount { .. } => {
            "is incomplete: an operator is missing an operand".to_owned()
        }
        E::FunctionIdentifierNotFound(f) => format!("calls `{f}`, which is not a known function"),
        E::WrongTypeCombination { .. } | E::TypeError { .. } => {
            "combines values of types that do not go together".to_owned()
        }
        other => format!("cannot be evaluated: {other}"),
    }
}

fn describe(v: &EValue) -> &'static str {
    match v {
        EValue::String(_) => "text",
        EValue::Float(_) => "a decimal number",
        EValue::Int(_) => "a whole number",
        EValue::Boolean(_) => "a boolean",
        EValue::Tuple(_) => "a tuple",
        EValue::Empty => "nothing",
    }
}

fn placeholder(ty: ValueType) -> EValue {
    match ty {
        ValueType::Bool => EValue::Boolean(false),
        ValueType::Int => EValue::Int(0),
        ValueType::Float | ValueType::Any => EValue::Float(0.0),
        ValueType::Text => EValue::String(String::new()),
        ValueType::Numbers => EValue::Tuple(vec![]),
    }
}

/// A blackboard value as an evalexpr value.
pub fn to_evalexpr(v: &Value) -> EValue {
    match v {
        Value::Bool(b) => EValue::Boolean(*b),
        Value::Int(i) => EValue::Int(*i),
        Value::Float(x) => EValue::Float(*x),
        Value::Text(s) => EValue::String(s.clone()),
        Value::Numbers(xs) => EValue::Tuple(xs.iter().map(|x| EValue::Float(*x)).collect()),
    }
}

/// The variables of one evaluation, as an evalexpr context (read-only: assignments fail).
struct Vars<'a>(&'a [(String, EValue)]);

impl Context for Vars<'_> {
    fn get_value(&self, identifier: &str) -> Option<&EValue> {
        self.0.iter().find(|(n, _)| n == identifier).map(|(_, v)| v)
    }

    fn call_function(&self, identifier: &str, _argument: &EValue) -> EvalexprResult<EValue> {
        Err(EvalexprError::FunctionIdentifierNotFound(identifier.to_owned()))
    }

    fn are_builtin_functions_disabled(&self) -> bool {
        false
    }

    fn set_builtin_functions_disabled(&mut self, _disabled: bool) -> EvalexprResult<()> {
        Err(EvalexprError::BuiltinFunctionsCannotBeDisabled)
    }
}

/// The leaf behind `check:`. As a plain check it succeeds when the expression is true. As the
/// guard of a `while` loop it runs while the expression is true and succeeds when it turns false.
pub struct CheckLeaf {
    expr: Arc<Expr>,
    scratch: Vec<(String, EValue)>,
}

impl CheckLeaf {
    /// A leaf evaluating `expr`.
    pub fn new(expr: Arc<Expr>) -> Self {
        Self { expr, scratch: Vec::new() }
    }
}

impl Leaf for CheckLeaf {
    fn tick(&mut self, ctx: &mut TickCtx<'_>) -> Status {
        match self.expr.eval(ctx.bb, &mut self.scratch) {
            Ok(true) => Status::Success,
            Ok(false) => Status::Failure,
            Err(e) => {
                ctx.say(e);
                Status::Failure
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sparta_behaviors::BlackboardLayout;

    fn expr(text: &str, layout: &mut BlackboardLayout, types: &[(&str, ValueType)]) -> Expr {
        let (tree, names) = parse(text).unwrap();
        let vars = names
            .into_iter()
            .map(|n| {
                let ty = types.iter().find(|(t, _)| *t == n).map(|x| x.1).unwrap_or(ValueType::Any);
                let k = layout.declare(&n, ty).unwrap();
                (n, VarSource::Key(k))
            })
            .collect();
        Expr::new(text, tree, vars)
    }

    #[test]
    fn evaluates_against_the_blackboard() {
        let mut layout = BlackboardLayout::new();
        let e = expr(
            "battery > 0.2 && !bumper",
            &mut layout,
            &[("battery", ValueType::Float), ("bumper", ValueType::Bool)],
        );
        let mut bb = Blackboard::new(layout.clone());
        bb.set_by_name("battery", Value::Float(0.5));
        bb.set_by_name("bumper", Value::Bool(false));
        let mut scratch = vec![];
        assert_eq!(e.eval(&bb, &mut scratch), Ok(true));
        bb.set_by_name("bumper", Value::Bool(true));
        assert_eq!(e.eval(&bb, &mut scratch), Ok(false));
    }

    #[test]
    fn unset_variables_are_an_evaluation_error() {
        let mut layout = BlackboardLayout::new();
        let e = expr("x > 1", &mut layout, &[("x", ValueType::Float)]);
        let bb = Blackboard::new(layout);
        assert!(e.eval(&bb, &mut vec![]).unwrap_err().contains("not set"));
    }

    #[test]
    fn trial_catches_type_errors_non_booleans_and_assignments() {
        let mut layout = BlackboardLayout::new();
        let types = [("flag", ValueType::Bool), ("x", ValueType::Float)];
        assert!(
            expr("x + 1", &mut layout, &types)
                .trial(|k| layout.value_type(k))
                .unwrap_err()
                .contains("true or false")
        );
        assert!(expr("flag > 2", &mut layout, &types).trial(|k| layout.value_type(k)).is_err());
        assert!(
            expr("x = 3", &mut layout, &types)
                .trial(|k| layout.value_type(k))
                .unwrap_err()
                .contains("assigns")
        );
        assert!(expr("1 / x > 0", &mut layout, &types).trial(|k| layout.value_type(k)).is_ok());
        assert!(expr("x < 3 || flag", &mut layout, &types).trial(|k| layout.value_type(k)).is_ok());
    }

    #[test]
    fn syntax_errors_are_reported_by_parse_or_by_the_trial() {
        assert!(parse(")").is_err());
        assert!(parse("(x").is_err());
        // evalexpr builds `x >` and `1 +` and only refuses them when evaluating; `x y` is a call.
        let mut layout = BlackboardLayout::new();
        for text in ["x > ", "1 +"] {
            let e = expr(text, &mut layout, &[("x", ValueType::Float)]);
            assert!(e.trial(|k| layout.value_type(k)).is_err(), "{text}");
        }
        assert!(parse("x y").unwrap_err().contains("not a known function"));
    }
}
