//! The guidance artifact (`hint2-guidance` JSON, version 1): the only contract
//! between the compiler and the runtime. `docs/artifact.md` documents every
//! field.
//!
//! This module belongs to the runtime side: it depends on `stl` (expression
//! programs, robustness) and nothing of the parser or the automata code. The
//! compiler builds an [`Artifact`] in `compile::guidance` and writes it with
//! [`Artifact::to_json`]; the runtime reads it with [`Artifact::from_json`],
//! which validates format, version, sizes, names and consistency and refuses
//! with an error naming the field.
//!
//! Letters: a high-level letter is an index h into `sigma_m` (a feasible label
//! set); a full letter is `h · 2^m + lo`, where lo is the valuation of the m
//! low-level atoms (bit j = atom j).
//!
//! Invariants of a loaded artifact: every table has the sizes the counts say;
//! every state index is below `automaton.states`; potentials are the discounted
//! distances of `automaton.delta_hi` to the accepting states; `delta_hi(q, h)` is
//! `delta(q, h, lo)` for some lo allowed by the state's low-level constraint
//! when one is.

pub mod safety;
pub mod score;

use serde::{Deserialize, Serialize};

use crate::stl::program::Program;
use crate::stl::robustness::Stl;

pub const FORMAT: &str = "hint2-guidance";
pub const VERSION: u64 = 1;

/// Most low-level atoms an artifact may have (a full letter fits a table row).
pub const MAX_ATOMS: usize = 12;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Artifact {
    pub format: String,
    pub version: u64,
    pub source: Source,
    /// AP_hi in model order.
    pub labels: Vec<String>,
    /// AP_lo: the low-level atoms, in bit order.
    pub atoms: Vec<LowAtom>,
    /// Σ_M: the feasible label sets (label indices, increasing), in letter order.
    pub sigma_m: Vec<Vec<u32>>,
    pub automaton: Automaton,
    pub gamma: f64,
    /// v_q for every state.
    pub potentials: Vec<f64>,
    pub low_level: LowLevel,
    pub stutter: Stutter,
    pub analysis: Analysis,
    /// The spec as STL over `atoms` and `labels` (for robustness-ranking baselines).
    pub stl: Stl,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Source {
    pub spec: String,
    pub spec_sha256: String,
    pub env_sha256: Option<String>,
    pub env_id: Option<String>,
    /// Length of the state vector, when the env declares it.
    pub state_dim: Option<u32>,
    pub compiler: String,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LowAtom {
    pub name: String,
    /// The predicate as written.
    pub text: String,
    /// Margin program: the atom holds iff the margin is > 0 (`strict`) or ≥ 0;
    /// the margin is its robustness.
    pub margin: Program,
    pub strict: bool,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Automaton {
    pub states: u32,
    pub initial: u32,
    /// Accepting states, increasing.
    pub accepting: Vec<u32>,
    /// `delta[q][h · 2^m + lo]`.
    pub delta: Vec<Vec<u32>>,
    /// `delta_hi[q][h]`: the high-level automaton.
    pub delta_hi: Vec<Vec<u32>>,
    /// States from which an accepting cycle is reachable.
    pub live: Vec<bool>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LowLevel {
    /// Distinct constraints over the atoms, each a disjunction of cubes
    /// `[care, value]` (the atoms in `care` must have the bits of `value`). An
    /// empty list is `false`; `[[0, 0]]` is `true`.
    pub constraints: Vec<Vec<[u64; 2]>>,
    /// `allowed[q][h]`: index of A(q, σ_h) in `constraints`.
    pub allowed: Vec<Vec<u32>>,
    /// Atoms whose value changes high-level progress (the method does not guide them).
    pub liveness_atoms: Vec<String>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Stutter {
    /// Definition 1 over Σ_M × 2^AP_lo.
    pub invariant_env: bool,
    /// Definition 1 for the high-level automaton over Σ_M.
    pub invariant_hi: bool,
    /// Classic (env-free) stutter invariance of the formula; `null` when the
    /// formula has `X` and was translated over the feasible letters only
    /// (`analysis.translated_over`), which cannot decide it.
    pub invariant_classic: Option<bool>,
    pub counterexample: Option<StutterCounterexample>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StutterCounterexample {
    pub state: u32,
    /// The label set read twice (names), and the low-level atoms true in it.
    pub labels: Vec<String>,
    pub atoms: Vec<String>,
    pub once: u32,
    pub twice: u32,
    /// What the state means: its residual obligation.
    pub residual: String,
    pub explanation: String,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Analysis {
    pub formula: String,
    pub syntactic_class: String,
    /// The class of the language over the letters translated: all 2^AP
    /// valuations, or with `translated_over` the feasible ones (relative to
    /// the env).
    pub semantic_class: String,
    /// `"sigma_m"` when the formula was translated over the env's feasible
    /// letters Σ_M × 2^AP_lo from the start rather than over 2^AP (absent
    /// otherwise).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub translated_over: Option<String>,
    /// The safety part φ_s and the liveness part φ_l, as formulas, when the
    /// formula splits syntactically.
    pub safety: Option<String>,
    pub liveness: Option<String>,
    pub warnings: Vec<String>,
}

/// A problem with an artifact: the JSON path of the field and what is wrong.
#[derive(Clone, Debug, PartialEq)]
pub struct ArtifactError {
    pub path: String,
    pub message: String,
}

impl std::fmt::Display for ArtifactError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.path.is_empty() {
            write!(f, "{}", self.message)
        } else {
            write!(f, "field `{}`: {}", self.path, self.message)
        }
    }
}

impl std::error::Error for ArtifactError {}

fn err<T>(path: impl Into<String>, message: impl Into<String>) -> Result<T, ArtifactError> {
    Err(ArtifactError {
        path: path.into(),
        message: message.into(),
    })
}

impl Artifact {
    /// The compact JSON text, with a final newline. Equal artifacts give equal bytes.
    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string(self).unwrap_or_default();
        s.push('\n');
        s
    }

    /// Parses and validates an artifact: the header first, then every field
    /// (the error names the first bad one by its path), then the invariants
    /// of `validate` (sizes that agree, states in range, potentials that are
    /// the automaton's).
    ///
    /// ```
    /// use hint2_contract::artifact::Artifact;
    /// let env = r#"{"format": "hint2-env", "version": 1, "labels": ["a"], "dt": 0.1}"#;
    /// let e = Artifact::from_json(env).unwrap_err();
    /// assert_eq!(e.to_string(), r#"field `format`: expected "hint2-guidance", found "hint2-env""#);
    /// let e = Artifact::from_json(r#"{"format": "hint2-guidance", "version": 1}"#).unwrap_err();
    /// assert_eq!(e.to_string(), "field `source`: missing");
    /// ```
    pub fn from_json(text: &str) -> Result<Artifact, ArtifactError> {
        let v: serde_json::Value = serde_json::from_str(text).map_err(|e| ArtifactError {
            path: String::new(),
            message: format!(
                "invalid JSON at line {}, column {}: {e}",
                e.line(),
                e.column()
            ),
        })?;
        if let Err(h) = crate::header::check(&v, FORMAT, VERSION) {
            return err(h.field, h.message);
        }
        let a: Artifact = deserialize(v)?;
        a.validate()?;
        Ok(a)
    }

    pub fn num_states(&self) -> usize {
        self.automaton.states as usize
    }

    pub fn num_atoms(&self) -> usize {
        self.atoms.len()
    }

    /// Number of full letters: |Σ_M| · 2^m.
    pub fn num_letters(&self) -> usize {
        self.sigma_m.len() << self.atoms.len()
    }

    /// The names of the labels in a label set (bit i = label i), in order.
    pub fn label_names(&self, set: u64) -> Vec<&str> {
        self.labels
            .iter()
            .enumerate()
            .filter(|(i, _)| set >> i & 1 == 1)
            .map(|(_, l)| l.as_str())
            .collect()
    }

    /// The index h of a label set (bit i = label i) in Σ_M.
    pub fn sigma_index(&self, labels: u64) -> Option<usize> {
        self.sigma_m
            .iter()
            .position(|s| s.iter().fold(0u64, |m, &i| m | 1 << i) == labels)
    }

    /// The low-level valuation of a state (bit j = atom j holds).
    pub fn low_bits(&self, state: &[f64]) -> u64 {
        self.atoms.iter().enumerate().fold(0, |m, (j, a)| {
            let x = a.margin.eval(state);
            let holds = if a.strict { x > 0.0 } else { x >= 0.0 };
            if holds { m | 1 << j } else { m }
        })
    }

    /// The shortest state vector the low-level atoms read: the largest state
    /// index of their margin programs, plus one (0 without atoms).
    pub fn state_len_needed(&self) -> usize {
        self.atoms
            .iter()
            .flat_map(|a| a.margin.0.iter())
            .filter_map(|i| match i {
                crate::stl::program::Instr::State(k) => Some(*k as usize + 1),
                _ => None,
            })
            .max()
            .unwrap_or(0)
    }

    /// δ(q, σ_h ∪ lo).
    pub fn step(&self, q: u32, h: usize, lo: u64) -> u32 {
        self.automaton.delta[q as usize][(h << self.atoms.len()) | lo as usize]
    }

    pub fn is_accepting(&self, q: u32) -> bool {
        self.automaton.accepting.binary_search(&q).is_ok()
    }

    fn validate(&self) -> Result<(), ArtifactError> {
        let n = self.automaton.states as usize;
        let m = self.atoms.len();
        if self.labels.len() > 64 {
            return err("labels", "more than 64 labels");
        }
        for (i, l) in self.labels.iter().enumerate() {
            if l.is_empty() {
                return err(format!("labels[{i}]"), "empty label name");
            }
            if self.labels[..i].contains(l) {
                return err(format!("labels[{i}]"), format!("duplicate label \"{l}\""));
            }
        }
        if m > MAX_ATOMS {
            return err("atoms", format!("{m} atoms; at most {MAX_ATOMS}"));
        }
        let state_dim = self.source.state_dim.map(|d| d as usize);
        for (j, a) in self.atoms.iter().enumerate() {
            if a.name.is_empty()
                || self.labels.contains(&a.name)
                || self.atoms[..j].iter().any(|b| b.name == a.name)
            {
                return err(
                    format!("atoms[{j}].name"),
                    format!("\"{}\" is empty, a label, or repeated", a.name),
                );
            }
            a.margin.check(state_dim).map_err(|e| ArtifactError {
                path: format!("atoms[{j}].margin"),
                message: e,
            })?;
        }
        if self.sigma_m.is_empty() {
            return err("sigma_m", "Σ_M is empty");
        }
        let mut seen: Vec<u64> = Vec::new();
        for (h, set) in self.sigma_m.iter().enumerate() {
            if set.windows(2).any(|w| w[0] >= w[1])
                || set.iter().any(|&i| i as usize >= self.labels.len())
            {
                return err(
                    format!("sigma_m[{h}]"),
                    "label indices must be increasing and below the number of labels",
                );
            }
            let mask = set.iter().fold(0u64, |acc, &i| acc | 1 << i);
            if seen.contains(&mask) {
                return err(format!("sigma_m[{h}]"), "repeated label set");
            }
            seen.push(mask);
        }
        let au = &self.automaton;
        if n == 0 {
            return err("automaton.states", "an automaton needs at least one state");
        }
        if au.initial as usize >= n {
            return err(
                "automaton.initial",
                format!("state {} does not exist ({n} states)", au.initial),
            );
        }
        if au.accepting.windows(2).any(|w| w[0] >= w[1])
            || au.accepting.iter().any(|&q| q as usize >= n)
        {
            return err("automaton.accepting", "states must be increasing and exist");
        }
        let letters = self.num_letters();
        let hi = self.sigma_m.len();
        check_table(&au.delta, "automaton.delta", n, letters, n)?;
        check_table(&au.delta_hi, "automaton.delta_hi", n, hi, n)?;
        if au.live.len() != n {
            return err(
                "automaton.live",
                format!("{} entries for {n} states", au.live.len()),
            );
        }
        if let Some(t) = &self.analysis.translated_over
            && t != "sigma_m"
        {
            return err(
                "analysis.translated_over",
                format!("`{t}` is not a known alphabet (only \"sigma_m\")"),
            );
        }
        if !(self.gamma > 0.0 && self.gamma <= 1.0) {
            return err("gamma", format!("{} is not in (0, 1]", self.gamma));
        }
        if self.potentials.len() != n {
            return err(
                "potentials",
                format!("{} potentials for {n} states", self.potentials.len()),
            );
        }
        if let Some(k) = self
            .potentials
            .iter()
            .position(|v| !(0.0..=1.0).contains(v))
        {
            return err(format!("potentials[{k}]"), "a potential must be in [0, 1]");
        }
        // The potentials are the discounted distances over delta_hi.
        let expect = potentials(&au.delta_hi, &au.accepting, n, self.gamma);
        if let Some(k) = (0..n).find(|&k| (expect[k] - self.potentials[k]).abs() > 1e-9) {
            return err(
                format!("potentials[{k}]"),
                format!(
                    "{} does not match the automaton (expected {})",
                    self.potentials[k], expect[k]
                ),
            );
        }
        let ll = &self.low_level;
        for (c, cubes) in ll.constraints.iter().enumerate() {
            if let Some(k) = cubes
                .iter()
                .position(|[care, value]| care >> m != 0 || value & !care != 0)
            {
                return err(
                    format!("low_level.constraints[{c}][{k}]"),
                    "a cube uses an atom that does not exist",
                );
            }
        }
        check_table(
            &ll.allowed,
            "low_level.allowed",
            n,
            hi,
            ll.constraints.len(),
        )?;
        for name in &ll.liveness_atoms {
            if !self.atoms.iter().any(|a| &a.name == name) {
                return err(
                    "low_level.liveness_atoms",
                    format!("\"{name}\" is not an atom"),
                );
            }
        }
        // delta_hi(q, h) is delta(q, h, lo) for an allowed lo (any lo if none is).
        for q in 0..n {
            for h in 0..hi {
                let target = au.delta_hi[q][h];
                let cubes = &ll.constraints[ll.allowed[q][h] as usize];
                let ok = (0..1u64 << m).any(|lo| {
                    let allowed =
                        cubes.is_empty() || cubes.iter().any(|[care, value]| lo & care == *value);
                    allowed && self.step(q as u32, h, lo) == target
                });
                if !ok {
                    return err(
                        format!("automaton.delta_hi[{q}][{h}]"),
                        "not a successor of the state on that label set under an allowed valuation",
                    );
                }
            }
        }
        if let Some(c) = &self.stutter.counterexample {
            if c.state as usize >= n || c.once as usize >= n || c.twice as usize >= n {
                return err(
                    "stutter.counterexample",
                    "refers to a state that does not exist",
                );
            }
        }
        check_stl(&self.stl, "stl", m, self.labels.len())?;
        Ok(())
    }
}

fn check_table(
    t: &[Vec<u32>],
    path: &str,
    rows: usize,
    cols: usize,
    bound: usize,
) -> Result<(), ArtifactError> {
    if t.len() != rows {
        return err(path, format!("{} rows, expected {rows}", t.len()));
    }
    for (q, row) in t.iter().enumerate() {
        if row.len() != cols {
            return err(
                format!("{path}[{q}]"),
                format!("{} entries, expected {cols}", row.len()),
            );
        }
        if let Some(k) = row.iter().position(|&x| x as usize >= bound) {
            return err(
                format!("{path}[{q}][{k}]"),
                format!("{} is out of range (< {bound})", row[k]),
            );
        }
    }
    Ok(())
}

fn check_stl(f: &Stl, path: &str, atoms: usize, labels: usize) -> Result<(), ArtifactError> {
    let kids: Vec<&Stl> = match f {
        Stl::True | Stl::False => vec![],
        Stl::Atom(i) => {
            return if (*i as usize) < atoms {
                Ok(())
            } else {
                err(path, format!("atom {i} does not exist"))
            };
        }
        Stl::Label(i) => {
            return if (*i as usize) < labels {
                Ok(())
            } else {
                err(path, format!("label {i} does not exist"))
            };
        }
        Stl::Not(x) | Stl::Next(x) => vec![x],
        Stl::And(xs) | Stl::Or(xs) => xs.iter().collect(),
        Stl::Eventually(lo, hi, x) | Stl::Always(lo, hi, x) => {
            if hi.is_some_and(|h| h < *lo) {
                return err(
                    path,
                    "an interval with its upper bound below its lower bound",
                );
            }
            vec![x]
        }
        Stl::Until(lo, hi, a, b) => {
            if hi.is_some_and(|h| h < *lo) {
                return err(
                    path,
                    "an interval with its upper bound below its lower bound",
                );
            }
            vec![a, b]
        }
        Stl::Implies(a, b)
        | Stl::Iff(a, b)
        | Stl::Xor(a, b)
        | Stl::WeakUntil(a, b)
        | Stl::Release(a, b)
        | Stl::StrongRelease(a, b) => vec![a, b],
    };
    for k in kids {
        check_stl(k, path, atoms, labels)?;
    }
    Ok(())
}

/// v_q = γ^d(q, F) over the edges of `delta_hi` (0 where F is unreachable).
pub fn potentials(delta_hi: &[Vec<u32>], accepting: &[u32], n: usize, gamma: f64) -> Vec<f64> {
    // The reversed edges in compressed rows: predecessors of d are
    // `pred[start[d]..start[d + 1]]`.
    let mut start = vec![0usize; n + 1];
    for &d in delta_hi.iter().flatten() {
        if (d as usize) < n {
            start[d as usize + 1] += 1;
        }
    }
    for i in 0..n {
        start[i + 1] += start[i];
    }
    let mut fill = start.clone();
    let mut pred = vec![0usize; start[n]];
    for (q, row) in delta_hi.iter().enumerate() {
        for &d in row {
            if (d as usize) < n {
                pred[fill[d as usize]] = q;
                fill[d as usize] += 1;
            }
        }
    }
    let mut dist = vec![usize::MAX; n];
    let mut queue = std::collections::VecDeque::new();
    for &f in accepting {
        if (f as usize) < n && dist[f as usize] == usize::MAX {
            dist[f as usize] = 0;
            queue.push_back(f as usize);
        }
    }
    while let Some(q) = queue.pop_front() {
        for &p in &pred[start[q]..start[q + 1]] {
            if dist[p] == usize::MAX {
                dist[p] = dist[q] + 1;
                queue.push_back(p);
            }
        }
    }
    dist.iter()
        .map(|&d| {
            if d == usize::MAX {
                0.0
            } else {
                gamma.powi(d as i32)
            }
        })
        .collect()
}

/// Deserializes with the full path of the first failing field in the error
/// (`automaton.delta[3][1]`; serde_path_to_error), a missing field named in
/// the path too.
fn deserialize(v: serde_json::Value) -> Result<Artifact, ArtifactError> {
    serde_path_to_error::deserialize::<_, Artifact>(v).map_err(|e| {
        let at = e.path().to_string();
        let at = if at == "." { String::new() } else { at };
        let inner = e.inner().to_string();
        let named = |prefix: &str| {
            let rest = inner.strip_prefix(prefix)?;
            let name = &rest[..rest.find('`')?];
            Some(if at.is_empty() {
                name.to_string()
            } else {
                format!("{at}.{name}")
            })
        };
        if let Some(path) = named("missing field `") {
            ArtifactError {
                path,
                message: "missing".into(),
            }
        } else {
            // An unknown field is already the last element of the path.
            ArtifactError {
                path: at,
                message: inner,
            }
        }
    })
}
