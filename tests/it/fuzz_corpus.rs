//! Replays the fuzz targets (`hint2::fuzzing`) over the seed corpus: the shipped
//! specs, the bench formulas, and every prefix of each (truncated inputs are the
//! commonest malformed ones).

use crate::common::{data, spec_files};

fn corpus() -> Vec<String> {
    let mut out: Vec<String> = spec_files()
        .into_iter()
        .map(|(p, _)| std::fs::read_to_string(p).unwrap())
        .collect();
    for f in ["bench/formulas.ltl", "bench/formulas.paren.ltl"] {
        out.extend(
            std::fs::read_to_string(data(f))
                .unwrap()
                .lines()
                .map(str::to_string),
        );
    }
    out
}

#[test]
fn fuzz_targets_hold_on_the_corpus_and_its_prefixes() {
    let mut runs = 0;
    for text in corpus() {
        let cuts: Vec<usize> = (0..=text.len())
            .filter(|&k| text.is_char_boundary(k))
            .collect();
        for k in cuts {
            let prefix = &text.as_bytes()[..k];
            hint2::fuzzing::parse(prefix);
            hint2::fuzzing::roundtrip(prefix);
            runs += 1;
        }
    }
    assert!(runs > 10_000, "{runs}");
}

#[test]
fn translate_target_holds_on_the_corpus() {
    for text in corpus() {
        hint2::fuzzing::translate(text.as_bytes());
    }
}
