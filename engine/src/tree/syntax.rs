//! Reading the tree format from a YAML node tree into [`super::ast`], with a positioned message
//! for every mistake: unknown keys and node kinds (with the nearest valid name), wrong value
//! shapes, empty composites, bad counts.

use sparta_behaviors::Value;

use super::ast::*;
use crate::diag::{Diagnostic, Pos, Source, did_you_mean};
use crate::yaml::{Node as Y, Yaml};

/// Most copies `retry` and `repeat` may make of their child.
pub const MAX_COUNT: i64 = 1000;

/// Every node kind keyword, for suggestions and the docs.
pub const NODE_KINDS: &[&str] = &[
    "sequence",
    "reactive_sequence",
    "fallback",
    "reactive_fallback",
    "parallel",
    "if",
    "while",
    "invert",
    "force_success",
    "force_failure",
    "timeout",
    "retry",
    "repeat",
    "wait",
    "action",
    "condition",
    "check",
    "subtree",
];

/// The keys that may stand beside a node kind's own key.
fn modifiers(kind: &str) -> &'static [&'static str] {
    match kind {
        "parallel" => &["name", "description", "policy"],
        "if" => &["name", "description", "then", "else"],
        "while" | "timeout" | "retry" | "repeat" => &["name", "description", "do"],
        "action" | "condition" | "subtree" => &["name", "description", "with"],
        _ => &["name", "description"],
    }
}

const TOP_KEYS: &[&str] = &["description", "include", "blackboard", "main", "trees"];
const DEF_KEYS: &[&str] = &["description", "params", "body"];

/// Reads one file. `file` is this file's index in the tree set.
pub struct Reader<'a> {
    pub source: &'a Source,
    pub file: FileId,
}

type R<T> = Result<T, Diagnostic>;

impl Reader<'_> {
    fn err(&self, pos: Pos, msg: impl Into<String>) -> Diagnostic {
        Diagnostic::at(self.source, pos, msg)
    }

    fn at(&self, pos: Pos) -> At {
        At { file: self.file, pos }
    }

    /// The whole file.
    pub fn file(&self, root: &Y) -> R<TreeFile> {
        let Some(entries) = root.as_map() else {
            return Err(self.err(
                root.pos,
                format!(
                    "a tree file is a mapping with a `trees:` section, but this file holds {}",
                    root.describe()
                ),
            ));
        };
        let mut out = TreeFile { includes: vec![], blackboard: vec![], main: None, trees: vec![] };
        let mut saw_trees = false;
        for (k, v) in entries {
            match k.as_str() {
                Some("description") => {
                    self.string(v, "description")?;
                }
                Some("include") => out.includes = self.includes(v)?,
                Some("blackboard") => out.blackboard = self.blackboard(v)?,
                Some("main") => out.main = Some((self.ident(v, "main")?, self.at(v.pos))),
                Some("trees") => {
                    saw_trees = true;
                    out.trees = self.trees(v)?;
                }
                _ => return Err(self.unknown_key(k, TOP_KEYS, "at the top of a tree file")),
            }
        }
        if !saw_trees {
            return Err(self.err(root.pos, "a tree file needs a `trees:` section"));
        }
        Ok(out)
    }

    fn unknown_key(&self, k: &Y, allowed: &[&str], where_: &str) -> Diagnostic {
        let text = k.key_text();
        let d = self
            .err(k.pos, format!("unknown key `{text}` {where_} (expected one of: {})", allowed.join(", ")));
        match did_you_mean(&text, allowed.iter().copied()) {
            Some(h) => d.with_help(h),
            None => d,
        }
    }

    fn string(&self, v: &Y, what: &str) -> R<String> {
        v.as_str()
            .map(str::to_owned)
            .ok_or_else(|| self.err(v.pos, format!("`{what}` must be a string, not {}", v.describe())))
    }

    fn ident(&self, v: &Y, what: &str) -> R<String> {
        let s = self.string(v, what)?;
        if is_ident(&s) {
            Ok(s)
        } else {
            Err(self.err(
                v.pos,
                format!(
                    "`{s}` is not a valid {what} name (letters, digits and `_`, not starting with a digit)"
                ),
            ))
        }
    }

    fn includes(&self, v: &Y) -> R<Vec<(String, At)>> {
        let items: Vec<&Y> = match &v.value {
            Yaml::Str(_) => vec![v],
            Yaml::Seq(items) => items.iter().collect(),
            _ => {
                return Err(self.err(
                    v.pos,
                    format!("`include` is a file path or a list of paths, not {}", v.describe()),
                ));
            }
        };
        items.into_iter().map(|i| Ok((self.string(i, "include")?, self.at(i.pos)))).collect()
    }

    fn blackboard(&self, v: &Y) -> R<Vec<(String, Value, At)>> {
        let Some(entries) = v.as_map() else {
            return Err(self.err(
                v.pos,
                format!("`blackboard` is a mapping of key: initial value, not {}", v.describe()),
            ));
        };
        let mut out = vec![];
        for (k, val) in entries {
            let name = self.ident(k, "blackboard key")?;
            match self.arg(val)? {
                Arg::Literal(value) => out.push((name, value, self.at(k.pos))),
                Arg::Ref(_) => {
                    return Err(
                        self.err(val.pos, "an initial blackboard value must be a constant, not a reference")
                    );
                }
            }
        }
        Ok(out)
    }

    /// A parameter value: `"{key}"` is a reference, everything else a constant.
    pub fn arg(&self, v: &Y) -> R<Arg> {
        Ok(match &v.value {
            Yaml::Bool(b) => Arg::Literal(Value::Bool(*b)),
            Yaml::Int(i) => Arg::Literal(Value::Int(*i)),
            Yaml::Float(x) if x.is_finite() => Arg::Literal(Value::Float(*x)),
            Yaml::Float(_) => return Err(self.err(v.pos, "numbers must be finite")),
            Yaml::Str(s) => match reference(s) {
                Some(Ok(name)) => Arg::Ref(name.to_owned()),
                Some(Err(())) => {
                    return Err(self.err(
                        v.pos,
                        format!(
                            "`{s}` looks like a blackboard reference but `{}` is not a valid key name",
                            &s[1..s.len() - 1]
                        ),
                    ));
                }
                None => Arg::Literal(Value::Text(s.clone())),
            },
            Yaml::Seq(items) => {
                let mut nums = Vec::with_capacity(items.len());
                for i in items {
                    match i.as_f64() {
                        Some(x) if x.is_finite() => nums.push(x),
                        _ => {
                            return Err(self.err(
                                i.pos,
                                format!("a list value holds numbers only, not {}", i.describe()),
                            ));
                        }
                    }
                }
                Arg::Literal(Value::Numbers(nums))
            }
            Yaml::Null => return Err(self.err(v.pos, "a value is missing here")),
            Yaml::Map(_) => {
                return Err(self.err(
                    v.pos,
                    "a value is a number, boolean, text, list of numbers or `{key}`, not a mapping",
                ));
            }
        })
    }

    fn args(&self, v: &Y) -> R<Vec<NamedArg>> {
        let Some(entries) = v.as_map() else {
            return Err(
                self.err(v.pos, format!("`with` is a mapping of parameter: value, not {}", v.describe()))
            );
        };
        entries
            .iter()
            .map(|(k, val)| {
                Ok(NamedArg { name: self.ident(k, "parameter")?, value: self.arg(val)?, at: self.at(k.pos) })
            })
            .collect()
    }

    fn trees(&self, v: &Y) -> R<Vec<TreeDef>> {
        let Some(entries) = v.as_map() else {
            return Err(
                self.err(v.pos, format!("`trees` is a mapping of tree name: tree, not {}", v.describe()))
            );
        };
        if entries.is_empty() {
            return Err(self.err(v.pos, "`trees` is empty: define at least one tree"));
        }
        entries.iter().map(|(k, body)| self.tree_def(k, body)).collect()
    }

    fn tree_def(&self, k: &Y, v: &Y) -> R<TreeDef> {
        let name = self.ident(k, "tree")?;
        let at = self.at(k.pos);
        let is_def_form = v.as_map().is_some_and(|m| m.iter().any(|(k, _)| k.as_str() == Some("body")));
        if !is_def_form {
            return Ok(TreeDef { name, params: vec![], body: self.node(v)?, at });
        }
        let mut params = vec![];
        let mut body = None;
        for (key, val) in v.as_map().unwrap_or_default() {
            match key.as_str() {
                Some("description") => {
                    self.string(val, "description")?;
                }
                Some("body") => body = Some(self.node(val)?),
                Some("params") => {
                    let Some(ps) = val.as_map() else {
                        return Err(self.err(
                            val.pos,
                            "`params` is a mapping of parameter name: default (`~` for required)",
                        ));
                    };
                    for (pk, pv) in ps {
                        let default = if pv.value == Yaml::Null { None } else { Some(self.arg(pv)?) };
                        params.push((self.ident(pk, "parameter")?, default, self.at(pk.pos)));
                    }
                }
                _ => return Err(self.unknown_key(key, DEF_KEYS, "in a tree definition")),
            }
        }
        let body = body.ok_or_else(|| self.err(v.pos, "missing `body`"))?;
        Ok(TreeDef { name, params, body, at })
    }

    /// One node.
    pub fn node(&self, v: &Y) -> R<Node> {
        let Some(entries) = v.as_map() else {
            let hint = match v.as_str() {
                Some(s) if NODE_KINDS.contains(&s) => format!("; write `{s}:` followed by its content"),
                Some(_) => "; an action is written `action: NAME`".to_owned(),
                None => String::new(),
            };
            return Err(self.err(
                v.pos,
                format!("a node is a mapping such as `sequence: [...]`, not {}{hint}", v.describe()),
            ));
        };
        let kinds: Vec<&(Y, Y)> =
            entries.iter().filter(|(k, _)| k.as_str().is_some_and(|s| NODE_KINDS.contains(&s))).collect();
        let (kind_key, kind_val) = match kinds.as_slice() {
            [one] => (&one.0, &one.1),
            [] => {
                let first = &entries.first().map(|e| &e.0);
                return Err(match first {
                    Some(k) => self.unknown_key(k, NODE_KINDS, "where a node kind was expected"),
                    None => self.err(v.pos, "an empty mapping is not a node"),
                });
            }
            [a, b, ..] => {
                return Err(self.err(
                    b.0.pos,
                    format!(
                        "one node has two kinds, `{}` and `{}`: put them in a sequence",
                        a.0.key_text(),
                        b.0.key_text()
                    ),
                ));
            }
        };
        let kind = kind_key.as_str().unwrap_or_default();
        let allowed = modifiers(kind);
        let mut name = None;
        let mut extra: Vec<(&str, &Y)> = vec![];
        for (k, val) in entries {
            if std::ptr::eq(k, kind_key) {
                continue;
            }
            match k.as_str() {
                Some("name") => name = Some(self.string(val, "name")?),
                Some("description") => {
                    self.string(val, "description")?;
                }
                Some(s) if allowed.contains(&s) => extra.push((s, val)),
                _ => {
                    let article = if kind.starts_with(['a', 'e', 'i', 'o', 'u']) { "an" } else { "a" };
                    let mut d = self.unknown_key(k, allowed, &format!("in {article} `{kind}` node"));
                    if d.help.is_none() && NODE_KINDS.contains(&k.as_str().unwrap_or_default()) {
                        d = d.with_help("put the two nodes in a sequence");
                    }
                    return Err(d);
                }
            }
        }
        if let Some(n) = &name
            && (n.is_empty() || n.contains('/') || n.contains(char::is_whitespace))
        {
            return Err(self.err(v.pos, format!("node name `{n}` must be non-empty, without `/` or spaces")));
        }
        let get = |key: &str| extra.iter().find(|(k, _)| *k == key).map(|(_, v)| *v);
        let need =
            |key: &str| get(key).ok_or_else(|| self.err(kind_key.pos, format!("`{kind}` needs `{key}:`")));
        let at = self.at(kind_key.pos);
        let kind = match kind {
            "sequence" => NodeKind::Sequence { reactive: false, children: self.children(kind_val, kind)? },
            "reactive_sequence" => {
                NodeKind::Sequence { reactive: true, children: self.children(kind_val, kind)? }
            }
            "fallback" => NodeKind::Fallback { reactive: false, children: self.children(kind_val, kind)? },
            "reactive_fallback" => {
                NodeKind::Fallback { reactive: true, children: self.children(kind_val, kind)? }
            }
            "parallel" => {
                let policy = match get("policy") {
                    None => Policy::All,
                    Some(p) => match p.as_str() {
                        Some("all") => Policy::All,
                        Some("any") => Policy::Any,
                        _ => return Err(self.err(p.pos, "`policy` is `all` or `any`")),
                    },
                };
                NodeKind::Parallel { policy, children: self.children(kind_val, kind)? }
            }
            "if" => NodeKind::If {
                condition: Box::new(self.condition(kind_val)?),
                then: Box::new(self.body(need("then")?)?),
                otherwise: get("else").map(|e| self.body(e)).transpose()?.map(Box::new),
            },
            "while" => {
                let d = need("do")?;
                let body = match d.as_seq() {
                    Some(_) => self.children(d, "do")?,
                    None => vec![self.node(d)?],
                };
                NodeKind::While { condition: Box::new(self.condition(kind_val)?), body }
            }
            "invert" => NodeKind::Invert(Box::new(self.node(kind_val)?)),
            "force_success" => NodeKind::ForceSuccess(Box::new(self.node(kind_val)?)),
            "force_failure" => NodeKind::ForceFailure(Box::new(self.node(kind_val)?)),
            "timeout" => {
                let seconds = match kind_val.as_f64() {
                    Some(s) if s.is_finite() && s > 0.0 => s,
                    _ => {
                        return Err(self.err(kind_val.pos, "`timeout` is a number of seconds greater than 0"));
                    }
                };
                NodeKind::Timeout { seconds, child: Box::new(self.body(need("do")?)?) }
            }
            "retry" => NodeKind::Retry {
                attempts: self.count(kind_val, "retry")?,
                child: Box::new(self.body(need("do")?)?),
            },
            "repeat" => {
                let times = match kind_val.as_str() {
                    Some("forever") => None,
                    _ => Some(self.count(kind_val, "repeat")?),
                };
                NodeKind::Repeat { times, child: Box::new(self.body(need("do")?)?) }
            }
            "wait" => match &kind_val.value {
                Yaml::Str(s) if s == "forever" => NodeKind::WaitForever,
                _ => match self.arg(kind_val)? {
                    Arg::Literal(v) => match v.as_f64() {
                        Some(s) if s >= 0.0 => NodeKind::Wait { seconds: Arg::Literal(Value::Float(s)) },
                        _ => {
                            return Err(
                                self.err(kind_val.pos, "`wait` is seconds (≥ 0), `{key}` or `forever`")
                            );
                        }
                    },
                    r @ Arg::Ref(_) => NodeKind::Wait { seconds: r },
                },
            },
            "action" | "condition" => NodeKind::Leaf {
                role: if kind == "action" { Role::Action } else { Role::Condition },
                leaf: self.ident(kind_val, kind)?,
                args: get("with").map(|w| self.args(w)).transpose()?.unwrap_or_default(),
            },
            "check" => NodeKind::Check { expr: self.expression(kind_val)? },
            "subtree" => NodeKind::Subtree {
                tree: self.ident(kind_val, "tree")?,
                args: get("with").map(|w| self.args(w)).transpose()?.unwrap_or_default(),
            },
            other => return Err(self.err(kind_key.pos, format!("unhandled node kind `{other}`"))),
        };
        Ok(Node { kind, name, at })
    }

    fn expression(&self, v: &Y) -> R<String> {
        match &v.value {
            Yaml::Str(s) if !s.trim().is_empty() => Ok(s.clone()),
            Yaml::Bool(b) => Ok(b.to_string()),
            _ => Err(self.err(
                v.pos,
                format!(
                    "`check` is an expression in a string, such as \"battery > 0.2\", not {}",
                    v.describe()
                ),
            )),
        }
    }

    /// A condition slot (`if`, `while`): an expression string, or a node.
    fn condition(&self, v: &Y) -> R<Node> {
        match &v.value {
            Yaml::Str(_) | Yaml::Bool(_) => Ok(Node {
                kind: NodeKind::Check { expr: self.expression(v)? },
                name: None,
                at: self.at(v.pos),
            }),
            _ => self.node(v),
        }
    }

    /// A single child slot: a node, or a list of nodes meaning a sequence.
    fn body(&self, v: &Y) -> R<Node> {
        match v.as_seq() {
            Some(_) => Ok(Node {
                kind: NodeKind::Sequence { reactive: false, children: self.children(v, "do")? },
                name: None,
                at: self.at(v.pos),
            }),
            None => self.node(v),
        }
    }

    fn children(&self, v: &Y, kind: &str) -> R<Vec<Node>> {
        let Some(items) = v.as_seq() else {
            return Err(
                self.err(v.pos, format!("`{kind}` takes a list of child nodes, not {}", v.describe()))
            );
        };
        if items.is_empty() {
            return Err(
                self.err(v.pos, format!("`{kind}` has no children: an empty composite has no meaning"))
            );
        }
        items.iter().map(|i| self.node(i)).collect()
    }

    fn count(&self, v: &Y, what: &str) -> R<u32> {
        match v.value {
            Yaml::Int(n) if (1..=MAX_COUNT).contains(&n) => Ok(n as u32),
            _ => Err(self.err(
                v.pos,
                format!(
                    "`{what}` is a whole number from 1 to {MAX_COUNT}{}",
                    if what == "repeat" { ", or `forever`" } else { "" }
                ),
            )),
        }
    }
}

/// `Some(Ok(name))` for `"{name}"`, `Some(Err)` for braces around a bad name, `None` otherwise.
pub fn reference(s: &str) -> Option<Result<&str, ()>> {
    let inner = s.strip_prefix('{')?.strip_suffix('}')?;
    Some(if is_ident(inner) { Ok(inner) } else { Err(()) })
}

/// Letters, digits and `_`, not starting with a digit.
pub fn is_ident(s: &str) -> bool {
    let mut chars = s.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}
