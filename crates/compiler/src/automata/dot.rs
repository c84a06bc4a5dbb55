//! Graphviz DOT output in Spot's style: left to right, an invisible initial
//! arrow, accepting states with a double circle, one edge per destination
//! labelled with a readable Boolean formula over the proposition names.

use std::fmt::Write;

use super::dba::Dba;
use super::labels::letters_to_formula;

fn escape(s: &str) -> String {
    s.replace('\\', "\\\\").replace('"', "\\\"")
}

/// Writes `dba` as DOT; `title` labels the graph, `state_names` (if given)
/// label the states under their numbers.
pub fn write(dba: &Dba, title: Option<&str>, state_names: Option<&[String]>) -> String {
    let mut out = String::from("digraph \"\" {\n  rankdir=LR\n");
    if let Some(t) = title {
        let _ = writeln!(out, "  label=\"{}\"\n  labelloc=\"t\"", escape(t));
    }
    out.push_str("  node [shape=\"circle\"]\n  I [label=\"\", style=invis, width=0]\n");
    let _ = writeln!(out, "  I -> {}", dba.init);
    for q in 0..dba.num_states() {
        let label = match state_names.and_then(|n| n.get(q)) {
            Some(name) => format!("{q}\\n{}", escape(name)),
            None => q.to_string(),
        };
        let _ = write!(out, "  {q} [label=\"{label}\"");
        if dba.accepting[q] {
            out.push_str(", peripheries=2");
        }
        out.push_str("]\n");
        for (d, set) in dba.edge_sets(q) {
            let _ = writeln!(
                out,
                "  {q} -> {d} [label=\"{}\"]",
                escape(&letters_to_formula(&set, &dba.aps))
            );
        }
    }
    out.push_str("}\n");
    out
}

/// DOT for a DBA over a restricted alphabet: `label(letters)` describes a group
/// of letter indices with the same destination.
pub fn write_with(dba: &Dba, title: Option<&str>, label: &dyn Fn(&[usize]) -> String) -> String {
    let mut out = String::from("digraph \"\" {\n  rankdir=LR\n");
    if let Some(t) = title {
        let _ = writeln!(out, "  label=\"{}\"\n  labelloc=\"t\"", escape(t));
    }
    out.push_str("  node [shape=\"circle\"]\n  I [label=\"\", style=invis, width=0]\n");
    let _ = writeln!(out, "  I -> {}", dba.init);
    for q in 0..dba.num_states() {
        let _ = write!(out, "  {q} [label=\"{q}\"");
        if dba.accepting[q] {
            out.push_str(", peripheries=2");
        }
        out.push_str("]\n");
        for (d, letters) in dba.edges_by_successor(q) {
            let _ = writeln!(out, "  {q} -> {d} [label=\"{}\"]", escape(&label(&letters)));
        }
    }
    out.push_str("}\n");
    out
}

/// DOT for a DBA with BDD labels ([`write`]'s layout, labels from
/// [`super::symbolic::SDba::cubes`]).
pub fn write_symbolic(dba: &super::symbolic::SDba, title: Option<&str>) -> String {
    let mut out = String::from("digraph \"\" {\n  rankdir=LR\n");
    if let Some(t) = title {
        let _ = writeln!(out, "  label=\"{}\"\n  labelloc=\"t\"", escape(t));
    }
    out.push_str("  node [shape=\"circle\"]\n  I [label=\"\", style=invis, width=0]\n");
    let _ = writeln!(out, "  I -> {}", dba.init);
    for (q, es) in dba.edges.iter().enumerate() {
        let _ = write!(out, "  {q} [label=\"{q}\"");
        if dba.accepting[q] {
            out.push_str(", peripheries=2");
        }
        out.push_str("]\n");
        for &(b, d) in es {
            let label = super::labels::cubes_to_formula(&dba.cubes(b), &dba.aps);
            let _ = writeln!(out, "  {q} -> {d} [label=\"{}\"]", escape(&label));
        }
    }
    out.push_str("}\n");
    out
}
