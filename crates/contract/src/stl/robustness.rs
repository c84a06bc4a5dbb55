//! STL robustness on finite traces (Donzé & Maler, FORMATS 2010), with RTAMT's
//! discrete-time offline conventions, a smooth variant, and analytic gradients
//! with respect to the trace.
//!
//! Conventions (RTAMT 0.4.10, checked in `tests/it/robustness.rs`): an atom's
//! robustness is its margin (`b − a` for `a < b`); `!` negates; `&`/`|` are
//! min/max; `a -> b` is `max(−a, b)`; `a <-> b` is `−|a − b|`; `xor` is `|a − b|` (two
//! equal infinities: `<->` is +∞ and `xor` −∞, where RTAMT gives NaN);
//! `X f` at the last step is +∞ (weak next); `F[a,b]` is the max over the window
//! `[t+a, t+b]` cut at the trace's end (−∞ if empty), `G[a,b]` the min (+∞ if
//! empty); `f U[a,b] g` is the max over t' in the window of
//! `min(g(t'), min_{t ≤ t'' < t'} f(t''))`; unbounded operators use the window
//! `[t, end]`. `W`, `R`, `M` are derived: `f W g = f U g | G f`,
//! `f R g = !(!f U !g)`, `f M g = !(!f W !g)`. A label has robustness +1 when it
//! holds and −1 when not.
//!
//! The smooth variant replaces min/max by `τ·log Σ exp(x/τ)` (and its negation),
//! as STLCG does, so that gradients flow to every element. Gradients are
//! reverse-mode: values per subformula and step forward, adjoints backward; the
//! exact variant's gradient is the subgradient through the first extreme.
//!
//! Cost: O(|φ| · n · w) for n steps and windows of w steps (`U` is O(n · w²)).

use serde::{Deserialize, Serialize};

use super::program::Program;

/// An STL formula over low-level atoms (indices into a table of margin
/// programs) and high-level labels (indices into the label vector).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Stl {
    True,
    False,
    Atom(u32),
    Label(u32),
    Not(Box<Stl>),
    And(Vec<Stl>),
    Or(Vec<Stl>),
    Implies(Box<Stl>, Box<Stl>),
    Iff(Box<Stl>, Box<Stl>),
    Xor(Box<Stl>, Box<Stl>),
    Next(Box<Stl>),
    /// `F[lo, hi]` (`hi = None`: to the end).
    Eventually(u32, Option<u32>, Box<Stl>),
    /// `G[lo, hi]`.
    Always(u32, Option<u32>, Box<Stl>),
    /// `lhs U[lo, hi] rhs`.
    Until(u32, Option<u32>, Box<Stl>, Box<Stl>),
    WeakUntil(Box<Stl>, Box<Stl>),
    Release(Box<Stl>, Box<Stl>),
    StrongRelease(Box<Stl>, Box<Stl>),
}

/// A finite trace: the state at each step, and optionally the label set (bit i
/// = label i) at each step.
pub struct Trace<'a> {
    pub states: &'a [Vec<f64>],
    pub labels: Option<&'a [u64]>,
}

/// Exact min/max, or log-sum-exp with a temperature.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Semantics {
    Exact,
    Smooth { temperature: f64 },
}

/// One node of the flattened formula.
#[derive(Clone, Debug)]
enum Op {
    Const(f64),
    Atom(u32),
    Label(u32),
    Neg(usize),
    Min(Vec<usize>),
    Max(Vec<usize>),
    Implies(usize, usize),
    Iff(usize, usize),
    Xor(usize, usize),
    Next(usize),
    WinMax(u32, Option<u32>, usize),
    WinMin(u32, Option<u32>, usize),
    Until(u32, Option<u32>, usize, usize),
}

/// A formula compiled to nodes in post-order (children before parents; the
/// last node is the root).
struct Net {
    ops: Vec<Op>,
}

fn build(f: &Stl, ops: &mut Vec<Op>) -> usize {
    let op = match f {
        Stl::True => Op::Const(f64::INFINITY),
        Stl::False => Op::Const(f64::NEG_INFINITY),
        Stl::Atom(i) => Op::Atom(*i),
        Stl::Label(i) => Op::Label(*i),
        Stl::Not(x) => Op::Neg(build(x, ops)),
        Stl::And(xs) => Op::Min(xs.iter().map(|x| build(x, ops)).collect()),
        Stl::Or(xs) => Op::Max(xs.iter().map(|x| build(x, ops)).collect()),
        Stl::Implies(a, b) => Op::Implies(build(a, ops), build(b, ops)),
        Stl::Iff(a, b) => Op::Iff(build(a, ops), build(b, ops)),
        Stl::Xor(a, b) => Op::Xor(build(a, ops), build(b, ops)),
        Stl::Next(x) => Op::Next(build(x, ops)),
        Stl::Eventually(lo, hi, x) => Op::WinMax(*lo, *hi, build(x, ops)),
        Stl::Always(lo, hi, x) => Op::WinMin(*lo, *hi, build(x, ops)),
        Stl::Until(lo, hi, a, b) => Op::Until(*lo, *hi, build(a, ops), build(b, ops)),
        Stl::WeakUntil(a, b) => {
            let (x, y) = (build(a, ops), build(b, ops));
            ops.push(Op::Until(0, None, x, y));
            let u = ops.len() - 1;
            ops.push(Op::WinMin(0, None, x));
            let g = ops.len() - 1;
            Op::Max(vec![u, g])
        }
        Stl::Release(a, b) => {
            // !( !a U !b )
            let (x, y) = (build(a, ops), build(b, ops));
            ops.push(Op::Neg(x));
            let nx = ops.len() - 1;
            ops.push(Op::Neg(y));
            let ny = ops.len() - 1;
            ops.push(Op::Until(0, None, nx, ny));
            Op::Neg(ops.len() - 1)
        }
        Stl::StrongRelease(a, b) => {
            // !( !a W !b ) = !( (!a U !b) | G !a )
            let (x, y) = (build(a, ops), build(b, ops));
            ops.push(Op::Neg(x));
            let nx = ops.len() - 1;
            ops.push(Op::Neg(y));
            let ny = ops.len() - 1;
            ops.push(Op::Until(0, None, nx, ny));
            let u = ops.len() - 1;
            ops.push(Op::WinMin(0, None, nx));
            let g = ops.len() - 1;
            ops.push(Op::Max(vec![u, g]));
            Op::Neg(ops.len() - 1)
        }
    };
    ops.push(op);
    ops.len() - 1
}

/// The window of steps [t + lo, t + hi] cut at `n`.
fn window(t: usize, lo: u32, hi: Option<u32>, n: usize) -> std::ops::Range<usize> {
    let start = t.saturating_add(lo as usize).min(n);
    let end = match hi {
        Some(h) => t.saturating_add(h as usize).saturating_add(1).min(n),
        None => n,
    };
    start..end.max(start)
}

/// `|a − b|`, with equal infinities at distance −∞ (so that `iff` of two
/// trivially true operands is +∞ and `xor` −∞, where RTAMT yields NaN).
fn distance(a: f64, b: f64) -> f64 {
    if a.is_infinite() && a == b {
        f64::NEG_INFINITY
    } else {
        (a - b).abs()
    }
}

/// max (or, with `min`, minimum) of `xs` and the weight of each element in
/// it: one-hot on the first extreme (exact) or the softmax weights (smooth).
pub fn extreme(xs: &[f64], min: bool, sem: Semantics) -> (f64, Vec<f64>) {
    let mut w = vec![0.0; xs.len()];
    if xs.is_empty() {
        return (
            if min {
                f64::INFINITY
            } else {
                f64::NEG_INFINITY
            },
            w,
        );
    }
    let sign = if min { -1.0 } else { 1.0 };
    let ys: Vec<f64> = xs.iter().map(|x| sign * x).collect();
    let (mut best, mut k) = (ys[0], 0);
    for (i, &y) in ys.iter().enumerate() {
        if y > best {
            best = y;
            k = i;
        }
    }
    match sem {
        Semantics::Smooth { temperature } if best.is_finite() && temperature > 0.0 => {
            let es: Vec<f64> = ys
                .iter()
                .map(|&y| ((y - best) / temperature).exp())
                .collect();
            let z: f64 = es.iter().sum();
            for (wi, e) in w.iter_mut().zip(&es) {
                *wi = e / z;
            }
            (sign * (best + temperature * z.ln()), w)
        }
        _ => {
            w[k] = 1.0;
            (sign * best, w)
        }
    }
}

impl Net {
    fn new(f: &Stl) -> Net {
        let mut ops = Vec::new();
        build(f, &mut ops);
        Net { ops }
    }

    /// Values of every node at every step.
    fn forward(&self, atoms: &[Program], tr: &Trace<'_>, sem: Semantics) -> Vec<Vec<f64>> {
        let n = tr.states.len();
        let mut val: Vec<Vec<f64>> = Vec::with_capacity(self.ops.len());
        for op in &self.ops {
            let v: Vec<f64> = match op {
                Op::Const(c) => vec![*c; n],
                Op::Atom(i) => tr
                    .states
                    .iter()
                    .map(|s| atoms.get(*i as usize).map_or(f64::NAN, |p| p.eval(s)))
                    .collect(),
                Op::Label(i) => (0..n)
                    .map(|t| match tr.labels {
                        Some(l) if l[t] >> i & 1 == 1 => 1.0,
                        _ => -1.0,
                    })
                    .collect(),
                Op::Neg(x) => val[*x].iter().map(|v| -v).collect(),
                Op::Min(xs) | Op::Max(xs) => {
                    let min = matches!(op, Op::Min(_));
                    (0..n)
                        .map(|t| {
                            extreme(&xs.iter().map(|&x| val[x][t]).collect::<Vec<_>>(), min, sem).0
                        })
                        .collect()
                }
                Op::Implies(a, b) => (0..n)
                    .map(|t| extreme(&[-val[*a][t], val[*b][t]], false, sem).0)
                    .collect(),
                Op::Iff(a, b) => (0..n).map(|t| -distance(val[*a][t], val[*b][t])).collect(),
                Op::Xor(a, b) => (0..n).map(|t| distance(val[*a][t], val[*b][t])).collect(),
                Op::Next(x) => (0..n)
                    .map(|t| {
                        if t + 1 < n {
                            val[*x][t + 1]
                        } else {
                            f64::INFINITY
                        }
                    })
                    .collect(),
                Op::WinMax(lo, hi, x) | Op::WinMin(lo, hi, x) => {
                    let min = matches!(op, Op::WinMin(..));
                    (0..n)
                        .map(|t| extreme(&val[*x][window(t, *lo, *hi, n)], min, sem).0)
                        .collect()
                }
                Op::Until(lo, hi, a, b) => (0..n)
                    .map(|t| {
                        let terms: Vec<f64> = window(t, *lo, *hi, n)
                            .map(|tp| {
                                let mut xs = vec![val[*b][tp]];
                                xs.extend_from_slice(&val[*a][t..tp]);
                                extreme(&xs, true, sem).0
                            })
                            .collect();
                        extreme(&terms, false, sem).0
                    })
                    .collect(),
            };
            val.push(v);
        }
        val
    }
}

/// Robustness of `f` at every step of the trace.
pub fn robustness(f: &Stl, atoms: &[Program], tr: &Trace<'_>, sem: Semantics) -> Vec<f64> {
    let net = Net::new(f);
    let mut val = net.forward(atoms, tr, sem);
    val.pop().unwrap_or_default()
}

/// Robustness of `f` at step 0 and its gradient with respect to every state
/// component of every step (`grad[t][i]`).
pub fn robustness_grad(
    f: &Stl,
    atoms: &[Program],
    tr: &Trace<'_>,
    sem: Semantics,
) -> (f64, Vec<Vec<f64>>) {
    let n = tr.states.len();
    let dim = tr.states.first().map_or(0, Vec::len);
    let mut grad = vec![vec![0.0; dim]; n];
    if n == 0 {
        return (f64::NAN, grad);
    }
    let net = Net::new(f);
    let val = net.forward(atoms, tr, sem);
    let root = net.ops.len() - 1;
    let mut adj: Vec<Vec<f64>> = vec![vec![0.0; n]; net.ops.len()];
    adj[root][0] = 1.0;
    for k in (0..net.ops.len()).rev() {
        for t in 0..n {
            let a = adj[k][t];
            if a == 0.0 {
                continue;
            }
            match &net.ops[k] {
                Op::Const(_) | Op::Label(_) => {}
                Op::Atom(i) => {
                    if let Some(p) = atoms.get(*i as usize) {
                        let (_, g) = p.grad(&tr.states[t]);
                        for (gi, d) in grad[t].iter_mut().zip(g) {
                            *gi += a * d;
                        }
                    }
                }
                Op::Neg(x) => adj[*x][t] -= a,
                Op::Min(xs) | Op::Max(xs) => {
                    let min = matches!(net.ops[k], Op::Min(_));
                    let vs: Vec<f64> = xs.iter().map(|&x| val[x][t]).collect();
                    let (_, w) = extreme(&vs, min, sem);
                    for (&x, wi) in xs.iter().zip(w) {
                        adj[x][t] += a * wi;
                    }
                }
                Op::Implies(x, y) => {
                    let (_, w) = extreme(&[-val[*x][t], val[*y][t]], false, sem);
                    adj[*x][t] -= a * w[0];
                    adj[*y][t] += a * w[1];
                }
                Op::Iff(x, y) | Op::Xor(x, y) => {
                    let d = val[*x][t] - val[*y][t];
                    let s = if d > 0.0 {
                        1.0
                    } else if d < 0.0 {
                        -1.0
                    } else {
                        0.0
                    };
                    let s = if matches!(net.ops[k], Op::Iff(..)) {
                        -s
                    } else {
                        s
                    };
                    adj[*x][t] += a * s;
                    adj[*y][t] -= a * s;
                }
                Op::Next(x) => {
                    if t + 1 < n {
                        adj[*x][t + 1] += a;
                    }
                }
                Op::WinMax(lo, hi, x) | Op::WinMin(lo, hi, x) => {
                    let min = matches!(net.ops[k], Op::WinMin(..));
                    let win = window(t, *lo, *hi, n);
                    let (_, w) = extreme(&val[*x][win.clone()], min, sem);
                    for (tp, wi) in win.zip(w) {
                        adj[*x][tp] += a * wi;
                    }
                }
                Op::Until(lo, hi, x, y) => {
                    let win: Vec<usize> = window(t, *lo, *hi, n).collect();
                    let inner: Vec<(Vec<f64>, f64, Vec<f64>)> = win
                        .iter()
                        .map(|&tp| {
                            let mut xs = vec![val[*y][tp]];
                            xs.extend_from_slice(&val[*x][t..tp]);
                            let (v, w) = extreme(&xs, true, sem);
                            (xs, v, w)
                        })
                        .collect();
                    let terms: Vec<f64> = inner.iter().map(|i| i.1).collect();
                    let (_, wo) = extreme(&terms, false, sem);
                    for ((&tp, (_, _, wi)), wout) in win.iter().zip(&inner).zip(wo) {
                        let b = a * wout;
                        if b == 0.0 {
                            continue;
                        }
                        adj[*y][tp] += b * wi[0];
                        for (j, w) in wi[1..].iter().enumerate() {
                            adj[*x][t + j] += b * w;
                        }
                    }
                }
            }
        }
    }
    (val[root][0], grad)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stl::program::Instr;

    fn x_minus(c: f64) -> Program {
        Program(vec![Instr::State(0), Instr::Const(c), Instr::Sub])
    }

    #[test]
    fn window_operators_follow_rtamt() {
        let states: Vec<Vec<f64>> = [0.0, 2.0, 1.0, -1.0].iter().map(|&x| vec![x]).collect();
        let tr = Trace {
            states: &states,
            labels: None,
        };
        let atoms = [x_minus(0.5)]; // x > 0.5
        let ev = Stl::Eventually(1, Some(2), Box::new(Stl::Atom(0)));
        assert_eq!(
            robustness(&ev, &atoms, &tr, Semantics::Exact),
            vec![1.5, 0.5, -1.5, f64::NEG_INFINITY]
        );
        let al = Stl::Always(0, Some(1), Box::new(Stl::Atom(0)));
        assert_eq!(
            robustness(&al, &atoms, &tr, Semantics::Exact),
            vec![-0.5, 0.5, -1.5, -1.5]
        );
        let nx = Stl::Next(Box::new(Stl::Atom(0)));
        assert_eq!(
            robustness(&nx, &atoms, &tr, Semantics::Exact)[3],
            f64::INFINITY
        );
    }

    #[test]
    fn iff_and_xor_of_equal_infinities_are_defined() {
        let states = vec![vec![0.0], vec![1.0]];
        let tr = Trace {
            states: &states,
            labels: None,
        };
        let atoms = [x_minus(0.5)];
        let nx = || Box::new(Stl::Next(Box::new(Stl::Atom(0))));
        // At the last step both operands are +∞ (weak next).
        let iff = robustness(&Stl::Iff(nx(), nx()), &atoms, &tr, Semantics::Exact);
        let xor = robustness(&Stl::Xor(nx(), nx()), &atoms, &tr, Semantics::Exact);
        assert_eq!(iff, vec![0.0, f64::INFINITY]);
        assert_eq!(xor, vec![0.0, f64::NEG_INFINITY]);
        let one = robustness(
            &Stl::Iff(nx(), Box::new(Stl::Atom(0))),
            &atoms,
            &tr,
            Semantics::Exact,
        );
        assert_eq!(one, vec![-1.0, f64::NEG_INFINITY]);
    }

    #[test]
    fn smooth_gradients_match_finite_differences() {
        let states: Vec<Vec<f64>> = [0.1, 0.7, 0.3, 0.9, 0.2]
            .iter()
            .map(|&x| vec![x, 1.0 - x])
            .collect();
        let atoms = [
            x_minus(0.5),
            Program(vec![Instr::State(1), Instr::Const(0.4), Instr::Sub]),
        ];
        let f = Stl::And(vec![
            Stl::Eventually(0, Some(3), Box::new(Stl::Atom(0))),
            Stl::Until(
                1,
                Some(3),
                Box::new(Stl::Atom(1)),
                Box::new(Stl::Not(Box::new(Stl::Atom(0)))),
            ),
            Stl::Implies(
                Box::new(Stl::Atom(1)),
                Box::new(Stl::Always(0, None, Box::new(Stl::Atom(0)))),
            ),
        ]);
        let sem = Semantics::Smooth { temperature: 0.2 };
        let tr = Trace {
            states: &states,
            labels: None,
        };
        let (v, g) = robustness_grad(&f, &atoms, &tr, sem);
        assert!((v - robustness(&f, &atoms, &tr, sem)[0]).abs() < 1e-12);
        for t in 0..states.len() {
            for i in 0..2 {
                let h = 1e-6;
                let mut a = states.clone();
                let mut b = states.clone();
                a[t][i] += h;
                b[t][i] -= h;
                let fa = robustness(
                    &f,
                    &atoms,
                    &Trace {
                        states: &a,
                        labels: None,
                    },
                    sem,
                )[0];
                let fb = robustness(
                    &f,
                    &atoms,
                    &Trace {
                        states: &b,
                        labels: None,
                    },
                    sem,
                )[0];
                let fd = (fa - fb) / (2.0 * h);
                assert!(
                    (fd - g[t][i]).abs() < 1e-5,
                    "t={t} i={i}: {fd} vs {}",
                    g[t][i]
                );
            }
        }
    }
}
