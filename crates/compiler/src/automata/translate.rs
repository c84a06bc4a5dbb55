//! LTL to a deterministic Büchi automaton, or a refusal: the one entry point of
//! the automata code.
//!
//! The route (`docs/automata.md`, "The route"; after Spot's `postproc.cc`):
//! 1. normalize (NNF and simplification, `ltl::normalize`), then Couvreur's
//!    tableau to a TGBA, reduced;
//! 2. try the minimal weak DBA ([`dba::wdba`]); it is right when the formula is
//!    a syntactic obligation, or when the product of the WDBA with the TGBA of
//!    the negation is empty. Then the language is an obligation: the semantic
//!    class is B, S, G or O (from the WDBA's shape), and the WDBA is the answer;
//! 3. otherwise, if the reduced TGBA is deterministic, degeneralize it; else
//!    degeneralize, determinize to a parity automaton and test Büchi-typeness
//!    (KPB). A DBA means the class is R; no DBA means P (the complement is
//!    DBA-recognizable) or T, with a witness;
//! 4. make acceptance state-based, minimize (Moore), number states breadth-first.
//!
//! Every automaton built is bounded by `TranslateOptions::max_states`; exceeding it is an
//! error, never an out-of-memory.

use super::TooLarge;
use super::dba::minimize::minimize;
use super::dba::wdba::{
    deterministic_tgba_to_dtba, minimal_wdba, minimal_wdba_of_dba, minimal_wdba_of_weak,
};
use super::dba::{Dba, Dtba, product};
use super::dpa::buchi_type::{self, Witness};
use super::dpa::determinize::determinize;
use super::graph::sccs;
use super::letters::{Alphabet, MAX_APS};
use super::tgba::Tgba;
use super::tgba::couvreur;
use crate::ltl::normalize::normalize;
use crate::ltl::{Ap, Arena, Class, Formula, Node};

/// Limits of a translation.
#[derive(Clone, Copy, Debug)]
pub struct TranslateOptions {
    /// Largest number of states of any automaton built along the way.
    pub max_states: usize,
    /// Translate a conjunction of independent parts part by part (on by
    /// default; off only to check that route against the general one).
    pub split: bool,
    /// The most cubes the symbolic route's edge labels may print as, in all
    /// (`inspect --max-cubes`): one per edge within 16 propositions, a
    /// label's BDD paths past 16.
    pub max_cubes: usize,
    /// How many states more than its tableau the powerset of a formula
    /// that is no syntactic obligation may have when its minimal WDBA is
    /// tried ([`WDBA_DET_MAX`] by default).
    pub wdba_det_max: usize,
}

pub const DEFAULT_MAX_STATES: usize = 20_000;

/// The default of [`TranslateOptions::max_cubes`]: 2^24, about a gigabyte
/// of HOA text over 16 propositions.
pub const DEFAULT_MAX_CUBES: usize = 1 << 24;

/// The cube limits a user may set (`--max-cubes`): up to 2^28 (the
/// enumerated product's SCC rows take 8 bytes an edge: 2 GiB there).
pub const MAX_CUBES_RANGE: std::ops::RangeInclusive<usize> = 1..=1 << 28;

/// The state limits a user may set (`--max-states`, the Python package's
/// `max_states`).
pub const MAX_STATES_RANGE: std::ops::RangeInclusive<usize> = 1..=10_000_000;

impl Default for TranslateOptions {
    fn default() -> TranslateOptions {
        TranslateOptions {
            max_states: DEFAULT_MAX_STATES,
            split: true,
            max_cubes: DEFAULT_MAX_CUBES,
            wdba_det_max: WDBA_DET_MAX,
        }
    }
}

/// Which construction produced the DBA (or the refusal).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Route {
    /// Minimal weak DBA of an obligation.
    Wdba,
    /// Degeneralization of a deterministic TGBA.
    DeterministicTgba,
    /// Determinization to parity, then Büchi-typeness.
    Parity,
    /// `G F ψ` with ψ a guarantee: the terminal WDBA of `F ψ`, restarted after
    /// each success (Esparza, Křetínský & Sickert, LICS 2018).
    GfGuarantee,
    /// Products of the DBAs of the operands of a top-level `&`, `|` or `X`.
    Composition,
}

impl Route {
    pub fn name(self) -> &'static str {
        match self {
            Route::Wdba => "minimal weak DBA",
            Route::DeterministicTgba => "deterministic TGBA, degeneralized",
            Route::Parity => "parity determinization, Büchi-type",
            Route::GfGuarantee => "G F guarantee, restarted terminal WDBA",
            Route::Composition => "product of the operands' DBAs",
        }
    }
}

#[derive(Clone, Debug)]
pub struct Translation {
    /// The semantic class (Spot's `%h` letter rule).
    pub semantic_class: Class,
    pub route: Route,
    /// The DBA, or why none exists.
    pub result: Result<Dba, Witness>,
    /// Sizes of the intermediate automata (for a split conjunction, the sum
    /// of its operands' tableaux).
    pub tgba_states: usize,
    pub dpa_states: Option<usize>,
    /// Whether the letters were a listed alphabet (the env's feasible
    /// letters) rather than all of 2^AP: then the class and the refusal are
    /// relative to it.
    pub feasible_only: bool,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Error {
    /// More propositions than the route supports (`limit`: [`MAX_APS`] for
    /// explicit letters, 64 for BDD labels).
    TooManyAps { count: usize, limit: usize },
    TooLarge {
        stage: &'static str,
        states: usize,
        limit: usize,
    },
    /// One state of the tableau would have more than `limit` edges.
    TooManyEdges { edges: usize, limit: usize },
    /// The automaton would not fit in memory: its `what` would need `amount`
    /// `unit`s, more than `limit`; `why` says what grows (explicit letters,
    /// 2^|AP| of them, or the distinct edge labels).
    TooBig {
        what: &'static str,
        unit: &'static str,
        amount: usize,
        limit: usize,
        why: &'static str,
    },
    /// The printed labels would hold more than `limit` cubes
    /// ([`TranslateOptions::max_cubes`]): the automaton itself is that
    /// large, so no other route helps.
    TooManyCubes { cubes: u64, limit: usize },
    /// No DBA exists (the symbolic parity route's verdict, past
    /// [`MAX_APS`] propositions; the explicit route gives it as
    /// [`Translation::result`]): the language's class and the witness.
    NoDba { class: Class, witness: Witness },
}

impl std::fmt::Display for Error {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Error::TooManyAps { count, limit } => write!(
                f,
                "the formula has {count} atomic propositions; at most {limit} are supported"
            ),
            Error::TooLarge {
                stage,
                states,
                limit,
            } => write!(
                f,
                "the {stage} would have more than {limit} states (reached {states}); raise --max-states or simplify the spec"
            ),
            Error::TooManyEdges { edges, limit } => write!(
                f,
                "a state of the TGBA would have more than {limit} edges (reached {edges}); --max-states bounds them too: raise it or simplify the spec"
            ),
            Error::TooBig {
                what,
                unit,
                amount,
                limit,
                why,
            } => write!(
                f,
                "the {what} would need more than {limit} {unit} (reached {amount}): {why}"
            ),
            Error::TooManyCubes { cubes, limit } => write!(
                f,
                "the automaton's edge labels would need more than {limit} cubes to print \
                 (reached {cubes}): counted one per edge within 16 propositions, a label's \
                 BDD paths past 16"
            ),
            Error::NoDba { class, .. } => write!(
                f,
                "this formula has no deterministic Büchi automaton: it is a {} property, not a recurrence",
                class.name()
            ),
        }
    }
}

/// The default of [`TranslateOptions::wdba_det_max`], Spot's
/// `wdba-det-max`: past that many states more than the tableau's, the
/// powerset of a formula that is no syntactic obligation is abandoned (the
/// formula is taken not to be an obligation worth a WDBA) and the
/// recurrence routes follow. `G F ((a0 & X F b0) | … | (a4 & X F b4))`:
/// 37 s to a powerset past 20,000 states before its 33-state DBA, 3.9 s
/// with this bound.
pub const WDBA_DET_MAX: usize = 4096;

/// The most letter steps (extra powerset states × letters) the WDBA guess
/// of [`WDBA_DET_MAX`] may take over explicit letters: all 4,096 extra
/// states up to 256 letters (8 propositions), fewer past them.
/// `G F ((a0 & X F b0) | … | (a4 & X F b4))` (10 propositions): 3.9 s to
/// its 33-state DBA with 4,096 extra states, 1,024 with this bound.
pub const WDBA_GUESS_STEPS: usize = 1 << 20;

/// Translates `f` over the atomic propositions `aps` (letter bit i = `aps[i]`),
/// every valuation a letter.
pub fn translate(
    arena: &mut Arena,
    f: Formula,
    aps: &[Ap],
    opts: TranslateOptions,
) -> Result<Translation, Error> {
    translate_over(arena, f, aps, &Alphabet::full(aps.len()), opts)
}

/// Translates `f` over the letters `alphabet` (valuations of `aps`, letter
/// bit i = `aps[i]`): the automaton reads only those, and every stage is
/// sized by them, not by 2^|aps|. Its language is L(f) ∩ alphabet^ω, and
/// the semantic class and any refusal are those of that language (with an
/// env's feasible letters: relative to the env). Over the full alphabet this
/// is [`translate`].
pub fn translate_over(
    arena: &mut Arena,
    f: Formula,
    aps: &[Ap],
    alphabet: &Alphabet,
    opts: TranslateOptions,
) -> Result<Translation, Error> {
    assert_eq!(alphabet.num_aps(), aps.len(), "the alphabet's propositions");
    // Every valuation is a letter: at most 2^MAX_APS of them.
    if alphabet.is_full() && aps.len() > MAX_APS {
        return Err(Error::TooManyAps {
            count: aps.len(),
            limit: MAX_APS,
        });
    }
    let feasible_only = !alphabet.is_full();
    let names: Vec<String> = aps.iter().map(|&a| arena.ap_name(a).to_string()).collect();
    let limit = opts.max_states;
    let too_large = |stage: &'static str| {
        move |states: usize| Error::TooLarge {
            stage,
            states,
            limit,
        }
    };
    let flags = arena.flags(f);
    let g = normalize(arena, f);
    if opts.split
        && let Some(t) = split_conjunction(arena, g, aps, alphabet, opts)?
    {
        return Ok(t);
    }
    let tableau_limit = |e: couvreur::Limit| tableau_error(e, limit);
    let mut tgba =
        couvreur::translate_over(arena, g, aps, alphabet, limit).map_err(tableau_limit)?;
    tgba.reduce();
    tgba.simulation_reduce();
    let tgba_states = tgba.num_states();

    // Obligations: the minimal weak DBA. For a formula that is no
    // syntactic obligation it is a guess, tried with a powerset of at most
    // `wdba_det_max` states more than the tableau's (Spot's `wdba-det-max`).
    // Over explicit letters a powerset state costs a step per letter, so
    // the guess also stops at WDBA_GUESS_STEPS of them.
    let wdba_limit = if flags.obligation {
        limit
    } else {
        let by_letters = WDBA_GUESS_STEPS / alphabet.len().max(1);
        limit.min(tgba_states.saturating_add(opts.wdba_det_max.min(by_letters)))
    };
    if let Ok(w) = minimal_wdba(&tgba, names.clone(), wdba_limit) {
        let sound = flags.obligation || {
            let nf = arena.not(f);
            let ng = normalize(arena, nf);
            let mut neg =
                couvreur::translate_over(arena, ng, aps, alphabet, limit).map_err(tableau_limit)?;
            neg.reduce();
            intersection_is_empty(&w, &neg)
        };
        if sound {
            let class = if flags.safety && flags.guarantee {
                Class::Bottom
            } else {
                weak_class(&w)
            };
            return Ok(Translation {
                semantic_class: class,
                route: Route::Wdba,
                result: Ok(w),
                tgba_states,
                dpa_states: None,
                feasible_only,
            });
        }
    }

    // Recurrence candidates that need no determinization; the smallest wins.
    let mut best: Option<(Dba, Route)> = None;
    let offer = |d: Dba, r: Route, best: &mut Option<(Dba, Route)>| {
        if best
            .as_ref()
            .is_none_or(|(b, _)| d.num_states() < b.num_states())
        {
            *best = Some((d, r));
        }
    };
    if tgba.is_deterministic() {
        let dtba = deterministic_tgba_to_dtba(&tgba);
        offer(
            minimize(&dtba.to_state_based(names.clone())),
            Route::DeterministicTgba,
            &mut best,
        );
        offer(
            minimize(&tgba.degeneralize_to_dba(names.clone())),
            Route::DeterministicTgba,
            &mut best,
        );
    }
    if let Some(d) = gf_guarantee(arena, g, aps, alphabet, opts)? {
        offer(d, Route::GfGuarantee, &mut best);
    }
    if let Some(d) = compose(arena, g, aps, alphabet, opts)? {
        offer(d, Route::Composition, &mut best);
    }
    if let Some((dba, route)) = best {
        let dba = super::dba::merge::reduce(&dba);
        check_size(&dba, limit)?;
        return Ok(Translation {
            semantic_class: Class::Recurrence,
            route,
            result: Ok(dba),
            tgba_states,
            dpa_states: None,
            feasible_only,
        });
    }

    let mut tba = tgba.degeneralize();
    tba.reduce();
    tba.simulation_reduce();
    let dpa = determinize(&tba, limit)
        .map_err(|e| too_large("parity automaton")(e.states))?
        .reduce();
    let dpa_states = Some(dpa.num_states());
    match buchi_type::to_dtba(&dpa) {
        Ok(dtba) => {
            let dba = super::dba::merge::reduce(&dtba.to_state_based(names));
            check_size(&dba, limit)?;
            Ok(Translation {
                semantic_class: Class::Recurrence,
                route: Route::Parity,
                result: Ok(dba),
                tgba_states,
                dpa_states,
                feasible_only,
            })
        }
        Err(witness) => {
            let class = if buchi_type::buchi_set(&buchi_type::Complement(&dpa)).is_ok() {
                Class::Persistence
            } else {
                Class::Reactivity
            };
            Ok(Translation {
                semantic_class: class,
                route: Route::Parity,
                result: Err(witness),
                tgba_states,
                dpa_states,
                feasible_only,
            })
        }
    }
}

/// `G F ψ` with ψ a syntactic guarantee: take the minimal WDBA of `F ψ`, whose
/// accepting states form one sink (it is terminal); redirect every edge into
/// the sink to the initial state and make it accepting. After each success the
/// automaton starts a fresh attempt, so it accepts iff ψ holds infinitely often.
/// `F ψ` when `g` is `G F ψ` with ψ a syntactic guarantee (the explicit and
/// the symbolic `G F ψ` routes' shape).
pub fn gf_guarantee_body(arena: &mut Arena, g: Formula) -> Option<Formula> {
    let Node::Globally(x) = arena.node(g) else {
        return None;
    };
    let fpsi = *x;
    let Node::Finally(psi) = arena.node(fpsi) else {
        return None;
    };
    arena.flags(*psi).guarantee.then_some(fpsi)
}

fn gf_guarantee(
    arena: &mut Arena,
    g: Formula,
    aps: &[Ap],
    alphabet: &Alphabet,
    opts: TranslateOptions,
) -> Result<Option<Dba>, Error> {
    let Some(fpsi) = gf_guarantee_body(arena, g) else {
        return Ok(None);
    };
    let t = translate_over(arena, fpsi, aps, alphabet, opts)?;
    let Ok(w) = t.result else { return Ok(None) };
    let l = w.num_letters();
    // Terminal: every successor of an accepting state is accepting.
    if !(0..w.num_states())
        .all(|q| !w.accepting[q] || (0..l).all(|i| w.accepting[w.next[q * l + i] as usize]))
    {
        return Ok(None);
    }
    let names = w.aps.clone();
    if w.accepting[w.init as usize] {
        // F ψ is valid, so G F ψ is too.
        return Ok(Some(Dba {
            aps: names,
            letters: w.letters.clone(),
            init: 0,
            next: vec![0; l],
            accepting: vec![true],
        }));
    }
    let mut next = w.next.clone();
    let mut acc = vec![false; next.len()];
    for q in 0..w.num_states() {
        for i in 0..l {
            if w.accepting[w.next[q * l + i] as usize] {
                next[q * l + i] = w.init;
                acc[q * l + i] = true;
            }
        }
    }
    let dtba = super::dba::Dtba {
        letters: w.letters.clone(),
        init: w.init,
        next,
        acc,
    };
    Ok(Some(minimize(&dtba.to_state_based(names))))
}

/// The DBA of a top-level `&`, `|` or `X` (and of `G(a & b)` as `G a & G b`)
/// from its operands' DBAs, when every operand has one.
fn compose(
    arena: &mut Arena,
    g: Formula,
    aps: &[Ap],
    alphabet: &Alphabet,
    opts: TranslateOptions,
) -> Result<Option<Dba>, Error> {
    let (parts, is_and): (Vec<Formula>, bool) = match arena.node(g).clone() {
        Node::And(ch) => (ch.to_vec(), true),
        Node::Or(ch) => (ch.to_vec(), false),
        Node::Next(x) => {
            let t = translate_over(arena, x, aps, alphabet, opts)?;
            return Ok(t.result.ok().map(|d| minimize(&product::next(&d))));
        }
        Node::Globally(x) => match arena.node(x).clone() {
            Node::And(ch) => (ch.iter().map(|&c| arena.globally(c)).collect(), true),
            _ => return Ok(None),
        },
        _ => return Ok(None),
    };
    let mut acc: Option<Dba> = None;
    for p in parts {
        let t = translate_over(arena, p, aps, alphabet, opts)?;
        let Ok(d) = t.result else { return Ok(None) };
        acc = Some(match acc {
            None => d,
            Some(x) if is_and => intersect(&x, &d, opts)?,
            Some(x) => {
                minimize(&product::union(&x, &d, opts.max_states).map_err(product_too_large(opts))?)
            }
        });
    }
    Ok(acc)
}

fn product_too_large(opts: TranslateOptions) -> impl Fn(TooLarge) -> Error {
    move |e: TooLarge| Error::TooLarge {
        stage: "DBA product",
        states: e.states,
        limit: opts.max_states,
    }
}

/// L(x) ∩ L(d) as a minimized state-based DBA.
fn intersect(x: &Dba, d: &Dba, opts: TranslateOptions) -> Result<Dba, Error> {
    let too_large = product_too_large(opts);
    let p = product::intersection(x, d, opts.max_states).map_err(&too_large)?;
    // State-based: at most twice the product's states.
    let sb = p.to_state_based(x.aps.clone());
    if sb.num_states() > opts.max_states {
        return Err(too_large(TooLarge {
            states: sb.num_states(),
        }));
    }
    Ok(minimize(&sb))
}

/// Largest product built by [`split_conjunction`], as the bound on its
/// table: letters × the product of the operands' sizes (× (operands + 1)
/// levels for recurrence; 2^27 entries, 512 MiB at most). Past it, independent
/// obligations are refused (their minimal WDBA is that product), and
/// obligations sharing propositions and recurrence go the general route, whose
/// tableau bounds refuse early.
const MAX_PRODUCT_TABLE: usize = 1 << 27;

/// Up to this many propositions, a conjunction with a recurrence part that
/// shares propositions goes the general route: it is cheap there (0.1 s for
/// `G F (a0 & x) & … & G F (a7 & x)`), and its best candidate can be smaller
/// than the parts' product (`G (c -> X !b) & G (a -> X !a) & G F (a & b &
/// X !a)`: 7 states, the product 9). Past it, the general route's tableau
/// grows like 2^|AP| a state (10 s for 13 propositions) and the product is
/// taken.
pub const SHARED_RECURRENCE_GENERAL_APS: usize = 8;

/// Conjunctions translated part by part, as Spot's `ltl-split` does for
/// independent parts: when the operands of a top-level `&` (a `G (ψ1 & ψ2)`
/// operand counting as `G ψ1` and `G ψ2`) have pairwise disjoint propositions
/// and each is a safety, guarantee, obligation or recurrence property, each is
/// translated over its own propositions and the DBA is the product of the
/// operands' DBAs; the whole formula's tableau (the product of the operands'
/// tableaux: 2^n edges for `G F a0 & … & G F a(n−1)`) is never built. With a
/// recurrence operand, the n-ary generalized product; with obligations only,
/// the minimal WDBA of their weak product. Obligations are split even when
/// they share propositions (`F (a0 & x) & … & F (a10 & x)`): the weak
/// product of DBAs is their intersection over the union of the propositions
/// (each part reads its own), and obligations are closed under intersection,
/// so its minimal WDBA is again the general route's answer.
///
/// Recurrence operands sharing propositions are split past
/// [`SHARED_RECURRENCE_GENERAL_APS`] propositions; their product may be an
/// obligation (`G F a & G !a` is empty), which Landweber's criterion on the
/// product decides ([`minimal_wdba_of_dba`]), and then its minimal WDBA is the
/// answer.
///
/// With a recurrence operand the class is R: with disjoint propositions, fixing a lasso word of the
/// other operands (each is satisfiable: an empty or universal one has class
/// B, and then this route is not taken) turns a DWDBA of the conjunction
/// into one of the recurrence operand, so the conjunction is no obligation.
/// Operands of class B, P or T send the formula down the general route
/// (which finds the refusal's witness).
/// The operands of a top-level `&` of `g` (normalized), with `G (ψ1 & ψ2)`
/// read as `G ψ1 & G ψ2` (normalization merges `G (x -> F a) & G (x -> F b)`
/// into `G ((F a | !x) & (F b | !x))`); `[g]` when it is no conjunction.
pub fn split_operands(arena: &mut Arena, g: Formula) -> Vec<Formula> {
    let top: Vec<Formula> = match arena.node(g).clone() {
        Node::And(ch) => ch.to_vec(),
        _ => vec![g],
    };
    let mut ch: Vec<Formula> = Vec::with_capacity(top.len());
    for c in top {
        match arena.node(c).clone() {
            Node::Globally(body) => match arena.node(body).clone() {
                Node::And(parts) => ch.extend(parts.iter().map(|&p| arena.globally(p))),
                _ => ch.push(c),
            },
            _ => ch.push(c),
        }
    }
    ch
}

/// The propositions of `aps` among `mine`, in the order of `aps`, and their
/// indices there (an operand's own letters, bit j = proposition j of its
/// own).
pub fn own_aps(aps: &[Ap], mine: &[Ap]) -> (Vec<Ap>, Vec<u32>) {
    aps.iter()
        .enumerate()
        .filter(|(_, a)| mine.contains(a))
        .map(|(i, &a)| (a, i as u32))
        .unzip()
}

fn split_conjunction(
    arena: &mut Arena,
    g: Formula,
    aps: &[Ap],
    alphabet: &Alphabet,
    opts: TranslateOptions,
) -> Result<Option<Translation>, Error> {
    let ch = split_operands(arena, g);
    if ch.len() < 2 {
        return Ok(None);
    }
    let mine: Vec<Vec<Ap>> = ch.iter().map(|&c| arena.aps_of(c)).collect();
    let mut owner: std::collections::HashSet<Ap> = std::collections::HashSet::new();
    let shared = !mine.iter().flatten().all(|&a| owner.insert(a));
    // Each operand over its own propositions (2^|its APs| letters, not
    // 2^|aps|; over a listed alphabet, the restrictions of its letters).
    let (owns, positions): (Vec<Vec<Ap>>, Vec<Vec<u32>>) =
        mine.iter().map(|mine| own_aps(aps, mine)).unzip();
    let (alphabets, proj) = product::projections(&positions, alphabet);
    let mut dbas = Vec::with_capacity(ch.len());
    let mut recurrence = false;
    let mut tgba_states = 0;
    for ((&c, own), own_alphabet) in ch.iter().zip(&owns).zip(&alphabets) {
        let t = translate_over(arena, c, own, own_alphabet, opts)?;
        match t.semantic_class {
            Class::Recurrence if shared && aps.len() <= SHARED_RECURRENCE_GENERAL_APS => {
                return Ok(None);
            }
            Class::Recurrence => recurrence = true,
            Class::Safety | Class::Guarantee | Class::Obligation => {}
            _ => return Ok(None),
        }
        let Ok(d) = t.result else { return Ok(None) };
        tgba_states += t.tgba_states;
        dbas.push(d);
    }
    let names: Vec<String> = aps.iter().map(|&a| arena.ap_name(a).to_string()).collect();
    // The products index their states densely (one slot per tuple and level)
    // and stop at `max_states` rows of 2^|aps| letters: bound both.
    let slots = |levels: usize, sizes: Vec<usize>| {
        sizes
            .into_iter()
            .try_fold(levels, |b, n| b.checked_mul(n))
            .unwrap_or(usize::MAX)
    };
    let fits = |slots: usize| {
        let rows = slots.min(opts.max_states.saturating_add(1));
        slots <= MAX_PRODUCT_TABLE
            && rows
                .checked_mul(alphabet.len())
                .is_some_and(|t| t <= MAX_PRODUCT_TABLE)
    };
    if !recurrence {
        let states = slots(1, dbas.iter().map(Dba::num_states).collect());
        if !fits(states) {
            if shared {
                // The parts' product may be far larger than its minimal WDBA.
                return Ok(None);
            }
            // The minimal WDBA of independent obligations is their product
            // (with the states of an empty part merged): the general route
            // would build the same automaton, after a far larger tableau.
            if states > opts.max_states {
                return Err(Error::TooLarge {
                    stage: "product of the conjunction's parts",
                    states,
                    limit: opts.max_states,
                });
            }
            return Err(Error::TooBig {
                what: "DBA's transition table",
                unit: "entries (states × letters)",
                amount: states.saturating_mul(alphabet.len()),
                limit: MAX_PRODUCT_TABLE,
                why: EXPLICIT,
            });
        }
        // Obligations: the weak product of the operands' minimal WDBAs (the
        // intersection, whether or not they share propositions), and its
        // minimal WDBA (unique: the general route's answer).
        let p = product::intersection_weak(&dbas, &proj, alphabet, names, opts.max_states)
            .map_err(product_too_large(opts))?;
        return wdba_translation(minimal_wdba_of_weak(&p), tgba_states, alphabet, opts).map(Some);
    }
    let dtbas: Vec<Dtba> = dbas
        .iter()
        .map(|d| Dtba::from_state_based(d).minimize())
        .collect();
    if !fits(slots(
        dtbas.len() + 1,
        dtbas.iter().map(Dtba::num_states).collect(),
    )) {
        return Ok(None);
    }
    let symbolic = if shared {
        None
    } else {
        symbolic_intersection(&dtbas, &positions, alphabet, &names, opts)?
    };
    let dba = match symbolic {
        Some(d) => d,
        None => {
            let p = product::intersection_all(&dtbas, &proj, alphabet, names, opts.max_states)
                .map_err(product_too_large(opts))?;
            minimize(&p)
        }
    };
    if shared {
        // Parts sharing propositions may make an obligation (`G F a & G !a`
        // is empty): then its minimal WDBA, the general route's answer.
        if let Some(w) = minimal_wdba_of_dba(&dba) {
            return wdba_translation(w, tgba_states, alphabet, opts).map(Some);
        }
    }
    let dba = super::dba::merge::reduce(&dba);
    check_size(&dba, opts.max_states)?;
    Ok(Some(Translation {
        semantic_class: Class::Recurrence,
        route: Route::Composition,
        result: Ok(dba),
        tgba_states,
        dpa_states: None,
        feasible_only: !alphabet.is_full(),
    }))
}

/// `minimize(intersection_all(parts))` over all 2^|AP| letters, built over
/// BDD labels ([`super::symbolic::conjunction::product`]: the same reachable
/// tuples and levels, the same Moore quotient and numbering, so the same
/// automaton; `lasso::symbolic_conjunctions_of_translated_parts_are_the_explicit_product`)
/// and only then tabulated: the product's unminimized states never get a
/// row of 2^|AP| letters (eight `G F a_i` beside four `G (b_j -> X c_j)`,
/// 16 propositions: 2.3 s → 0.6 s). Taken for parts over disjoint
/// propositions only: with shared ones a state's partial combinations
/// merge less and the letters are few (`G (x -> F a0) & … & G (x -> F
/// a9)`, 11 propositions: 3.5 s → 4.0 s). `None` over a listed alphabet,
/// or when the BDD route stops at its own bounds (node budget, product
/// edges): then the explicit product decides.
fn symbolic_intersection(
    parts: &[Dtba],
    positions: &[Vec<u32>],
    alphabet: &Alphabet,
    names: &[String],
    opts: TranslateOptions,
) -> Result<Option<Dba>, Error> {
    use super::symbolic::Symbolic;
    use super::symbolic::conjunction::{Part, product};
    use super::symbolic::wdba::Refused;
    if !alphabet.is_full() {
        return Ok(None);
    }
    let parts: Vec<Part> = parts
        .iter()
        .zip(positions)
        .map(|(d, p)| Part {
            dtba: d.clone(),
            positions: p.clone(),
        })
        .collect();
    match product(&parts, names.to_vec(), opts.max_states, false) {
        Ok(s) => Ok(Some(s.to_explicit())),
        Err(Refused::Product(e)) => Err(product_too_large(opts)(e)),
        Err(_) => Ok(None),
    }
}

/// What grows on the explicit route.
const EXPLICIT: &str = "letters are explicit, 2^|AP| of them";

/// What grows on the symbolic route.
const LABELS: &str = "the automaton has that many distinct edge labels";

/// Why a tableau was not built, as an error (`limit`: the state limit).
fn tableau_error(e: couvreur::Limit, limit: usize) -> Error {
    match e {
        couvreur::Limit::States(states) => Error::TooLarge {
            stage: "TGBA",
            states,
            limit,
        },
        couvreur::Limit::Edges(edges) => Error::TooManyEdges { edges, limit },
        couvreur::Limit::Bytes(bytes) => Error::TooBig {
            what: "TGBA's edges",
            unit: "bytes of letter sets",
            amount: bytes,
            limit: couvreur::MAX_LETTER_BYTES,
            why: EXPLICIT,
        },
        couvreur::Limit::Labels(nodes) => labels_error(nodes),
    }
}

/// The BDD labels' node budget, exceeded, as an error.
fn labels_error(nodes: usize) -> Error {
    Error::TooBig {
        what: "symbolic edge labels",
        unit: "BDD nodes",
        amount: nodes,
        limit: super::symbolic::bdd::MAX_NODES,
        why: LABELS,
    }
}

/// The DBA of `f` over the propositions `aps` (at most 64) with BDD edge
/// labels ([`super::symbolic`]), when `f` is a syntactic obligation or a
/// conjunction of `G F ψ` over disjoint propositions (ψ propositional);
/// past [`MAX_APS`] propositions also a `G F` conjunction over shared ones,
/// any conjunction whose operands each read at most [`MAX_APS`], a formula
/// whose reduced tableau is deterministic, `G F ψ` of a guarantee, and
/// the rest by determinization ([`translate_symbolic_fallback`]; a formula
/// with no DBA is [`Error::NoDba`]); `None` otherwise (the explicit
/// route decides). Within [`MAX_APS`] it is the automaton [`translate`]
/// gives (for obligations the minimal WDBA, numbered the same way) without
/// a table of 2^|aps| letters; past them, an automaton of the same language.
pub fn translate_symbolic(
    arena: &mut Arena,
    f: Formula,
    aps: &[Ap],
    opts: TranslateOptions,
) -> Result<Option<Box<dyn super::symbolic::Symbolic>>, Error> {
    use super::symbolic::wdba;
    if aps.len() > 64 {
        // BDD variables are a letter's 64 bits (the explicit route reads
        // at most 16).
        return Err(Error::TooManyAps {
            count: aps.len(),
            limit: 64,
        });
    }
    let g = normalize(arena, f);
    if !arena.flags(f).obligation {
        // Past the explicit route's reach, the level counter also when the
        // ψ share propositions (correct, not always the fewest states).
        if aps.len() <= MAX_APS {
            let d = super::symbolic::recurrence::translate(arena, g, aps);
            return Ok(d.map(|d| Box::new(d) as Box<dyn super::symbolic::Symbolic>));
        }
        if let Some(d) = super::symbolic::recurrence::translate_shared(arena, g, aps) {
            return Ok(Some(Box::new(d)));
        }
        return fallback(arena, g, aps, opts);
    }
    let nodes = super::symbolic::bdd::MAX_NODES;
    let cubes = opts.max_cubes as u64;
    wdba::translate_within(arena, g, aps, opts.max_states, nodes, cubes)
        .map(Some)
        .map_err(|e| refused_error(e, opts))
}

/// The DBA of a recurrence formula over the propositions `aps` (at most
/// 64) with BDD labels, when it is a conjunction whose operands each read
/// at most [`MAX_APS`] ([`super::symbolic::conjunction`]: each operand by
/// the explicit route over its own propositions, their generalized product
/// over BDDs, Moore), or else the smaller of the DBAs of a deterministic
/// reduced tableau ([`super::symbolic::degeneralize`]) and of `G F ψ` with
/// ψ a guarantee ([`super::symbolic::gf_guarantee`]), or else, past
/// [`MAX_APS`] propositions, the parity route's
/// ([`super::symbolic::parity`]: determinization, Büchi-type test), whose
/// verdict that no DBA exists is [`Error::NoDba`]; each merged and verified
/// over its labels' atoms ([`super::symbolic::merge`]).
/// The explicit route builds the same automata among its candidates and
/// then merges states by merge-and-verify, so [`translate_symbolic`] takes
/// this only past 16 propositions; within them it is what `hint2c inspect`
/// falls back on when the explicit route refuses (its tables of 2^|aps|
/// letters per state too large).
pub fn translate_symbolic_fallback(
    arena: &mut Arena,
    f: Formula,
    aps: &[Ap],
    opts: TranslateOptions,
) -> Result<Option<Box<dyn super::symbolic::Symbolic>>, Error> {
    if aps.len() > 64 {
        return Ok(None);
    }
    let g = normalize(arena, f);
    fallback(arena, g, aps, opts)
}

fn fallback(
    arena: &mut Arena,
    g: Formula,
    aps: &[Ap],
    opts: TranslateOptions,
) -> Result<Option<Box<dyn super::symbolic::Symbolic>>, Error> {
    // Operands each within the explicit route's reach, joined over BDDs;
    // past a limit of that route, the others may still answer, and the
    // first refusal is the one reported if none does.
    let mut refused = None;
    match super::symbolic::conjunction::translate(arena, g, aps, opts) {
        Ok(Some(Ok(d))) => return Ok(Some(Box::new(super::symbolic::merge::reduce(d)))),
        Ok(Some(Err(e))) => refused = Some(refused_error(e, opts)),
        Ok(None) => {}
        Err(e) => refused = Some(e),
    }
    // A deterministic reduced tableau, degeneralized over BDDs, and `G F ψ`
    // by its restarted `F ψ`: the smaller, the first on a tie (the order
    // the explicit route offers them in).
    let max = opts.max_states;
    let mut take = |r: Result<Option<super::symbolic::SDba>, super::symbolic::wdba::Refused>| {
        r.unwrap_or_else(|e| {
            refused.get_or_insert(refused_error(e, opts));
            None
        })
    };
    let a = take(super::symbolic::degeneralize::translate(arena, g, aps, max));
    let b = take(super::symbolic::gf_guarantee::translate(arena, g, aps, max));
    let mut d = match (a, b) {
        (Some(a), Some(b)) if b.accepting.len() < a.accepting.len() => Some(b),
        (Some(a), _) => Some(a),
        (None, b) => b,
    };
    // The rest: determinization to a parity automaton, and its verdict;
    // only past the explicit route's reach (within it, that route has just
    // run the same determinization over letters and refused).
    if d.is_none() && aps.len() > MAX_APS {
        use super::symbolic::parity::{self, Outcome};
        match parity::translate(arena, g, aps, max) {
            Ok(Outcome::Dba { dba, .. }) => d = Some(dba),
            Ok(Outcome::NoDba { class, witness, .. }) => {
                // Definitive: no route has a DBA to give.
                return Err(Error::NoDba { class, witness });
            }
            Err(e) => {
                refused.get_or_insert(refused_error(e, opts));
            }
        }
    }
    // As the explicit route ends: merge-and-verify (over the labels' atoms).
    match (d, refused) {
        (Some(d), _) => Ok(Some(Box::new(super::symbolic::merge::reduce(d)))),
        (None, Some(e)) => Err(e),
        (None, None) => Ok(None),
    }
}

/// A symbolic construction's refusal as an error.
fn refused_error(e: super::symbolic::wdba::Refused, opts: TranslateOptions) -> Error {
    use super::symbolic::wdba::{self, Refused};
    match e {
        Refused::Tableau(e) => tableau_error(e, opts.max_states),
        Refused::Powerset(e) => Error::TooLarge {
            stage: "powerset automaton",
            states: e.states,
            limit: opts.max_states,
        },
        Refused::Parity(e) => Error::TooLarge {
            stage: "parity automaton",
            states: e.states,
            limit: opts.max_states,
        },
        Refused::Product(e) => Error::TooLarge {
            stage: "product of the conjunction's parts",
            states: e.states,
            limit: opts.max_states,
        },
        Refused::Labels(nodes) => labels_error(nodes),
        Refused::Edges(edges) => Error::TooBig {
            what: "product of the conjunction's parts",
            unit: "edges",
            amount: edges,
            limit: wdba::MAX_PRODUCT_EDGES,
            why: "each of its states has an edge per combination of its parts' edges",
        },
        Refused::Regions(regions) => Error::TooBig {
            what: "parity automaton",
            unit: "regions of letters in one macrostate",
            amount: regions,
            limit: super::symbolic::parity::MAX_REGIONS,
            why: "each set of letters that enables the same edges at every state of a macrostate is stepped on its own",
        },
        Refused::Atoms(refinements) => Error::TooBig {
            what: "parity automaton",
            unit: "refinements of its Büchi automaton's letter atoms",
            amount: refinements,
            limit: super::symbolic::parity::MAX_ATOM_WORK,
            why: "each state's letters are split by every label of its edges",
        },
        Refused::Cubes(cubes) => Error::TooManyCubes {
            cubes,
            limit: opts.max_cubes,
        },
        Refused::StateEdges(edges) => Error::TooBig {
            what: "product of the conjunction's parts",
            unit: "edges out of one state",
            amount: edges,
            limit: super::symbolic::product::MAX_STATE_EDGES,
            why: "a state has an edge per combination of its parts' edges",
        },
    }
}

/// The translation of an obligation by its minimal WDBA `w`, within the
/// state limit.
fn wdba_translation(
    w: Dba,
    tgba_states: usize,
    alphabet: &Alphabet,
    opts: TranslateOptions,
) -> Result<Translation, Error> {
    check_size(&w, opts.max_states)?;
    Ok(Translation {
        semantic_class: weak_class(&w),
        route: Route::Wdba,
        result: Ok(w),
        tgba_states,
        dpa_states: None,
        feasible_only: !alphabet.is_full(),
    })
}

fn check_size(dba: &Dba, limit: usize) -> Result<(), Error> {
    if dba.num_states() > limit {
        return Err(Error::TooLarge {
            stage: "DBA",
            states: dba.num_states(),
            limit,
        });
    }
    Ok(())
}

/// Is L(w) ∩ L(tgba) empty? `w` is a weak DBA (its SCCs are all accepting or
/// all rejecting), so a product cycle is accepting iff it visits an accepting
/// state of `w` and covers every acceptance set of `tgba`.
fn intersection_is_empty(w: &Dba, tgba: &Tgba) -> bool {
    use rustc_hash::FxHashMap as HashMap;
    let l = w.num_letters();
    // Both over the same alphabet: a TGBA letter is the DBA's letter index.
    debug_assert_eq!(l, tgba.num_letters());
    let mut index: HashMap<(u32, u32), u32> = HashMap::default();
    let mut pairs: Vec<(u32, u32)> = Vec::new();
    let mut adj: Vec<Vec<(u32, u64)>> = Vec::new();
    let mut queue: Vec<u32> = Vec::new();
    for &t in &tgba.init {
        let id = pairs.len() as u32;
        if index.insert((w.init, t), id).is_none() {
            pairs.push((w.init, t));
            adj.push(Vec::new());
            queue.push(id);
        }
    }
    while let Some(p) = queue.pop() {
        let (q, t) = pairs[p as usize];
        for e in &tgba.edges[t as usize] {
            for a in e.letters.iter() {
                let i = a as usize;
                let key = (w.next[q as usize * l + i], e.dst);
                let id = match index.get(&key) {
                    Some(&id) => id,
                    None => {
                        let id = pairs.len() as u32;
                        index.insert(key, id);
                        pairs.push(key);
                        adj.push(Vec::new());
                        queue.push(id);
                        id
                    }
                };
                adj[p as usize].push((id, e.marks));
            }
        }
    }
    let (comp, comps) = sccs(pairs.len(), |p| {
        adj[p as usize].iter().map(|x| x.0).collect::<Vec<_>>()
    });
    let all = tgba.all_marks();
    let mut marks = vec![0u64; comps.len()];
    let mut internal = vec![false; comps.len()];
    for (p, es) in adj.iter().enumerate() {
        for &(d, m) in es {
            if comp[p] == comp[d as usize] {
                internal[comp[p] as usize] = true;
                marks[comp[p] as usize] |= m;
            }
        }
    }
    !comps.iter().enumerate().any(|(c, states)| {
        internal[c]
            && marks[c] & all == all
            && states
                .iter()
                .any(|&p| w.accepting[pairs[p as usize].0 as usize])
    })
}

/// The class of an obligation from its minimal weak DBA: S if every cycle
/// through live states is accepting; G if the automaton is terminal (no path
/// leads from an accepting cycle to a non-accepting one: every state reachable
/// from an accepting nontrivial SCC is accepting); B if both, else O. Trivial
/// SCCs (no cycle) do not count: their acceptance never matters.
pub fn weak_class(w: &Dba) -> Class {
    let l = w.num_letters();
    let n = w.num_states();
    let live = w.live();
    let (comp, comps) = sccs(n, |q| {
        (0..l)
            .map(move |i| w.next[q as usize * l + i])
            .collect::<Vec<_>>()
    });
    let nontrivial: Vec<bool> = comps
        .iter()
        .map(|states| {
            states.len() > 1 || (0..l).any(|i| w.next[states[0] as usize * l + i] == states[0])
        })
        .collect();
    let cycle_acc = |q: usize| nontrivial[comp[q] as usize] && w.accepting[q];
    let safety = (0..n).all(|q| !nontrivial[comp[q] as usize] || !live[q] || w.accepting[q]);
    // States reachable from an accepting cycle must all be accepting cycles.
    let from_acc =
        super::graph::reachable(n, (0..n as u32).filter(|&q| cycle_acc(q as usize)), |q| {
            (0..l)
                .map(move |i| w.next[q as usize * l + i])
                .collect::<Vec<_>>()
        });
    let guarantee = (0..n).all(|q| !from_acc[q] || cycle_acc(q));
    match (safety, guarantee) {
        (true, true) => Class::Bottom,
        (true, false) => Class::Safety,
        (false, true) => Class::Guarantee,
        (false, false) => Class::Obligation,
    }
}

/// Text dumps of the intermediate automata of the general route, for
/// debugging (`hint2c inspect --dump`): the normalized formula, the reduced
/// TGBA, the degeneralized TBA, the parity automaton (when at most
/// `max_states`), and the final DBA in HOA.
pub fn trace(
    arena: &mut Arena,
    f: Formula,
    aps: &[Ap],
    opts: TranslateOptions,
) -> Vec<(&'static str, String)> {
    let mut out: Vec<(&'static str, String)> = Vec::new();
    if aps.len() > MAX_APS {
        out.push((
            "skipped",
            format!(
                "{} propositions: the general route over 2^AP takes at most {MAX_APS}",
                aps.len()
            ),
        ));
        return out;
    }
    let names: Vec<String> = aps.iter().map(|&a| arena.ap_name(a).to_string()).collect();
    let g = normalize(arena, f);
    out.push(("normalized", crate::ltl::print::readable(arena, g)));
    let Ok(mut tgba) = couvreur::translate(arena, g, aps, opts.max_states) else {
        return out;
    };
    out.push(("tableau", tgba.dump(&names)));
    tgba.reduce();
    tgba.simulation_reduce();
    out.push(("tgba", tgba.dump(&names)));
    let mut tba = tgba.degeneralize();
    tba.reduce();
    tba.simulation_reduce();
    out.push(("tba", tba.dump(&names)));
    if let Ok(dpa) = determinize(&tba, opts.max_states) {
        out.push(("dpa", dpa.reduce().dump(&names)));
    }
    if let Ok(t) = translate(arena, f, aps, opts) {
        match t.result {
            Ok(d) => out.push(("dba", super::hoa::write(&d, None))),
            Err(w) => out.push(("refusal", format!("{w:?}"))),
        }
    }
    out
}
