//! The Hanoi Omega-Automata format (HOA v1, <https://adl.github.io/hoaf/>):
//! writing DBAs, and reading the (Büchi) automata that Spot writes, for tests
//! and interop.
//!
//! The writer emits state-based Büchi acceptance (`Acceptance: 1 Inf(0)`), edge
//! labels as Boolean expressions over AP indices (one edge per destination,
//! letters merged), and the properties `trans-labels explicit-labels state-acc
//! deterministic complete`.
//!
//! The reader accepts explicit labels, `Inf(0)` acceptance (state- or
//! transition-based), several start states, and aliases-free headers; anything
//! else is an error naming the line.

use std::fmt::Write;

use super::dba::Dba;
use super::labels::{push_hoa_cubes, push_hoa_label};
use super::letters::{Letter, LetterSet};

/// Writes the HOA text of a state-based deterministic Büchi automaton to
/// `w`: the header (`complete` adds that property), then per state its line
/// and the edges `edges(out, q)` appends, each as `[label] successor`. The
/// text goes out in chunks of about 64 KiB, so an automaton of millions of
/// edges is never held whole.
fn emit_to(
    w: &mut dyn std::io::Write,
    name: Option<&str>,
    (states, init): (usize, u32),
    aps: &[String],
    complete: bool,
    accepting: &[bool],
    mut edges: impl FnMut(&mut String, usize),
) -> std::io::Result<()> {
    let mut out = String::from("HOA: v1\n");
    if let Some(name) = name {
        let _ = writeln!(out, "name: {}", quote(name));
    }
    let _ = writeln!(out, "States: {states}");
    let _ = writeln!(out, "Start: {init}");
    let _ = write!(out, "AP: {}", aps.len());
    for a in aps {
        let _ = write!(out, " {}", quote(a));
    }
    out.push_str("\nacc-name: Buchi\nAcceptance: 1 Inf(0)\n");
    out.push_str("properties: trans-labels explicit-labels state-acc deterministic");
    if complete {
        out.push_str(" complete");
    }
    out.push_str("\n--BODY--\n");
    for q in 0..states {
        let _ = write!(out, "State: {q}");
        if accepting[q] {
            out.push_str(" {0}");
        }
        out.push('\n');
        edges(&mut out, q);
        if out.len() >= super::WRITE_CHUNK {
            w.write_all(out.as_bytes())?;
            out.clear();
        }
    }
    out.push_str("--END--\n");
    w.write_all(out.as_bytes())
}

/// [`emit_to`] into a string.
fn emit(
    name: Option<&str>,
    size: (usize, u32),
    aps: &[String],
    complete: bool,
    accepting: &[bool],
    edges: impl FnMut(&mut String, usize),
) -> String {
    super::written(|w| emit_to(w, name, size, aps, complete, accepting, edges))
}

/// Writes a DBA whose letters are not plain valuations of `aps` (a restricted
/// alphabet): `label(letters)` gives the HOA label (over AP indices) of a group of
/// letter indices with the same destination. Claims `deterministic`, not
/// `complete` (letters outside the alphabet have no edge).
pub fn write_with(
    dba: &Dba,
    name: Option<&str>,
    aps: &[String],
    label: &dyn Fn(&[usize]) -> String,
) -> String {
    let size = (dba.num_states(), dba.init);
    emit(name, size, aps, false, &dba.accepting, |out, q| {
        for (d, letters) in dba.edges_by_successor(q) {
            let _ = writeln!(out, "[{}] {d}", label(&letters));
        }
    })
}

/// Writes `dba` as HOA v1. `name` goes in the `name:` header if given.
pub fn write(dba: &Dba, name: Option<&str>) -> String {
    let k = dba.aps.len();
    let complete = dba.letters.len() == 1usize << k;
    let size = (dba.num_states(), dba.init);
    emit(name, size, &dba.aps, complete, &dba.accepting, |out, q| {
        for (d, set) in dba.edge_sets(q) {
            out.push('[');
            push_hoa_label(out, &set, k);
            let _ = writeln!(out, "] {d}");
        }
    })
}

/// Writes a DBA with BDD labels as HOA v1 to `w`: the same text as
/// [`write`] of the same automaton over explicit letters (same header,
/// states and labels).
pub fn write_symbolic_to(
    dba: &mut dyn super::symbolic::Symbolic,
    name: Option<&str>,
    w: &mut dyn std::io::Write,
) -> std::io::Result<()> {
    let size = (dba.num_states(), dba.init());
    let aps = dba.aps().to_vec();
    let accepting = dba.accepting().to_vec();
    emit_to(w, name, size, &aps, true, &accepting, |out, q| {
        dba.edges(q as u32, &mut |cubes, d| {
            out.push('[');
            push_hoa_cubes(out, cubes);
            let _ = writeln!(out, "] {d}");
        })
    })
}

/// [`write_symbolic_to`] into a string.
pub fn write_symbolic(dba: &mut dyn super::symbolic::Symbolic, name: Option<&str>) -> String {
    super::written(|w| write_symbolic_to(dba, name, w))
}

fn quote(s: &str) -> String {
    let mut q = String::from("\"");
    for c in s.chars() {
        if c == '"' || c == '\\' {
            q.push('\\');
        }
        q.push(c);
    }
    q.push('"');
    q
}

/// An automaton read from HOA: possibly nondeterministic and incomplete, with
/// Büchi acceptance on states and/or edges.
#[derive(Clone, Debug)]
pub struct Hoa {
    pub aps: Vec<String>,
    pub start: Vec<u32>,
    pub accepting_state: Vec<bool>,
    /// Per state: (letters, destination, accepting edge).
    pub edges: Vec<Vec<(LetterSet, u32, bool)>>,
}

impl Hoa {
    pub fn num_states(&self) -> usize {
        self.edges.len()
    }

    pub fn is_deterministic(&self) -> bool {
        self.start.len() <= 1
            && self.edges.iter().all(|es| {
                es.iter()
                    .enumerate()
                    .all(|(i, a)| es[i + 1..].iter().all(|b| !a.0.intersects(&b.0)))
            })
    }

    /// The successor of a deterministic automaton, `None` if there is no edge.
    pub fn succ(&self, q: u32, letter: Letter) -> Option<(u32, bool)> {
        self.edges[q as usize]
            .iter()
            .find(|(l, _, _)| l.contains(letter))
            .map(|&(_, d, acc)| (d, acc))
    }
}

/// Reads a HOA v1 automaton with Büchi (`Inf(0)`) or trivial acceptance.
pub fn read(text: &str) -> Result<Hoa, String> {
    let mut lines = text.lines().enumerate();
    let mut states: Option<usize> = None;
    let mut start = Vec::new();
    let mut aps: Vec<String> = Vec::new();
    let mut acc_all = false;
    for (no, line) in lines.by_ref() {
        let line = line.trim();
        if line == "--BODY--" {
            break;
        }
        let (key, rest) = line
            .split_once(':')
            .ok_or(format!("line {}: expected a header item", no + 1))?;
        let rest = rest.trim();
        match key {
            "HOA" if rest != "v1" => {
                return Err(format!("line {}: unsupported HOA version {rest}", no + 1));
            }
            "States" => {
                states = Some(
                    rest.parse()
                        .map_err(|_| format!("line {}: bad States", no + 1))?,
                )
            }
            "Start" => start.push(
                rest.parse()
                    .map_err(|_| format!("line {}: bad Start", no + 1))?,
            ),
            "AP" => aps = parse_aps(rest).map_err(|e| format!("line {}: {e}", no + 1))?,
            "Acceptance" => match rest {
                "1 Inf(0)" => {}
                "0 t" => acc_all = true,
                _ => return Err(format!("line {}: unsupported acceptance `{rest}`", no + 1)),
            },
            _ => {}
        }
    }
    let n = states.ok_or("missing States")?;
    let k = aps.len();
    let n_letters = 1usize << k;
    let mut accepting_state = vec![acc_all; n];
    let mut edges: Vec<Vec<(LetterSet, u32, bool)>> = vec![Vec::new(); n];
    let mut cur: Option<usize> = None;
    for (no, line) in lines {
        let line = line.trim();
        if line == "--END--" {
            break;
        }
        if line.is_empty() {
            continue;
        }
        if let Some(rest) = line.strip_prefix("State:") {
            let rest = rest.trim();
            let id: usize = rest
                .split_whitespace()
                .next()
                .and_then(|x| x.parse().ok())
                .ok_or(format!("line {}: bad State", no + 1))?;
            if id >= n {
                return Err(format!("line {}: state {id} out of range", no + 1));
            }
            if rest.contains("{0}") {
                accepting_state[id] = true;
            }
            cur = Some(id);
            continue;
        }
        let q = cur.ok_or(format!("line {}: edge before any State", no + 1))?;
        let close = line
            .find(']')
            .ok_or(format!("line {}: expected [label]", no + 1))?;
        let label = &line[1..close];
        let rest = line[close + 1..].trim();
        let dst: u32 = rest
            .split_whitespace()
            .next()
            .and_then(|x| x.parse().ok())
            .ok_or(format!("line {}: bad destination", no + 1))?;
        let set = parse_label(label, k, n_letters).map_err(|e| format!("line {}: {e}", no + 1))?;
        edges[q].push((set, dst, acc_all || rest.contains("{0}")));
    }
    Ok(Hoa {
        aps,
        start,
        accepting_state,
        edges,
    })
}

fn parse_aps(rest: &str) -> Result<Vec<String>, String> {
    let mut it = rest.splitn(2, ' ');
    let count: usize = it
        .next()
        .and_then(|x| x.parse().ok())
        .ok_or("bad AP count")?;
    let mut aps = Vec::new();
    let mut chars = it.next().unwrap_or("").chars().peekable();
    while let Some(c) = chars.next() {
        if c == '"' {
            let mut s = String::new();
            while let Some(c) = chars.next() {
                match c {
                    '\\' => {
                        if let Some(e) = chars.next() {
                            s.push(e);
                        }
                    }
                    '"' => break,
                    c => s.push(c),
                }
            }
            aps.push(s);
        }
    }
    if aps.len() != count {
        return Err(format!("AP: {count} declared, {} given", aps.len()));
    }
    Ok(aps)
}

/// Parses a label expression (`t`, `f`, AP numbers, `!`, `&`, `|`, parentheses).
fn parse_label(s: &str, k: usize, n: usize) -> Result<LetterSet, String> {
    let toks: Vec<char> = s.chars().filter(|c| !c.is_whitespace()).collect();
    let mut pos = 0;
    let r = or_expr(&toks, &mut pos, k, n)?;
    if pos != toks.len() {
        return Err(format!("unexpected `{}` in label", toks[pos]));
    }
    Ok(r)
}

fn or_expr(t: &[char], p: &mut usize, k: usize, n: usize) -> Result<LetterSet, String> {
    let mut acc = and_expr(t, p, k, n)?;
    while *p < t.len() && t[*p] == '|' {
        *p += 1;
        acc = acc.or(&and_expr(t, p, k, n)?);
    }
    Ok(acc)
}

fn and_expr(t: &[char], p: &mut usize, k: usize, n: usize) -> Result<LetterSet, String> {
    let mut acc = not_expr(t, p, k, n)?;
    while *p < t.len() && t[*p] == '&' {
        *p += 1;
        acc = acc.and(&not_expr(t, p, k, n)?);
    }
    Ok(acc)
}

fn not_expr(t: &[char], p: &mut usize, k: usize, n: usize) -> Result<LetterSet, String> {
    match t.get(*p) {
        Some('!') => {
            *p += 1;
            Ok(LetterSet::full(n).minus(&not_expr(t, p, k, n)?))
        }
        Some('(') => {
            *p += 1;
            let r = or_expr(t, p, k, n)?;
            if t.get(*p) != Some(&')') {
                return Err("missing `)` in label".into());
            }
            *p += 1;
            Ok(r)
        }
        Some('t') => {
            *p += 1;
            Ok(LetterSet::full(n))
        }
        Some('f') => {
            *p += 1;
            Ok(LetterSet::empty(n))
        }
        Some(c) if c.is_ascii_digit() => {
            let mut v = 0usize;
            while let Some(d) = t.get(*p).and_then(|c| c.to_digit(10)) {
                v = v * 10 + d as usize;
                *p += 1;
            }
            if v >= k {
                return Err(format!("AP {v} out of range"));
            }
            Ok(LetterSet::literal(n, v as u32, true))
        }
        Some(c) => Err(format!("unexpected `{c}` in label")),
        None => Err("label ends early".into()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn write_then_read() {
        // GF a over AP a, b (b unused): 2 states.
        let dba = Dba {
            aps: vec!["a".into(), "b \"x\"".into()],
            letters: vec![0, 1, 2, 3],
            init: 0,
            next: vec![0, 1, 0, 1, 0, 1, 0, 1],
            accepting: vec![false, true],
        };
        let text = write(&dba, Some("GF a"));
        assert!(text.contains("AP: 2 \"a\" \"b \\\"x\\\"\""), "{text}");
        assert!(
            text.contains(
                "properties: trans-labels explicit-labels state-acc deterministic complete"
            )
        );
        assert!(text.contains("State: 1 {0}\n[!0] 0\n[0] 1\n"), "{text}");
        let h = read(&text).unwrap();
        assert_eq!(h.aps, dba.aps);
        assert!(h.is_deterministic());
        for q in 0..2u32 {
            for letter in 0..4 {
                assert_eq!(h.succ(q, letter).map(|x| x.0), dba.step(q, letter));
            }
        }
        assert_eq!(h.accepting_state, dba.accepting);
    }

    #[test]
    fn labels() {
        let s = parse_label("0&!1 | !(0|1)", 2, 4).unwrap();
        assert_eq!(s.iter().collect::<Vec<_>>(), vec![0, 1]);
        assert!(parse_label("0&", 2, 4).is_err());
        assert!(parse_label("3", 2, 4).is_err());
    }
}
