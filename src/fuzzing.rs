//! Bodies of the fuzz targets, shared by `fuzz/` (cargo-fuzz) and the test suite
//! (which replays the seed corpus), so both exercise the same code.

use crate::syntax::ast::EraseSpans;
use crate::syntax::{self, print};

/// Parse arbitrary bytes; render any error. Must never panic.
pub fn parse(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match syntax::parse_spec(text) {
        Ok(spec) => {
            if let Err(diags) = crate::resolve::resolve(&spec, None, text) {
                let _ = crate::diagnostic::render::to_string("fuzz", text, &diags);
            }
        }
        Err(e) => {
            let _ = crate::diagnostic::render::to_string("fuzz", text, &[e.to_diagnostic()]);
        }
    }
}

/// If the bytes parse, printing and parsing again gives the same tree.
pub fn roundtrip(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(mut spec) = syntax::parse_spec(text) else {
        return;
    };
    let printed = print::spec(&spec);
    let mut again = match syntax::parse_spec(&printed) {
        Ok(s) => s,
        Err(e) => {
            panic!("printed spec does not parse: {e:?}\ninput: {text:?}\nprinted: {printed:?}")
        }
    };
    spec.erase_spans();
    again.erase_spans();
    assert_eq!(
        spec, again,
        "round trip changed the tree\ninput: {text:?}\nprinted: {printed:?}"
    );
}

/// If the bytes parse as a formula with at most 4 propositions, the translation
/// (bounded to 500 states per automaton)
/// never panics, and a DBA it returns agrees with the evaluator on lasso words
/// drawn from the input bytes.
pub fn translate(data: &[u8]) {
    use crate::automata::translate::Options;
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(mut r) = crate::compile::front(text, None) else {
        return;
    };
    if r.atoms.len() > 4 {
        return;
    }
    let Ok(t) = crate::compile::automaton(&mut r, Options { max_states: 500 }) else {
        return;
    };
    let k = r.atoms.len();
    let aps = crate::compile::automaton_aps(&mut r);
    // Letters over the automaton's propositions, mapped to the arena's AP bits.
    let to_arena = |l: u64| -> u64 {
        aps.iter()
            .enumerate()
            .filter(|(i, _)| l >> i & 1 == 1)
            .fold(0, |acc, (_, a)| acc | 1 << a.0)
    };
    let mut seed = data.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3)
    });
    let mut next = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    };
    if let Ok(dba) = &t.result {
        for _ in 0..8 {
            let m = (next() % 4) as usize;
            let n = 1 + (next() % 4) as usize;
            let word: Vec<u64> = (0..m + n).map(|_| next() % (1u64 << k)).collect();
            let (u, v) = word.split_at(m);
            let ours = dba.accepts_lasso(u, v).expect("letters of the alphabet");
            let au: Vec<u64> = u.iter().map(|&l| to_arena(l)).collect();
            let av: Vec<u64> = v.iter().map(|&l| to_arena(l)).collect();
            let truth = crate::ltl::eval::holds(&r.arena, r.formula, &au, &av);
            assert_eq!(ours, truth, "DBA of {text:?} on {u:?}·{v:?}^ω");
        }
    }
}
