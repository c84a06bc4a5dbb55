//! The translation against its oracles: Spot's reference automata (language
//! equivalence through a product), the refusal of every P/T formula, and the
//! lasso evaluator on random formulas and words.

use hint2::automata::equiv;
use hint2::automata::hoa;
use hint2::automata::translate::{TranslateOptions, translate};
use hint2::compile;
use hint2::ltl::Class;

use crate::common::{Rng, bench_rows, data};

fn class_letter(c: Class) -> String {
    c.letter().to_string()
}

#[test]

fn bench_formulas_match_spot() {
    let rows = bench_rows();
    let mut failures = Vec::new();
    let mut checked = 0;
    let mut sizes: Vec<(usize, usize, usize)> = Vec::new();
    for row in &rows {
        let mut r = compile::front(&row.formula, None).expect("parses");
        let aps = r.arena.aps_of(r.formula);
        let t = match translate(&mut r.arena, r.formula, &aps, TranslateOptions::default()) {
            Ok(t) => t,
            Err(e) => {
                failures.push(format!("{} {}: {e}", row.index, row.formula));
                continue;
            }
        };
        if class_letter(t.semantic_class) != row.sem_class {
            failures.push(format!(
                "{} {}: class {} vs Spot {}",
                row.index,
                row.formula,
                class_letter(t.semantic_class),
                row.sem_class
            ));
        }
        let text = std::fs::read_to_string(data(&format!("bench/hoa/{}.hoa", row.index))).unwrap();
        let reference = hoa::read(&text).unwrap();
        match (&t.result, row.ref_deterministic) {
            (Ok(dba), true) => {
                checked += 1;
                let complete = text.contains(" complete");
                sizes.push((
                    row.index,
                    dba.num_states(),
                    row.ref_states + usize::from(!complete),
                ));
                if let Some(cex) = equiv::compare(dba, &reference) {
                    failures.push(format!(
                        "{} {}: differs from Spot: {cex:?}",
                        row.index, row.formula
                    ));
                }
            }
            (Err(_), true) => failures.push(format!(
                "{} {}: refused but Spot has a DBA",
                row.index, row.formula
            )),
            (Ok(_), false) => failures.push(format!(
                "{} {}: DBA but Spot has none",
                row.index, row.formula
            )),
            (Err(_), false) => {}
        }
    }
    let le = sizes.iter().filter(|(_, o, r)| o <= r).count();
    let worst = sizes
        .iter()
        .map(|(_, o, r)| *o as f64 / *r as f64)
        .fold(0.0, f64::max);
    let larger: Vec<String> = sizes
        .iter()
        .filter(|(_, o, r)| o > r)
        .map(|(i, o, r)| format!("#{i}: {o} > {r}"))
        .collect();
    eprintln!(
        "sizes: {le}/{} at most Spot's (complete), worst ratio {worst:.2}; larger: {}",
        sizes.len(),
        larger.join(", ")
    );
    assert!(
        failures.is_empty(),
        "{} failures ({checked} compared):\n{}",
        failures.len(),
        failures.join("\n")
    );
}

#[test]
fn classic_stutter_invariance_matches_spot() {
    use hint2::automata::stutter;
    let mut failures = Vec::new();
    let mut checked = 0;
    for row in bench_rows().iter().filter(|r| r.ref_deterministic) {
        let mut r = compile::front(&row.formula, None).unwrap();
        let t = compile::automaton(&mut r, TranslateOptions::default()).unwrap();
        let dba = t.result.unwrap();
        let ours = stutter::classic(&dba);
        checked += 1;
        // The compiler skips the check for formulas without X (Peled & Wilke):
        // Spot agrees that every one of them is stutter-invariant.
        if !hint2::ltl::has_next(&r.arena, r.formula) && !row.stutter_invariant {
            failures.push(format!(
                "{} {}: X-free but not stutter-invariant for Spot",
                row.index, row.formula
            ));
        }
        if ours.is_ok() != row.stutter_invariant {
            failures.push(format!(
                "{} {}: ours {:?}, Spot {}",
                row.index, row.formula, ours, row.stutter_invariant
            ));
        }
        if let Err(w) = ours {
            // The witness is not in the language (it only stutters to a word that is).
            assert_eq!(
                dba.accepts_lasso(&w.prefix, &w.cycle),
                Some(false),
                "{}",
                row.formula
            );
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {checked}:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

/// A conjunction of independent parts is translated part by part (Spot's
/// `ltl-split`): the same language, class and size as the general route,
/// which builds the whole formula's tableau; for obligations the very same
/// automaton (the minimal WDBA is unique); and the split is taken only when
/// its conditions hold.
#[test]
fn split_conjunctions_match_the_general_route() {
    use hint2::automata::translate::Route;
    // (formula, route of the split, or None where no split is expected)
    let cases = [
        ("G F a & G F b", Some(Route::Composition)),
        ("G F a & G F b & G F c & G F d", Some(Route::Composition)),
        ("G F a & G b", Some(Route::Composition)),
        ("G F a & F b", Some(Route::Composition)),
        (
            "G F (a & X b) & G F c & G (d -> X e)",
            Some(Route::Composition),
        ),
        ("F a & F b", Some(Route::Wdba)),
        ("F a & F b & F c & F d & F e", Some(Route::Wdba)),
        ("F a & G b", Some(Route::Wdba)),
        ("G (a -> X b) & F (c & X d) & (e U f)", Some(Route::Wdba)),
        // `G (ψ1 & ψ2)` read as `G ψ1 & G ψ2`.
        ("G ((p0 -> F p1) & (p2 -> F p3))", Some(Route::Composition)),
        ("G ((a -> X b) & (b -> X !a)) & F c", Some(Route::Wdba)),
        // Obligations sharing propositions: the product of the parts' WDBAs.
        ("F (a & x) & F (b & x) & F (c & x)", Some(Route::Wdba)),
        ("G (a -> X b) & F (b & c) & (a U c)", Some(Route::Wdba)),
        ("F a & G !a", Some(Route::Wdba)),          // empty
        ("G a & F !a & F b", Some(Route::Wdba)),    // empty
        ("F (a & X !a) & G (a | b) & F G b", None), // a persistence part
        ("G F a & F G b", None),                    // a persistence part: refused, with a witness
        // Recurrence sharing propositions: the generalized product, or the
        // minimal WDBA where the product turns out to be an obligation.
        // (past SHARED_RECURRENCE_GENERAL_APS propositions; up to it, the
        // general route).
        ("G F (a & b) & G F (a & !b)", None),
        (
            "G F (a & x) & G F (b & x) & G F (c & x) & G F (d & x) & G F (e & x) & G F (f & x) & G F (g & x) & G F (h & x)",
            Some(Route::Composition),
        ),
        (
            "G F (a & b & c & d & e & f & g & h) & G F (a & x) & G (x -> X !x)",
            Some(Route::Composition),
        ),
        (
            "G F (a & b & c & d & e & f & g & h & i) & G !a",
            Some(Route::Wdba),
        ), // empty
        (
            "G F (a & b & c & d & e & f & g & h & i) & G a",
            Some(Route::Composition),
        ),
        // G b & G !a: safety, though one part is a recurrence.
        (
            "(G F (a & c & d & e & f & g & h & i) | G b) & G !a",
            Some(Route::Wdba),
        ),
        ("G F a & F G !a & G b", None), // a persistence part
        ("G F a & false", None),
    ];
    for (f, split) in cases {
        let (a, b) = (split_route(f, true), split_route(f, false));
        assert_eq!(a.semantic_class, b.semantic_class, "{f}: class");
        match split {
            Some(route) => assert_eq!(a.route, route, "{f}: route"),
            None => assert_eq!(a.route, b.route, "{f}: split, though it should not be"),
        }
        match (&a.result, &b.result) {
            (Ok(x), Ok(y)) => {
                assert!(equiv::same_language(x, y), "{f}: languages differ");
                assert!(
                    x.num_states() <= y.num_states(),
                    "{f}: {} states split, {} not",
                    x.num_states(),
                    y.num_states()
                );
                if a.route == Route::Wdba {
                    assert_eq!(x, y, "{f}: minimal WDBAs differ");
                }
            }
            (Err(_), Err(_)) => {}
            _ => panic!("{f}: one route refuses, the other does not"),
        }
    }
}

/// The translation of `f` with or without the split of conjunctions.
fn split_route(f: &str, split: bool) -> hint2::automata::translate::Translation {
    let mut r = compile::front(f, None).expect("parses");
    let aps = r.arena.aps_of(r.formula);
    let opts = TranslateOptions {
        split,
        ..Default::default()
    };
    translate(&mut r.arena, r.formula, &aps, opts).expect("translates")
}

/// A literal or a small Boolean combination over `aps`.
fn random_literal(rng: &mut Rng, aps: &[&str]) -> String {
    let n = aps.len() as u64;
    let p = aps[rng.below(n) as usize];
    match rng.below(4) {
        0 => format!("!{p}"),
        1 => format!("({p} & {})", aps[rng.below(n) as usize]),
        2 => format!("({p} | !{})", aps[rng.below(n) as usize]),
        _ => p.to_string(),
    }
}

/// Random conjunctions whose parts share propositions, drawn from safety,
/// guarantee and obligation shapes over three propositions, then from
/// recurrence shapes too over nine: the split route (the product of the
/// parts' DBAs) and the general one (the whole formula's tableau) give the
/// same class, and the same minimal WDBA for obligations; for recurrence the
/// same language.
#[test]
fn split_parts_sharing_propositions_match_the_general_route() {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let mut split_taken = 0;
    for round in 0..300 {
        // Obligations only over three propositions in the first half,
        // recurrence parts too after, over nine (past
        // SHARED_RECURRENCE_GENERAL_APS, so that they are split).
        let recurrence = round >= 150;
        let aps: &[&str] = if recurrence {
            &["a", "b", "c", "d", "e", "f", "g", "h", "i"]
        } else {
            &["a", "b", "c"]
        };
        let s = &mut rng;
        let parts: Vec<String> = (0..2 + s.below(2))
            .map(|_| {
                let (x, y) = (random_literal(s, aps), random_literal(s, aps));
                match s.below(if recurrence { 10 } else { 6 }) {
                    0 => format!("F {x}"),
                    1 => format!("G {x}"),
                    2 => format!("G ({x} -> X {y})"),
                    3 => format!("({x} U {y})"),
                    4 => format!("F ({x} & X {y})"),
                    5 => format!("(G {x} | F {y})"),
                    6 => format!("G F {x}"),
                    7 => format!("G ({x} -> F {y})"),
                    8 => format!("(G F {x} | G {y})"),
                    _ => format!("G F ({x} & X {y})"),
                }
            })
            .collect();
        let mut f = parts.join(" & ");
        if recurrence {
            // A part over all nine propositions, so that the formula has more
            // than SHARED_RECURRENCE_GENERAL_APS.
            let all = "(a & b & c & d & e & f & g & h & i)";
            let x = random_literal(s, aps);
            f += &match s.below(4) {
                0 => format!(" & G F {all}"),
                1 => format!(" & (G F {all} | G {x})"),
                2 => format!(" & F {all}"),
                _ => format!(" & G ({x} | {all})"),
            };
        }
        let (a, b) = (split_route(&f, true), split_route(&f, false));
        assert_eq!(a.semantic_class, b.semantic_class, "{f}: class");
        match (&a.result, &b.result) {
            // The product may have more states than the general route's best
            // candidate (SHARED_RECURRENCE_GENERAL_APS).
            (Ok(x), Ok(y)) if a.semantic_class == Class::Recurrence => {
                assert!(equiv::same_language(x, y), "{f}: languages differ");
            }
            _ => {
                assert_eq!(a.route, b.route, "{f}: route");
                assert_eq!(a.result, b.result, "{f}: automata differ");
            }
        }
        split_taken += usize::from(a.tgba_states != b.tgba_states);
    }
    // The generator must exercise the split: most formulas take it (the
    // parts' tableaux, summed, differ in size from the whole one's).
    assert!(split_taken > 100, "the split was taken {split_taken} times");
}

/// Every syntactic obligation of the bench, and the growth families, give
/// the same HOA text through the symbolic route (BDD labels) as through the
/// explicit one: the minimal WDBA is unique and both number it alike.
#[test]
fn symbolic_and_explicit_routes_agree() {
    use hint2::automata::translate::translate_symbolic;
    let mut formulas: Vec<String> = bench_rows().into_iter().map(|r| r.formula).collect();
    for n in [1usize, 3, 6] {
        let names: Vec<String> = (0..n).map(|i| format!("a{i}")).collect();
        let mut chain = names[n - 1].clone();
        for a in names[..n - 1].iter().rev() {
            chain = format!("{a} & X F({chain})");
        }
        formulas.push(format!("F({chain})"));
        formulas.push(
            names
                .iter()
                .map(|a| format!("F {a}"))
                .collect::<Vec<_>>()
                .join(" & "),
        );
        formulas.push(
            names
                .iter()
                .map(|a| format!("F ({a} & x)"))
                .collect::<Vec<_>>()
                .join(" & "),
        );
    }
    let mut compared = 0;
    for text in &formulas {
        let mut r = compile::front(text, None).expect("parses");
        let aps = r.arena.aps_of(r.formula);
        let mut arena = r.arena.clone();
        let Some(mut s) =
            translate_symbolic(&mut arena, r.formula, &aps, TranslateOptions::default())
                .unwrap_or_else(|e| panic!("{text}: {e}"))
        else {
            continue;
        };
        let t = translate(&mut r.arena, r.formula, &aps, TranslateOptions::default())
            .unwrap_or_else(|e| panic!("{text}: {e}"));
        let d = t.result.as_ref().expect("an obligation has a DBA");
        assert_eq!(
            hoa::write_symbolic(s.as_mut(), None),
            hoa::write(d, None),
            "{text}"
        );
        compared += 1;
    }
    assert!(compared >= 60, "only {compared} obligations");
}
