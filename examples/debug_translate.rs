//! Scratch: dump the intermediate automata of one formula, and check each
//! against the evaluator on a lasso given as "prefix;cycle" letter numbers.
use hint2::automata::hoa;
use hint2::automata::tgba::couvreur;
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
    let mut t = couvreur::translate(&mut r.arena, g, &aps, 10000).unwrap();
    println!("{}", t.dump(&names));
    t.reduce();
    t.simulation_reduce();
    println!("simulated {}", t.dump(&names));
    if let Some(w) = std::env::args().nth(2) {
        let (p, c) = w.split_once(';').unwrap();
        let parse = |s: &str| -> Vec<u64> {
            s.split(',')
                .filter(|x| !x.is_empty())
                .map(|x| x.parse().unwrap())
                .collect()
        };
        let (p, c) = (parse(p), parse(c));
        println!(
            "evaluator: {}",
            hint2::ltl::eval::holds(&r.arena, r.formula, &p, &c)
        );
        let mut raw = couvreur::translate(&mut r.arena, g, &aps, 10000).unwrap();
        println!("fm tgba: {}", raw.accepts_lasso(&p, &c));
        raw.reduce();
        println!("reduced: {}", raw.accepts_lasso(&p, &c));
        raw.simulation_reduce();
        println!("simulated: {}", raw.accepts_lasso(&p, &c));
        let mut tba = raw.degeneralize();
        println!("degen: {}", tba.accepts_lasso(&p, &c));
        tba.reduce();
        tba.simulation_reduce();
        println!("tba reduced: {}", tba.accepts_lasso(&p, &c));
        let dpa = hint2::automata::dpa::determinize::determinize(&tba, 100000).unwrap();
        println!("dpa: {}", dpa.accepts_lasso(&p, &c));
        let dpa = dpa.reduce();
        println!("dpa reduced: {}", dpa.accepts_lasso(&p, &c));
    }
    let tr =
        hint2::automata::translate::translate(&mut r.arena, r.formula, &aps, Default::default())
            .unwrap();
    println!("class {:?} route {:?}", tr.semantic_class, tr.route);
    match &tr.result {
        Ok(d) => println!("{}", hoa::write(d, None)),
        Err(w) => println!("witness {w:?}"),
    }
}
