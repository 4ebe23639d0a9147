//! One test per error class of `sparta check`, through the library: every mistake a tree can
//! hold is reported at the line (and, where it means something, the column) of the offending
//! text, in words, with a suggestion where one exists. The last tests run the real binary with
//! `--json`.

use std::path::Path;
use std::process::Command;

use sparta_engine::default_registry;
use sparta_engine::diag::Diagnostic;
use sparta_engine::tree::{load_program, program_from_str};

mod support;
use support::TempDir;

// ---------------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------------

fn headlines(ds: &[Diagnostic]) -> String {
    ds.iter().map(Diagnostic::headline).collect::<Vec<_>>().join("\n")
}

/// Every diagnostic for `text`, read as `t.yaml`; panics if the tree compiles.
fn diags(text: &str) -> Vec<Diagnostic> {
    match program_from_str(Path::new("t.yaml"), text, &default_registry()) {
        Ok(_) => panic!("this tree should not pass `sparta check`:\n{text}"),
        Err(ds) => {
            assert!(!ds.is_empty(), "refused without a diagnostic:\n{text}");
            ds
        }
    }
}

/// The only diagnostic for `text`.
fn one(text: &str) -> Diagnostic {
    let ds = diags(text);
    assert_eq!(ds.len(), 1, "expected exactly one diagnostic, got:\n{}", headlines(&ds));
    ds.into_iter().next().unwrap()
}

/// Assert the position of `d`.
fn at(d: &Diagnostic, line: u32, col: u32) {
    assert_eq!((d.pos.line, d.pos.col), (line, col), "wrong position: {}", d.headline());
}

/// Assert that the message of `d` holds every one of `words`.
fn says(d: &Diagnostic, words: &[&str]) {
    for w in words {
        assert!(d.message.contains(w), "message lacks {w:?}: {}", d.headline());
    }
}

/// Assert that the help of `d` holds every one of `words`.
fn helps(d: &Diagnostic, words: &[&str]) {
    let help = d.help.as_deref().unwrap_or_else(|| panic!("no help: {}", d.headline()));
    for w in words {
        assert!(help.contains(w), "help lacks {w:?}: {}", d.headline());
    }
}

fn load_err(path: &Path) -> Vec<Diagnostic> {
    match load_program(path, &default_registry()) {
        Ok(_) => panic!("{} should not pass `sparta check`", path.display()),
        Err(ds) => ds,
    }
}

// ---------------------------------------------------------------------------------------------
// Structure
// ---------------------------------------------------------------------------------------------

#[test]
fn unknown_node_kind_suggests_the_nearest() {
    let d = one("trees:\n  main:\n    sequnce:\n      - action: succeed\n");
    at(&d, 3, 5);
    says(&d, &["unknown key `sequnce`", "node kind"]);
    helps(&d, &["did you mean `sequence`?"]);
    assert!(d.headline().starts_with("t.yaml:3:5: unknown key `sequnce`"), "{}", d.headline());
    assert!(d.headline().ends_with("(did you mean `sequence`?)"), "{}", d.headline());
}

#[test]
fn two_kinds_in_one_node() {
    let d = one("trees:\n  main:\n    action: succeed\n    wait: 1.0\n");
    at(&d, 4, 5); // the second kind
    says(&d, &["two kinds", "`action`", "`wait`", "sequence"]);
}

#[test]
fn unknown_key_in_a_node_suggests_the_nearest() {
    let d = one("trees:\n  main:\n    action: succeed\n    wiht: {}\n");
    at(&d, 4, 5);
    says(&d, &["unknown key `wiht`", "in an `action` node"]);
    helps(&d, &["did you mean `with`?"]);

    let d = one("trees:\n  main:\n    retry: 2\n    doo: { action: succeed }\n");
    at(&d, 4, 5);
    says(&d, &["unknown key `doo`", "in a `retry` node"]);
    helps(&d, &["`do`"]);
}

// ---------------------------------------------------------------------------------------------
// Leaves and their parameters
// ---------------------------------------------------------------------------------------------

#[test]
fn unknown_action_suggests_the_nearest() {
    let d = one("blackboard: { n: 0 }\ntrees:\n  main:\n    action: incremnt\n    with: { key: n }\n");
    at(&d, 4, 5);
    says(&d, &["unknown action `incremnt`"]);
    helps(&d, &["did you mean `increment`?"]);

    let d = one("trees:\n  main:\n    condition: alwys\n");
    at(&d, 3, 5);
    says(&d, &["unknown condition `alwys`"]);
    helps(&d, &["`always`"]);
}

#[test]
fn action_used_with_a_condition_leaf_and_vice_versa() {
    let ds = diags(
        "blackboard: { f: true }
trees:
  main:
    sequence:
      - action: always
      - action: never
      - action: is_true
        with: { value: \"{f}\" }
      - condition: succeed
      - condition: log
        with: { message: hi }
",
    );
    assert_eq!(ds.len(), 5, "{}", headlines(&ds));
    for (d, (line, leaf, right)) in ds.iter().zip([
        (5, "always", "condition"),
        (6, "never", "condition"),
        (7, "is_true", "condition"),
        (9, "succeed", "action"),
        (10, "log", "action"),
    ]) {
        at(d, line, 9);
        says(d, &[&format!("`{leaf}` is a"), &format!("write `{right}: {leaf}`")]);
    }
}

#[test]
fn unknown_parameter_suggests_the_nearest() {
    let d = one("trees:\n  main:\n    action: increment\n    with: { key: n, bye: 2 }\n");
    at(&d, 4, 21);
    says(&d, &["`increment` has no parameter `bye`"]);
    helps(&d, &["did you mean `by`?"]);

    // Without a near name the help lists the parameters.
    let d = one("trees:\n  main:\n    action: increment\n    with: { key: n, zzz: 2 }\n");
    at(&d, 4, 21);
    helps(&d, &["key", "by"]);

    // A leaf without parameters says so.
    let d = one("trees:\n  main:\n    action: succeed\n    with: { speed: 2 }\n");
    at(&d, 4, 13);
    says(&d, &["`succeed` takes no parameters", "`speed`"]);
}

#[test]
fn missing_required_parameter_names_it_with_its_type_and_doc() {
    let d = one("trees:\n  main:\n    action: log\n");
    at(&d, 3, 5);
    says(&d, &["`log` needs parameter `message`", "text", "text for the trace"]);

    let d = one("trees:\n  main:\n    sequence:\n      - action: increment\n        with: { by: 2 }\n");
    at(&d, 4, 9);
    says(&d, &["`increment` needs parameter `key`", "int", "counter to change"]);
}

#[test]
fn mistyped_literal_parameters() {
    // `wait` takes seconds.
    let d = one("trees:\n  main:\n    sequence:\n      - wait: true\n");
    at(&d, 4, 15);
    says(&d, &["`wait`", "seconds"]);

    // An int parameter given a float.
    let d =
        one("blackboard: { n: 0 }\ntrees:\n  main:\n    action: increment\n    with: { key: n, by: 1.5 }\n");
    at(&d, 5, 21);
    says(&d, &["`by` of `increment` is int", "float is given"]);

    // A text parameter given a number.
    let d = one("trees:\n  main:\n    action: log\n    with: { message: 3 }\n");
    at(&d, 4, 13);
    says(&d, &["`message` of `log` is text", "int is given"]);

    // An int is accepted where a float is expected.
    assert!(
        program_from_str(Path::new("t.yaml"), "trees:\n  main:\n    wait: 1\n", &default_registry()).is_ok()
    );
}

#[test]
fn output_parameter_given_a_non_key() {
    let d = one("trees:\n  main:\n    action: increment\n    with: { key: 3 }\n");
    at(&d, 4, 13);
    says(&d, &["`key` of `increment`", "names the blackboard key it writes"]);

    let d = one("trees:\n  main:\n    action: increment\n    with: { key: \"not a key\" }\n");
    at(&d, 4, 13);
    says(&d, &["names the blackboard key it writes"]);

    // Through a subtree parameter bound to a constant.
    let d = one("trees:
  main:
    subtree: count
    with: { counter: 3 }
  count:
    params: { counter: ~ }
    body:
      action: increment
      with: { key: \"{counter}\" }
");
    at(&d, 9, 15);
    says(&d, &["`key` of `increment`", "bound to a constant"]);
}

// ---------------------------------------------------------------------------------------------
// The blackboard
// ---------------------------------------------------------------------------------------------

#[test]
fn key_type_clash_between_initial_value_and_use() {
    let d =
        one("blackboard: { flag: true }\ntrees:\n  main:\n    action: increment\n    with: { key: flag }\n");
    at(&d, 5, 13);
    says(&d, &["blackboard key `flag` is bool", "given that type at t.yaml:1", "int is used here"]);

    // Between two uses: the first one fixes the type.
    let d = one("blackboard: { flag: true }
trees:
  main:
    sequence:
      - action: increment
        with: { key: n }
      - condition: is_true
        with: { value: \"{n}\" }
");
    at(&d, 8, 17);
    says(&d, &["blackboard key `n` is int", "t.yaml:6", "bool is used here"]);
}

#[test]
fn key_read_but_never_written_suggests_a_similar_key() {
    let d = one(
        "blackboard: { energy: 3 }\ntrees:\n  main:\n    condition: is_true\n    with: { value: \"{enrgy}\" }\n",
    );
    at(&d, 5, 13);
    says(&d, &["blackboard key `enrgy`", "read here but never written or initialised"]);
    helps(&d, &["did you mean `energy`?"]);

    // In an expression, with no similar key: the help says how to initialise it.
    let d = one("trees:\n  main:\n    check: \"zzz > 1\"\n");
    at(&d, 3, 5);
    says(&d, &["blackboard key `zzz`", "never written or initialised"]);
    helps(&d, &["`zzz: …`", "`blackboard:`"]);

    // A key written by a leaf counts as written.
    let ok = "trees:\n  main:\n    sequence:\n      - action: increment\n        with: { key: n }\n      - check: \"n > 0\"\n";
    assert!(program_from_str(Path::new("t.yaml"), ok, &default_registry()).is_ok());
}

// ---------------------------------------------------------------------------------------------
// Expressions
// ---------------------------------------------------------------------------------------------

const BB: &str = "blackboard: { flag: true, x: 1.0, n: 2, name: \"a\" }\n";

fn expr_diag(expr: &str) -> Diagnostic {
    one(&format!("{BB}trees:\n  main:\n    check: '{expr}'\n"))
}

/// Words of evalexpr's own messages and debug output, which a tree author should never see.
const INTERNALS: &[&str] = &["Value::", "Float(", "Int(", "Boolean(", "String(", "Tuple(", "Expected a"];

fn plain_words(d: &Diagnostic) {
    for w in INTERNALS {
        assert!(!d.message.contains(w), "evalexpr internals ({w:?}) in: {}", d.headline());
    }
}

#[test]
fn expression_that_is_not_boolean() {
    let d = expr_diag("x + 1");
    at(&d, 4, 5);
    says(&d, &["`x + 1`", "must be true or false", "number"]);
    plain_words(&d);

    let d = expr_diag("name");
    says(&d, &["must be true or false", "text"]);

    // In a `while`, the position is that of the expression.
    let d = one(&format!("{BB}trees:\n  main:\n    while: \"n * 2\"\n    do: {{ action: succeed }}\n"));
    at(&d, 4, 12);
    says(&d, &["must be true or false"]);
}

#[test]
fn expression_type_errors_are_in_plain_words() {
    for (expr, words) in [
        ("flag > 2", &["needs a number or text", "a boolean", "flag: bool"][..]),
        ("x && flag", &["needs true or false", "decimal number", "x: float", "flag: bool"]),
        ("!x", &["needs true or false", "number"]),
        ("name * 2 > x", &["needs a number", "text", "name: text"]),
        ("floor(flag) > 0", &["needs a number", "a boolean"]),
        ("name + 1 > 0", &["types that do not go together"]),
        ("foo(x)", &["`foo`", "not a known function"]),
        ("x > ", &["incomplete"]),
    ] {
        let d = expr_diag(expr);
        at(&d, 4, 5);
        says(&d, &[&format!("`{expr}`")]);
        says(&d, words);
        plain_words(&d);
    }
}

/// Built-in functions given the wrong number of arguments fall through to evalexpr's own
/// message (`Expected a Value::Tuple, but got Float(0.0).`). The translation lives in
/// `engine/src/expr.rs` (`explain`), outside what this change may touch.
#[test]
fn expression_arity_errors_are_in_plain_words() {
    for expr in ["max(x) > 0", "min(n) > 0", "math::pow(x) > 0", "if(flag, 1) > 0"] {
        plain_words(&expr_diag(expr));
    }
}

/// evalexpr's `shl` builtin shifts with `<<`, which panics in debug builds on a shift of 64 or
/// more; the trial evaluation at load time then panics `sparta check`. Guarding it belongs in
/// `engine/src/expr.rs`.
#[test]
fn expression_with_an_overflowing_shift_is_refused_not_a_panic() {
    let d = expr_diag("shl(n, 100) > 0");
    at(&d, 4, 5);
    plain_words(&d);
}

#[test]
fn expression_that_assigns() {
    for expr in ["x = 3", "x += 1"] {
        let d = expr_diag(expr);
        at(&d, 4, 5);
        says(&d, &[&format!("`{expr}`"), "assigns", "may only read"]);
    }
}

// ---------------------------------------------------------------------------------------------
// Subtrees
// ---------------------------------------------------------------------------------------------

#[test]
fn unknown_subtree_suggests_the_nearest() {
    let d = one("trees:\n  main:\n    subtree: vist\n  visit:\n    action: succeed\n");
    at(&d, 3, 5);
    says(&d, &["unknown subtree `vist`"]);
    helps(&d, &["did you mean `visit`?"]);

    let d = one("trees:\n  main:\n    subtree: zzz\n  visit:\n    action: succeed\n");
    helps(&d, &["defined trees", "main", "visit"]);
}

#[test]
fn subtree_cycle_shows_the_cycle() {
    let d = one("main: a
trees:
  a:
    subtree: b
  b:
    sequence:
      - action: succeed
      - subtree: a
");
    at(&d, 8, 9);
    says(&d, &["subtree cycle", "a → b → a"]);

    // A tree calling itself.
    let d = one("trees:\n  main:\n    fallback:\n      - action: fail\n      - subtree: main\n");
    at(&d, 5, 9);
    says(&d, &["main → main"]);
}

const VISIT: &str = "  visit:
    params: { counter: ~, seconds: 1.0 }
    body:
      sequence:
        - wait: \"{seconds}\"
        - action: increment
          with: { key: \"{counter}\" }
";

#[test]
fn missing_required_subtree_parameter() {
    let d = one(&format!("trees:\n  main:\n    subtree: visit\n    with: {{ seconds: 2 }}\n{VISIT}"));
    at(&d, 3, 5);
    says(&d, &["subtree `visit` needs parameter `counter`"]);
}

#[test]
fn unknown_subtree_parameter_suggests_the_nearest() {
    let d =
        one(&format!("trees:\n  main:\n    subtree: visit\n    with: {{ counter: n, secs: 2 }}\n{VISIT}"));
    at(&d, 4, 25);
    says(&d, &["subtree `visit` has no parameter `secs`"]);
    helps(&d, &["did you mean `seconds`?"]);

    let d = one("trees:\n  main:\n    subtree: leaf\n    with: { x: 1 }\n  leaf:\n    action: succeed\n");
    at(&d, 4, 13);
    helps(&d, &["declares no `params`"]);
}

// ---------------------------------------------------------------------------------------------
// Composites and decorators
// ---------------------------------------------------------------------------------------------

#[test]
fn empty_composites() {
    let d = one("trees:\n  main:\n    sequence: []\n");
    at(&d, 3, 15);
    says(&d, &["`sequence` has no children"]);

    let d = one("trees:\n  main:\n    fallback: []\n");
    at(&d, 3, 15);
    says(&d, &["`fallback` has no children"]);

    let d = one("trees:\n  main:\n    while: \"true\"\n    do: []\n");
    at(&d, 4, 9);
    says(&d, &["has no children"]);
}

#[test]
fn retry_counts_out_of_range() {
    for n in ["0", "100000", "-1", "2.5", "many"] {
        let d = one(&format!("trees:\n  main:\n    retry: {n}\n    do: {{ action: succeed }}\n"));
        at(&d, 3, 12);
        says(&d, &["`retry` is a whole number from 1 to 1000"]);
    }
    let d = one("trees:\n  main:\n    repeat: 0\n    do: { action: succeed }\n");
    at(&d, 3, 13);
    says(&d, &["`repeat` is a whole number from 1 to 1000", "`forever`"]);
}

#[test]
fn timeout_must_be_positive() {
    for s in ["-1", "0", "soon"] {
        let d = one(&format!("trees:\n  main:\n    timeout: {s}\n    do: {{ action: succeed }}\n"));
        at(&d, 3, 14);
        says(&d, &["`timeout` is a number of seconds greater than 0"]);
    }
}

#[test]
fn while_condition_must_not_be_an_action() {
    let d = one("trees:\n  main:\n    while: { action: succeed }\n    do: { action: succeed }\n");
    at(&d, 3, 14);
    says(&d, &["condition of `while`", "expression or a `condition:` leaf"]);

    let d = one(
        "trees:\n  main:\n    while:\n      sequence: [{ condition: always }]\n    do: { action: succeed }\n",
    );
    at(&d, 4, 7);
    says(&d, &["condition of `while`"]);

    // A condition leaf is fine.
    let ok = "trees:\n  main:\n    while: { condition: never }\n    do: { action: succeed }\n";
    assert!(program_from_str(Path::new("t.yaml"), ok, &default_registry()).is_ok());
}

// ---------------------------------------------------------------------------------------------
// Files
// ---------------------------------------------------------------------------------------------

#[test]
fn main_naming_an_unknown_tree() {
    let d = one("main: patrl\ntrees:\n  patrol:\n    action: succeed\n  other:\n    action: succeed\n");
    at(&d, 1, 7);
    says(&d, &["`main` names tree `patrl`", "not defined"]);
    helps(&d, &["did you mean `patrol`?"]);
}

#[test]
fn tree_defined_twice_across_an_include() {
    let dir = TempDir::new("twice");
    let top = dir.write(
        "top.yaml",
        "include: [lib.yaml]\ntrees:\n  main:\n    subtree: shared\n  shared:\n    action: succeed\n",
    );
    dir.write("lib.yaml", "trees:\n  other:\n    action: succeed\n  shared:\n    action: fail\n");
    let ds = load_err(&top);
    assert_eq!(ds.len(), 1, "{}", headlines(&ds));
    let d = &ds[0];
    assert!(d.path.ends_with("lib.yaml"), "reported in the second definition's file: {}", d.headline());
    at(d, 4, 3);
    says(d, &["tree `shared` is defined twice", "top.yaml:5"]);
}

#[test]
fn include_of_a_missing_file_points_at_the_include_entry() {
    let dir = TempDir::new("missing");
    dir.write("lib.yaml", "trees:\n  other:\n    action: succeed\n");
    let top = dir.write(
        "top.yaml",
        "trees:\n  main:\n    action: succeed\ninclude:\n  - lib.yaml\n  - nothere.yaml\n",
    );
    let ds = load_err(&top);
    assert_eq!(ds.len(), 1, "{}", headlines(&ds));
    let d = &ds[0];
    assert!(d.path.ends_with("top.yaml"), "{}", d.headline());
    at(d, 6, 5);
    says(d, &["cannot include `nothere.yaml`"]);

    // The single-string form too.
    let top = dir.write("one.yaml", "include: gone.yaml\ntrees:\n  main:\n    action: succeed\n");
    let ds = load_err(&top);
    at(&ds[0], 1, 10);
    says(&ds[0], &["cannot include `gone.yaml`"]);
}

#[test]
fn several_problems_are_all_reported() {
    let ds = diags(
        "blackboard: { n: 0 }
trees:
  main:
    sequence:
      - action: incremnt
        with: { key: n }
      - action: log
      - condition: is_true
        with: { value: \"{missing_key}\" }
      - subtree: nowhere
      - check: \"n = 1\"
",
    );
    assert!(ds.len() >= 3, "{}", headlines(&ds));
    let mut found: Vec<(u32, u32)> = ds.iter().map(|d| (d.pos.line, d.pos.col)).collect();
    found.sort_unstable();
    assert_eq!(found, [(5, 9), (7, 9), (9, 17), (10, 9), (11, 9)], "{}", headlines(&ds));
    for (line, words) in [
        (5, "unknown action `incremnt`"),
        (7, "needs parameter `message`"),
        (9, "`missing_key`"),
        (10, "unknown subtree `nowhere`"),
        (11, "assigns"),
    ] {
        let d = ds.iter().find(|d| d.pos.line == line).unwrap();
        says(d, &[words]);
    }
}

// ---------------------------------------------------------------------------------------------
// The binary
// ---------------------------------------------------------------------------------------------

fn check_json(path: &Path) -> (Option<i32>, serde_json::Value) {
    let out = Command::new(env!("CARGO_BIN_EXE_sparta"))
        .arg("check")
        .arg(path)
        .arg("--json")
        .output()
        .expect("run sparta check");
    let stdout = String::from_utf8(out.stdout).expect("utf-8 stdout");
    assert_eq!(stdout.trim_end().lines().count(), 1, "one line of JSON on stdout:\n{stdout}");
    // `from_str` refuses trailing content: stdout is exactly one JSON value.
    let v: serde_json::Value =
        serde_json::from_str(&stdout).unwrap_or_else(|e| panic!("stdout is not JSON ({e}):\n{stdout}"));
    assert!(v.is_object(), "{v}");
    (out.status.code(), v)
}

#[test]
fn binary_check_json_on_a_bad_and_a_good_file() {
    let dir = TempDir::new("json");
    let bad = dir.write(
        "bad.yaml",
        "blackboard: { n: 0 }\ntrees:\n  main:\n    sequence:\n      - action: incremnt\n        with: { key: n }\n      - action: log\n",
    );
    let (code, v) = check_json(&bad);
    assert_eq!(code, Some(2), "{v}");
    assert_eq!(v["ok"], false, "{v}");
    let files = v["files"].as_array().expect("files");
    assert_eq!(files.len(), 1, "{v}");
    assert_eq!(files[0]["ok"], false, "{v}");
    let errors = files[0]["errors"].as_array().expect("errors");
    assert_eq!(errors.len(), 2, "{v}");
    let positions: Vec<(u64, u64)> =
        errors.iter().map(|e| (e["line"].as_u64().unwrap(), e["column"].as_u64().unwrap())).collect();
    assert_eq!(positions, [(5, 9), (7, 9)], "{v}");
    assert!(errors[0]["message"].as_str().unwrap().contains("unknown action `incremnt`"), "{v}");
    assert_eq!(errors[0]["help"], "did you mean `increment`?", "{v}");
    assert!(errors[1]["message"].as_str().unwrap().contains("`message`"), "{v}");
    assert!(errors[0]["path"].as_str().unwrap().ends_with("bad.yaml"), "{v}");

    let good = dir.write(
        "good.yaml",
        "blackboard: { n: 0 }\ntrees:\n  main:\n    sequence:\n      - action: increment\n        with: { key: n }\n      - check: \"n > 0\"\n",
    );
    let (code, v) = check_json(&good);
    assert_eq!(code, Some(0), "{v}");
    assert_eq!(v["ok"], true, "{v}");
    assert_eq!(v["files"][0]["ok"], true, "{v}");
    assert_eq!(v["files"][0]["errors"].as_array().map(Vec::len), Some(0), "{v}");
}
