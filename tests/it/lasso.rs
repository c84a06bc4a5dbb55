//! The lasso property test: random formulas (every operator, constants,
//! formulas without atoms) × random ultimately periodic words; the DBA (or the
//! intermediate TGBA) accepts exactly the words the evaluator says satisfy the
//! formula, and every refusal's witness is checked with the evaluator too. Both
//! tableaux are judged: Couvreur's (the route) and Gastin–Oddoux's.
//!
//! `HINT2_LASSO_FORMULAS=N` runs N formulas instead of the default.

use hint2::automata::tgba::{couvreur, gastin_oddoux};
use hint2::automata::translate::{TranslateOptions, translate};
use hint2::ltl::normalize::normalize;
use hint2::ltl::{Arena, Formula, eval};

use crate::common::Rng;

fn random_formula(a: &mut Arena, rng: &mut Rng, aps: &[Formula], depth: u32) -> Formula {
    let leaf = depth == 0 || rng.below(5) == 0;
    if leaf {
        return match rng.below(10) {
            0 => a.tt(),
            1 => a.ff(),
            _ if aps.is_empty() => a.constant(rng.below(2) == 0),
            _ => aps[rng.below(aps.len() as u64) as usize],
        };
    }
    let sub = |a: &mut Arena, rng: &mut Rng| random_formula(a, rng, aps, depth - 1);
    match rng.below(16) {
        0 => {
            let x = sub(a, rng);
            a.not(x)
        }
        1 => {
            let x = sub(a, rng);
            a.next(x)
        }
        2 => {
            let x = sub(a, rng);
            a.finally(x)
        }
        3 => {
            let x = sub(a, rng);
            a.globally(x)
        }
        k => {
            let (x, y) = (sub(a, rng), sub(a, rng));
            match k {
                4 | 5 => a.and2(x, y),
                6 | 7 => a.or2(x, y),
                8 => a.xor(x, y),
                9 => a.equiv(x, y),
                10 => a.implies(x, y),
                11 => a.until(x, y),
                12 => a.release(x, y),
                13 => a.weak_until(x, y),
                14 => a.strong_release(x, y),
                _ => a.until(x, y),
            }
        }
    }
}

fn random_word(rng: &mut Rng, k: usize, max: u64) -> Vec<u64> {
    let len = rng.below(max) as usize;
    (0..len).map(|_| rng.below(1 << k)).collect()
}

#[test]
fn dba_acceptance_equals_the_semantics_on_random_lassos() {
    let formulas: usize = std::env::var("HINT2_LASSO_FORMULAS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(2500);
    let lassos_per_formula = 40;
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let mut checks = 0usize;
    let mut refused = 0usize;
    for n in 0..formulas {
        let mut a = Arena::new();
        let k = [0usize, 1, 2, 2, 3][n % 5];
        let names = ["p", "q", "r"];
        let aps: Vec<Formula> = names[..k].iter().map(|x| a.ap(x)).collect();
        let f = random_formula(&mut a, &mut rng, &aps, 4);
        let ap_ids: Vec<_> = (0..k as u32).map(hint2::ltl::Ap).collect();
        let text = hint2::ltl::print::readable(&a, f);
        // The tableau TGBA alone, on a few words (localizes translation bugs).
        let mut tgba_arena = a.clone();
        let g = normalize(&mut tgba_arena, f);
        let tgba =
            couvreur::translate(&mut tgba_arena, g, &ap_ids, 100_000).expect("small formula");
        // Gastin–Oddoux's very weak alternating route, the other tableau.
        let go = gastin_oddoux::translate(&tgba_arena, g, &ap_ids, 100_000).expect("small formula");
        let t = translate(&mut a, f, &ap_ids, TranslateOptions::default())
            .unwrap_or_else(|e| panic!("{text}: {e}"));
        for _ in 0..lassos_per_formula {
            let prefix = random_word(&mut rng, k, 4);
            let mut cycle = random_word(&mut rng, k, 4);
            if cycle.is_empty() {
                cycle.push(rng.below(1 << k));
            }
            let truth = eval::holds(&a, f, &prefix, &cycle);
            assert_eq!(
                tgba.accepts_lasso(&prefix, &cycle),
                truth,
                "TGBA of {text} on {prefix:?}·{cycle:?}^ω"
            );
            assert_eq!(
                go.accepts_lasso(&prefix, &cycle),
                truth,
                "Gastin–Oddoux TGBA of {text} on {prefix:?}·{cycle:?}^ω"
            );
            if let Ok(dba) = &t.result {
                let acc = dba
                    .accepts_lasso(&prefix, &cycle)
                    .expect("letters of the alphabet");
                assert_eq!(acc, truth, "DBA of {text} on {prefix:?}·{cycle:?}^ω");
            }
            checks += 1;
        }
        if let Err(w) = &t.result {
            refused += 1;
            // u·v^ω is in the language, u·(v^j·w)^ω is not.
            assert!(
                eval::holds(&a, f, &w.prefix, &w.cycle),
                "{text}: witness u·v^ω must satisfy it: {w:?}"
            );
            for j in 1..=3 {
                let mut c: Vec<u64> = std::iter::repeat_n(w.cycle.clone(), j).flatten().collect();
                c.extend(&w.spoiler);
                assert!(
                    !eval::holds(&a, f, &w.prefix, &c),
                    "{text}: u·(v^{j}·w)^ω must not satisfy it: {w:?}"
                );
            }
        }
    }
    assert!(checks >= 100_000 || formulas < 2500, "{checks} checks");
    eprintln!("lasso: {checks} checks on {formulas} formulas ({refused} refused)");
}

/// The two alphabets of a translation checked against each other and the
/// evaluator (issue 14): over a random listed alphabet (a random set of
/// valuations, half the time the letters of an exclusion group), the DBA of
/// `translate_over` accepts exactly the words over those letters that satisfy
/// the formula, a refusal's witness is over them and checked like the
/// route's; wherever the translation over every valuation has a DBA, so does
/// the listed one (Σ^ω is a safety language, so L ∩ Σ^ω stays recurrence),
/// with the language of the full DBA restricted to Σ; and an obligation stays
/// one (of class B, S, G or O).
#[test]
fn listed_alphabets_agree_with_the_full_one_and_the_semantics() {
    use hint2::automata::dba::Dba;
    use hint2::automata::letters::Alphabet;
    use hint2::automata::translate::translate_over;
    use hint2::ltl::Class;
    let weak = |c: Class| {
        matches!(
            c,
            Class::Bottom | Class::Safety | Class::Guarantee | Class::Obligation
        )
    };
    let mut rng = Rng(0x51C3_A4E1_0F00_D5ED);
    let (mut checks, mut gained) = (0usize, 0usize);
    for n in 0..600 {
        let mut a = Arena::new();
        let k = [1usize, 2, 3, 3, 4][n % 5];
        let names = ["p", "q", "r", "s"];
        let aps: Vec<Formula> = names[..k].iter().map(|x| a.ap(x)).collect();
        let f = random_formula(&mut a, &mut rng, &aps, 4);
        let ap_ids: Vec<_> = (0..k as u32).map(hint2::ltl::Ap).collect();
        let text = hint2::ltl::print::readable(&a, f);
        let letters: Vec<u64> = if n % 2 == 0 {
            // At most one proposition true: {} and the singletons (some dropped).
            std::iter::once(0)
                .chain((0..k).map(|i| 1u64 << i))
                .filter(|&v| v == 0 || rng.below(4) != 0)
                .collect()
        } else {
            let mut v: Vec<u64> = (0..1u64 << k).filter(|_| rng.below(2) == 0).collect();
            if v.is_empty() {
                v.push(rng.below(1 << k));
            }
            v
        };
        let sigma = Alphabet::listed(k, letters.clone());
        let pick = |rng: &mut Rng| letters[rng.below(letters.len() as u64) as usize];
        let full = translate(&mut a.clone(), f, &ap_ids, TranslateOptions::default())
            .unwrap_or_else(|e| panic!("{text}: {e}"));
        let listed = translate_over(&mut a, f, &ap_ids, &sigma, TranslateOptions::default())
            .unwrap_or_else(|e| panic!("{text}: {e}"));
        // A list of every valuation is the full alphabet.
        assert_eq!(listed.feasible_only, sigma.valuations().len() < 1 << k);
        assert!(!full.feasible_only);
        if let Ok(d) = &listed.result {
            assert_eq!(d.letters, sigma.valuations(), "{text}: the listed letters");
            for _ in 0..30 {
                let prefix: Vec<u64> = (0..rng.below(4)).map(|_| pick(&mut rng)).collect();
                let cycle: Vec<u64> = (0..1 + rng.below(4)).map(|_| pick(&mut rng)).collect();
                assert_eq!(
                    d.accepts_lasso(&prefix, &cycle),
                    Some(eval::holds(&a, f, &prefix, &cycle)),
                    "{text} over {letters:?} on {prefix:?}·{cycle:?}^ω"
                );
                checks += 1;
            }
        }
        match (&full.result, &listed.result) {
            (Ok(fd), Ok(ld)) => {
                let restricted = Dba {
                    aps: fd.aps.clone(),
                    letters: ld.letters.clone(),
                    init: fd.init,
                    next: (0..fd.num_states() as u32)
                        .flat_map(|q| ld.letters.iter().map(move |&v| fd.succ(q, v as usize)))
                        .collect(),
                    accepting: fd.accepting.clone(),
                };
                assert!(
                    hint2::automata::equiv::same_language(&restricted, ld),
                    "{text} over {letters:?}: the full DBA restricted differs"
                );
                if weak(full.semantic_class) {
                    assert!(weak(listed.semantic_class), "{text} over {letters:?}");
                }
            }
            (Ok(_), Err(w)) => panic!("{text} over {letters:?}: refused only over Σ: {w:?}"),
            (Err(_), Ok(_)) => gained += 1,
            (Err(_), Err(_)) => {}
        }
        if let Err(w) = &listed.result {
            let all_in = |x: &[u64]| x.iter().all(|v| letters.contains(v));
            assert!(
                all_in(&w.prefix) && all_in(&w.cycle) && all_in(&w.spoiler),
                "{text}: {w:?}"
            );
            assert!(eval::holds(&a, f, &w.prefix, &w.cycle), "{text}: {w:?}");
            for j in 1..=3 {
                let mut c: Vec<u64> = std::iter::repeat_n(w.cycle.clone(), j).flatten().collect();
                c.extend(&w.spoiler);
                assert!(!eval::holds(&a, f, &w.prefix, &c), "{text}: {w:?}");
            }
        }
    }
    assert!(checks >= 10_000, "{checks} checks");
    eprintln!("listed alphabets: {checks} checks, {gained} formulas with a DBA only over Σ");
}

/// The explicit route's DBA of `f` (which must have one).
fn explicit_dba(
    a: &mut Arena,
    f: Formula,
    ap_ids: &[hint2::ltl::Ap],
    text: &str,
) -> hint2::automata::dba::Dba {
    let t = translate(a, f, ap_ids, TranslateOptions::default())
        .unwrap_or_else(|e| panic!("{text}: {e}"));
    t.result
        .unwrap_or_else(|w| panic!("{text}: no DBA ({w:?})"))
}

/// Twenty random lassos over `k` propositions (cycles of at most `max`
/// letters): the symbolic automaton accepts those the evaluator says hold.
fn symbolic_lassos_agree(
    a: &Arena,
    f: Formula,
    s: &dyn hint2::automata::symbolic::Symbolic,
    rng: &mut Rng,
    k: usize,
    max: u64,
    text: &str,
) {
    lassos_agree(a, f, s, (20, 0), text, || {
        let prefix = random_word(rng, k, 3);
        let mut cycle = random_word(rng, k, max);
        if cycle.is_empty() {
            cycle.push(rng.below(1 << k));
        }
        (prefix, cycle)
    });
}

/// The symbolic route (BDD labels) against the explicit one and the
/// semantics: on random syntactic obligations over 1–5 propositions the same
/// HOA text (state for state, label for label), and acceptance of random
/// lassos as the LTL evaluator says.
#[test]
fn symbolic_route_agrees_with_the_explicit_one_and_the_semantics() {
    use hint2::automata::hoa;
    use hint2::automata::translate::translate_symbolic;
    let mut rng = Rng(0x0B1D_D5EE_D000_0014);
    let mut compared = 0usize;
    for n in 0..800 {
        let mut a = Arena::new();
        let k = 1 + n % 5;
        let names = ["p", "q", "r", "s", "t"];
        let aps: Vec<Formula> = names[..k].iter().map(|x| a.ap(x)).collect();
        let f = random_formula(&mut a, &mut rng, &aps, 4);
        let ap_ids: Vec<_> = (0..k as u32).map(hint2::ltl::Ap).collect();
        let text = hint2::ltl::print::readable(&a, f);
        let symbolic = translate_symbolic(&mut a.clone(), f, &ap_ids, TranslateOptions::default())
            .unwrap_or_else(|e| panic!("{text}: {e}"));
        let Some(mut s) = symbolic else {
            assert!(!a.flags(f).obligation, "{text}: a syntactic obligation");
            continue;
        };
        let d = &explicit_dba(&mut a, f, &ap_ids, &text);
        assert_eq!(
            hoa::write_symbolic(s.as_mut(), None),
            hoa::write(d, None),
            "{text}"
        );
        assert_eq!(s.to_explicit(), *d, "{text}");
        symbolic_lassos_agree(&a, f, s.as_ref(), &mut rng, k, 3, &text);
        compared += 1;
    }
    assert!(compared > 150, "only {compared} obligations drawn");
}

/// `rounds` lassos from `draw` (an empty cycle read as `∅^ω`), each
/// accepted by `s` (the automaton of `text`) as the evaluator says, at
/// least `each` of them holding and as many failing.
fn lassos_agree(
    a: &Arena,
    f: Formula,
    s: &dyn hint2::automata::symbolic::Symbolic,
    (rounds, each): (usize, usize),
    text: &str,
    mut draw: impl FnMut() -> (Vec<u64>, Vec<u64>),
) {
    let mut outcomes = [0usize; 2];
    for _ in 0..rounds {
        let (prefix, mut cycle) = draw();
        if cycle.is_empty() {
            cycle.push(0);
        }
        let holds = eval::holds(a, f, &prefix, &cycle);
        assert_eq!(
            s.accepts_lasso(&prefix, &cycle),
            holds,
            "{text} on {prefix:?} ({cycle:?})^ω"
        );
        outcomes[usize::from(holds)] += 1;
    }
    assert!(
        outcomes.iter().all(|&n| n >= each),
        "{text}: both verdicts: {outcomes:?}"
    );
}

/// Conjunctions of random obligations in groups over disjoint propositions
/// (a group's operands share theirs), where the symbolic route enumerates
/// the weak product of the groups' automata instead of storing it: the same
/// HOA text as the explicit route's product (states, acceptance of the
/// transient ones, labels into the sink), the same explicit automaton, and
/// lassos as the evaluator says.
#[test]
fn symbolic_products_of_independent_obligations_agree_with_the_explicit_route() {
    use hint2::automata::hoa;
    use hint2::automata::translate::translate_symbolic;
    let mut rng = Rng(0x1D3B_E4D3_0B11_0014);
    let mut compared = 0usize;
    let mut with_sink = 0usize;
    for round in 0..300 {
        let mut a = Arena::new();
        let groups = 2 + round % 3;
        let widths: Vec<usize> = (0..groups).map(|_| 1 + rng.below(2) as usize).collect();
        let k: usize = widths.iter().sum();
        // Propositions numbered group by group, or (every other round)
        // interleaved across the groups: the product's edge order is then
        // sorted, not made in order.
        let mut props: Vec<Vec<Formula>> = vec![Vec::new(); groups];
        for j in 0..2 {
            for (g, &w) in widths.iter().enumerate() {
                for jj in 0..w {
                    if (round % 2 == 0 && j == 0) || (round % 2 == 1 && jj == j) {
                        props[g].push(a.ap(&format!("g{g}p{jj}")));
                    }
                }
            }
        }
        let mut parts: Vec<Formula> = Vec::new();
        for props in &props {
            for _ in 0..1 + rng.below(2) {
                let mut part = a.finally(props[0]);
                for _ in 0..50 {
                    let f = random_formula(&mut a, &mut rng, props, 3);
                    if a.flags(f).obligation {
                        part = f;
                        break;
                    }
                }
                parts.push(part);
            }
        }
        let f = a.and(parts);
        let text = hint2::ltl::print::readable(&a, f);
        let ap_ids: Vec<_> = (0..k as u32).map(hint2::ltl::Ap).collect();
        let mut s = translate_symbolic(&mut a.clone(), f, &ap_ids, TranslateOptions::default())
            .unwrap_or_else(|e| panic!("{text}: {e}"))
            .unwrap_or_else(|| panic!("{text}: a syntactic obligation"));
        let d = &explicit_dba(&mut a, f, &ap_ids, &text);
        let hoa_text = hoa::write_symbolic(s.as_mut(), None);
        assert_eq!(hoa_text, hoa::write(d, None), "{text}");
        assert_eq!(s.to_explicit(), *d, "{text}");
        symbolic_lassos_agree(&a, f, s.as_ref(), &mut rng, k, 4, &text);
        with_sink += usize::from(hoa_text.contains("|"));
        compared += 1;
    }
    assert_eq!(compared, 300);
    assert!(
        with_sink > 30,
        "labels of several cubes in {with_sink} only"
    );
}

/// The enumerated product past 16 propositions, where its labels into the
/// sink print as BDD paths: `G (x_i -> X y_i)` for ten disjoint pairs is
/// 2^10 live tuples and a sink, and accepts the lassos the evaluator says.
#[test]
fn symbolic_products_over_many_propositions_agree_with_the_semantics() {
    use hint2::automata::hoa;
    use hint2::automata::translate::translate_symbolic;
    let mut rng = Rng(0x5EED_0020_0B11_0014);
    let mut a = Arena::new();
    let pairs = 10;
    let mut parts = Vec::new();
    for i in 0..pairs {
        let x = a.ap(&format!("x{i}"));
        let y = a.ap(&format!("y{i}"));
        let next = a.next(y);
        let nx = a.not(x);
        let body = a.or2(nx, next);
        parts.push(a.globally(body));
    }
    let f = a.and(parts);
    let k = 2 * pairs;
    let ap_ids: Vec<_> = (0..k as u32).map(hint2::ltl::Ap).collect();
    let mut s = translate_symbolic(&mut a.clone(), f, &ap_ids, TranslateOptions::default())
        .unwrap()
        .expect("a syntactic obligation");
    assert_eq!(s.num_states(), (1 << pairs) + 1);
    // Per tuple, one edge per choice of x's (each part's two live edges),
    // and one into the sink from the 1023 tuples that owe some y, labelled
    // "some owed y missing": a BDD, printed as its paths.
    let text = hoa::write_symbolic(s.as_mut(), None);
    let edges = text.lines().filter(|l| l.starts_with('[')).count();
    assert_eq!(edges, (1 << (2 * pairs)) + (1 << pairs) - 1 + 1);
    assert!(text.contains("] 1024\n") && text.contains(" | "));
    // The cubes counted before printing are the cubes printed.
    let printed: usize = text
        .lines()
        .filter(|l| l.starts_with('['))
        .map(|l| l.matches(" | ").count() + 1)
        .sum();
    assert_eq!(s.printed_cubes(), printed as u64);
    // x bits at random, y bits mostly set: violations are rare enough for
    // both verdicts.
    lassos_agree(&a, f, s.as_ref(), (400, 20), "the pairs", || {
        let mut word = |len: u64| -> Vec<u64> {
            (0..rng.below(len))
                .map(|_| {
                    (0..pairs).fold(0u64, |v, i| {
                        let x = rng.below(2) << (2 * i);
                        let y = u64::from(rng.below(25) != 0) << (2 * i + 1);
                        v | x | y
                    })
                })
                .collect()
        };
        (word(6), word(6))
    });
}

/// Past 16 propositions, where the explicit route refuses: a chain of 24
/// behaviours, and the same under a safety constraint, against the
/// evaluator on lassos whose letters use every proposition.
#[test]
fn symbolic_route_translates_obligations_over_many_propositions() {
    use hint2::automata::translate::translate_symbolic;
    let mut rng = Rng(0x0024_A9B5_5EED_0001);
    for guarded in [false, true] {
        let mut a = Arena::new();
        let k = 24;
        let ps: Vec<Formula> = (0..k).map(|i| a.ap(&format!("a{i}"))).collect();
        let mut chain = ps[k - 1];
        for &p in ps[..k - 1].iter().rev() {
            let f = a.finally(chain);
            let x = a.next(f);
            chain = a.and2(p, x);
        }
        let mut f = a.finally(chain);
        if guarded {
            // G !(a0 & a23): the first and last behaviours never together.
            let both = a.and2(ps[0], ps[k - 1]);
            let never = a.not(both);
            let g = a.globally(never);
            f = a.and2(g, f);
        }
        let ap_ids: Vec<_> = (0..k as u32).map(hint2::ltl::Ap).collect();
        assert!(matches!(
            translate(&mut a.clone(), f, &ap_ids, TranslateOptions::default()),
            Err(hint2::automata::translate::Error::TooManyAps {
                count: 24,
                limit: 16
            })
        ));
        let s = translate_symbolic(&mut a, f, &ap_ids, TranslateOptions::default())
            .unwrap()
            .expect("a syntactic obligation");
        // k + 1 states, and one more (a sink) with the constraint.
        assert_eq!(s.num_states(), k + 1 + usize::from(guarded));
        // Letters with few propositions true, so that the chain advances.
        lassos_agree(&a, f, s.as_ref(), (300, 1), "the chain", || {
            let mut word = |len: u64| -> Vec<u64> {
                (0..rng.below(len))
                    .map(|_| (0..6).fold(0u64, |v, _| v | 1 << rng.below(k as u64)))
                    .collect()
            };
            (word(40), word(60))
        });
    }
}

#[test]
fn symbolic_route_stops_at_its_bdd_node_budget() {
    use hint2::automata::hoa;
    use hint2::automata::symbolic::wdba::{self, Refused};
    let mut a = Arena::new();
    let k = 24;
    let ps: Vec<Formula> = (0..k).map(|i| a.ap(&format!("a{i}"))).collect();
    // A chain of 24 (tableau and powerset), and F (a_i & a23) for i < 6 (a
    // weak product of six automata).
    let mut chain = ps[k - 1];
    for &p in ps[..k - 1].iter().rev() {
        let f = a.finally(chain);
        let x = a.next(f);
        chain = a.and2(p, x);
    }
    let chain = a.finally(chain);
    let parts: Vec<Formula> = (0..6)
        .map(|i| {
            let both = a.and2(ps[i], ps[k - 1]);
            a.finally(both)
        })
        .collect();
    let conj = a.and(parts);
    let aps: Vec<_> = (0..k as u32).map(hint2::ltl::Ap).collect();
    for (f, states) in [(chain, k + 1), (conj, 64)] {
        let g = normalize(&mut a, f);
        let mut full = wdba::translate(&mut a, g, &aps, 1000).unwrap();
        assert_eq!(full.num_states(), states);
        let used = full.manager().size();
        assert!(used > 6, "one node per literal at least: {used}");
        // Exactly the nodes it needs: built, the same automaton.
        let mut tight = wdba::translate_within(&mut a, g, &aps, 1000, used, u64::MAX).unwrap();
        assert_eq!(
            hoa::write_symbolic(tight.as_mut(), None),
            hoa::write_symbolic(full.as_mut(), None)
        );
        // One node fewer, or far fewer: refused, naming the nodes it had made.
        for budget in [used - 1, used / 2, 4] {
            match wdba::translate_within(&mut a, g, &aps, 1000, budget, u64::MAX) {
                Err(Refused::Labels(n)) | Err(Refused::Tableau(couvreur::Limit::Labels(n))) => {
                    assert!(n > budget, "{n} nodes over a budget of {budget}")
                }
                other => panic!("budget {budget}: {:?}", other.map(|d| d.num_states())),
            }
        }
    }
}

/// The level counter when the ψ of `G F ψ1 & … & G F ψm` share
/// propositions (taken past 16 propositions, where the explicit route
/// cannot run): on random such conjunctions over at most 6 propositions,
/// the explicit route's language with at least its states, and lassos as
/// the evaluator says; past 16 propositions, `G F (a_i & x)` over twenty.
#[test]
fn symbolic_counter_over_shared_propositions_keeps_the_language() {
    use hint2::automata::equiv::same_language;
    use hint2::automata::symbolic::Symbolic;
    use hint2::automata::symbolic::recurrence::translate_shared;
    let mut rng = Rng(0x5A4E_D0C0_0147_0014);
    let mut larger = 0usize;
    let mut compared = 0usize;
    for round in 0..200 {
        let mut a = Arena::new();
        let k = 2 + round % 5;
        let ps: Vec<Formula> = (0..k).map(|i| a.ap(&format!("p{i}"))).collect();
        let parts = 2 + rng.below(3) as usize;
        let gfs: Vec<Formula> = (0..parts)
            .map(|_| {
                let psi = random_propositional(&mut a, &mut rng, &ps, 2);
                let f = a.finally(psi);
                a.globally(f)
            })
            .collect();
        let f = a.and(gfs);
        let g = normalize(&mut a, f);
        let text = hint2::ltl::print::readable(&a, f);
        let ap_ids: Vec<_> = (0..k as u32).map(hint2::ltl::Ap).collect();
        let Some(s) = translate_shared(&a, g, &ap_ids) else {
            continue;
        };
        let d = &explicit_dba(&mut a, f, &ap_ids, &text);
        assert!(same_language(&s.to_explicit(), d), "{text}");
        assert!(
            s.num_states() >= d.num_states(),
            "{text}: fewer than explicit"
        );
        larger += usize::from(s.num_states() > d.num_states());
        symbolic_lassos_agree(&a, f, &s, &mut rng, k, 4, &text);
        compared += 1;
    }
    assert!(compared > 120, "only {compared} counters");
    eprintln!("{compared} counters, {larger} larger than the explicit route's");
    // Past 16 propositions: G F (a_i & x) for twenty a_i.
    let mut a = Arena::new();
    let x = a.ap("x");
    let gfs: Vec<Formula> = (0..20)
        .map(|i| {
            let ai = a.ap(&format!("a{i}"));
            let both = a.and2(ai, x);
            let f = a.finally(both);
            a.globally(f)
        })
        .collect();
    let f = a.and(gfs);
    let ap_ids: Vec<_> = (0..21u32).map(hint2::ltl::Ap).collect();
    let s = hint2::automata::translate::translate_symbolic(
        &mut a.clone(),
        f,
        &ap_ids,
        TranslateOptions::default(),
    )
    .unwrap()
    .expect("the level counter");
    assert_eq!(s.num_states(), 21);
    lassos_agree(&a, f, s.as_ref(), (300, 20), "G F (a_i & x)", || {
        // x mostly on, a few a_i at a time: a cycle may or may not meet all.
        let mut word = |len: u64| -> Vec<u64> {
            (0..rng.below(len))
                .map(|_| {
                    let on = (0..8).fold(0u64, |v, _| v | 2 << rng.below(20));
                    on | u64::from(rng.below(5) != 0)
                })
                .collect()
        };
        (word(5), word(12))
    });
}

/// A random propositional formula over `aps` (depth at most `depth`).
fn random_propositional(a: &mut Arena, rng: &mut Rng, aps: &[Formula], depth: u32) -> Formula {
    if depth == 0 || rng.below(3) == 0 {
        let p = aps[rng.below(aps.len() as u64) as usize];
        return if rng.below(2) == 0 { p } else { a.not(p) };
    }
    let l = random_propositional(a, rng, aps, depth - 1);
    let r = random_propositional(a, rng, aps, depth - 1);
    if rng.below(2) == 0 {
        a.and2(l, r)
    } else {
        a.or2(l, r)
    }
}

/// Conjunctions of `G F ψ` (ψ propositional, over disjoint propositions)
/// through the symbolic level counter against the explicit route's
/// generalized product: the same HOA text, and lassos as the evaluator says.
#[test]
fn symbolic_recurrence_conjunctions_agree_with_the_explicit_route() {
    use hint2::automata::hoa;
    use hint2::automata::translate::translate_symbolic;
    let mut rng = Rng(0x6F00_0D5E_ED00_0014);
    let mut compared = 0usize;
    for round in 0..150 {
        let mut a = Arena::new();
        let parts = 2 + round % 4;
        let mut gfs: Vec<Formula> = Vec::new();
        for i in 0..parts {
            // One or two propositions of its own, in a random Boolean shape.
            let x = a.ap(&format!("x{i}"));
            let y = a.ap(&format!("y{i}"));
            let nx = a.not(x);
            let ny = a.not(y);
            let psi = match rng.below(6) {
                0 => x,
                1 => nx,
                2 => a.and2(x, ny),
                3 => a.or2(nx, y),
                4 => {
                    let both = a.and2(x, y);
                    let neither = a.and2(nx, ny);
                    a.or2(both, neither)
                }
                _ => a.or2(x, y),
            };
            let fpsi = a.finally(psi);
            gfs.push(a.globally(fpsi));
        }
        let f = a.and(gfs);
        let text = hint2::ltl::print::readable(&a, f);
        // Letter bit i is proposition i (x0 y0 x1 y1 …, used or not).
        let k = 2 * parts;
        let ap_ids: Vec<_> = (0..k as u32).map(hint2::ltl::Ap).collect();
        let mut s = translate_symbolic(&mut a.clone(), f, &ap_ids, TranslateOptions::default())
            .unwrap_or_else(|e| panic!("{text}: {e}"))
            .unwrap_or_else(|| panic!("{text}: a recurrence conjunction"));
        let d = &explicit_dba(&mut a, f, &ap_ids, &text);
        assert_eq!(
            hoa::write_symbolic(s.as_mut(), None),
            hoa::write(d, None),
            "{text}"
        );
        symbolic_lassos_agree(&a, f, s.as_ref(), &mut rng, k, 4, &text);
        compared += 1;
    }
    assert_eq!(compared, 150);
}

/// An operand for a conjunction over its own propositions `own` (and
/// perhaps a shared one): a random formula, or a response, recurrence or
/// safety shape, so that many conjunctions are recurrences.
fn random_operand(a: &mut Arena, rng: &mut Rng, own: &[Formula]) -> Formula {
    let i = rng.below(own.len() as u64) as usize;
    let p = own[i];
    let q = own[(i + 1) % own.len()];
    match rng.below(6) {
        0 => random_formula(a, rng, own, 3),
        1 | 2 => {
            let fq = a.finally(q);
            let r = a.implies(p, fq);
            a.globally(r)
        }
        3 | 4 => {
            let psi = random_propositional(a, rng, own, 2);
            let f = a.finally(psi);
            a.globally(f)
        }
        _ => {
            let body = random_formula(a, rng, own, 2);
            a.globally(body)
        }
    }
}

/// Conjunctions whose operands the explicit route translates one by one
/// (random operands over their own propositions, a third of the rounds
/// sharing one more), joined by the symbolic generalized product: the HOA
/// text of the explicit product of the same parts (`intersection_all` over
/// 2^|AP| letters, then Moore), the language of the explicit route's whole
/// translation (which also merges states, so never more states than the
/// product), and lassos as the evaluator says.
#[test]
fn symbolic_conjunctions_of_translated_parts_are_the_explicit_product() {
    use hint2::automata::dba::minimize::minimize;
    use hint2::automata::dba::product::{intersection_all, projections};
    use hint2::automata::equiv::same_language;
    use hint2::automata::hoa;
    use hint2::automata::letters::Alphabet;
    use hint2::automata::symbolic::Symbolic;
    use hint2::automata::symbolic::conjunction::{parts, product};
    let mut rng = Rng(0xC0_0A1D_0000_0014);
    let opts = TranslateOptions::default();
    let (mut compared, mut recurrent, mut larger) = (0usize, 0usize, 0usize);
    let mut sunk_fewer = 0usize;
    for round in 0..300 {
        let mut a = Arena::new();
        let shared = round % 3 == 0;
        let x = a.ap("x");
        let mut ops = Vec::new();
        for i in 0..2 + round % 3 {
            let mut own = vec![a.ap(&format!("p{i}"))];
            if rng.below(2) == 0 {
                own.push(a.ap(&format!("q{i}")));
            }
            if shared {
                own.push(x);
            }
            ops.push(random_operand(&mut a, &mut rng, &own));
        }
        let f = a.and(ops);
        let text = hint2::ltl::print::readable(&a, f);
        let k = a.ap_names().len();
        let ap_ids: Vec<_> = (0..k as u32).map(hint2::ltl::Ap).collect();
        let names: Vec<String> = ap_ids.iter().map(|&p| a.ap_name(p).to_string()).collect();
        let g = normalize(&mut a, f);
        let ps = parts(&mut a, g, &ap_ids, opts).unwrap_or_else(|e| panic!("{text}: {e}"));
        let Some(ps) = ps else { continue };
        let mut s = product(&ps, names.clone(), opts.max_states, false)
            .unwrap_or_else(|e| panic!("{text}: {e:?}"));
        let sunk = product(&ps, names.clone(), opts.max_states, true)
            .unwrap_or_else(|e| panic!("{text}: {e:?}"));
        assert!(
            same_language(&sunk.to_explicit(), &s.to_explicit()),
            "{text}"
        );
        assert!(sunk.num_states() <= s.num_states(), "{text}");
        sunk_fewer += usize::from(sunk.num_states() < s.num_states());
        let alphabet = Alphabet::full(k);
        let positions: Vec<Vec<u32>> = ps.iter().map(|p| p.positions.clone()).collect();
        let (_, proj) = projections(&positions, &alphabet);
        let dtbas: Vec<_> = ps.iter().map(|p| p.dtba.clone()).collect();
        let e = intersection_all(&dtbas, &proj, &alphabet, names, opts.max_states).unwrap();
        assert_eq!(
            hoa::write_symbolic(&mut s, None),
            hoa::write(&minimize(&e), None),
            "{text}"
        );
        let d = &explicit_dba(&mut a, f, &ap_ids, &text);
        assert!(same_language(&s.to_explicit(), d), "{text}");
        assert!(s.num_states() >= d.num_states(), "{text}");
        larger += usize::from(s.num_states() > d.num_states());
        recurrent += usize::from(s.accepting.iter().any(|&b| !b));
        symbolic_lassos_agree(&a, f, &s, &mut rng, k, 4, &text);
        compared += 1;
    }
    assert!(compared > 150 && recurrent > 50, "{compared} ({recurrent})");
    eprintln!(
        "{compared} conjunctions, {larger} with more states than the explicit route's, \
         {sunk_fewer} fewer with one sink"
    );
}

/// Past 16 propositions, where the explicit route cannot run: nine
/// responses `G (x_i -> F y_i)`, and ten `G F a_i` beside four `G (b_i -> X
/// c_i)`, through the symbolic product of their parts, accept the lassos
/// the evaluator says hold (both verdicts often).
#[test]
fn symbolic_conjunctions_past_sixteen_propositions_keep_the_semantics() {
    use hint2::automata::symbolic::Symbolic;
    use hint2::automata::translate::translate_symbolic;
    let opts = TranslateOptions::default();
    let mut rng = Rng(0x0E5_9011_5E00_0014);
    let mut a = Arena::new();
    let responses: Vec<Formula> = (0..9)
        .map(|i| {
            let x = a.ap(&format!("x{i}"));
            let y = a.ap(&format!("y{i}"));
            let fy = a.finally(y);
            let r = a.implies(x, fy);
            a.globally(r)
        })
        .collect();
    let f = a.and(responses);
    let ap_ids: Vec<_> = (0..18u32).map(hint2::ltl::Ap).collect();
    let s = translate_symbolic(&mut a.clone(), f, &ap_ids, opts)
        .unwrap()
        .expect("the product of the responses");
    lassos_agree(&a, f, s.as_ref(), (300, 40), "responses", || {
        let prefix = random_word(&mut rng, 18, 4);
        let mut cycle = random_word(&mut rng, 18, 6);
        if cycle.is_empty() {
            cycle.push(rng.below(1 << 18));
        }
        (prefix, cycle)
    });

    let mut a = Arena::new();
    let mut ops = Vec::new();
    for i in 0..10 {
        let ai = a.ap(&format!("a{i}"));
        let fa = a.finally(ai);
        ops.push(a.globally(fa));
    }
    for i in 0..4 {
        let b = a.ap(&format!("b{i}"));
        let c = a.ap(&format!("c{i}"));
        let xc = a.next(c);
        let r = a.implies(b, xc);
        ops.push(a.globally(r));
    }
    let f = a.and(ops);
    let ap_ids: Vec<_> = (0..18u32).map(hint2::ltl::Ap).collect();
    let s = translate_symbolic(&mut a.clone(), f, &ap_ids, opts)
        .unwrap()
        .expect("the product of the recurrences and safety pairs");
    // Bits 0–9 the a_i, then b_i c_i in pairs: a b_i is rare and a c_i
    // frequent, so the safety parts hold often enough.
    let mut letter = |rng: &mut Rng| -> u64 {
        let mut l = rng.below(1 << 10);
        for i in 0..4 {
            l |= u64::from(rng.below(6) == 0) << (10 + 2 * i);
            l |= u64::from(rng.below(4) != 0) << (11 + 2 * i);
        }
        l
    };
    lassos_agree(
        &a,
        f,
        s.as_ref(),
        (400, 20),
        "recurrences and safety",
        || {
            let word = |rng: &mut Rng, len: u64, letter: &mut dyn FnMut(&mut Rng) -> u64| {
                (0..rng.below(len)).map(|_| letter(rng)).collect::<Vec<_>>()
            };
            let prefix = word(&mut rng, 4, &mut letter);
            let mut cycle = word(&mut rng, 8, &mut letter);
            if cycle.is_empty() {
                cycle.push(letter(&mut rng));
            }
            (prefix, cycle)
        },
    );
    // Propositional and safety operands over seventeen b_i beside a G F:
    // the tuples where a part is in its rejecting sink are one sink (not
    // 2^17 of them).
    let mut a = Arena::new();
    let x = a.ap("x");
    let bs: Vec<Formula> = (0..17).map(|i| a.ap(&format!("b{i}"))).collect();
    let fx = a.finally(x);
    let gfx = a.globally(fx);
    let all = a.and(bs.clone());
    let now = a.and2(gfx, all);
    let gall = a.globally(all);
    let always = a.and2(gfx, gall);
    let ap_ids: Vec<_> = (0..18u32).map(hint2::ltl::Ap).collect();
    for (f, text) in [
        (now, "G F x & b0 & … & b16"),
        (always, "G F x & G (b0 & … & b16)"),
    ] {
        // The product itself (the fallback would also find the whole
        // formula's deterministic tableau).
        let g = normalize(&mut a, f);
        let s = hint2::automata::symbolic::conjunction::translate(&mut a, g, &ap_ids, opts)
            .unwrap_or_else(|e| panic!("{text}: {e}"))
            .expect("a conjunction")
            .unwrap_or_else(|e| panic!("{text}: {e:?}"));
        assert!(s.num_states() <= 4, "{text}: {} states", s.num_states());
        lassos_agree(&a, f, &s, (300, 30), text, || {
            // The b_i on but now and then one off; x now and then.
            let mut word = |len: u64| -> Vec<u64> {
                (0..rng.below(len))
                    .map(|_| {
                        let mut l = ((1u64 << 18) - 2) | u64::from(rng.below(2) == 0);
                        if rng.below(8) == 0 {
                            l &= !(2 << rng.below(17));
                        }
                        l
                    })
                    .collect()
            };
            (word(3), word(5))
        });
    }
    // Within 16 propositions, what inspect falls back on when the explicit
    // route refuses: a shift register of seven steps beside fourteen G F.
    let mut a = Arena::new();
    let b = a.ap("b");
    let c = a.ap("c");
    let mut xc = c;
    for _ in 0..7 {
        xc = a.next(xc);
    }
    let reg = a.implies(b, xc);
    let mut ops = vec![a.globally(reg)];
    for i in 0..14 {
        let ai = a.ap(&format!("a{i}"));
        let fa = a.finally(ai);
        ops.push(a.globally(fa));
    }
    let f = a.and(ops);
    let ap_ids: Vec<_> = (0..16u32).map(hint2::ltl::Ap).collect();
    let s =
        hint2::automata::translate::translate_symbolic_fallback(&mut a.clone(), f, &ap_ids, opts)
            .unwrap()
            .expect("the shift register's product");
    lassos_agree(
        &a,
        f,
        s.as_ref(),
        (300, 30),
        "shift register and G F",
        || {
            // b rare, c mostly on, the a_i random.
            let mut word = |len: u64| -> Vec<u64> {
                (0..rng.below(len))
                    .map(|_| {
                        let bc = u64::from(rng.below(10) == 0) | u64::from(rng.below(8) != 0) << 1;
                        bc | rng.below(1 << 14) << 2
                    })
                    .collect()
            };
            (word(10), word(12))
        },
    );
}

/// Formulas whose reduced tableau is deterministic, degeneralized over BDD
/// labels (`symbolic::degeneralize`): on random formulas over 1–4
/// propositions the language of the explicit route's DBA (whose candidates
/// include this one, Moore-minimized, so it never has fewer states) and
/// lassos as the evaluator says; past 16 propositions, a response to a
/// conjunction of sixteen and the same beside a `G F` over an eighteenth,
/// lassos with both verdicts.
#[test]
fn symbolic_degeneralization_keeps_the_language() {
    use hint2::automata::equiv::same_language;
    use hint2::automata::symbolic::Symbolic;
    use hint2::automata::symbolic::degeneralize::translate as degeneralize;
    use hint2::automata::translate::translate_symbolic;
    let mut rng = Rng(0xDE6E_0E4A_112E_0014);
    let (mut compared, mut recurrent, mut larger) = (0usize, 0usize, 0usize);
    for n in 0..600 {
        let mut a = Arena::new();
        let k = 1 + n % 4;
        let aps: Vec<Formula> = (0..k).map(|i| a.ap(&format!("p{i}"))).collect();
        let f = if n % 2 == 0 {
            random_formula(&mut a, &mut rng, &aps, 4)
        } else {
            random_operand(&mut a, &mut rng, &aps)
        };
        let text = hint2::ltl::print::readable(&a, f);
        let ap_ids: Vec<_> = (0..k as u32).map(hint2::ltl::Ap).collect();
        let g = normalize(&mut a, f);
        let s =
            degeneralize(&mut a, g, &ap_ids, 20_000).unwrap_or_else(|e| panic!("{text}: {e:?}"));
        let Some(s) = s else { continue };
        let d = &explicit_dba(&mut a, f, &ap_ids, &text);
        assert!(same_language(&s.to_explicit(), d), "{text}");
        assert!(s.num_states() >= d.num_states(), "{text}: fewer states");
        larger += usize::from(s.num_states() > d.num_states());
        recurrent += usize::from(!a.flags(f).obligation);
        symbolic_lassos_agree(&a, f, &s, &mut rng, k, 4, &text);
        compared += 1;
    }
    assert!(compared > 250 && recurrent > 50, "{compared} ({recurrent})");
    eprintln!(
        "{compared} deterministic tableaux, {recurrent} not syntactic obligations, \
         {larger} with more states than the explicit route's"
    );
    // Past 16 propositions: a0 answered by a1 … a16 all at once.
    let mut a = Arena::new();
    let ps: Vec<Formula> = (0..18).map(|i| a.ap(&format!("a{i}"))).collect();
    let all = a.and(ps[1..17].to_vec());
    let fall = a.finally(all);
    let r = a.implies(ps[0], fall);
    let response = a.globally(r);
    let f17 = a.finally(ps[17]);
    let gf = a.globally(f17);
    let both = a.and2(response, gf);
    let ap_ids: Vec<_> = (0..18u32).map(hint2::ltl::Ap).collect();
    for (f, text) in [(response, "response"), (both, "response & G F a17")] {
        let s = translate_symbolic(&mut a.clone(), f, &ap_ids, TranslateOptions::default())
            .unwrap()
            .unwrap_or_else(|| panic!("{text}: a deterministic tableau"));
        // a1 … a16 mostly on: the answer comes now and then.
        lassos_agree(&a, f, s.as_ref(), (300, 30), text, || {
            let mut word = |len: u64| -> Vec<u64> {
                (0..rng.below(len))
                    .map(|_| {
                        let mut l = (1u64 << 18) - 1;
                        for _ in 0..rng.below(3) {
                            l &= !(1 << rng.below(18));
                        }
                        l
                    })
                    .collect()
            };
            (word(4), word(6))
        });
    }
}

/// `G F ψ` with ψ a syntactic guarantee through `symbolic::gf_guarantee`
/// (the minimal WDBA of `F ψ` restarted after each success): on random ψ
/// over 1–4 propositions the explicit route's language, never fewer states
/// than its answer (which offers this very candidate), and lassos as the
/// evaluator says; past 16 propositions, `G F (a0 & X F (a1 & … & a16))`
/// (its tableau is not deterministic), lassos with both verdicts.
#[test]
fn symbolic_gf_guarantee_keeps_the_language() {
    use hint2::automata::equiv::same_language;
    use hint2::automata::symbolic::Symbolic;
    use hint2::automata::symbolic::gf_guarantee::translate as gf_guarantee;
    use hint2::automata::translate::translate_symbolic;
    let mut rng = Rng(0x6F6A_A2A7_EE00_0014);
    let (mut compared, mut larger) = (0usize, 0usize);
    for n in 0..1500 {
        let mut a = Arena::new();
        let k = 1 + n % 4;
        let aps: Vec<Formula> = (0..k).map(|i| a.ap(&format!("p{i}"))).collect();
        let psi = random_formula(&mut a, &mut rng, &aps, 3);
        if !a.flags(psi).guarantee {
            continue;
        }
        let fpsi = a.finally(psi);
        let f = a.globally(fpsi);
        let text = hint2::ltl::print::readable(&a, f);
        let ap_ids: Vec<_> = (0..k as u32).map(hint2::ltl::Ap).collect();
        let g = normalize(&mut a, f);
        let s =
            gf_guarantee(&mut a, g, &ap_ids, 20_000).unwrap_or_else(|e| panic!("{text}: {e:?}"));
        let Some(s) = s else { continue };
        // Where the tableau is deterministic too, the fallback prints the
        // smaller of the two (the first on a tie), merged.
        let degeneralize = hint2::automata::symbolic::degeneralize::translate;
        let t =
            degeneralize(&mut a, g, &ap_ids, 20_000).unwrap_or_else(|e| panic!("{text}: {e:?}"));
        let fallback = hint2::automata::translate::translate_symbolic_fallback(
            &mut a,
            f,
            &ap_ids,
            TranslateOptions::default(),
        )
        .unwrap_or_else(|e| panic!("{text}: {e}"))
        .expect("G F of a guarantee");
        let chosen = match t {
            Some(t) if t.num_states() <= s.num_states() => t,
            _ => gf_guarantee(&mut a, g, &ap_ids, 20_000).unwrap().unwrap(),
        };
        let merged = hint2::automata::symbolic::merge::reduce(chosen);
        assert_eq!(fallback.num_states(), merged.num_states(), "{text}");
        let d = &explicit_dba(&mut a, f, &ap_ids, &text);
        assert!(same_language(&s.to_explicit(), d), "{text}");
        assert!(s.num_states() >= d.num_states(), "{text}: fewer states");
        larger += usize::from(s.num_states() > d.num_states());
        symbolic_lassos_agree(&a, f, &s, &mut rng, k, 4, &text);
        compared += 1;
    }
    assert!(compared > 150, "{compared}");
    eprintln!("{compared} G F ψ, {larger} with more states than the explicit route's");
    let mut a = Arena::new();
    let ps: Vec<Formula> = (0..17).map(|i| a.ap(&format!("a{i}"))).collect();
    let all = a.and(ps[1..].to_vec());
    let fall = a.finally(all);
    let xf = a.next(fall);
    let both = a.and2(ps[0], xf);
    let fb = a.finally(both);
    let f = a.globally(fb);
    let ap_ids: Vec<_> = (0..17u32).map(hint2::ltl::Ap).collect();
    let s = translate_symbolic(&mut a.clone(), f, &ap_ids, TranslateOptions::default())
        .unwrap()
        .expect("G F of a guarantee");
    lassos_agree(
        &a,
        f,
        s.as_ref(),
        (300, 30),
        "G F (a0 & X F (a1 & … & a16))",
        || a0_now_and_then(&mut rng, 3),
    );
}

/// A lasso over a0 … a16 (prefix of up to 3 letters, cycle of up to 5)
/// with a1 … a16 mostly on (fewer than `drops` of them off in a letter)
/// and a0 on in a third of the letters.
fn a0_now_and_then(rng: &mut Rng, drops: u64) -> (Vec<u64>, Vec<u64>) {
    let mut word = |len: u64| -> Vec<u64> {
        (0..rng.below(len))
            .map(|_| {
                let mut l = ((1u64 << 17) - 2) | u64::from(rng.below(3) == 0);
                for _ in 0..rng.below(drops) {
                    l &= !(2 << rng.below(16));
                }
                l
            })
            .collect()
    };
    (word(4), word(6))
}

/// Is `w` a witness that no DBA accepts the language of `f`: `u v^ω`
/// satisfies it and `u (v^k s)^ω` does not, for k = 1, 2, 3?
fn witness_holds(a: &Arena, f: Formula, w: &hint2::automata::dpa::buchi_type::Witness) -> bool {
    eval::holds(a, f, &w.prefix, &w.cycle)
        && (1..=3).all(|k| {
            let mut c: Vec<u64> = (0..k).flat_map(|_| w.cycle.iter().copied()).collect();
            c.extend(&w.spoiler);
            !eval::holds(a, f, &w.prefix, &c)
        })
}

/// The parity route over BDD labels (`symbolic::parity`: determinization
/// over regions of letters, bisimulation, the Büchi-type test): on random
/// formulas over 1–4 propositions the explicit route's verdict; where a
/// DBA exists, the same language, and after merge-and-verify over the
/// labels' atoms (`symbolic::merge`) the same language still, as many
/// states as the explicit merge of the same automaton over every letter
/// and never fewer than the explicit answer; where none does, the same
/// class and a witness the evaluator confirms; past 16 propositions,
/// lassos with both verdicts, and witnesses for a persistence and a
/// reactivity formula.
#[test]
fn symbolic_parity_route_keeps_the_language() {
    use hint2::automata::equiv::same_language;
    use hint2::automata::symbolic::Symbolic;
    use hint2::automata::symbolic::merge;
    use hint2::automata::symbolic::parity::{Outcome, translate as parity};
    use hint2::automata::translate::{Error, translate_symbolic};
    use hint2::ltl::Class;
    let mut rng = Rng(0x9A41_7700_D9A0_0014);
    let (mut dbas, mut refused, mut larger, mut merges) = (0usize, 0usize, 0usize, 0usize);
    let (mut determinized, mut same) = (0usize, 0usize);
    for n in 0..1200 {
        let mut a = Arena::new();
        let k = 1 + n % 4;
        let aps: Vec<Formula> = (0..k).map(|i| a.ap(&format!("p{i}"))).collect();
        let f = if n % 3 == 0 {
            random_operand(&mut a, &mut rng, &aps)
        } else {
            random_formula(&mut a, &mut rng, &aps, 4)
        };
        let text = hint2::ltl::print::readable(&a, f);
        let ap_ids: Vec<_> = (0..k as u32).map(hint2::ltl::Ap).collect();
        let t = translate(&mut a, f, &ap_ids, TranslateOptions::default())
            .unwrap_or_else(|e| panic!("{text}: {e}"));
        let g = normalize(&mut a, f);
        let out = parity(&mut a, g, &ap_ids, 20_000).unwrap_or_else(|e| panic!("{text}: {e:?}"));
        let dpa = match out {
            Outcome::Dba { dba, dpa_states } => {
                let d = t
                    .result
                    .as_ref()
                    .unwrap_or_else(|w| panic!("{text}: {w:?}"));
                let before = dba.to_explicit();
                assert!(same_language(&before, d), "{text}");
                symbolic_lassos_agree(&a, f, &dba, &mut rng, k, 4, &text);
                // Merge-and-verify over the labels' atoms: the explicit
                // merge's answer on the same automaton over every letter.
                let merged = merge::reduce(dba);
                let explicit = hint2::automata::dba::merge::reduce(&before);
                assert!(same_language(&merged.to_explicit(), d), "{text}: merged");
                assert_eq!(merged.num_states(), explicit.num_states(), "{text}: merged");
                merges += usize::from(merged.num_states() < before.num_states());
                assert!(
                    merged.num_states() >= d.num_states(),
                    "{text}: fewer states"
                );
                larger += usize::from(merged.num_states() > d.num_states());
                symbolic_lassos_agree(&a, f, &merged, &mut rng, k, 4, &text);
                dbas += 1;
                dpa_states
            }
            Outcome::NoDba {
                class,
                witness,
                dpa_states,
            } => {
                assert!(t.result.is_err(), "{text}: the explicit route has a DBA");
                assert_eq!(class, t.semantic_class, "{text}");
                assert!(witness_holds(&a, f, &witness), "{text}: {witness:?}");
                refused += 1;
                dpa_states
            }
        };
        if let Some(e) = t.dpa_states {
            determinized += 1;
            same += usize::from(dpa == e);
        }
    }
    assert!(
        dbas > 300 && refused > 30 && determinized > 30 && merges > 30,
        "{dbas} DBAs ({merges} merged), {refused} refusals, {determinized} determinized"
    );
    eprintln!(
        "{dbas} DBAs ({merges} smaller after merging, {larger} larger than the explicit \
         route's), {refused} refusals; \
         of {determinized} the explicit route determinized, {same} with as many parity states"
    );
    // Past 16 propositions.
    let mut a = Arena::new();
    let ps: Vec<Formula> = (0..17).map(|i| a.ap(&format!("a{i}"))).collect();
    let all = a.and(ps[1..].to_vec());
    let ap_ids: Vec<_> = (0..17u32).map(hint2::ltl::Ap).collect();
    let opts = TranslateOptions::default();
    // G (a0 -> F (a1 & X (a1 & … & a16))): its tableau is not deterministic.
    let xall = a.next(all);
    let both = a.and2(ps[1], xall);
    let fb = a.finally(both);
    let r = a.implies(ps[0], fb);
    let f = a.globally(r);
    let s = translate_symbolic(&mut a.clone(), f, &ap_ids, opts)
        .unwrap_or_else(|e| panic!("{e}"))
        .expect("the parity route");
    lassos_agree(
        &a,
        f,
        s.as_ref(),
        (300, 30),
        "G (a0 -> F (a1 & X …))",
        || a0_now_and_then(&mut rng, 2),
    );
    // F G (a1 & … & a16), and its disjunction with G F a0.
    let fg = {
        let g = a.globally(all);
        a.finally(g)
    };
    let gf0 = {
        let f0 = a.finally(ps[0]);
        a.globally(f0)
    };
    let reactive = a.or2(fg, gf0);
    for (f, class) in [(fg, Class::Persistence), (reactive, Class::Reactivity)] {
        let text = hint2::ltl::print::readable(&a, f);
        match translate_symbolic(&mut a.clone(), f, &ap_ids, opts) {
            Err(Error::NoDba { class: c, witness }) => {
                assert_eq!(c, class, "{text}");
                assert!(witness_holds(&a, f, &witness), "{text}: {witness:?}");
            }
            Err(e) => panic!("{text}: {e}"),
            Ok(_) => panic!("{text}: a DBA"),
        }
    }
}

/// `TranslateOptions::wdba_det_max` (Spot's `wdba-det-max`): for a formula
/// that is no syntactic obligation, the minimal WDBA is only a guess, and
/// its powerset is abandoned past that many states more than the tableau.
/// On random such formulas that the default translates by their WDBA, a
/// bound of 0 leaves some of them to the recurrence routes, with the same
/// language; syntactic obligations keep their WDBA whatever the bound.
#[test]
fn wdba_guesses_stop_at_wdba_det_max() {
    use hint2::automata::equiv::same_language;
    use hint2::automata::translate::Route;
    let mut rng = Rng(0x3D8A_0000_0D47_0014);
    let tight = TranslateOptions {
        wdba_det_max: 0,
        ..TranslateOptions::default()
    };
    let (mut guessed, mut moved, mut kept) = (0usize, 0usize, 0usize);
    for n in 0..1500 {
        let mut a = Arena::new();
        let k = 1 + n % 3;
        let aps: Vec<Formula> = (0..k).map(|i| a.ap(&format!("p{i}"))).collect();
        let f = random_formula(&mut a, &mut rng, &aps, 4);
        let text = hint2::ltl::print::readable(&a, f);
        let ap_ids: Vec<_> = (0..k as u32).map(hint2::ltl::Ap).collect();
        let t = translate(&mut a, f, &ap_ids, TranslateOptions::default()).unwrap();
        if t.route != Route::Wdba {
            continue;
        }
        let u = translate(&mut a, f, &ap_ids, tight).unwrap();
        if a.flags(f).obligation {
            assert_eq!(u.route, Route::Wdba, "{text}");
            kept += 1;
            continue;
        }
        guessed += 1;
        if u.route != Route::Wdba {
            moved += 1;
            let (d, e) = (t.result.as_ref().unwrap(), u.result.as_ref().unwrap());
            assert!(same_language(d, e), "{text}");
        } else {
            assert_eq!(
                u.result.as_ref().unwrap(),
                t.result.as_ref().unwrap(),
                "{text}"
            );
        }
    }
    assert!(
        moved > 10 && kept > 100,
        "{moved} of {guessed} guesses moved, {kept} kept"
    );
    eprintln!(
        "{moved} of {guessed} WDBA guesses left to other routes at 0; {kept} obligations kept"
    );
}
