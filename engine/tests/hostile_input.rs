//! Hostile input to the real `sparta check` binary: every case must be refused with exit code 2,
//! a first stderr line `path:line:column: message` (or `path: message` where no position is
//! known), no panic, and it must finish. Big inputs are generated here, never committed.
//!
//! The 20 s limit is a hang guard, not a timing assertion; the measured duration of every case
//! is printed (`cargo test -- --nocapture` shows it).

use std::path::Path;
use std::time::Duration;

mod support;
use support::{HANG_GUARD, TempDir, check_guarded};

struct Outcome {
    code: Option<i32>,
    stderr: String,
    elapsed: Duration,
}

impl Outcome {
    fn first_line(&self) -> &str {
        self.stderr.lines().next().unwrap_or("")
    }
}

/// Run `sparta check path` with the hang guard and print how long it took.
fn check(dir: &TempDir, case: &str, path: &Path) -> Outcome {
    let (code, stderr, elapsed) = check_guarded(path, &dir.0.join(format!("{case}.stderr")));
    eprintln!("hostile case {case:<22} exit {code:?} in {:>8.1} ms", elapsed.as_secs_f64() * 1e3);
    Outcome { code, stderr, elapsed }
}

/// Whether the headline carries a `line:column` after the path.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Position {
    /// `path:line:column: message`.
    Known,
    /// `path: message`.
    None,
    /// Either form is fine.
    Any,
}

/// Split `path:line:column: rest` into `(line, col, rest)`.
fn split_position(after_path: &str) -> Option<(u32, u32, &str)> {
    let (line, rest) = after_path.split_once(':')?;
    let (col, rest) = rest.split_once(':')?;
    Some((line.parse().ok()?, col.parse().ok()?, rest.strip_prefix(' ')?))
}

/// The shared assertions; returns the message part of the headline and the position, if any.
fn assert_refused(
    case: &str,
    path: &Path,
    out: &Outcome,
    position: Position,
) -> (String, Option<(u32, u32)>) {
    let shown = path.display().to_string();
    let first = out.first_line();
    assert_eq!(out.code, Some(2), "{case}: exit code; stderr:\n{}", clip(&out.stderr));
    assert!(!first.trim().is_empty(), "{case}: first stderr line is empty; stderr:\n{}", clip(&out.stderr));
    assert!(!out.stderr.contains("panicked"), "{case}: panicked:\n{}", clip(&out.stderr));
    assert!(!out.stderr.contains("RUST_BACKTRACE"), "{case}: backtrace hint:\n{}", clip(&out.stderr));
    assert!(out.elapsed < HANG_GUARD);
    let after = first
        .strip_prefix(shown.as_str())
        .and_then(|r| r.strip_prefix(':'))
        .unwrap_or_else(|| panic!("{case}: first line does not start with `{shown}:`: {}", clip(first)));
    let (message, pos) = match split_position(after) {
        Some((line, col, rest)) => (rest.to_owned(), Some((line, col))),
        None => (after.strip_prefix(' ').unwrap_or(after).to_owned(), None),
    };
    match (position, pos) {
        (Position::Known, None) => panic!("{case}: expected `line:column` in the headline: {}", clip(first)),
        (Position::Known, Some((line, col))) => {
            assert!(line >= 1 && col >= 1, "{case}: {}", clip(first))
        }
        (Position::None, Some(_)) => panic!("{case}: expected no position in the headline: {}", clip(first)),
        _ => {}
    }
    assert!(!message.trim().is_empty(), "{case}: empty message: {}", clip(first));
    (message, pos)
}

/// At most 600 characters of `s`, for failure messages about huge outputs.
fn clip(s: &str) -> String {
    if s.chars().count() <= 600 {
        s.to_owned()
    } else {
        format!("{}…", s.chars().take(600).collect::<String>())
    }
}

/// Write `bytes` as `name`, check it, apply the shared assertions, return message and position.
fn refused(tag: &str, name: &str, bytes: &[u8], position: Position) -> (String, Option<(u32, u32)>) {
    let dir = TempDir::new(tag);
    let path = dir.write(name, bytes);
    let out = check(&dir, tag, &path);
    assert_refused(tag, &path, &out, position)
}

fn assert_mentions(case: &str, message: &str, any_of: &[&str]) {
    let lower = message.to_lowercase();
    assert!(
        any_of.iter().any(|w| lower.contains(&w.to_lowercase())),
        "{case}: message should mention one of {any_of:?}: {}",
        clip(message)
    );
}

/// A fixed-seed xorshift64 stream, so the "random" input is the same on every run.
fn xorshift_bytes(n: usize, mut state: u64) -> Vec<u8> {
    let mut out = Vec::with_capacity(n);
    while out.len() < n {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        out.extend_from_slice(&state.to_le_bytes());
    }
    out.truncate(n);
    out
}

// ---------------------------------------------------------------------------------------------
// Malformed YAML
// ---------------------------------------------------------------------------------------------

#[test]
fn yaml_syntax_error() {
    let (msg, pos) = refused("syntax", "syntax.yaml", b"trees:\n  main: [unclosed, list\n", Position::Known);
    assert_eq!(pos.map(|p| p.0), Some(2), "{msg}");
    assert_mentions("syntax", &msg, &["bracket", "unclosed", "flow", "expected"]);
}

#[test]
fn tab_indentation() {
    let (msg, pos) = refused("tab", "tab.yaml", b"trees:\n\tmain:\n\t\twait: 1\n", Position::Known);
    assert_eq!(pos.map(|p| p.0), Some(2), "{msg}");
    assert_mentions("tab", &msg, &["tab"]);
}

#[test]
fn empty_file() {
    let (msg, _) = refused("empty", "empty.yaml", b"", Position::Any);
    assert_mentions("empty", &msg, &["no content", "empty"]);
}

#[test]
fn comment_only_file() {
    let (msg, _) =
        refused("comment", "comment.yaml", b"# nothing but a comment\n\n   # and another\n", Position::Any);
    assert_mentions("comment", &msg, &["no content", "empty"]);
}

#[test]
fn top_level_list() {
    let (msg, pos) = refused("list", "list.yaml", b"- sequence: [wait: 1]\n- wait: 2\n", Position::Known);
    assert_eq!(pos, Some((1, 1)), "{msg}");
    assert_mentions("list", &msg, &["mapping"]);
    assert_mentions("list", &msg, &["list"]);
}

#[test]
fn top_level_scalar() {
    let (msg, pos) = refused("scalar", "scalar.yaml", b"just some words\n", Position::Known);
    assert_eq!(pos, Some((1, 1)), "{msg}");
    assert_mentions("scalar", &msg, &["mapping"]);
    assert_mentions("scalar", &msg, &["string"]);
}

#[test]
fn duplicate_keys() {
    let text = b"trees:\n  main:\n    wait: 1\n  other:\n    wait: 2\n  main:\n    wait: 3\n";
    let (msg, pos) = refused("duplicate", "dup.yaml", text, Position::Known);
    assert_eq!(pos.map(|p| p.0), Some(6), "{msg}");
    assert_mentions("duplicate", &msg, &["duplicate"]);
    assert!(msg.contains("main"), "duplicate: message should name the key: {msg}");
    assert!(!msg.contains("DuplicateKeyPolicy"), "duplicate: message leaks a library option: {msg}");
}

#[test]
fn unknown_node_kind_suggests_the_nearest() {
    let text = b"trees:\n  main:\n    sequnce:\n      - wait: 1\n";
    let (msg, pos) = refused("unknown-kind", "kind.yaml", text, Position::Known);
    assert_eq!(pos, Some((3, 5)), "{msg}");
    assert!(msg.contains("sequnce"), "{msg}");
    assert!(msg.contains("did you mean `sequence`"), "{msg}");
}

// ---------------------------------------------------------------------------------------------
// Resource exhaustion
// ---------------------------------------------------------------------------------------------

/// Nine levels of anchors, each a list of nine aliases of the previous: 9^9 ≈ 387 million
/// leaves if expanded.
#[test]
fn billion_laughs() {
    let mut text = String::from("a0: &a0 [lol, lol, lol, lol, lol, lol, lol, lol, lol]\n");
    for i in 1..=9 {
        let refs = vec![format!("*a{}", i - 1); 9].join(", ");
        text.push_str(&format!("a{i}: &a{i} [{refs}]\n"));
    }
    text.push_str("trees:\n  main:\n    wait: 1\n");
    let (msg, _) = refused("billion-laughs", "bomb.yaml", text.as_bytes(), Position::Known);
    assert_mentions("billion-laughs", &msg, &["alias", "anchor", "nodes", "limit"]);
    assert!(!msg.contains("{ "), "billion-laughs: message shows a Rust debug value: {msg}");
    assert!(!msg.trim_end().ends_with("(used"), "billion-laughs: message is cut off: {msg}");
    let opens = msg.matches('(').count();
    let closes = msg.matches(')').count();
    assert_eq!(opens, closes, "billion-laughs: unbalanced parentheses (truncated message?): {msg}");
}

#[test]
fn deep_flow_nesting() {
    let text = "[".repeat(200_000);
    let (msg, pos) = refused("flow-nesting", "flow.yaml", text.as_bytes(), Position::Known);
    assert_eq!(pos.map(|p| p.0), Some(1), "{msg}");
    assert_mentions("flow-nesting", &msg, &["nest", "recursion", "deep", "limit"]);
}

#[test]
fn deep_block_mappings() {
    let mut text = String::new();
    for i in 0..1000 {
        text.push_str(&"  ".repeat(i));
        text.push_str("a:\n");
    }
    let (msg, _) = refused("block-nesting", "deep.yaml", text.as_bytes(), Position::Known);
    assert_mentions("block-nesting", &msg, &["nest", "deep", "depth", "levels"]);
    assert!(!msg.contains("{ "), "block-nesting: message shows a Rust debug value: {msg}");
}

#[test]
fn five_megabyte_scalar() {
    let mut text = b"trees: \"".to_vec();
    text.extend(std::iter::repeat_n(b'x', 5 * 1024 * 1024));
    text.extend_from_slice(b"\"\n");
    let (msg, _) = refused("5MB-scalar", "big.yaml", &text, Position::Any);
    assert_mentions("5MB-scalar", &msg, &["1 MiB"]);
    assert_mentions("5MB-scalar", &msg, &["bytes"]);
}

// ---------------------------------------------------------------------------------------------
// Not text, not a file
// ---------------------------------------------------------------------------------------------

#[test]
fn random_binary() {
    let bytes = xorshift_bytes(64 * 1024, 0x9E37_79B9_7F4A_7C15);
    let (msg, _) = refused("random-binary", "random.bin", &bytes, Position::Known);
    assert_mentions("random-binary", &msg, &["UTF-8", "binary", "control character"]);
}

#[test]
fn invalid_utf8() {
    let (msg, pos) =
        refused("invalid-utf8", "latin1.yaml", b"trees:\n  main:\n    wait: \"caf\xe9\"\n", Position::Known);
    assert_eq!(pos, Some((3, 15)), "{msg}");
    assert_mentions("invalid-utf8", &msg, &["UTF-8"]);
}

#[test]
fn nonexistent_path() {
    let dir = TempDir::new("missing");
    let path = dir.0.join("no-such-tree.yaml");
    let out = check(&dir, "nonexistent", &path);
    let (msg, _) = assert_refused("nonexistent", &path, &out, Position::None);
    assert_mentions("nonexistent", &msg, &["cannot read", "no such file", "not found"]);
}

#[test]
fn directory_instead_of_file() {
    let dir = TempDir::new("directory");
    let path = dir.0.join("looks-like.yaml");
    std::fs::create_dir(&path).expect("create dir");
    let out = check(&dir, "directory", &path);
    let (msg, _) = assert_refused("directory", &path, &out, Position::None);
    assert_mentions("directory", &msg, &["directory"]);
}
