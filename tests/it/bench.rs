//! The shared bench formulas (Spot's output): every line parses in both its
//! printed and its fully parenthesized form, both give the same normalized
//! formula, and the syntactic class and flags equal Spot's.

use crate::common::{bench_rows, data};
use hint2::compile;
use hint2::ltl::print;

fn lines(name: &str) -> Vec<String> {
    std::fs::read_to_string(data(name))
        .expect("bench file")
        .lines()
        .map(str::to_string)
        .collect()
}

#[test]
fn every_bench_formula_parses_in_both_forms_to_the_same_formula() {
    let plain = lines("bench/formulas.ltl");
    let paren = lines("bench/formulas.paren.ltl");
    assert_eq!(plain.len(), 241);
    assert_eq!(plain.len(), paren.len());
    let mut failures = Vec::new();
    for (k, (a, b)) in plain.iter().zip(&paren).enumerate() {
        match (compile::front(a, None), compile::front(b, None)) {
            (Ok(ra), Ok(rb)) => {
                let (pa, pb) = (
                    print::parenthesized(&ra.arena, ra.formula),
                    print::parenthesized(&rb.arena, rb.formula),
                );
                if pa != pb {
                    failures.push(format!("line {}: {pa}  vs  {pb}", k + 1));
                }
            }
            (ra, rb) => failures.push(format!(
                "line {}: parse failed: {:?} / {:?}",
                k + 1,
                ra.err().map(|d| d[0].message.clone()),
                rb.err().map(|d| d[0].message.clone())
            )),
        }
    }
    assert!(
        failures.is_empty(),
        "{} failures:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

#[test]
fn syntactic_class_and_flags_match_spot_on_all_rows() {
    let rows = bench_rows();
    assert_eq!(rows.len(), 241);
    let mut failures = Vec::new();
    for row in &rows {
        for text in [&row.formula, &row.formula_paren] {
            let r = compile::front(text, None).expect("parses");
            let flags = r.arena.flags(r.formula);
            let (class, letters) = (flags.class().letter().to_string(), flags.letters());
            if class != row.synt_class || letters != row.synt_flags {
                failures.push(format!(
                    "row {} ({}): {text}: got {class}/{letters}, Spot {}/{}",
                    row.index, row.origin, row.synt_class, row.synt_flags
                ));
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} failures:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

#[test]
fn printed_formulas_parse_back_to_themselves() {
    // The Spot printers (parenthesized and readable) are read back by our parser
    // as the same formula, on every bench formula.
    for line in lines("bench/formulas.ltl") {
        let r = compile::front(&line, None).unwrap();
        let paren = print::parenthesized(&r.arena, r.formula);
        for text in [paren.clone(), print::readable(&r.arena, r.formula)] {
            let again = compile::front(&text, None).unwrap();
            assert_eq!(
                print::parenthesized(&again.arena, again.formula),
                paren,
                "{line} -> {text}"
            );
        }
    }
}
