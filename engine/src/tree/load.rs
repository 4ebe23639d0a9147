//! Loading a tree file and the files it includes into one [`TreeSet`].

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use super::ast::{At, TreeDef, TreeFile};
use super::syntax::Reader;
use crate::diag::{Diagnostic, Source, did_you_mean};
use crate::yaml;

/// Most files one tree may pull in through `include`.
pub const MAX_FILES: usize = 64;

/// A tree file with everything it includes, names not yet resolved.
pub struct TreeSet {
    pub sources: Vec<Source>,
    pub files: Vec<TreeFile>,
    /// The entry tree's name (`main:` of the first file, else `main`, else the only tree);
    /// `None` for a library of subtrees with no entry.
    pub main: Option<String>,
    /// Tree name → (file, index in that file's `trees`).
    pub trees: HashMap<String, (usize, usize)>,
}

impl TreeSet {
    /// The definition of tree `name`.
    pub fn tree(&self, name: &str) -> Option<&TreeDef> {
        self.trees.get(name).map(|&(f, i)| &self.files[f].trees[i])
    }

    /// A diagnostic at `at`.
    pub fn diag(&self, at: At, message: impl Into<String>) -> Diagnostic {
        Diagnostic::at(&self.sources[at.file], at.pos, message)
    }

    /// All tree names, sorted.
    pub fn tree_names(&self) -> Vec<&str> {
        let mut v: Vec<&str> = self.trees.keys().map(String::as_str).collect();
        v.sort_unstable();
        v
    }
}

/// Load `path` and its includes (relative to the including file; cycles and repeats refused).
pub fn load(path: &Path) -> Result<TreeSet, Diagnostic> {
    let (source, node) = yaml::load_file(path)?;
    load_parsed(path, source, node)
}

/// Load from text already in memory (includes are resolved against `path`'s folder).
pub fn load_str(path: &Path, text: &str) -> Result<TreeSet, Diagnostic> {
    let (source, node) = yaml::parse(&path.display().to_string(), text.as_bytes())?;
    load_parsed(path, source, node)
}

fn load_parsed(path: &Path, source: Source, node: yaml::Node) -> Result<TreeSet, Diagnostic> {
    let mut set = TreeSet { sources: vec![], files: vec![], main: None, trees: HashMap::new() };
    let mut seen: Vec<PathBuf> = vec![canonical(path)];
    let mut queue: Vec<(PathBuf, Source, yaml::Node)> = vec![(path.to_path_buf(), source, node)];
    while let Some((file_path, source, node)) = queue.pop() {
        let id = set.sources.len();
        let file = Reader { source: &source, file: id }.file(&node)?;
        for (inc, at) in &file.includes {
            let inc_path = file_path.parent().unwrap_or(Path::new(".")).join(inc);
            let canon = canonical(&inc_path);
            if seen.contains(&canon) {
                // A diamond or a cycle: each file is read once.
                continue;
            }
            if seen.len() >= MAX_FILES {
                return Err(Diagnostic::at(&source, at.pos, format!("more than {MAX_FILES} included files")));
            }
            seen.push(canon);
            let (s, n) = yaml::load_file(&inc_path).map_err(|d| {
                if d.pos.line == 0 {
                    Diagnostic::at(&source, at.pos, format!("cannot include `{inc}`: {}", d.message))
                } else {
                    d
                }
            })?;
            queue.push((inc_path, s, n));
        }
        for (i, def) in file.trees.iter().enumerate() {
            if let Some(&(f, j)) = set.trees.get(&def.name) {
                let first = &set.files[f].trees[j];
                let d = Diagnostic::at(
                    &source,
                    def.at.pos,
                    format!(
                        "tree `{}` is defined twice (first at {}:{})",
                        def.name, set.sources[first.at.file].path, first.at.pos.line
                    ),
                );
                return Err(d);
            }
            set.trees.insert(def.name.clone(), (id, i));
        }
        set.sources.push(source);
        set.files.push(file);
    }
    set.main = entry_name(&set)?;
    Ok(set)
}

fn entry_name(set: &TreeSet) -> Result<Option<String>, Diagnostic> {
    let first = &set.files[0];
    if let Some((name, at)) = &first.main {
        if set.trees.contains_key(name) {
            return Ok(Some(name.clone()));
        }
        let d = set.diag(*at, format!("`main` names tree `{name}`, which is not defined"));
        return Err(match did_you_mean(name, set.tree_names()) {
            Some(h) => d.with_help(h),
            None => d,
        });
    }
    if set.trees.contains_key("main") {
        return Ok(Some("main".into()));
    }
    match first.trees.as_slice() {
        [only] => Ok(Some(only.name.clone())),
        _ => Ok(None),
    }
}

impl TreeSet {
    /// The entry tree, or the message for a library without one.
    pub fn entry(&self) -> Result<&str, Diagnostic> {
        self.main.as_deref().ok_or_else(|| {
            let first = &self.files[0];
            Diagnostic::at(
                &self.sources[0],
                first.trees.first().map(|t| t.at.pos).unwrap_or_default(),
                "several trees and none is called `main`: say which one runs with `main: NAME`",
            )
        })
    }

    /// The trees defined in the first file (not in its includes), in file order.
    pub fn own_trees(&self) -> impl Iterator<Item = &str> {
        self.files[0].trees.iter().map(|t| t.name.as_str())
    }
}

fn canonical(p: &Path) -> PathBuf {
    std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf())
}
