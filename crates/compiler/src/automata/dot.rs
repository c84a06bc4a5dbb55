//! Graphviz DOT output in Spot's style: left to right, an invisible initial
//! arrow, accepting states with a double circle, one edge per destination
//! labelled with a readable Boolean formula over the proposition names.

use std::fmt::Write;

use super::dba::Dba;
use super::labels::letters_to_formula;

fn escape(s: &str) -> String {
    s.replace('\\', "\\\\").replace('"', "\\\"")
}

/// Writes the DOT text of a DBA to `w`: `state(q)` labels state q, and
/// `edges(out, q)` appends its edges, each from [`edge`]; in chunks of
/// about 64 KiB.
fn emit_to(
    w: &mut dyn std::io::Write,
    title: Option<&str>,
    init: u32,
    accepting: &[bool],
    state: impl Fn(usize) -> String,
    mut edges: impl FnMut(&mut String, usize),
) -> std::io::Result<()> {
    let mut out = String::from("digraph \"\" {\n  rankdir=LR\n");
    if let Some(t) = title {
        let _ = writeln!(out, "  label=\"{}\"\n  labelloc=\"t\"", escape(t));
    }
    out.push_str("  node [shape=\"circle\"]\n  I [label=\"\", style=invis, width=0]\n");
    let _ = writeln!(out, "  I -> {init}");
    for (q, &acc) in accepting.iter().enumerate() {
        let _ = write!(out, "  {q} [label=\"{}\"", state(q));
        if acc {
            out.push_str(", peripheries=2");
        }
        out.push_str("]\n");
        edges(&mut out, q);
        if out.len() >= super::WRITE_CHUNK {
            w.write_all(out.as_bytes())?;
            out.clear();
        }
    }
    out.push_str("}\n");
    w.write_all(out.as_bytes())
}

/// [`emit_to`] into a string.
fn emit(
    title: Option<&str>,
    init: u32,
    accepting: &[bool],
    state: impl Fn(usize) -> String,
    edges: impl FnMut(&mut String, usize),
) -> String {
    super::written(|w| emit_to(w, title, init, accepting, state, edges))
}

/// One edge line, its label escaped.
fn edge(out: &mut String, q: usize, d: u32, label: &str) {
    let _ = writeln!(out, "  {q} -> {d} [label=\"{}\"]", escape(label));
}

/// Writes `dba` as DOT; `title` labels the graph, `state_names` (if given)
/// label the states under their numbers.
pub fn write(dba: &Dba, title: Option<&str>, state_names: Option<&[String]>) -> String {
    let state = |q: usize| match state_names.and_then(|n| n.get(q)) {
        Some(name) => format!("{q}\\n{}", escape(name)),
        None => q.to_string(),
    };
    emit(title, dba.init, &dba.accepting, state, |out, q| {
        for (d, set) in dba.edge_sets(q) {
            edge(out, q, d, &letters_to_formula(&set, &dba.aps));
        }
    })
}

/// DOT for a DBA over a restricted alphabet: `label(letters)` describes a group
/// of letter indices with the same destination.
pub fn write_with(dba: &Dba, title: Option<&str>, label: &dyn Fn(&[usize]) -> String) -> String {
    emit(
        title,
        dba.init,
        &dba.accepting,
        |q| q.to_string(),
        |out, q| {
            for (d, letters) in dba.edges_by_successor(q) {
                edge(out, q, d, &label(&letters));
            }
        },
    )
}

/// DOT for a DBA with BDD labels ([`write`]'s layout, labels from
/// [`super::symbolic::cubes`]), to `w`.
pub fn write_symbolic_to(
    dba: &mut dyn super::symbolic::Symbolic,
    title: Option<&str>,
    w: &mut dyn std::io::Write,
) -> std::io::Result<()> {
    let aps = dba.aps().to_vec();
    let accepting = dba.accepting().to_vec();
    let init = dba.init();
    emit_to(
        w,
        title,
        init,
        &accepting,
        |q| q.to_string(),
        |out, q| {
            dba.edges(q as u32, &mut |cubes, d| {
                edge(out, q, d, &super::labels::cubes_to_formula(cubes, &aps));
            })
        },
    )
}

/// [`write_symbolic_to`] into a string.
pub fn write_symbolic(dba: &mut dyn super::symbolic::Symbolic, title: Option<&str>) -> String {
    super::written(|w| write_symbolic_to(dba, title, w))
}
