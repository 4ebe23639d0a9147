//! Graphviz DOT of a compiled tree, drawn from the program's shape (what bonsai-bt runs,
//! including the plumbing the compiler adds, drawn dashed).

use std::fmt::Write as _;

use crate::tree::{Program, ShapeKind};

/// The compiled tree as a DOT digraph.
pub fn to_dot(program: &Program) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "digraph \"{}\" {{", escape(&program.main));
    out.push_str("  node [fontname=\"Helvetica\", fontsize=10];\n");
    for (i, node) in program.shape.iter().enumerate() {
        let (shape, style) = match node.kind {
            ShapeKind::Leaf(id) if program.leaves[id.0 as usize].hidden => ("box", "dashed"),
            ShapeKind::Leaf(id) if program.leaves[id.0 as usize].kind == "check" => ("ellipse", "solid"),
            ShapeKind::Leaf(_) => ("box", "rounded"),
            _ => ("box", "bold"),
        };
        let _ = writeln!(
            out,
            "  n{i} [label=\"{}\", shape={shape}, style={style}, tooltip=\"{}\"];",
            escape(&node.label),
            escape(&node.path)
        );
        for c in &node.children {
            let _ = writeln!(out, "  n{i} -> n{c};");
        }
    }
    out.push_str("}\n");
    out
}

fn escape(s: &str) -> String {
    s.replace('\\', "\\\\").replace('"', "\\\"")
}
