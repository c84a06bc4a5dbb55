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
