//! The tree-test harness (`sparta_engine::testing`, `sparta test`): a passing test passes, every
//! kind of wrong expectation fails with a message naming what differed, substitutes answer as
//! scripted and keep their leaves' ports, and malformed test files are refused with a position.
//! Trees and test files are written into a fresh temp dir per test.

use std::path::Path;
use std::process::Command;

use sparta_behaviors::Status;
use sparta_engine::default_registry;
use sparta_engine::diag::Diagnostic;
use sparta_engine::testing::{self, TestFile, TestResult};

mod support;
use support::TempDir;

/// A temp dir holding the fixture trees below.
fn fixture_dir(tag: &str) -> TempDir {
    let d = TempDir::new(&format!("treetest-{tag}"));
    d.write("tree.yaml", TREE);
    d.write("hang.yaml", HANG);
    d.write("loop.yaml", LOOP);
    d
}

// ---------------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------------

/// Three leaves in a row. At dt = 0.1 s: `work` succeeds at tick 1, `slow` (0.3 s) starts at
/// tick 1 and succeeds at tick 4, where `finish` runs: 4 ticks, `slow` ticked 4 times.
const TREE: &str = "blackboard:
  count: 0
  done: false
  energy: 5
trees:
  main:
    sequence:
      - name: work
        action: increment
        with: { key: count }
      - name: slow
        wait: 0.3
      - name: finish
        action: set
        with: { key: done, value: true }
";

/// A leaf that never finishes under a 0.5 s timeout: ticked at ticks 1..=6 (t = 0 … 0.5 s), the
/// deadline fires at tick 6 and `hang` is halted once.
const HANG: &str = "trees:
  main:
    timeout: 0.5
    do:
      name: hang
      action: running
";

/// A loop whose condition is the only `check` of the tree.
const LOOP: &str = "blackboard: { energy: 10, count: 0 }
trees:
  main:
    while: \"energy > 3\"
    do:
      - action: increment
        with: { key: count }
";

fn load(dir: &TempDir, name: &str, text: &str) -> Result<TestFile, Vec<Diagnostic>> {
    let path = dir.write(name, text);
    testing::load(&path, &default_registry())
}

fn loaded(dir: &TempDir, name: &str, text: &str) -> TestFile {
    load(dir, name, text).unwrap_or_else(|ds| {
        panic!("test file refused:\n{}", ds.iter().map(Diagnostic::headline).collect::<Vec<_>>().join("\n"))
    })
}

fn refused(dir: &TempDir, name: &str, text: &str) -> Vec<Diagnostic> {
    match load(dir, name, text) {
        Ok(_) => panic!("test file should be refused:\n{text}"),
        Err(ds) => {
            assert!(!ds.is_empty(), "refused without a diagnostic");
            ds
        }
    }
}

fn run(dir: &TempDir, text: &str) -> Vec<TestResult> {
    loaded(dir, "t.test.yaml", text).run()
}

/// Assert position and message words of `d`.
fn at(d: &Diagnostic, line: u32, col: u32, words: &[&str]) {
    assert_eq!((d.pos.line, d.pos.col), (line, col), "wrong position: {}", d.headline());
    for w in words {
        assert!(d.message.contains(w), "message lacks {w:?}: {}", d.headline());
    }
}

fn helps(d: &Diagnostic, words: &[&str]) {
    let help = d.help.as_deref().unwrap_or_else(|| panic!("no help: {}", d.headline()));
    for w in words {
        assert!(help.contains(w), "help lacks {w:?}: {}", d.headline());
    }
}

fn assert_passed(r: &TestResult) {
    assert!(r.passed(), "test `{}` failed: {:?}", r.name, r.failures);
}

// ---------------------------------------------------------------------------------------------
// Passing and failing
// ---------------------------------------------------------------------------------------------

#[test]
fn a_passing_test_passes() {
    let dir = fixture_dir("pass");
    let rs = run(
        &dir,
        "tree: tree.yaml
tests:
  - name: runs_through
    expect:
      status: success
      ticks: 4
      blackboard: { count: 1, done: true }
      ticked: { work: 1, slow: 4, finish: 1, \"main/*\": 6 }
      halted: { slow: 0 }
",
    );
    assert_eq!(rs.len(), 1);
    assert_passed(&rs[0]);
    assert_eq!((rs[0].ticks, rs[0].status), (4, Status::Success));
}

#[test]
fn wrong_expectations_fail_naming_what_differed() {
    let dir = fixture_dir("fail");
    let rs = run(
        &dir,
        "tree: tree.yaml
tests:
  - name: wrong_status
    expect: { status: failure }
  - name: wrong_ticks
    expect: { ticks: 5 }
  - name: wrong_blackboard
    expect: { blackboard: { count: 2, done: true } }
  - name: wrong_ticked
    expect: { ticked: { slow: 3 } }
  - name: wrong_halted
    expect: { halted: { slow: 1 } }
  - name: right
    expect: { status: success, ticks: 4 }
",
    );
    let want = [
        ("wrong_status", "status: expected failure, got success after 4 ticks"),
        ("wrong_ticks", "ticks: expected 5, got 4"),
        ("wrong_blackboard", "blackboard `count`: expected 2, got 1"),
        ("wrong_ticked", "ticked `slow`: expected 3, got 4"),
        ("wrong_halted", "halted `slow`: expected 1, got 0"),
    ];
    assert_eq!(rs.len(), want.len() + 1);
    for (r, (name, failure)) in rs.iter().zip(want) {
        assert_eq!(r.name, name);
        assert!(!r.passed(), "`{name}` should fail");
        assert_eq!(r.failures, [failure], "`{name}`");
    }
    assert_passed(&rs[5]);

    // Halting counted for real: the hanging leaf is halted once by the timeout.
    let rs = loaded(
        &dir,
        "h.test.yaml",
        "tree: hang.yaml
tests:
  - name: right
    expect: { status: failure, ticks: 6, ticked: { hang: 6 }, halted: { hang: 1 } }
  - name: wrong
    expect: { halted: { hang: 0 }, ticked: { hang: 5 } }
",
    )
    .run();
    assert_passed(&rs[0]);
    assert_eq!(rs[1].failures, ["ticked `hang`: expected 5, got 6", "halted `hang`: expected 0, got 1"]);
}

// ---------------------------------------------------------------------------------------------
// Substitutes
// ---------------------------------------------------------------------------------------------

#[test]
fn returns_running_for_some_ticks_then_a_status() {
    let dir = fixture_dir("script");
    let rs = run(
        &dir,
        "tree: tree.yaml
tests:
  - name: running_then_success
    substitute:
      slow: { returns: running, ticks: 2, then: success }
    expect: { status: success, ticks: 3, ticked: { slow: 3 }, blackboard: { done: true } }
  - name: running_then_failure
    substitute:
      slow: { returns: running, ticks: 2, then: failure }
    expect: { status: failure, ticks: 3, ticked: { finish: 0 }, blackboard: { done: false } }
  - name: always_failure
    substitute:
      work: { returns: failure }
    expect: { status: failure, ticks: 1, ticked: { slow: 0 }, blackboard: { count: 0 } }
  - name: by_path_glob
    substitute:
      \"main/s*\": { returns: success }
    expect: { status: success, ticks: 1 }
",
    );
    for r in &rs {
        assert_passed(r);
    }
}

#[test]
fn when_substitution_answers_by_expression() {
    let dir = fixture_dir("when");
    let rs = run(
        &dir,
        "tree: tree.yaml
tests:
  - name: holds
    blackboard: { energy: 5 }
    substitute:
      finish: { when: \"energy > 2 && count == 1\", writes: { done: true } }
    expect: { status: success, blackboard: { done: true } }
  - name: does_not_hold
    blackboard: { energy: 1 }
    substitute:
      finish: { when: \"energy > 2\" }
    expect: { status: failure, ticks: 4, blackboard: { done: false } }
",
    );
    for r in &rs {
        assert_passed(r);
    }
}

/// A `while` condition that is substituted still answers as a condition: success keeps the
/// loop going, failure ends it.
#[test]
fn a_substituted_while_condition_keeps_its_meaning() {
    let dir = fixture_dir("guard");
    let rs = loaded(
        &dir,
        "l.test.yaml",
        "tree: loop.yaml
tests:
  - name: scripted
    substitute:
      check: { returns: success, ticks: 3, then: failure }
    expect: { status: success, blackboard: { count: 3 }, ticked: { check: 4 } }
  - name: by_expression
    substitute:
      check: { when: \"count < 2\" }
    expect: { status: success, blackboard: { count: 2 } }
",
    )
    .run();
    for r in &rs {
        assert_passed(r);
    }
}

#[test]
fn a_pattern_matching_no_leaf_is_a_load_error_with_a_position() {
    let dir = fixture_dir("nomatch");
    let ds = refused(
        &dir,
        "t.test.yaml",
        "tree: tree.yaml
tests:
  - name: a
    substitute:
      nothing_here: { returns: failure }
    expect: { status: failure }
",
    );
    at(&ds[0], 5, 7, &["`nothing_here` matches no leaf of the tree"]);
    helps(&ds[0], &["main/work", "main/slow", "main/finish"]);

    let ds = refused(
        &dir,
        "t.test.yaml",
        "tree: tree.yaml
tests:
  - name: a
    substitute:
      \"main/**/nope\": { returns: failure }
    expect: { status: failure }
",
    );
    at(&ds[0], 5, 7, &["`main/**/nope` matches no leaf"]);

    // In `expect` too.
    let ds = refused(
        &dir,
        "t.test.yaml",
        "tree: tree.yaml\ntests:\n  - name: a\n    expect: { ticked: { wrok: 1 } }\n",
    );
    at(&ds[0], 4, 25, &["`wrok` matches no leaf"]);
    helps(&ds[0], &["main/work"]);
}

#[test]
fn a_substitute_keeps_its_leafs_ports() {
    let dir = fixture_dir("ports");
    let ds = refused(
        &dir,
        "t.test.yaml",
        "tree: tree.yaml
tests:
  - name: a
    substitute:
      work: { writes: { done: true } }
    expect: { status: success }
",
    );
    at(&ds[0], 5, 25, &["keeps its leaf's ports", "`work` writes count", "not `done`"]);

    // A leaf that writes nothing.
    let ds = refused(
        &dir,
        "t.test.yaml",
        "tree: tree.yaml
tests:
  - name: a
    substitute:
      slow: { writes: { count: 3 } }
    expect: { status: success }
",
    );
    at(&ds[0], 5, 25, &["keeps its leaf's ports", "writes no keys"]);

    // A declared key, but the wrong type.
    let ds = refused(
        &dir,
        "t.test.yaml",
        "tree: tree.yaml
tests:
  - name: a
    substitute:
      work: { writes: { count: yes } }
    expect: { status: success }
",
    );
    at(&ds[0], 5, 32, &["`count` is int", "given"]);
}

// ---------------------------------------------------------------------------------------------
// Malformed test files
// ---------------------------------------------------------------------------------------------

#[test]
fn a_test_without_expect_is_refused() {
    let dir = fixture_dir("noexpect");
    let ds = refused(
        &dir,
        "t.test.yaml",
        "tree: tree.yaml
tests:
  - name: a
    substitute:
      work: { returns: failure }
",
    );
    at(&ds[0], 3, 5, &["test `a` has no `expect`"]);
}

#[test]
fn unknown_keys_are_refused_with_a_suggestion() {
    let dir = fixture_dir("keys");
    for (text, line, col, key, near) in [
        ("tree: tree.yaml\ntest:\n  - name: a\n    expect: { status: success }\n", 2, 1, "test", "tests"),
        (
            "tree: tree.yaml\ntests:\n  - name: a\n    substitue:\n      work: { returns: failure }\n    expect: { status: failure }\n",
            4,
            5,
            "substitue",
            "substitute",
        ),
        (
            "tree: tree.yaml\ntests:\n  - name: a\n    substitute:\n      work: { retuns: failure }\n    expect: { status: failure }\n",
            5,
            15,
            "retuns",
            "returns",
        ),
        ("tree: tree.yaml\ntests:\n  - name: a\n    expect: { staus: failure }\n", 4, 15, "staus", "status"),
    ] {
        let ds = refused(&dir, "t.test.yaml", text);
        at(&ds[0], line, col, &[&format!("unknown key `{key}`")]);
        helps(&ds[0], &[&format!("did you mean `{near}`?")]);
    }
}

#[test]
fn a_tree_that_does_not_pass_check_is_refused() {
    let dir = fixture_dir("badtree");
    dir.write("bad.yaml", "trees:\n  main:\n    action: incremnt\n    with: { key: n }\n");
    let ds = refused(
        &dir,
        "t.test.yaml",
        "# a test of a broken tree\ntree: bad.yaml\ntests:\n  - name: a\n    expect: { status: success }\n",
    );
    assert!(ds.len() >= 2, "the tree's own diagnostics follow");
    at(&ds[0], 2, 7, &["the tree `bad.yaml` does not pass `sparta check`"]);
    assert!(ds[0].path.ends_with("t.test.yaml"), "{}", ds[0].headline());
    assert!(ds[1].path.ends_with("bad.yaml"), "{}", ds[1].headline());
    at(&ds[1], 3, 5, &["unknown action `incremnt`"]);

    // A tree file that does not exist.
    let ds = refused(
        &dir,
        "t.test.yaml",
        "tree: nothere.yaml\ntests:\n  - name: a\n    expect: { status: success }\n",
    );
    at(&ds[0], 1, 7, &["`nothere.yaml`"]);
}

// ---------------------------------------------------------------------------------------------
// The binary
// ---------------------------------------------------------------------------------------------

fn sparta_test(path: &Path) -> (Option<i32>, String) {
    let out =
        Command::new(env!("CARGO_BIN_EXE_sparta")).arg("test").arg(path).output().expect("run sparta test");
    (out.status.code(), String::from_utf8(out.stderr).expect("utf-8 stderr"))
}

fn last_line(s: &str) -> &str {
    s.trim_end().lines().last().unwrap_or("")
}

#[test]
fn binary_sparta_test_counts_and_exit_codes() {
    let dir = fixture_dir("bin");
    let good = dir.write(
        "good.test.yaml",
        "tree: tree.yaml\ntests:\n  - name: a\n    expect: { status: success }\n  - name: b\n    expect: { ticks: 4 }\n",
    );
    let (code, err) = sparta_test(&good);
    assert_eq!(last_line(&err), "2 passed, 0 failed", "{err}");
    assert_eq!(code, Some(0), "{err}");
    assert!(err.contains("::a ... ok"), "{err}");

    let failing = dir.write(
        "failing.test.yaml",
        "tree: tree.yaml\ntests:\n  - name: a\n    expect: { status: success }\n  - name: b\n    expect: { ticks: 7 }\n",
    );
    let (code, err) = sparta_test(&failing);
    assert_eq!(last_line(&err), "1 passed, 1 failed", "{err}");
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("::b ... FAILED"), "{err}");
    assert!(err.contains("ticks: expected 7, got 4"), "{err}");

    let bad = dir.write("bad.test.yaml", "tree: tree.yaml\ntests:\n  - name: a\n");
    let (code, err) = sparta_test(&bad);
    assert_eq!(last_line(&err), "0 passed, 0 failed", "{err}");
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("has no `expect`"), "{err}");

    // A bad file among good ones: the good ones still run, and the exit code says bad input.
    let (code, err) = {
        let out = Command::new(env!("CARGO_BIN_EXE_sparta"))
            .arg("test")
            .args([&good, &bad])
            .output()
            .expect("run sparta test");
        (out.status.code(), String::from_utf8(out.stderr).expect("utf-8 stderr"))
    };
    assert_eq!(last_line(&err), "2 passed, 0 failed", "{err}");
    assert_eq!(code, Some(2), "{err}");
}
