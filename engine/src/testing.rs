//! Tree tests with substituted leaves: run a mission tree with some leaves replaced by scripted
//! stand-ins and check what it did — the tree-level form of "unit-test behaviors with mocked
//! drivers". The substitutes keep the ports of the leaves they replace: a tree that fails
//! `sparta check` cannot be tested, and a substitute may write only keys its leaf declares.
//!
//! ```yaml
//! tree: ../patrol.yaml            # relative to this file
//! tests:
//!   - name: gives_up_when_battery_low
//!     blackboard: { battery: 0.1 }  # set before the first tick
//!     dt: 0.1                       # seconds per tick (default 0.1)
//!     max_ticks: 100                # default 1000
//!     substitute:                   # leaf kind, node name, or path glob → script
//!       move_to: { returns: running, ticks: 3, then: success }
//!       "main/**/dock": { when: "battery > 0.5", writes: { docked: true } }
//!     expect:
//!       status: failure             # success | failure | running (still running at max_ticks)
//!       ticks: 4
//!       blackboard: { docked: false }
//!       ticked: { move_to: 3 }      # how many times matching leaves were ticked
//!       halted: { move_to: 1 }      # how many times matching leaves were halted
//! ```

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use sparta_behaviors::{Key, Leaf, Status, TickCtx, Value};

use crate::diag::{Diagnostic, Pos, Source, did_you_mean};
use crate::expr::{self, Expr, VarSource};
use crate::runtime::Mission;
use crate::tree::syntax::Reader;
use crate::tree::{self, LeafId, LeafSlot, Program, ast::Arg};
use crate::yaml::{self, Node as Y, Yaml};

/// The outcome of one test.
#[derive(Debug, Clone)]
pub struct TestResult {
    pub name: String,
    /// Empty when the test passed.
    pub failures: Vec<String>,
    pub ticks: u64,
    pub status: Status,
}

impl TestResult {
    /// `true` when every expectation held.
    pub fn passed(&self) -> bool {
        self.failures.is_empty()
    }
}

/// A loaded test file, ready to run.
pub struct TestFile {
    pub path: PathBuf,
    pub program: Arc<Program>,
    pub cases: Vec<Case>,
}

/// One test of a file.
pub struct Case {
    pub name: String,
    dt: f64,
    max_ticks: u64,
    blackboard: Vec<(Key, Value)>,
    substitutes: Vec<(Pattern, Script)>,
    expect_status: Option<Status>,
    expect_ticks: Option<u64>,
    expect_bb: Vec<(Key, Value)>,
    expect_ticked: Vec<(Pattern, u64)>,
    expect_halted: Vec<(Pattern, u64)>,
}

#[derive(Clone)]
struct Pattern {
    text: String,
    /// Leaves it matches.
    leaves: Vec<LeafId>,
}

#[derive(Clone)]
struct Script {
    returns: Status,
    ticks: Option<u64>,
    then: Status,
    when: Option<Arc<Expr>>,
    writes: Vec<(Key, Value)>,
}

const CASE_KEYS: &[&str] = &["name", "blackboard", "dt", "max_ticks", "substitute", "expect"];
const SCRIPT_KEYS: &[&str] = &["returns", "ticks", "then", "when", "writes"];
const EXPECT_KEYS: &[&str] = &["status", "ticks", "blackboard", "ticked", "halted"];

type R<T> = Result<T, Vec<Diagnostic>>;

/// Load a test file and the tree it names.
pub fn load(path: &Path, registry: &sparta_behaviors::Registry) -> R<TestFile> {
    let (source, root) = yaml::load_file(path).map_err(|d| vec![d])?;
    let l = Loader { source: &source };
    let entries =
        root.as_map().ok_or_else(|| l.err(root.pos, "a test file is a mapping with `tree:` and `tests:`"))?;
    let mut tree_path = None;
    let mut tests = None;
    for (k, v) in entries {
        match k.as_str() {
            Some("tree") => tree_path = Some(v),
            Some("tests") => tests = Some(v),
            _ => return Err(l.unknown(k, &["tree", "tests"])),
        }
    }
    let tree_node =
        tree_path.ok_or_else(|| l.err(root.pos, "a test file needs `tree:` (the tree file to test)"))?;
    let rel = tree_node.as_str().ok_or_else(|| l.err(tree_node.pos, "`tree` is a path to a tree file"))?;
    let full = path.parent().unwrap_or(Path::new(".")).join(rel);
    let program = tree::load_program(&full, registry).map_err(|mut ds| {
        ds.insert(
            0,
            Diagnostic::at(&source, tree_node.pos, format!("the tree `{rel}` does not pass `sparta check`")),
        );
        ds
    })?;
    let tests = tests.ok_or_else(|| l.err(root.pos, "a test file needs `tests:` (a list of tests)"))?;
    let items = tests
        .as_seq()
        .filter(|s| !s.is_empty())
        .ok_or_else(|| l.err(tests.pos, "`tests` is a non-empty list"))?;
    let mut cases = vec![];
    let mut names: HashMap<String, Pos> = HashMap::new();
    for item in items {
        let case = l.case(item, &program)?;
        if let Some(first) = names.insert(case.name.clone(), item.pos) {
            return Err(l.err(
                item.pos,
                format!("test `{}` is defined twice (first at line {})", case.name, first.line),
            ));
        }
        cases.push(case);
    }
    Ok(TestFile { path: path.to_path_buf(), program: Arc::new(program), cases })
}

struct Loader<'a> {
    source: &'a Source,
}

impl Loader<'_> {
    fn err(&self, pos: Pos, msg: impl Into<String>) -> Vec<Diagnostic> {
        vec![Diagnostic::at(self.source, pos, msg)]
    }

    fn unknown(&self, k: &Y, allowed: &[&str]) -> Vec<Diagnostic> {
        let text = k.key_text();
        let d = Diagnostic::at(
            self.source,
            k.pos,
            format!("unknown key `{text}` (expected one of: {})", allowed.join(", ")),
        );
        vec![match did_you_mean(&text, allowed.iter().copied()) {
            Some(h) => d.with_help(h),
            None => d,
        }]
    }

    fn map<'n>(&self, v: &'n Y, what: &str) -> R<&'n [(Y, Y)]> {
        v.as_map().ok_or_else(|| self.err(v.pos, format!("`{what}` is a mapping, not {}", v.describe())))
    }

    fn status(&self, v: &Y) -> R<Status> {
        v.as_str()
            .and_then(Status::parse)
            .ok_or_else(|| self.err(v.pos, "a status is `success`, `failure` or `running`"))
    }

    fn count(&self, v: &Y, what: &str) -> R<u64> {
        match v.value {
            Yaml::Int(n) if n >= 0 => Ok(n as u64),
            _ => Err(self.err(v.pos, format!("`{what}` is a whole number ≥ 0"))),
        }
    }

    fn value(&self, v: &Y) -> R<Value> {
        match (Reader { source: self.source, file: 0 }).arg(v).map_err(|d| vec![d])? {
            Arg::Literal(v) => Ok(v),
            Arg::Ref(_) => Err(self.err(v.pos, "expected a constant, not a reference")),
        }
    }

    /// `key: value` pairs against the program's blackboard, type-checked.
    fn values(
        &self,
        v: &Y,
        what: &str,
        program: &Program,
        allowed: Option<&[Key]>,
        leaf: &str,
    ) -> R<Vec<(Key, Value)>> {
        let mut out = vec![];
        for (k, val) in self.map(v, what)? {
            let name = k.key_text();
            let Some(key) = program.layout.key(&name) else {
                let d =
                    Diagnostic::at(self.source, k.pos, format!("the tree has no blackboard key `{name}`"));
                let d = match did_you_mean(&name, program.layout.names()) {
                    Some(h) => d.with_help(h),
                    None => d,
                };
                return Err(vec![d]);
            };
            if let Some(allowed) = allowed
                && !allowed.contains(&key)
            {
                let list: Vec<&str> = allowed.iter().map(|k| program.layout.name(*k)).collect();
                let have = if list.is_empty() { "no keys".to_owned() } else { list.join(", ") };
                return Err(self.err(
                    k.pos,
                    format!("a substitute keeps its leaf's ports: `{leaf}` writes {have}, not `{name}`"),
                ));
            }
            let value = self.value(val)?;
            let ty = program.layout.value_type(key);
            if !ty.accepts(value.value_type()) {
                return Err(
                    self.err(val.pos, format!("`{name}` is {ty}, but {} is given", value.value_type()))
                );
            }
            out.push((key, value));
        }
        Ok(out)
    }

    fn pattern(&self, k: &Y, program: &Program) -> R<Pattern> {
        let text = k.key_text();
        let glob = glob::Pattern::new(&text)
            .map_err(|e| self.err(k.pos, format!("`{text}` is not a valid glob: {e}")))?;
        let opts = glob::MatchOptions {
            case_sensitive: true,
            require_literal_separator: true,
            require_literal_leading_dot: false,
        };
        let leaves: Vec<LeafId> = program
            .leaves
            .iter()
            .enumerate()
            .filter(|(_, s)| !s.hidden)
            .filter(|(_, s)| {
                let path = &program.shape[s.node].path;
                if text.contains('/') {
                    glob.matches_with(path, opts)
                } else {
                    let last = path.rsplit('/').next().unwrap_or(path);
                    glob.matches_with(&s.kind, opts) || glob.matches_with(last, opts)
                }
            })
            .map(|(i, _)| LeafId(i as u32))
            .collect();
        if leaves.is_empty() {
            let paths: Vec<&str> = program
                .leaves
                .iter()
                .filter(|s| !s.hidden)
                .map(|s| program.shape[s.node].path.as_str())
                .collect();
            let d = Diagnostic::at(self.source, k.pos, format!("`{text}` matches no leaf of the tree"));
            let d = match did_you_mean(
                &text,
                paths.iter().copied().chain(program.leaves.iter().map(|s| s.kind.as_str())),
            ) {
                Some(h) => d.with_help(h),
                None => d.with_help(format!("leaves: {}", paths.join(", "))),
            };
            return Err(vec![d]);
        }
        Ok(Pattern { text, leaves })
    }

    fn script(&self, k: &Y, v: &Y, program: &Program, pattern: &Pattern) -> R<Script> {
        let mut s = Script {
            returns: Status::Success,
            ticks: None,
            then: Status::Success,
            when: None,
            writes: vec![],
        };
        let mut then_given = false;
        for (key, val) in self.map(v, "substitute")? {
            match key.as_str() {
                Some("returns") => s.returns = self.status(val)?,
                Some("ticks") => s.ticks = Some(self.count(val, "ticks")?),
                Some("then") => {
                    s.then = self.status(val)?;
                    then_given = true;
                }
                Some("when") => {
                    let text = val
                        .as_str()
                        .ok_or_else(|| self.err(val.pos, "`when` is an expression in a string"))?;
                    let (tree, names) = expr::parse(text).map_err(|e| self.err(val.pos, e))?;
                    let mut vars = vec![];
                    for n in names {
                        let key = program.layout.key(&n).ok_or_else(|| {
                            self.err(val.pos, format!("`{n}` is not a blackboard key of the tree"))
                        })?;
                        vars.push((n, VarSource::Key(key)));
                    }
                    let e = Expr::new(text, tree, vars);
                    e.trial(|k| program.layout.value_type(k)).map_err(|m| self.err(val.pos, m))?;
                    s.when = Some(Arc::new(e));
                }
                Some("writes") => {
                    // Every leaf the pattern matches must declare each written key.
                    let mut allowed: Option<Vec<Key>> = None;
                    for id in &pattern.leaves {
                        let w = &program.leaves[id.0 as usize].writes;
                        allowed = Some(match allowed {
                            None => w.clone(),
                            Some(a) => a.into_iter().filter(|k| w.contains(k)).collect(),
                        });
                    }
                    let allowed = allowed.unwrap_or_default();
                    s.writes = self.values(val, "writes", program, Some(&allowed), &pattern.text)?;
                }
                _ => return Err(self.unknown(key, SCRIPT_KEYS)),
            }
        }
        if s.when.is_some() && (s.ticks.is_some() || then_given) {
            return Err(self.err(
                k.pos,
                "a substitute answers either by `when:` or by `returns`/`ticks`/`then`, not both",
            ));
        }
        if s.ticks.is_none() && then_given {
            return Err(self.err(k.pos, "`then` needs `ticks` (how many ticks `returns` lasts)"));
        }
        for id in &pattern.leaves {
            let slot: &LeafSlot = &program.leaves[id.0 as usize];
            if slot.kind == "check" && s.returns == Status::Running && s.when.is_none() {
                return Err(self.err(
                    k.pos,
                    format!("`{}` is a check; it cannot return running", program.shape[slot.node].path),
                ));
            }
        }
        Ok(s)
    }

    fn case(&self, v: &Y, program: &Program) -> R<Case> {
        let entries = self.map(v, "test")?;
        let mut case = Case {
            name: String::new(),
            dt: 0.1,
            max_ticks: 1000,
            blackboard: vec![],
            substitutes: vec![],
            expect_status: None,
            expect_ticks: None,
            expect_bb: vec![],
            expect_ticked: vec![],
            expect_halted: vec![],
        };
        let mut has_expect = false;
        for (k, val) in entries {
            match k.as_str() {
                Some("name") => {
                    case.name = val
                        .as_str()
                        .filter(|s| !s.is_empty())
                        .ok_or_else(|| self.err(val.pos, "`name` is a non-empty string"))?
                        .to_owned()
                }
                Some("blackboard") => case.blackboard = self.values(val, "blackboard", program, None, "")?,
                Some("dt") => {
                    case.dt = val
                        .as_f64()
                        .filter(|x| x.is_finite() && *x > 0.0)
                        .ok_or_else(|| self.err(val.pos, "`dt` is seconds per tick, > 0"))?
                }
                Some("max_ticks") => case.max_ticks = self.count(val, "max_ticks")?.clamp(1, 10_000_000),
                Some("substitute") => {
                    for (pk, pv) in self.map(val, "substitute")? {
                        let p = self.pattern(pk, program)?;
                        let s = self.script(pk, pv, program, &p)?;
                        case.substitutes.push((p, s));
                    }
                }
                Some("expect") => {
                    has_expect = true;
                    for (ek, ev) in self.map(val, "expect")? {
                        match ek.as_str() {
                            Some("status") => case.expect_status = Some(self.status(ev)?),
                            Some("ticks") => case.expect_ticks = Some(self.count(ev, "ticks")?),
                            Some("blackboard") => {
                                case.expect_bb = self.values(ev, "blackboard", program, None, "")?
                            }
                            Some(w @ ("ticked" | "halted")) => {
                                let mut list = vec![];
                                for (pk, pv) in self.map(ev, w)? {
                                    list.push((self.pattern(pk, program)?, self.count(pv, w)?));
                                }
                                if w == "ticked" {
                                    case.expect_ticked = list
                                } else {
                                    case.expect_halted = list
                                }
                            }
                            _ => return Err(self.unknown(ek, EXPECT_KEYS)),
                        }
                    }
                }
                _ => return Err(self.unknown(k, CASE_KEYS)),
            }
        }
        if case.name.is_empty() {
            return Err(self.err(v.pos, "each test needs a `name`"));
        }
        if !has_expect {
            return Err(self.err(
                v.pos,
                format!("test `{}` has no `expect`: a test that cannot fail is no test", case.name),
            ));
        }
        Ok(case)
    }
}

/// A scripted stand-in for a leaf.
struct Substitute {
    script: Script,
    count: u64,
    scratch: Vec<(String, evalexpr::Value)>,
}

impl Leaf for Substitute {
    fn tick(&mut self, ctx: &mut TickCtx<'_>) -> Status {
        self.count += 1;
        for (k, v) in &self.script.writes {
            ctx.bb.set(*k, v.clone());
        }
        if let Some(e) = &self.script.when {
            return match e.eval(ctx.bb, &mut self.scratch) {
                Ok(true) => Status::Success,
                Ok(false) => Status::Failure,
                Err(m) => {
                    ctx.say(m);
                    Status::Failure
                }
            };
        }
        match self.script.ticks {
            Some(n) if self.count > n => self.script.then,
            _ => self.script.returns,
        }
    }
}

impl Case {
    /// Run this test on a fresh mission.
    pub fn run(&self, program: &Arc<Program>) -> TestResult {
        let mut failures = vec![];
        let mission = Mission::with_leaves(program.clone(), |id, slot| {
            // The last matching substitution wins, so specific patterns can follow broad ones.
            self.substitutes.iter().rev().find(|(p, _)| p.leaves.contains(&id)).map(|(_, s)| {
                let leaf = Box::new(Substitute { script: s.clone(), count: 0, scratch: vec![] });
                // The condition of a `while` answers as a condition: keep the loop guard around it.
                match slot.recipe {
                    tree::Recipe::Guard(_) => Box::new(crate::internal::Guard(leaf)) as Box<dyn Leaf>,
                    _ => leaf as Box<dyn Leaf>,
                }
            })
        });
        let mut mission = match mission {
            Ok(m) => m,
            Err(e) => {
                return TestResult {
                    name: self.name.clone(),
                    failures: vec![e],
                    ticks: 0,
                    status: Status::Failure,
                };
            }
        };
        for (k, v) in &self.blackboard {
            mission.blackboard_mut().set(*k, v.clone());
        }
        let n = program.leaves.len();
        let mut ticked = vec![0u64; n];
        let mut halted = vec![0u64; n];
        let mut status = Status::Running;
        while mission.ticks() < self.max_ticks {
            status = mission.tick(self.dt);
            for (id, _) in &mission.trace().ticked {
                ticked[id.0 as usize] += 1;
            }
            for id in &mission.trace().halted {
                halted[id.0 as usize] += 1;
            }
            if status.is_done() {
                break;
            }
        }
        if !status.is_done() {
            mission.halt_all();
            for id in &mission.trace().halted {
                halted[id.0 as usize] += 1;
            }
        }
        let ticks = mission.ticks();
        if let Some(want) = self.expect_status
            && want != status
        {
            failures.push(format!("status: expected {want}, got {status} after {ticks} ticks"));
        }
        if let Some(want) = self.expect_ticks
            && want != ticks
        {
            failures.push(format!("ticks: expected {want}, got {ticks}"));
        }
        for (k, want) in &self.expect_bb {
            let name = program.layout.name(*k);
            match mission.blackboard().get(*k) {
                Some(got) if got.approx_eq(want, 1e-9) => {}
                Some(got) => failures.push(format!("blackboard `{name}`: expected {want}, got {got}")),
                None => failures.push(format!("blackboard `{name}`: expected {want}, but it is not set")),
            }
        }
        for (label, list, counts) in
            [("ticked", &self.expect_ticked, &ticked), ("halted", &self.expect_halted, &halted)]
        {
            for (p, want) in list {
                let got: u64 = p.leaves.iter().map(|id| counts[id.0 as usize]).sum();
                if got != *want {
                    failures.push(format!("{label} `{}`: expected {want}, got {got}", p.text));
                }
            }
        }
        TestResult { name: self.name.clone(), failures, ticks, status }
    }
}

impl TestFile {
    /// Run every test of the file.
    pub fn run(&self) -> Vec<TestResult> {
        self.cases.iter().map(|c| c.run(&self.program)).collect()
    }
}
