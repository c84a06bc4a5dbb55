//! The compiler pipeline as one call per stage: the facade the CLI and tests use.
//!
//! [`guidance`] builds the artifact from the DBA.
//!
//! [`front`]: spec text (+ env) → [`Resolved`] (parse, then resolve).
//! [`automaton`]: the resolved formula → its DBA, or a refusal explained as a
//! [`Diagnostic`] (the semantic class and a witness word).
//! [`compile`]: all of it, spec text (+ env) → artifact; what `hint2c compile`
//! and `hint2 eval` call.

pub mod guidance;

use crate::automata::dpa::buchi_type::Witness;
use crate::automata::letters::Alphabet;
use crate::automata::translate::{self, TranslateOptions, Translation};
use crate::diagnostic::{Diagnostic, Label};
use crate::env::Env;
use crate::ltl::{Ap, Class};
use crate::resolve::{self, Resolved};
use crate::syntax;

/// Parses and resolves a spec; on failure, every diagnostic found.
pub fn front(source: &str, env: Option<&Env>) -> Result<Resolved, Vec<Diagnostic>> {
    let spec = syntax::parse_spec(source).map_err(|e| vec![e.to_diagnostic()])?;
    resolve::resolve(&spec, env, source)
}

/// The automaton's propositions, in the order of `r.atoms` (labels in env
/// order, then low-level atoms): letter bit i is `aps[i]`.
pub fn automaton_aps(r: &mut Resolved) -> Vec<Ap> {
    let names: Vec<String> = r.atoms.iter().map(|a| a.name.clone()).collect();
    names.iter().map(|n| r.arena.ap_id(n)).collect()
}

/// Translates the resolved formula over 2^AP. `Ok` holds the translation,
/// whose result may be a refusal (see [`refusal`]); `Err` is a limit exceeded.
pub fn automaton(r: &mut Resolved, opts: TranslateOptions) -> Result<Translation, Box<Diagnostic>> {
    automaton_for(r, None, Letters::All, opts)
}

/// Which letters the translation reads (`hint2c compile --letters`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Letters {
    /// With an env and more than [`AUTO_ALL_APS`] propositions, the feasible
    /// letters; otherwise every valuation.
    #[default]
    Auto,
    /// Every valuation of the propositions (2^|AP|), then restricted to the
    /// env's letters: the class and classic stutter verdict are the
    /// formula's own.
    All,
    /// The env's feasible letters Σ_M × 2^AP_lo from the start: the same
    /// automaton over Σ_M, built from |Σ_M| · 2^|AP_lo| letters (|AP_hi| + 1
    /// with one exclusion group) instead of 2^|AP|, and beyond
    /// [`crate::automata::letters::MAX_APS`] propositions; the semantic class
    /// is then relative to the env. Without an env, the same as `All`.
    Feasible,
}

impl Letters {
    /// Every choice, by its name (`--letters NAME`, `letters="NAME"`).
    pub const NAMED: [(&'static str, Letters); 3] = [
        ("auto", Letters::Auto),
        ("all", Letters::All),
        ("feasible", Letters::Feasible),
    ];

    pub fn name(self) -> &'static str {
        Self::NAMED
            .iter()
            .find(|(_, l)| *l == self)
            .map_or("auto", |(n, _)| n)
    }

    pub fn from_name(name: &str) -> Option<Letters> {
        Self::NAMED
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, l)| *l)
    }
}

/// Up to this many propositions, [`Letters::Auto`] translates over every
/// valuation (at most 32 letters: a few milliseconds either way), so that the
/// artifact records the formula's own class and classic stutter verdict; every
/// spec in `specs/` has at most 5. Past it, over 2^AP with an env of
/// exclusive labels, `F a0 & … & F a7` takes 99 ms and over Σ_M 5 ms
/// (`hint2c bench --family f-and --exclusive --letters all|feasible`).
pub const AUTO_ALL_APS: usize = 5;

/// Translates the resolved formula over the letters `letters` chooses (see
/// [`Letters`]): [`automaton`], or over the env's feasible letters.
pub fn automaton_for(
    r: &mut Resolved,
    env: Option<&Env>,
    letters: Letters,
    opts: TranslateOptions,
) -> Result<Translation, Box<Diagnostic>> {
    let aps = automaton_aps(r);
    let feasible = match (env, letters) {
        (None, _) | (_, Letters::All) => false,
        (Some(_), Letters::Feasible) => true,
        (Some(_), Letters::Auto) => aps.len() > AUTO_ALL_APS,
    };
    let alphabet = if feasible {
        // Valuations are u64 bit sets.
        if aps.len() >= 64 {
            return Err(translate_error(
                r,
                translate::Error::TooManyAps {
                    count: aps.len(),
                    limit: 63,
                },
            ));
        }
        Alphabet::listed(aps.len(), guidance::feasible_valuations(r, env)?)
    } else {
        Alphabet::full(aps.len())
    };
    let t = translate::translate_over(&mut r.arena, r.formula, &aps, &alphabet, opts);
    t.map_err(|e| translate_error(r, e))
}

/// The resolved formula's automaton over 2^AP with BDD edge labels
/// ([`translate::translate_symbolic`]; the explicit route's automaton
/// without its 2^|AP| letters, so also for formulas over more propositions
/// than an explicit alphabet holds): `Ok(None)` when that route does not
/// apply (see [`translate::translate_symbolic`]). Labels that would print
/// as more than `opts.max_cubes` cubes are refused.
pub fn symbolic_automaton(
    r: &mut Resolved,
    opts: TranslateOptions,
) -> Result<Option<Box<dyn crate::automata::symbolic::Symbolic>>, SymbolicRefusal> {
    let aps = automaton_aps(r);
    let d = translate::translate_symbolic(&mut r.arena, r.formula, &aps, opts)
        .map_err(|e| symbolic_refusal(r, e))?;
    within_cubes(r, d, opts)
}

/// The resolved formula's automaton by
/// [`translate::translate_symbolic_fallback`] (a conjunction whose
/// operands each read at most 16 propositions, their product over BDD
/// labels; a deterministic reduced tableau, degeneralized; `G F` of a
/// guarantee; the rest determinized, or refused with a witness), for a
/// formula the explicit route refused for its tables of 2^|AP| letters:
/// `Ok(None)` when neither applies. Labels that would print as more than
/// `opts.max_cubes` cubes are refused.
pub fn symbolic_fallback(
    r: &mut Resolved,
    opts: TranslateOptions,
) -> Result<Option<Box<dyn crate::automata::symbolic::Symbolic>>, SymbolicRefusal> {
    let aps = automaton_aps(r);
    let d = translate::translate_symbolic_fallback(&mut r.arena, r.formula, &aps, opts)
        .map_err(|e| symbolic_refusal(r, e))?;
    within_cubes(r, d, opts)
}

fn symbolic_refusal(r: &Resolved, e: translate::Error) -> SymbolicRefusal {
    SymbolicRefusal {
        explicit_may_succeed: !matches!(e, translate::Error::TooManyCubes { .. }),
        diagnostic: translate_error(r, e),
    }
}

/// `d`, or its refusal when its labels print as more than `opts.max_cubes`.
fn within_cubes(
    r: &Resolved,
    d: Option<Box<dyn crate::automata::symbolic::Symbolic>>,
    opts: TranslateOptions,
) -> Result<Option<Box<dyn crate::automata::symbolic::Symbolic>>, SymbolicRefusal> {
    if let Some(d) = &d {
        let cubes = d.printed_cubes();
        if cubes > opts.max_cubes as u64 {
            let limit = opts.max_cubes;
            let e = translate::Error::TooManyCubes { cubes, limit };
            return Err(symbolic_refusal(r, e));
        }
    }
    Ok(d)
}

/// Why [`symbolic_automaton`] gave no automaton.
pub struct SymbolicRefusal {
    pub diagnostic: Box<Diagnostic>,
    /// Whether the explicit route may still build it: yes for the symbolic
    /// route's own limits (BDD nodes, a tableau or powerset larger than the
    /// explicit route's reduced ones), no when the automaton itself would
    /// print as too many cubes (the explicit route's is the same one).
    pub explicit_may_succeed: bool,
}

/// A translation limit as a diagnostic on the formula.
pub fn translate_error(r: &Resolved, e: translate::Error) -> Box<Diagnostic> {
    let hint = match e {
        translate::Error::NoDba { class, witness } => {
            return Box::new(refusal(r, class, &witness));
        }
        translate::Error::TooManyAps { .. } => {
            "compile against an env whose exclusion groups keep Σ_M small, split the spec, \
             or group propositions into fewer labels"
        }
        translate::Error::TooLarge { .. } | translate::Error::TooManyEdges { .. } => {
            "raise --max-states, or use fewer nested temporal operators"
        }
        translate::Error::TooManyCubes { .. } => {
            "raise --max-cubes, or split the spec into parts over fewer propositions"
        }
        translate::Error::TooBig { .. } => {
            "split the spec into parts over fewer propositions, or compile against an env"
        }
    };
    Box::new(
        Diagnostic::error(e.to_string())
            .with_code("E0202")
            .with_primary(Label::new(r.formula_span, "while translating this formula"))
            .with_hint(hint),
    )
}

/// Everything `hint2c compile` decides: the state limit of the translation and
/// the guidance options. The defaults are the CLI's.
#[derive(Clone, Copy, Debug, Default)]
pub struct CompileOptions {
    pub translate: TranslateOptions,
    /// Which letters the translation reads.
    pub letters: Letters,
    pub guidance: guidance::GuidanceOptions,
}

/// A compiled spec: its artifact and the warnings on the way.
#[derive(Clone, Debug)]
pub struct Compiled {
    pub artifact: hint2_contract::artifact::Artifact,
    pub warnings: Vec<Diagnostic>,
}

/// The whole pipeline in-process: spec text (and the env with the text it was
/// read from, whose hash the artifact records) to a guidance artifact, or every
/// diagnostic that refuses it (warnings found before the refusal first).
///
/// ```
/// use hint2_compiler::compile::{CompileOptions, compile};
/// let out = compile("F (a & X F b)", None, CompileOptions::default()).unwrap();
/// assert_eq!(out.artifact.labels, ["a", "b"]);
/// // A persistence formula has no deterministic Büchi automaton: refused, with why.
/// let refused = compile("F G a", None, CompileOptions::default()).unwrap_err();
/// assert!(refused.iter().any(|d| d.is_error()));
/// ```
pub fn compile(
    source: &str,
    env: Option<(&Env, &str)>,
    opts: CompileOptions,
) -> Result<Compiled, Vec<Diagnostic>> {
    let mut resolved = front(source, env.map(|e| e.0))?;
    let mut warnings = std::mem::take(&mut resolved.warnings);
    let fail = |mut w: Vec<Diagnostic>, d: Diagnostic| {
        w.push(d);
        w
    };
    let t = automaton_for(
        &mut resolved,
        env.map(|e| e.0),
        opts.letters,
        opts.translate,
    )
    .map_err(|d| fail(warnings.clone(), *d))?;
    let dba = match &t.result {
        Ok(d) => d.clone(),
        Err(w) => {
            let d = refusal(&resolved, t.semantic_class, w);
            return Err(fail(warnings, d));
        }
    };
    let built = guidance::build(
        &mut resolved,
        &t,
        &dba,
        env.map(|e| e.0),
        env.map(|e| e.1),
        source,
        opts.guidance,
    )
    .map_err(|d| fail(warnings.clone(), *d))?;
    warnings.extend(built.warnings);
    Ok(Compiled {
        artifact: built.artifact,
        warnings,
    })
}

/// A word written with sets of proposition names: `{a, b} {} {a}`.
pub fn word_text(letters: &[u64], names: &[String]) -> String {
    letters
        .iter()
        .map(|&l| {
            let set: Vec<&str> = (0..names.len())
                .filter(|&i| l >> i & 1 == 1)
                .map(|i| names[i].as_str())
                .collect();
            format!("{{{}}}", set.join(", "))
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// The diagnostic for a formula with no DBA.
pub fn refusal(r: &Resolved, class: Class, w: &Witness) -> Diagnostic {
    let names: Vec<String> = r.atoms.iter().map(|a| a.name.clone()).collect();
    let u = if w.prefix.is_empty() {
        String::new()
    } else {
        format!("{} ", word_text(&w.prefix, &names))
    };
    let v = word_text(&w.cycle, &names);
    let s = word_text(&w.spoiler, &names);
    let hint = match class {
        Class::Persistence => {
            "a persistence property (like `F G p`, \"from some point on, always p\") has no DBA; \
             a bounded version such as `F G[0,50] p` (p for 50 steps) or `G F p` (p infinitely often) has one"
        }
        _ => {
            "a reactivity property (a Boolean combination of recurrence and persistence, like \
             `G F p -> G F q`) has no DBA; hint2 needs a recurrence formula"
        }
    };
    Diagnostic::error(format!(
        "this formula has no deterministic Büchi automaton: it is a {} ({}) property, not a recurrence",
        class.name(),
        class.letter()
    ))
    .with_code("E0201")
    .with_primary(Label::new(r.formula_span, format!("{} formula", class.name())))
    .with_hint(format!(
        "witness: the word {u}({v})^ω satisfies it, but {u}(({v})^k {s})^ω does not, for any k ≥ 1; \
         no deterministic Büchi automaton tells these apart (Landweber)"
    ))
    .with_hint(hint)
}
