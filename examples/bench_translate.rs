//! Scratch: translate every bench formula, printing sizes and times.
use hint2::automata::translate::{TranslateOptions, translate};
use std::time::Instant;

fn main() {
    let text = std::fs::read_to_string("tests/data/bench/formulas.ltl").unwrap();
    let only: Option<usize> = std::env::args().nth(1).and_then(|x| x.parse().ok());
    std::thread::Builder::new()
        .stack_size(
            std::env::var("STACK")
                .ok()
                .and_then(|s| s.parse().ok())
                .unwrap_or(512 << 20),
        )
        .spawn(move || {
            for (k, line) in text.lines().enumerate() {
                if only.is_some_and(|o| o != k + 1) {
                    continue;
                }
                eprint!("{} {} ... ", k + 1, line);
                let t0 = Instant::now();
                let mut r = hint2::compile::front(line, None).unwrap();
                let aps = r.arena.aps_of(r.formula);
                let t = translate(&mut r.arena, r.formula, &aps, TranslateOptions::default());
                let ms = t0.elapsed().as_secs_f64() * 1e3;
                match t {
                    Ok(t) => eprintln!(
                        "{} {:?} states={:?} tgba={} dpa={:?} {ms:.2}ms",
                        t.semantic_class.letter(),
                        t.route,
                        t.result.as_ref().map(|d| d.num_states()).ok(),
                        t.tgba_states,
                        t.dpa_states
                    ),
                    Err(e) => eprintln!("ERROR {e} {ms:.2}ms"),
                }
            }
        })
        .unwrap()
        .join()
        .unwrap();
}
