//! Scratch: translate many random formulas; report slow ones and limits hit.
use hint2::automata::translate::{TranslateOptions, translate};
use hint2::ltl::{Arena, Formula};
use std::time::Instant;

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
}

fn random(a: &mut Arena, r: &mut Rng, aps: &[Formula], d: u32) -> Formula {
    if d == 0 || r.below(6) == 0 {
        return aps[r.below(aps.len() as u64) as usize];
    }
    match r.below(12) {
        0 => {
            let x = random(a, r, aps, d - 1);
            a.not(x)
        }
        1 => {
            let x = random(a, r, aps, d - 1);
            a.next(x)
        }
        2 | 3 => {
            let x = random(a, r, aps, d - 1);
            a.finally(x)
        }
        4 | 5 => {
            let x = random(a, r, aps, d - 1);
            a.globally(x)
        }
        k => {
            let x = random(a, r, aps, d - 1);
            let y = random(a, r, aps, d - 1);
            match k {
                6 | 7 => a.and2(x, y),
                8 | 9 => a.or2(x, y),
                10 => a.until(x, y),
                _ => a.release(x, y),
            }
        }
    }
}

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(2000);
    let k: usize = std::env::args()
        .nth(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(4);
    let mut r = Rng(12345);
    let mut times = Vec::new();
    let mut errs = 0;
    let mut slow = Vec::new();
    for _ in 0..n {
        let mut a = Arena::new();
        let aps: Vec<Formula> = (0..k).map(|i| a.ap(&format!("p{i}"))).collect();
        let f = random(&mut a, &mut r, &aps, 5);
        let ids = a.aps_of(f);
        let t0 = Instant::now();
        let res = translate(
            &mut a,
            f,
            &ids,
            TranslateOptions {
                max_states: 20000,
                ..Default::default()
            },
        );
        let ms = t0.elapsed().as_secs_f64() * 1e3;
        if res.is_err() {
            errs += 1;
        }
        if ms > 100.0 {
            slow.push((
                ms,
                hint2::ltl::print::readable(&a, f),
                res.map(|t| t.result.map(|d| d.num_states()).ok()).ok(),
            ));
        }
        times.push(ms);
    }
    times.sort_by(f64::total_cmp);
    println!(
        "n={n} median {:.3} p99 {:.2} max {:.1} ms, limit errors {errs}",
        times[n / 2],
        times[n * 99 / 100],
        times[n - 1]
    );
    slow.sort_by(|a, b| b.0.total_cmp(&a.0));
    for s in slow.iter().take(8) {
        println!("{:.0} ms {} -> {:?}", s.0, s.1, s.2);
    }
}
