//! Scratch: dump the intermediate automata of one formula.
use hint2::automata::{hoa, tgba::gastin_oddoux};
use hint2::ltl::normalize::normalize;

fn main() {
    let f = std::env::args().nth(1).unwrap();
    let mut r = hint2::compile::front(&f, None).unwrap();
    let aps = r.arena.aps_of(r.formula);
    let names: Vec<String> = aps
        .iter()
        .map(|&a| r.arena.ap_name(a).to_string())
        .collect();
    let g = normalize(&mut r.arena, r.formula);
    println!("normalized: {}", hint2::ltl::print::readable(&r.arena, g));
    let mut t = gastin_oddoux::translate(&r.arena, g, &aps, 10000).unwrap();
    println!("{}", t.dump(&names));
    t.reduce();
    println!("reduced {}", t.dump(&names));
    let tr =
        hint2::automata::translate::translate(&mut r.arena, r.formula, &aps, Default::default())
            .unwrap();
    println!("class {:?} route {:?}", tr.semantic_class, tr.route);
    match &tr.result {
        Ok(d) => println!("{}", hoa::write(d, None)),
        Err(w) => println!("witness {w:?}"),
    }
}
