//! Scratch: time the stages of one translation.
use hint2::automata::tgba::couvreur;
use hint2::ltl::normalize::normalize;
use std::time::Instant;

fn main() {
    let f = std::env::args().nth(1).unwrap();
    let mut r = hint2::compile::front(&f, None).unwrap();
    let aps = r.arena.aps_of(r.formula);
    let names: Vec<String> = aps
        .iter()
        .map(|&a| r.arena.ap_name(a).to_string())
        .collect();
    let t = Instant::now();
    let g = normalize(&mut r.arena, r.formula);
    eprintln!("normalize {:?}", t.elapsed());
    let t = Instant::now();
    let mut tg = couvreur::translate(&mut r.arena, g, &aps, 100000).unwrap();
    eprintln!("tableau {:?} ({} states)", t.elapsed(), tg.num_states());
    let t = Instant::now();
    tg.reduce();
    eprintln!("reduce {:?} ({} states)", t.elapsed(), tg.num_states());
    let t = Instant::now();
    tg.bisimulation_reduce();
    eprintln!(
        "bisimulation {:?} ({} states)",
        t.elapsed(),
        tg.num_states()
    );
    let t = Instant::now();
    tg.simulation_reduce();
    eprintln!("simulation {:?} ({} states)", t.elapsed(), tg.num_states());
    let t = Instant::now();
    let w = hint2::automata::dba::wdba::minimal_wdba(&tg, names, 100000).unwrap();
    eprintln!("wdba {:?} ({} states)", t.elapsed(), w.num_states());
    let t = Instant::now();
    let _ =
        hint2::automata::translate::translate(&mut r.arena, r.formula, &aps, Default::default());
    eprintln!("whole translate {:?}", t.elapsed());
}
