//! The symbolic route's inner loop on three BDD packages, side by side:
//! hint2's own manager (`hint2_compiler::automata::symbolic::bdd`),
//! `biodivine-lib-bdd` and `oxidd`. The workload is the weak product of
//! `F a0 & … & F a(n−1)` as `symbolic::wdba` builds it: for each of the 2^n
//! tuples (the propositions already seen), the conjunctions of the parts'
//! edge labels (a_i or ¬a_i for a part still waiting, true for a part done),
//! each label put in a hash set (as the powerset's atoms and Moore's
//! signatures are), and the union of a tuple's labels checked to be true
//! (as Moore's per-class unions are). 3^n labels in all.
//!
//! Usage: `cargo run --release -- [N ...]` (default 8 10 12), from
//! `scripts/bdd-crates/`; prints ms per package (minimum of three runs) and
//! the number of distinct labels, which all three must agree on.

use std::collections::HashSet;
use std::time::Instant;

/// The operations the workload needs, per package.
trait Labels {
    type L: Clone + Eq + std::hash::Hash;
    fn t(&mut self) -> Self::L;
    fn lit(&mut self, v: usize, positive: bool) -> Self::L;
    fn and(&mut self, a: &Self::L, b: &Self::L) -> Self::L;
    fn or(&mut self, a: &Self::L, b: &Self::L) -> Self::L;
}

struct Own(hint2_compiler::automata::symbolic::bdd::Manager);

impl Labels for Own {
    type L = hint2_compiler::automata::symbolic::bdd::Bdd;
    fn t(&mut self) -> Self::L {
        hint2_compiler::automata::symbolic::bdd::Bdd::TRUE
    }
    fn lit(&mut self, v: usize, positive: bool) -> Self::L {
        self.0.literal(v as u32, positive)
    }
    fn and(&mut self, a: &Self::L, b: &Self::L) -> Self::L {
        self.0.and(*a, *b)
    }
    fn or(&mut self, a: &Self::L, b: &Self::L) -> Self::L {
        self.0.or(*a, *b)
    }
}

struct Biodivine(biodivine_lib_bdd::BddVariableSet);

impl Labels for Biodivine {
    type L = biodivine_lib_bdd::Bdd;
    fn t(&mut self) -> Self::L {
        self.0.mk_true()
    }
    fn lit(&mut self, v: usize, positive: bool) -> Self::L {
        let var = self.0.variables()[v];
        if positive {
            self.0.mk_var(var)
        } else {
            self.0.mk_not_var(var)
        }
    }
    fn and(&mut self, a: &Self::L, b: &Self::L) -> Self::L {
        a.and(b)
    }
    fn or(&mut self, a: &Self::L, b: &Self::L) -> Self::L {
        a.or(b)
    }
}

struct Oxidd(oxidd::bdd::BDDManagerRef);

impl Labels for Oxidd {
    type L = oxidd::bdd::BDDFunction;
    fn t(&mut self) -> Self::L {
        use oxidd::{BooleanFunction, ManagerRef};
        self.0
            .with_manager_shared(|m| oxidd::bdd::BDDFunction::t(m))
    }
    fn lit(&mut self, v: usize, positive: bool) -> Self::L {
        use oxidd::{BooleanFunction, ManagerRef};
        self.0.with_manager_shared(|m| {
            if positive {
                oxidd::bdd::BDDFunction::var(m, v as u32).expect("memory")
            } else {
                oxidd::bdd::BDDFunction::not_var(m, v as u32).expect("memory")
            }
        })
    }
    fn and(&mut self, a: &Self::L, b: &Self::L) -> Self::L {
        use oxidd::BooleanFunction;
        a.and(b).expect("memory")
    }
    fn or(&mut self, a: &Self::L, b: &Self::L) -> Self::L {
        use oxidd::BooleanFunction;
        a.or(b).expect("memory")
    }
}

/// The workload; returns the number of distinct labels.
fn product<P: Labels>(p: &mut P, n: usize) -> usize {
    let pos: Vec<P::L> = (0..n).map(|i| p.lit(i, true)).collect();
    let neg: Vec<P::L> = (0..n).map(|i| p.lit(i, false)).collect();
    let t = p.t();
    let mut distinct: HashSet<P::L> = HashSet::new();
    for seen in 0..1u64 << n {
        let mut partial = vec![t.clone()];
        for i in 0..n {
            if seen >> i & 1 == 1 {
                continue;
            }
            let mut next = Vec::with_capacity(2 * partial.len());
            for b in &partial {
                next.push(p.and(b, &pos[i]));
                next.push(p.and(b, &neg[i]));
            }
            partial = next;
        }
        let mut union = partial[0].clone();
        for b in &partial[1..] {
            union = p.or(&union, b);
        }
        assert!(union == t, "a tuple's labels cover every letter");
        distinct.extend(partial);
    }
    distinct.len()
}

fn time<P: Labels>(make: impl Fn() -> P, n: usize) -> (f64, usize) {
    let mut best = f64::INFINITY;
    let mut count = 0;
    for _ in 0..3 {
        let mut p = make();
        let start = Instant::now();
        count = product(&mut p, n);
        best = best.min(start.elapsed().as_secs_f64() * 1000.0);
    }
    (best, count)
}

fn main() {
    let sizes: Vec<usize> = std::env::args()
        .skip(1)
        .map(|a| a.parse().expect("sizes are numbers"))
        .collect();
    let sizes = if sizes.is_empty() {
        vec![8, 10, 12]
    } else {
        sizes
    };
    println!("| n | labels | hint2 ms | biodivine-lib-bdd ms | oxidd ms |");
    println!("|---:|---:|---:|---:|---:|");
    for n in sizes {
        let (own, a) = time(
            || Own(hint2_compiler::automata::symbolic::bdd::Manager::new(n)),
            n,
        );
        let (bio, b) = time(
            || Biodivine(biodivine_lib_bdd::BddVariableSet::new_anonymous(n as u16)),
            n,
        );
        let (ox, c) = time(
            || {
                use oxidd::{Manager, ManagerRef};
                let m = oxidd::bdd::new_manager(1 << 24, 1 << 22, 1);
                m.with_manager_exclusive(|m| {
                    m.add_vars(n as u32);
                });
                Oxidd(m)
            },
            n,
        );
        assert!(a == b && b == c, "distinct labels: {a} {b} {c}");
        println!("| {n} | {a} | {own:.1} | {bio:.1} | {ox:.1} |");
    }
}
