//! Diagnostics for files people write: one `path:line:column: message` line, then the source
//! around the spot, rendered with miette.

use std::fmt;
use std::sync::Arc;

/// Lines longer than this are not shown in snippets.
const MAX_SNIPPET_LINE: usize = 300;

/// A position in a source file, 1-based. Line 0 means the position is not known.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Pos {
    pub line: u32,
    pub col: u32,
}

impl Pos {
    /// A known position.
    pub fn new(line: u32, col: u32) -> Self {
        Self { line, col }
    }
}

/// A loaded source file: its display path and its text.
#[derive(Debug, Clone)]
pub struct Source {
    pub path: String,
    pub text: Arc<str>,
}

/// Something wrong with a file, and where.
#[derive(Debug, Clone)]
pub struct Diagnostic {
    pub path: String,
    pub pos: Pos,
    pub message: String,
    /// A suggestion, e.g. the nearest valid name.
    pub help: Option<String>,
    /// The file's text, for the rendered snippet.
    pub text: Option<Arc<str>>,
}

impl Diagnostic {
    /// A diagnostic at `pos` in `source`.
    pub fn at(source: &Source, pos: Pos, message: impl Into<String>) -> Self {
        Self {
            path: source.path.clone(),
            pos,
            message: message.into(),
            help: None,
            text: Some(source.text.clone()),
        }
    }

    /// A diagnostic about a whole file (no position, no snippet).
    pub fn file(path: impl Into<String>, message: impl Into<String>) -> Self {
        Self { path: path.into(), pos: Pos::default(), message: message.into(), help: None, text: None }
    }

    /// Add a suggestion.
    pub fn with_help(mut self, help: impl Into<String>) -> Self {
        self.help = Some(help.into());
        self
    }

    /// The one-line form: `path:line:column: message`, or `path: message` without a position.
    pub fn headline(&self) -> String {
        let mut s = if self.pos.line > 0 {
            format!("{}:{}:{}: {}", self.path, self.pos.line, self.pos.col, self.message)
        } else {
            format!("{}: {}", self.path, self.message)
        };
        if let Some(h) = &self.help {
            s.push_str(" (");
            s.push_str(h);
            s.push(')');
        }
        s
    }

    /// The headline followed by the source around the position, for a terminal.
    pub fn render(&self) -> String {
        let mut out = self.headline();
        let line_len = self
            .text
            .as_deref()
            .and_then(|t| t.lines().nth(self.pos.line.saturating_sub(1) as usize))
            .map_or(0, str::len);
        // A snippet of a huge line (minified or generated input) would flood the terminal.
        if let (Some(text), true) = (&self.text, self.pos.line > 0 && line_len <= MAX_SNIPPET_LINE)
            && let Some(offset) = byte_offset(text, self.pos)
        {
            let report = miette::MietteDiagnostic::new(self.message.clone())
                .with_labels([miette::LabeledSpan::at_offset(offset, "here")]);
            let report = miette::Report::new(report)
                .with_source_code(miette::NamedSource::new(self.path.clone(), text.to_string()));
            let handler =
                miette::GraphicalReportHandler::new_themed(miette::GraphicalTheme::unicode_nocolor())
                    .with_context_lines(2);
            let mut rendered = String::new();
            if handler.render_report(&mut rendered, report.as_ref()).is_ok() {
                out.push('\n');
                out.push_str(rendered.trim_end());
            }
        }
        out
    }
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.headline())
    }
}

impl std::error::Error for Diagnostic {}

/// The byte offset of a 1-based line and column (columns count characters).
fn byte_offset(text: &str, pos: Pos) -> Option<usize> {
    let mut offset = 0usize;
    for (i, line) in text.split_inclusive('\n').enumerate() {
        if i + 1 == pos.line as usize {
            let col = pos.col.saturating_sub(1) as usize;
            let within = line.char_indices().nth(col).map(|(b, _)| b).unwrap_or(line.len().saturating_sub(1));
            return Some(offset + within);
        }
        offset += line.len();
    }
    None
}

/// Exit code for bad input: an unreadable or invalid file, a bad flag (FORMATS.md).
pub const BAD_INPUT: u8 = 2;

/// The closest of `candidates` to `word`, if it is close enough to be a likely typo.
pub fn nearest<'a>(word: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    candidates
        .into_iter()
        .map(|c| (strsim::jaro_winkler(word, c), c))
        .filter(|(score, _)| *score >= 0.8)
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, c)| c)
}

/// "did you mean `x`?" for the nearest candidate, if any.
pub fn did_you_mean<'a>(word: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<String> {
    nearest(word, candidates).map(|c| format!("did you mean `{c}`?"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn headline_has_path_line_column() {
        let src = Source { path: "t.yaml".into(), text: "a: 1\nb: 2\n".into() };
        let d = Diagnostic::at(&src, Pos::new(2, 4), "bad value").with_help("did you mean `c`?");
        assert_eq!(d.headline(), "t.yaml:2:4: bad value (did you mean `c`?)");
        let rendered = d.render();
        assert!(rendered.starts_with("t.yaml:2:4: bad value"));
        assert!(rendered.contains("b: 2"), "{rendered}");
    }

    #[test]
    fn nearest_suggests_typos_only() {
        assert_eq!(nearest("sequnce", ["sequence", "fallback"]), Some("sequence"));
        assert_eq!(nearest("zzz", ["sequence", "fallback"]), None);
    }

    #[test]
    fn byte_offset_handles_positions_past_the_end() {
        assert_eq!(byte_offset("ab\ncd", Pos::new(2, 2)), Some(4));
        assert_eq!(byte_offset("ab\ncd", Pos::new(3, 1)), None);
        assert_eq!(byte_offset("ab\ncd", Pos::new(1, 99)), Some(2));
    }
}
