//! From the DBA to the guidance artifact: Σ_M restriction, the env-relative and
//! classic stutter checks, potentials, the safety/liveness split, the
//! low-level constraints A(q, σ_hi), the high-level automaton δ_hi
//! (`docs/artifact.md`, "Fields"; Definition 1 and Proposition 1 of the
//! paper).
//!
//! Letters of the restricted automaton are numbered `h · 2^m + lo`: h indexes
//! Σ_M (feasible label sets over all env labels) and lo is the valuation of the
//! m low-level atoms. The restricted DBA is minimized again (Moore, then
//! verified merges) over that alphabet, so it is the automaton of the formula
//! over Σ_M × 2^AP_lo.

use hint2_contract::fsutil::sha256_hex;

use crate::automata::dba::Dba;
use crate::automata::letters::LetterSet;
use crate::automata::translate::Translation;
use crate::automata::{dba, labels, stutter};
use crate::diagnostic::{Diagnostic, Label};
use crate::env::Env;
use crate::ltl::{Class, Node};
use crate::resolve::{AtomKind, Resolved};
use hint2_contract::artifact::{
    self, Analysis, Artifact, Automaton, LowAtom, LowLevel, Source, Stutter, StutterCounterexample,
};
use hint2_contract::stl::program::Program;

/// Options of `hint2c compile`.
#[derive(Clone, Copy, Debug)]
pub struct GuidanceOptions {
    /// Discount of the potentials, in (0, 1].
    pub gamma: f64,
    /// Refuse a spec that is not stutter-invariant relative to the env.
    pub strict: bool,
}

/// The potentials' default discount.
pub const DEFAULT_GAMMA: f64 = 0.9;

impl Default for GuidanceOptions {
    fn default() -> Self {
        GuidanceOptions {
            gamma: DEFAULT_GAMMA,
            strict: false,
        }
    }
}

/// Most label sets Σ_M may have.
pub const MAX_SIGMA: usize = 4096;

/// What [`build`] produces: the artifact, the restricted automaton (for
/// `inspect`), and warnings.
pub struct Built {
    pub artifact: Artifact,
    pub restricted: Dba,
    pub warnings: Vec<Diagnostic>,
}

/// The letters of the restricted automaton: Σ_M × 2^AP_lo, numbered
/// `h · 2^m + lo`.
struct Alphabet {
    /// AP_hi: every env label (model order), or the formula's labels.
    labels: Vec<String>,
    /// Σ_M, as label sets over `labels`.
    sigma: Vec<u64>,
    /// AP_lo, the formula's low-level atoms with their margin programs.
    atoms: Vec<LowAtom>,
}

impl Alphabet {
    fn m(&self) -> usize {
        self.atoms.len()
    }
    fn lo_count(&self) -> usize {
        1 << self.m()
    }
    fn hi_count(&self) -> usize {
        self.sigma.len()
    }
    fn letters(&self) -> usize {
        self.hi_count() * self.lo_count()
    }
    /// The names of the labels of Σ_M's `h`-th set.
    fn set_names(&self, h: usize) -> Vec<String> {
        (0..self.labels.len())
            .filter(|&i| self.sigma[h] >> i & 1 == 1)
            .map(|i| self.labels[i].clone())
            .collect()
    }
    /// The names of the atoms true in valuation `lo`.
    fn atom_names(&self, lo: usize) -> Vec<String> {
        (0..self.m())
            .filter(|&j| lo >> j & 1 == 1)
            .map(|j| self.atoms[j].name.clone())
            .collect()
    }
}

/// The propositions of a restricted automaton: the labels, then the atoms.
fn ap_names(labels: &[String], atoms: &[LowAtom]) -> Vec<String> {
    labels
        .iter()
        .cloned()
        .chain(atoms.iter().map(|x| x.name.clone()))
        .collect()
}

/// The automaton over the alphabet, reduced again, with what it is made from.
struct Restricted {
    dba: Dba,
    /// The original DBA's letter of each restricted letter.
    letter_map: Vec<u64>,
    live: Vec<bool>,
    lo_count: usize,
}

impl Restricted {
    fn succ(&self, q: usize, h: usize, lo: usize) -> u32 {
        let letters = self.dba.num_letters();
        self.dba.next[q * letters + h * self.lo_count + lo]
    }
}

/// A(q, σ_h): the atom valuations that keep the run live, as cubes (shared)
/// and as letter sets: `sets[allowed[q][h]]` is the set `cubes[allowed[q][h]]`
/// covers (a cover is exact, so equal sets share an index).
struct Constraints {
    cubes: Vec<Vec<[u64; 2]>>,
    allowed: Vec<Vec<u32>>,
    sets: Vec<LetterSet>,
}

impl Constraints {
    /// A(q, σ_h) as a set of atom valuations.
    fn set(&self, q: usize, h: usize) -> &LetterSet {
        &self.sets[self.allowed[q][h] as usize]
    }
}

/// The high-level automaton δ_hi, its potentials, and the atoms that change
/// progress among allowed valuations.
struct HighLevel {
    accepting: Vec<u32>,
    delta_hi: Vec<Vec<u32>>,
    potentials: Vec<f64>,
    liveness_atoms: Vec<String>,
}

/// Builds the artifact of a resolved spec whose translation produced `dba`:
/// the alphabet, the restriction, A(q, σ_h), δ_hi, the stutter verdicts, the
/// warnings, then the artifact.
#[allow(clippy::too_many_arguments)]
pub fn build(
    r: &mut Resolved,
    t: &Translation,
    dba: &Dba,
    env: Option<&Env>,
    env_text: Option<&str>,
    source: &str,
    opts: GuidanceOptions,
) -> Result<Built, Box<Diagnostic>> {
    let alphabet = alphabet(r, env)?;
    let restricted = restrict(r, dba, &alphabet);
    let constraints = constraints(&restricted, &alphabet);
    let high = high_level(&restricted, &alphabet, &constraints, opts.gamma);
    let stutter = stutter_verdicts(r, t, dba, &restricted, &alphabet, &high);
    let warnings = warnings(r, &stutter, &high.liveness_atoms, opts.strict)?;
    let (safety, liveness) = split(r);
    let analysis = Analysis {
        formula: crate::ltl::print::readable(&r.arena, r.formula),
        syntactic_class: r.arena.class(r.formula).letter().to_string(),
        semantic_class: t.semantic_class.letter().to_string(),
        translated_over: (!dba.reads_every_valuation()).then(|| "sigma_m".to_string()),
        safety,
        liveness,
        warnings: warnings.iter().map(|d| d.message.clone()).collect(),
    };
    let source = Source {
        spec: source.to_string(),
        spec_sha256: sha256_hex(source.as_bytes()),
        env_sha256: env_text.map(|t| sha256_hex(t.as_bytes())),
        env_id: env.and_then(|e| e.id.clone()),
        state_dim: env.and_then(|e| e.state_dim.map(|d| d as u32)),
        compiler: format!("hint2c {}", env!("CARGO_PKG_VERSION")),
    };
    let artifact = assemble(
        alphabet,
        &restricted,
        constraints,
        high,
        stutter,
        source,
        analysis,
        r,
        opts.gamma,
    );
    Ok(Built {
        artifact,
        restricted: restricted.dba,
        warnings,
    })
}

/// The alphabet: AP_hi and Σ_M (from the env, or every set of the formula's
/// labels), AP_lo (the formula's predicates); refused when too large.
fn alphabet(r: &Resolved, env: Option<&Env>) -> Result<Alphabet, Box<Diagnostic>> {
    let fail = |msg: String, hint: &str| {
        Box::new(
            Diagnostic::error(msg)
                .with_code("E0301")
                .with_primary(Label::new(r.formula_span, "in this spec"))
                .with_hint(hint.to_string()),
        )
    };
    let labels: Vec<String> = match env {
        Some(e) => e.labels.clone(),
        None => r.labels().map(|a| a.name.clone()).collect(),
    };
    let sigma: Vec<u64> = match env {
        Some(e) => e.feasible_sets(MAX_SIGMA).ok_or_else(|| {
            fail(
                format!("the env's Σ_M has more than {MAX_SIGMA} label sets"),
                "constrain the labels with exclusion groups or list the feasible sets",
            )
        })?,
        None => {
            if labels.len() > 12 {
                return Err(fail(
                    format!(
                        "{} labels without an env give 2^{} label sets",
                        labels.len(),
                        labels.len()
                    ),
                    "pass --env with the feasible label sets",
                ));
            }
            (0..1u64 << labels.len()).collect()
        }
    };
    let atoms: Vec<LowAtom> = r
        .atoms
        .iter()
        .filter_map(|a| match &a.kind {
            AtomKind::Predicate { predicate, text } => Some(LowAtom {
                name: a.name.clone(),
                text: text.clone(),
                margin: Program::margin(predicate),
                strict: matches!(
                    predicate.cmp,
                    hint2_contract::stl::Cmp::Lt | hint2_contract::stl::Cmp::Gt
                ),
            }),
            AtomKind::Label { .. } => None,
        })
        .collect();
    if atoms.len() > artifact::MAX_ATOMS {
        return Err(fail(
            format!(
                "{} low-level atoms; at most {}",
                atoms.len(),
                artifact::MAX_ATOMS
            ),
            "combine predicates, e.g. with min/max, into fewer atoms",
        ));
    }
    Ok(Alphabet {
        labels,
        sigma,
        atoms,
    })
}

/// The valuations of the formula's propositions (`r.atoms`: letter bit i is
/// atom i) that the env's letters Σ_M × 2^AP_lo read as, sorted, without
/// duplicates: the alphabet of a translation over the feasible letters
/// (`compile::Letters::Feasible`). Refused as [`build`] would refuse the
/// alphabet.
pub fn feasible_valuations(r: &Resolved, env: Option<&Env>) -> Result<Vec<u64>, Box<Diagnostic>> {
    let a = alphabet(r, env)?;
    let mut v = letter_map(r, &a);
    v.sort_unstable();
    v.dedup();
    Ok(v)
}

/// The formula's valuation (over `r.atoms`) of each letter of the alphabet.
fn letter_map(r: &Resolved, a: &Alphabet) -> Vec<u64> {
    let lo_count = a.lo_count();
    // The DBA's letter for full letter (h, lo): its propositions are r.atoms.
    let proj = |h: usize, lo: usize| -> u64 {
        let mut mask = 0u64;
        let mut pred = 0;
        for (bit, atom) in r.atoms.iter().enumerate() {
            match atom.kind {
                AtomKind::Label { .. } => {
                    let li = a
                        .labels
                        .iter()
                        .position(|l| *l == atom.name)
                        .unwrap_or(usize::MAX);
                    if li < 64 && a.sigma[h] >> li & 1 == 1 {
                        mask |= 1 << bit;
                    }
                }
                AtomKind::Predicate { .. } => {
                    if lo >> pred & 1 == 1 {
                        mask |= 1 << bit;
                    }
                    pred += 1;
                }
            }
        }
        mask
    };
    (0..a.letters())
        .map(|x| proj(x / lo_count, x % lo_count))
        .collect()
}

/// The DBA over the alphabet (each letter read as the DBA letter of its
/// labels and atoms), reduced again. `dba` reads every valuation, or (after
/// a translation over the feasible letters) at least those of the alphabet.
fn restrict(r: &Resolved, dba: &Dba, a: &Alphabet) -> Restricted {
    let lo_count = a.lo_count();
    let letter_map = letter_map(r, a);
    let mut next = Vec::with_capacity(dba.num_states() * a.letters());
    for q in 0..dba.num_states() as u32 {
        for &lm in &letter_map {
            next.push(dba.step(q, lm).unwrap_or(q));
        }
    }
    let raw = Dba {
        aps: ap_names(&a.labels, &a.atoms),
        letters: (0..a.letters() as u64).collect(),
        init: dba.init,
        next,
        accepting: dba.accepting.clone(),
    };
    // After a translation over these very letters (`Letters::Feasible`), the
    // table only repeats the translation's columns (letters that differ in
    // labels the formula does not read): its states are already minimized
    // and merged over those letters, and reducing again would only repeat
    // that work (merge-and-verify: 60 ms for `F a0 & … & F a7`).
    let dba = if dba.reads_every_valuation() {
        dba::merge::reduce(&raw)
    } else {
        raw
    };
    let live = dba.live();
    Restricted {
        dba,
        letter_map,
        live,
        lo_count,
    }
}

/// A(q, σ_h) for every state and label set: the valuations whose successor is
/// live, covered by cubes over the atoms (equal covers shared).
fn constraints(rd: &Restricted, a: &Alphabet) -> Constraints {
    let n = rd.dba.num_states();
    let mut cubes: Vec<Vec<[u64; 2]>> = Vec::new();
    let mut allowed: Vec<Vec<u32>> = vec![vec![0; a.hi_count()]; n];
    let mut sets: Vec<LetterSet> = Vec::new();
    // Each distinct set once (by its bits), covered once: a state and label
    // set cost one pass over the atom valuations, with no allocation.
    let mut index: rustc_hash::FxHashMap<Vec<u64>, u32> = Default::default();
    let mut bits = vec![0u64; a.lo_count().div_ceil(64)];
    for q in 0..n {
        for h in 0..a.hi_count() {
            bits.fill(0);
            for lo in 0..a.lo_count() {
                if rd.live[rd.succ(q, h, lo) as usize] {
                    bits[lo / 64] |= 1 << (lo % 64);
                }
            }
            let k = match index.get(bits.as_slice()) {
                Some(&k) => k,
                None => {
                    let set = LetterSet::from_fn(a.lo_count(), |lo| {
                        bits[lo as usize / 64] >> (lo % 64) & 1 == 1
                    });
                    let cover: Vec<[u64; 2]> = labels::cover(&set, a.m())
                        .into_iter()
                        .map(|c| [c.care, c.value])
                        .collect();
                    cubes.push(cover);
                    sets.push(set);
                    let k = (cubes.len() - 1) as u32;
                    index.insert(bits.clone(), k);
                    k
                }
            };
            allowed[q][h] = k;
        }
    }
    Constraints {
        cubes,
        allowed,
        sets,
    }
}

/// δ_hi: from each state and label set, the allowed successor nearest to
/// acceptance (distances over live-preserving edges); its potentials; and
/// the atoms whose value changes progress among allowed valuations.
fn high_level(rd: &Restricted, a: &Alphabet, c: &Constraints, gamma: f64) -> HighLevel {
    let n = rd.dba.num_states();
    let accepting: Vec<u32> = (0..n as u32)
        .filter(|&q| rd.dba.accepting[q as usize])
        .collect();
    let mut allowed_edges: Vec<Vec<u32>> = vec![Vec::new(); n];
    for (q, edges) in allowed_edges.iter_mut().enumerate() {
        edges.reserve(a.hi_count());
        for h in 0..a.hi_count() {
            for lo in c.set(q, h).iter() {
                edges.push(rd.succ(q, h, lo as usize));
            }
        }
    }
    let v_allowed = artifact::potentials(&allowed_edges, &accepting, n, gamma);
    let value = |q: usize, h: usize, lo: usize| v_allowed[rd.succ(q, h, lo) as usize];
    let mut delta_hi: Vec<Vec<u32>> = vec![vec![0; a.hi_count()]; n];
    let mut liveness_atoms: Vec<String> = Vec::new();
    for q in 0..n {
        for h in 0..a.hi_count() {
            let set = c.set(q, h);
            let by_value =
                |&x: &usize, &y: &usize| value(q, h, x).total_cmp(&value(q, h, y)).then(y.cmp(&x));
            let best = if set.is_empty() {
                (0..a.lo_count()).max_by(by_value)
            } else {
                set.iter().map(|x| x as usize).max_by(by_value)
            }
            .unwrap_or(0);
            delta_hi[q][h] = rd.succ(q, h, best);
            if set.is_empty() {
                continue;
            }
            for j in 0..a.m() {
                let changes = set.iter().any(|lo| {
                    let other = lo ^ (1 << j);
                    set.contains(other) && value(q, h, lo as usize) != value(q, h, other as usize)
                });
                let name = &a.atoms[j].name;
                if changes && !liveness_atoms.contains(name) {
                    liveness_atoms.push(name.clone());
                }
            }
        }
    }
    let potentials = artifact::potentials(&delta_hi, &accepting, n, gamma);
    HighLevel {
        accepting,
        delta_hi,
        potentials,
        liveness_atoms,
    }
}

/// Stutter invariance: classic (of the language), relative to the env
/// (Definition 1, with a counterexample explained), and of δ_hi.
fn stutter_verdicts(
    r: &mut Resolved,
    t: &Translation,
    dba: &Dba,
    rd: &Restricted,
    a: &Alphabet,
    high: &HighLevel,
) -> Stutter {
    // LTL without X is stutter-invariant (Peled & Wilke, IPL 1997): no
    // automaton check is needed, and for many propositions that check is
    // the most expensive step of compiling (O(|Q|² · |Σ|²) letters; issue 14).
    // After a translation over the feasible letters only, the language over
    // 2^AP is not at hand: the verdict is then known only without X.
    let classic = if !crate::ltl::has_next(&r.arena, r.formula) {
        Some(true)
    } else if dba.reads_every_valuation() {
        Some(stutter::classic(dba).is_ok())
    } else {
        None
    };
    let reach = rd.dba.reachable();
    let dh = &high.delta_hi;
    let hi_ok = (0..rd.dba.num_states())
        .all(|q| !reach[q] || (0..a.hi_count()).all(|h| dh[dh[q][h] as usize][h] == dh[q][h]));
    let counterexample = stutter::env_relative(&rd.dba).err().map(|v| {
        let lo_count = a.lo_count();
        let (h, lo) = (v.letter / lo_count, v.letter % lo_count);
        let describe = |x: usize| -> String {
            let mut parts = a.set_names(x / lo_count);
            parts.extend(a.atom_names(x % lo_count));
            format!("{{{}}}", parts.join(", "))
        };
        let residual = residual_of(r, &rd.dba, v.state, &rd.letter_map, &describe);
        let known = t.semantic_class == Class::Recurrence
            && rd.dba.accepting[v.once as usize]
            && v.twice != v.once;
        let explanation = if known {
            format!(
                "state {} is entered on this label set and is accepting; holding the label set must leave it \
                 (to state {}), or a stuttering tail would be accepted. With state-based acceptance a recurring \
                 cycle cannot satisfy Definition 1 at its accepting state, so Proposition 1 is approximate there",
                v.once, v.twice
            )
        } else {
            format!(
                "from state {}, this label set read once leads to state {} but read twice to state {}: how long \
                 it is held matters, so Proposition 1's distribution of automaton states is approximate from \
                 this state",
                v.state, v.once, v.twice
            )
        };
        StutterCounterexample {
            state: v.state,
            labels: a.set_names(h),
            atoms: a.atom_names(lo),
            once: v.once,
            twice: v.twice,
            residual,
            explanation,
        }
    });
    Stutter {
        invariant_env: counterexample.is_none(),
        invariant_hi: hi_ok,
        invariant_classic: classic,
        counterexample,
    }
}

/// The warnings: not stutter-invariant relative to the env (an error with
/// `strict`), and liveness carried by low-level atoms.
fn warnings(
    r: &Resolved,
    stutter: &Stutter,
    liveness_atoms: &[String],
    strict: bool,
) -> Result<Vec<Diagnostic>, Box<Diagnostic>> {
    let mut warnings = Vec::new();
    if let Some(c) = &stutter.counterexample {
        let d = Diagnostic::warning(
            "the spec is not stutter-invariant relative to the env (Definition 1)",
        )
        .with_code("W0301")
        .with_primary(Label::new(r.formula_span, "this formula"))
        .with_hint(format!(
            "state {} ({}) with label set {{{}}}{}: {}",
            c.state,
            c.residual,
            c.labels.join(", "),
            if c.atoms.is_empty() {
                String::new()
            } else {
                format!(" and atoms {{{}}}", c.atoms.join(", "))
            },
            c.explanation
        ));
        if strict {
            return Err(Box::new(Diagnostic {
                severity: crate::diagnostic::Severity::Error,
                ..d
            }));
        }
        warnings.push(d);
    }
    if !liveness_atoms.is_empty() {
        warnings.push(
            Diagnostic::warning(format!(
                "low-level atoms carry liveness: {} (the high-level guidance does not steer them)",
                liveness_atoms.join(", ")
            ))
            .with_code("W0302")
            .with_primary(Label::new(r.formula_span, "this formula"))
            .with_hint(
                "only safety constraints should be low-level; make progress depend on labels",
            ),
        );
    }
    Ok(warnings)
}

/// The artifact from the stages' results.
#[allow(clippy::too_many_arguments)]
fn assemble(
    a: Alphabet,
    rd: &Restricted,
    c: Constraints,
    high: HighLevel,
    stutter: Stutter,
    source: Source,
    analysis: Analysis,
    r: &Resolved,
    gamma: f64,
) -> Artifact {
    let n = rd.dba.num_states();
    let letters = a.letters();
    let sigma_m = a
        .sigma
        .iter()
        .map(|&s| {
            (0..a.labels.len() as u32)
                .filter(|&i| s >> i & 1 == 1)
                .collect()
        })
        .collect();
    Artifact {
        format: artifact::FORMAT.to_string(),
        version: artifact::VERSION,
        source,
        labels: a.labels,
        atoms: a.atoms,
        sigma_m,
        automaton: Automaton {
            states: n as u32,
            initial: rd.dba.init,
            accepting: high.accepting,
            delta: (0..n)
                .map(|q| rd.dba.next[q * letters..(q + 1) * letters].to_vec())
                .collect(),
            delta_hi: high.delta_hi,
            live: rd.live.clone(),
        },
        gamma,
        potentials: high.potentials,
        low_level: LowLevel {
            constraints: c.cubes,
            allowed: c.allowed,
            liveness_atoms: high.liveness_atoms,
        },
        stutter,
        analysis,
        stl: r.stl.clone(),
    }
}

/// What state `q` means: a shortest word reaching it, and what remains to be
/// done there (the spec progressed along that word).
fn residual_of(
    r: &mut Resolved,
    d: &Dba,
    q: u32,
    letter_map: &[u64],
    names: &dyn Fn(usize) -> String,
) -> String {
    let l = d.num_letters();
    let word = crate::automata::graph::shortest_path(d.num_states(), d.init, q, |p, out| {
        out.extend((0..l).map(|i| (d.next[p as usize * l + i], i)))
    })
    .unwrap_or_default();
    // Letters over the arena's propositions: r.atoms[k] is the DBA's bit k.
    let aps: Vec<crate::ltl::Ap> = crate::compile::automaton_aps(r);
    let arena_word: Vec<u64> = word
        .iter()
        .map(|&i| {
            let dm = letter_map[i];
            aps.iter()
                .enumerate()
                .filter(|(k, _)| dm >> k & 1 == 1)
                .fold(0, |acc, (_, a)| acc | 1 << a.0)
        })
        .collect();
    let nnf = crate::ltl::normalize::nnf(&mut r.arena, r.formula);
    let rest = crate::ltl::progress::progress_word(&mut r.arena, nnf, &arena_word);
    let history = if word.is_empty() {
        "the initial state".to_string()
    } else {
        format!(
            "reached by {}",
            word.iter().map(|&i| names(i)).collect::<Vec<_>>().join(" ")
        )
    };
    format!(
        "{history}; still to do: {}",
        crate::ltl::print::readable(&r.arena, rest)
    )
}

/// φ_s and φ_l as formulas when the formula splits syntactically: the
/// conjuncts that are syntactic safety formulas, and the others.
fn split(r: &Resolved) -> (Option<String>, Option<String>) {
    let a = &r.arena;
    let f = r.formula;
    if a.flags(f).safety {
        return (Some(crate::ltl::print::readable(a, f)), Some("1".into()));
    }
    let Node::And(ch) = a.node(f) else {
        return (None, None);
    };
    let (s, l): (Vec<_>, Vec<_>) = ch.iter().partition(|&&c| a.flags(c).safety);
    if s.is_empty() {
        return (None, None);
    }
    let text = |xs: &[crate::ltl::Formula]| {
        xs.iter()
            .map(|&x| {
                let t = crate::ltl::print::readable(a, x);
                if xs.len() > 1 && matches!(a.node(x), Node::Or(_) | Node::And(_)) {
                    format!("({t})")
                } else {
                    t
                }
            })
            .collect::<Vec<_>>()
            .join(" & ")
    };
    (Some(text(&s)), Some(text(&l)))
}

/// The automaton of an artifact as a [`Dba`] over its full letters (letter i
/// = h · 2^m + lo), with propositions labels ++ atoms.
pub fn artifact_dba(a: &Artifact) -> Dba {
    let n = a.num_states();
    Dba {
        aps: ap_names(&a.labels, &a.atoms),
        letters: (0..a.num_letters() as u64).collect(),
        init: a.automaton.initial,
        next: a.automaton.delta.iter().flatten().copied().collect(),
        accepting: (0..n as u32).map(|q| a.is_accepting(q)).collect(),
    }
}

/// HOA (`hoa_format`) or DOT of an automaton over an artifact's letters
/// (an artifact's own, [`artifact_dba`], or a part of it): what `hint2c
/// inspect --hoa/--dot` prints and the Python package's `to_hoa`/`to_dot`.
pub fn sigma_output(art: &Artifact, d: &Dba, title: &str, hoa_format: bool) -> String {
    let atoms: Vec<String> = art.atoms.iter().map(|x| x.name.clone()).collect();
    let aps: Vec<String> = art
        .labels
        .iter()
        .cloned()
        .chain(atoms.iter().cloned())
        .collect();
    let label =
        |letters: &[usize]| sigma_label(&art.labels, &art.sigma_m, &atoms, letters, hoa_format);
    if hoa_format {
        crate::automata::hoa::write_with(d, Some(title), &aps, &label)
    } else {
        crate::automata::dot::write_with(d, Some(title), &label)
    }
}

/// The safety part φ_s as an automaton: the live states, all accepting; every
/// other state becomes one rejecting sink.
pub fn safety_automaton(d: &Dba) -> Dba {
    part_automaton(d, false)
}

/// The liveness part φ_l as an automaton: the same, with the non-live states
/// merged into an accepting sink (once safety is violated, anything goes).
pub fn liveness_automaton(d: &Dba) -> Dba {
    part_automaton(d, true)
}

fn part_automaton(d: &Dba, liveness: bool) -> Dba {
    let live = d.live();
    let n = d.num_states();
    let l = d.num_letters();
    let sink = n as u32;
    let mut next = Vec::with_capacity((n + 1) * l);
    for q in 0..n {
        for i in 0..l {
            let s = d.next[q * l + i];
            next.push(if live[q] && live[s as usize] { s } else { sink });
        }
    }
    next.extend(std::iter::repeat_n(sink, l));
    let mut accepting: Vec<bool> = (0..n)
        .map(|q| if liveness { d.accepting[q] } else { live[q] })
        .collect();
    accepting.push(liveness);
    let init = if live[d.init as usize] { d.init } else { sink };
    crate::automata::dba::minimize::minimize(&Dba {
        aps: d.aps.clone(),
        letters: d.letters.clone(),
        init,
        next,
        accepting,
    })
}

/// A label for a group of full letters (`h · 2^m + lo`) of an artifact's
/// alphabet. `exact`: an HOA expression over AP indices (labels, then atoms)
/// that holds exactly on those letters among all valuations; otherwise a short
/// readable form over names, exact only among the feasible letters.
pub fn sigma_label(
    labels: &[String],
    sigma: &[Vec<u32>],
    atoms: &[String],
    letters: &[usize],
    exact: bool,
) -> String {
    let m = atoms.len();
    let lo_count = 1usize << m;
    let ln = labels.len();
    // Group the label sets by the atom valuations they come with.
    let mut by_h: Vec<(usize, Vec<usize>)> = Vec::new();
    for &x in letters {
        let (h, lo) = (x / lo_count, x % lo_count);
        match by_h.iter_mut().find(|(g, _)| *g == h) {
            Some((_, v)) => v.push(lo),
            None => by_h.push((h, vec![lo])),
        }
    }
    let mut groups: Vec<(Vec<usize>, Vec<usize>)> = Vec::new();
    for (h, los) in by_h {
        match groups.iter_mut().find(|(l, _)| *l == los) {
            Some((_, hs)) => hs.push(h),
            None => groups.push((los, vec![h])),
        }
    }
    let atom_part = |los: &[usize]| -> String {
        if los.len() == lo_count {
            return String::new();
        }
        let ls = LetterSet::from_fn(lo_count, |x| los.contains(&(x as usize)));
        if !exact {
            return labels::letters_to_formula(&ls, atoms);
        }
        labels::cover(&ls, m)
            .iter()
            .map(|c| {
                let lits: Vec<String> = (0..m)
                    .filter(|&j| c.care >> j & 1 == 1)
                    .map(|j| {
                        if c.value >> j & 1 == 1 {
                            (ln + j).to_string()
                        } else {
                            format!("!{}", ln + j)
                        }
                    })
                    .collect();
                format!("({})", lits.join("&"))
            })
            .collect::<Vec<_>>()
            .join(" | ")
    };
    let set_exact = |h: usize| -> String {
        (0..ln as u32)
            .map(|i| {
                if sigma[h].contains(&i) {
                    i.to_string()
                } else {
                    format!("!{i}")
                }
            })
            .collect::<Vec<_>>()
            .join("&")
    };
    let set_readable = |h: usize| -> String {
        if sigma[h].is_empty() {
            "{}".into()
        } else {
            sigma[h]
                .iter()
                .map(|&i| crate::ltl::print::atom_name(&labels[i as usize]))
                .collect::<Vec<_>>()
                .join(" & ")
        }
    };
    let paren = |xs: Vec<String>, sep: &str| -> String {
        if xs.len() == 1 {
            xs[0].clone()
        } else {
            xs.iter()
                .map(|x| format!("({x})"))
                .collect::<Vec<_>>()
                .join(sep)
        }
    };
    let terms: Vec<String> = groups
        .iter()
        .map(|(los, hs)| {
            let label_part = if exact {
                if ln == 0 {
                    String::new()
                } else {
                    paren(hs.iter().map(|&h| set_exact(h)).collect(), " | ")
                }
            } else if hs.len() == sigma.len() {
                String::new()
            } else {
                let rest: Vec<usize> = (0..sigma.len()).filter(|h| !hs.contains(h)).collect();
                if rest.len() < hs.len() {
                    let r = paren(rest.iter().map(|&h| set_readable(h)).collect(), " | ");
                    if rest.len() == 1 && !r.contains(' ') {
                        format!("!{r}")
                    } else {
                        format!("!({r})")
                    }
                } else {
                    paren(hs.iter().map(|&h| set_readable(h)).collect(), " | ")
                }
            };
            let ap = atom_part(los);
            let and = if exact { "&" } else { " & " };
            match (label_part.is_empty(), ap.is_empty()) {
                (true, true) => {
                    if exact {
                        "t".into()
                    } else {
                        "true".into()
                    }
                }
                (false, true) => label_part,
                (true, false) => ap,
                (false, false) => format!("({label_part}){and}({ap})"),
            }
        })
        .collect();
    paren(terms, " | ")
}
