//! Reading YAML that people wrote, with every node's position and a hard bound on what a file
//! can cost.
//!
//! Files are parsed by serde-saphyr into a small spanned tree ([`Node`]); the tree format, the
//! world format and the test format are then read from that tree by hand so that every error
//! can name its line. Limits: [`MAX_FILE_BYTES`] per file, [`MAX_DEPTH`] levels of nesting, a
//! few hundred aliases, and duplicate keys are an error.

use std::path::Path;
use std::sync::Arc;

use serde::de::{self, Deserialize, Deserializer, MapAccess, SeqAccess, Visitor};
use serde_saphyr::Spanned;

use crate::diag::{Diagnostic, Pos, Source};

/// The largest file accepted (1 MiB): a mission tree is a few kilobytes.
pub const MAX_FILE_BYTES: usize = 1 << 20;
/// Deepest nesting of mappings and sequences accepted.
pub const MAX_DEPTH: usize = 96;
/// Deepest nesting of flow collections (`[` and `{`) accepted.
pub const MAX_FLOW_DEPTH: usize = 48;
/// Most aliases (`*name`) accepted in one file.
pub const MAX_ALIASES: usize = 256;
/// Most nodes (scalars and collections) in one file, counting alias expansion.
pub const MAX_NODES: usize = 100_000;

/// A YAML value with the position it came from.
#[derive(Debug, Clone, PartialEq)]
pub struct Node {
    pub value: Yaml,
    pub pos: Pos,
}

/// The shape of a YAML value.
#[derive(Debug, Clone, PartialEq)]
pub enum Yaml {
    Null,
    Bool(bool),
    Int(i64),
    Float(f64),
    Str(String),
    Seq(Vec<Node>),
    /// Entries in file order; keys are unique (duplicates are rejected while parsing).
    Map(Vec<(Node, Node)>),
}

impl Node {
    /// A short word for the kind of value, for messages ("a mapping", "a string", …).
    pub fn describe(&self) -> &'static str {
        match self.value {
            Yaml::Null => "nothing (null)",
            Yaml::Bool(_) => "a boolean",
            Yaml::Int(_) => "an integer",
            Yaml::Float(_) => "a number",
            Yaml::Str(_) => "a string",
            Yaml::Seq(_) => "a list",
            Yaml::Map(_) => "a mapping",
        }
    }

    /// The string, if this is one.
    pub fn as_str(&self) -> Option<&str> {
        match &self.value {
            Yaml::Str(s) => Some(s),
            _ => None,
        }
    }

    /// The entries, if this is a mapping.
    pub fn as_map(&self) -> Option<&[(Node, Node)]> {
        match &self.value {
            Yaml::Map(m) => Some(m),
            _ => None,
        }
    }

    /// The items, if this is a list.
    pub fn as_seq(&self) -> Option<&[Node]> {
        match &self.value {
            Yaml::Seq(s) => Some(s),
            _ => None,
        }
    }

    /// The number, if this is an int or a float.
    pub fn as_f64(&self) -> Option<f64> {
        match self.value {
            Yaml::Int(i) => Some(i as f64),
            Yaml::Float(x) => Some(x),
            _ => None,
        }
    }

    /// The key text of a mapping key (non-string keys are shown as YAML would write them).
    pub fn key_text(&self) -> String {
        match &self.value {
            Yaml::Str(s) => s.clone(),
            Yaml::Null => "null".into(),
            Yaml::Bool(b) => b.to_string(),
            Yaml::Int(i) => i.to_string(),
            Yaml::Float(x) => x.to_string(),
            Yaml::Seq(_) | Yaml::Map(_) => "<complex key>".into(),
        }
    }
}

impl<'de> Deserialize<'de> for Node {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let spanned = Spanned::<Yaml>::deserialize(d)?;
        let loc = spanned.referenced;
        Ok(Node { value: spanned.value, pos: Pos::new(clamp(loc.line()), clamp(loc.column())) })
    }
}

fn clamp(x: u64) -> u32 {
    u32::try_from(x).unwrap_or(u32::MAX)
}

impl<'de> Deserialize<'de> for Yaml {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(YamlVisitor)
    }
}

struct YamlVisitor;

impl<'de> Visitor<'de> for YamlVisitor {
    type Value = Yaml;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("any YAML value")
    }
    fn visit_unit<E>(self) -> Result<Yaml, E> {
        Ok(Yaml::Null)
    }
    fn visit_none<E>(self) -> Result<Yaml, E> {
        Ok(Yaml::Null)
    }
    fn visit_some<D: Deserializer<'de>>(self, d: D) -> Result<Yaml, D::Error> {
        Yaml::deserialize(d)
    }
    fn visit_bool<E>(self, v: bool) -> Result<Yaml, E> {
        Ok(Yaml::Bool(v))
    }
    fn visit_i64<E>(self, v: i64) -> Result<Yaml, E> {
        Ok(Yaml::Int(v))
    }
    fn visit_u64<E: de::Error>(self, v: u64) -> Result<Yaml, E> {
        i64::try_from(v).map(Yaml::Int).or(Ok(Yaml::Float(v as f64)))
    }
    fn visit_i128<E>(self, v: i128) -> Result<Yaml, E> {
        Ok(i64::try_from(v).map(Yaml::Int).unwrap_or(Yaml::Float(v as f64)))
    }
    fn visit_u128<E>(self, v: u128) -> Result<Yaml, E> {
        Ok(i64::try_from(v).map(Yaml::Int).unwrap_or(Yaml::Float(v as f64)))
    }
    fn visit_f64<E>(self, v: f64) -> Result<Yaml, E> {
        Ok(Yaml::Float(v))
    }
    fn visit_str<E>(self, v: &str) -> Result<Yaml, E> {
        Ok(Yaml::Str(v.to_owned()))
    }
    fn visit_string<E>(self, v: String) -> Result<Yaml, E> {
        Ok(Yaml::Str(v))
    }
    fn visit_bytes<E: de::Error>(self, _v: &[u8]) -> Result<Yaml, E> {
        Err(E::custom("binary values are not accepted here"))
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Yaml, A::Error> {
        let mut items = Vec::new();
        while let Some(item) = seq.next_element::<Node>()? {
            items.push(item);
        }
        Ok(Yaml::Seq(items))
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Yaml, A::Error> {
        let mut entries: Vec<(Node, Node)> = Vec::new();
        while let Some(key) = map.next_key::<Node>()? {
            let value = map.next_value::<Node>()?;
            if entries.iter().any(|(k, _)| k.value == key.value) {
                return Err(de::Error::custom(format!(
                    "duplicate key `{}` at line {}",
                    key.key_text(),
                    key.pos.line
                )));
            }
            entries.push((key, value));
        }
        Ok(Yaml::Map(entries))
    }
}

fn options() -> serde_saphyr::Options {
    let mut budget = serde_saphyr::Budget::default();
    budget.max_reader_input_bytes = Some(MAX_FILE_BYTES);
    budget.max_depth = MAX_DEPTH;
    budget.flow_nesting_limit = MAX_FLOW_DEPTH;
    budget.max_aliases = MAX_ALIASES;
    budget.max_anchors = MAX_ALIASES;
    budget.max_nodes = MAX_NODES;
    budget.max_events = 4 * MAX_NODES;
    budget.max_documents = 1;
    budget.max_total_scalar_bytes = MAX_FILE_BYTES;
    budget.max_recorded_anchor_events = MAX_NODES;
    budget.max_recorded_anchor_bytes = MAX_FILE_BYTES;
    let mut opts = serde_saphyr::Options::default();
    opts.budget = Some(budget);
    opts.duplicate_keys = serde_saphyr::DuplicateKeyPolicy::Error;
    // YAML 1.2 booleans only: `y`, `no`, `on` stay text (a key named `y` is common on robots).
    opts.strict_booleans = true;
    opts.with_snippet = false;
    opts
}

/// Read `path` and parse it; see [`parse`].
pub fn load_file(path: &Path) -> Result<(Source, Node), Diagnostic> {
    let shown = path.display().to_string();
    let meta = std::fs::metadata(path).map_err(|e| Diagnostic::file(&shown, format!("cannot read: {e}")))?;
    if meta.is_dir() {
        return Err(Diagnostic::file(&shown, "is a directory, not a file"));
    }
    if meta.len() > MAX_FILE_BYTES as u64 {
        return Err(too_large(&shown, meta.len() as usize));
    }
    let bytes = std::fs::read(path).map_err(|e| Diagnostic::file(&shown, format!("cannot read: {e}")))?;
    parse(&shown, &bytes)
}

fn too_large(path: &str, len: usize) -> Diagnostic {
    Diagnostic::file(
        path,
        format!("file is {len} bytes; sparta reads YAML files of at most {MAX_FILE_BYTES} bytes (1 MiB)"),
    )
}

/// Parse one YAML document from `bytes`. Refuses, with a positioned message: more than
/// [`MAX_FILE_BYTES`], invalid UTF-8, syntax errors (tabs used for indentation among them),
/// duplicate keys, nesting past the limits, alias bombs, several documents, and an empty file.
pub fn parse(path: &str, bytes: &[u8]) -> Result<(Source, Node), Diagnostic> {
    if bytes.len() > MAX_FILE_BYTES {
        return Err(too_large(path, bytes.len()));
    }
    let text = match std::str::from_utf8(bytes) {
        Ok(t) => t,
        Err(e) => {
            let good = &bytes[..e.valid_up_to()];
            let line = good.iter().filter(|&&b| b == b'\n').count() + 1;
            let col = std::str::from_utf8(good)
                .map(|g| g.rsplit('\n').next().map_or(0, |l| l.chars().count()))
                .unwrap_or(0)
                + 1;
            let mut d = Diagnostic::file(path, "is not valid UTF-8 text (is it a binary file?)");
            d.pos = Pos::new(clamp(line as u64), clamp(col as u64));
            return Err(d);
        }
    };
    let source = Source { path: path.to_owned(), text: Arc::from(text) };
    if let Some((line, col)) = first_forbidden_char(text) {
        return Err(Diagnostic::at(
            &source,
            Pos::new(line, col),
            "control character in a text file (is it a binary file?)",
        ));
    }
    if text.trim().is_empty() || text.lines().all(|l| l.trim().is_empty() || l.trim_start().starts_with('#'))
    {
        return Err(Diagnostic::at(
            &source,
            Pos::new(1, 1),
            "the file has no content (only blank lines or comments)",
        ));
    }
    match serde_saphyr::from_str_with_options::<Node>(text, options()) {
        Ok(node) => Ok((source, node)),
        Err(e) => {
            let pos =
                e.location().map(|l| Pos::new(clamp(l.line()), clamp(l.column()))).unwrap_or(Pos::new(1, 1));
            Err(Diagnostic::at(&source, pos, error_message(&e)))
        }
    }
}

/// serde-saphyr's message in words for the person who wrote the file. Its own text is kept
/// except where it is meant for programmers: budget breaches (a Rust debug value) and duplicate
/// keys (advice about its options). Alias wrappers are looked through, so the message names the
/// cause and is not cut inside their "(used at line …)" suffix by [`one_line`].
fn error_message(e: &serde_saphyr::Error) -> String {
    use serde_saphyr::Error as E;
    let mut inner = e;
    while let E::AliasError { error, .. } | E::WithSnippet { error, .. } = inner {
        inner = error;
    }
    match inner {
        E::Budget { breach, .. } => budget_message(breach),
        E::DuplicateMappingKey { key: Some(k), .. } => {
            format!("duplicate key `{k}`: a key may appear only once in a mapping")
        }
        E::DuplicateMappingKey { key: None, .. } => {
            "duplicate key: a key may appear only once in a mapping".to_owned()
        }
        other => one_line(&other.to_string()),
    }
}

/// Which of the limits set in [`options`] a file went past.
fn budget_message(breach: &serde_saphyr::budget::BudgetBreach) -> String {
    use serde_saphyr::budget::BudgetBreach as B;
    match breach {
        B::Depth { .. } => format!("nesting is deeper than {MAX_DEPTH} levels"),
        B::Aliases { .. } => format!("more than {MAX_ALIASES} aliases (`*name`)"),
        B::Anchors { .. } => format!("more than {MAX_ALIASES} anchors (`&name`)"),
        B::Nodes { .. } | B::Events { .. } => {
            format!("more than {MAX_NODES} values, counting what aliases expand to")
        }
        B::RecordedAnchorEvents { .. } => {
            format!("aliases expand to more than {MAX_NODES} values (an alias bomb?)")
        }
        B::RecordedAnchorBytes { .. } => {
            format!("aliases expand to more than {MAX_FILE_BYTES} bytes (an alias bomb?)")
        }
        B::AliasAnchorRatio { .. } => {
            "too many aliases for the anchors they name (an alias bomb?)".to_owned()
        }
        B::ScalarBytes { .. } | B::InputBytes { .. } => {
            format!("more than {MAX_FILE_BYTES} bytes (1 MiB) of text")
        }
        B::Documents { .. } => "a file holds one YAML document, but this one has several (`---`)".to_owned(),
        other => format!("the file is too large or too complex to read ({other:?})"),
    }
}

/// Control characters other than tab, newline and carriage return (YAML forbids them).
fn first_forbidden_char(text: &str) -> Option<(u32, u32)> {
    for (i, line) in text.lines().enumerate() {
        for (j, c) in line.chars().enumerate() {
            if (c.is_control() && c != '\t' && c != '\r') || c == '\u{FEFF}' && (i, j) != (0, 0) {
                return Some((clamp(i as u64 + 1), clamp(j as u64 + 1)));
            }
        }
    }
    None
}

/// serde-saphyr's message without its own location prefix, on one line.
fn one_line(message: &str) -> String {
    let first = message.lines().next().unwrap_or(message).trim();
    let first = first.strip_prefix("error: ").unwrap_or(first);
    // Drop a trailing " at line X, column Y" — the headline carries the position.
    match first.rfind(" at line ") {
        Some(i) => first[..i].trim_end().to_owned(),
        None => first.to_owned(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ok(text: &str) -> Node {
        parse("t.yaml", text.as_bytes()).unwrap().1
    }

    fn err(text: &str) -> Diagnostic {
        parse("t.yaml", text.as_bytes()).unwrap_err()
    }

    #[test]
    fn nodes_carry_line_and_column() {
        let n = ok("a:\n  b: [1, 2.5, x]\n");
        let (k, v) = &n.as_map().unwrap()[0];
        assert_eq!(k.as_str(), Some("a"));
        assert_eq!(k.pos, Pos::new(1, 1));
        let (k2, v2) = &v.as_map().unwrap()[0];
        assert_eq!(k2.pos, Pos::new(2, 3));
        let items = v2.as_seq().unwrap();
        assert_eq!(items[0].value, Yaml::Int(1));
        assert_eq!(items[1].value, Yaml::Float(2.5));
        assert_eq!(items[2].as_str(), Some("x"));
        assert_eq!(items[2].pos.line, 2);
    }

    #[test]
    fn duplicate_keys_are_refused_with_a_position() {
        let d = err("a: 1\nb: 2\na: 3\n");
        assert!(d.message.contains("duplicate"), "{}", d.headline());
        assert_eq!(d.pos.line, 3, "{}", d.headline());
    }

    #[test]
    fn empty_and_comment_only_files_are_refused() {
        assert!(err("").message.contains("no content"));
        assert!(err("# just a comment\n\n").message.contains("no content"));
    }

    #[test]
    fn invalid_utf8_names_the_spot() {
        let d = parse("t.yaml", b"a: 1\nb: \xff\n").unwrap_err();
        assert!(d.message.contains("UTF-8"));
        assert_eq!(d.pos, Pos::new(2, 4));
    }

    #[test]
    fn one_line_strips_location_suffix() {
        assert_eq!(one_line("error: bad thing at line 3, column 4\nmore"), "bad thing");
    }
}
