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
