//! Expression programs: a resolved arithmetic expression as a postfix
//! instruction list, the form in which the artifact carries low-level atoms.
//! Evaluation and reverse-mode gradients with respect to the state vector.
//!
//! A program runs on a stack of values (scalars or vectors). Invariant of a
//! valid program ([`Program::check`]): every instruction finds operands of the
//! right shapes, and exactly one scalar remains. Cost: O(length) for a value,
//! O(length) more for the gradient.

use serde::{Deserialize, Serialize};

use super::{ArithOp, Expr, Func};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Instr {
    /// Push state component i.
    State(u32),
    /// Push a constant.
    Const(f64),
    /// Pop n scalars, push them as a vector (first pushed first).
    Pack(u32),
    /// Pop a vector, push its component i.
    Index(u32),
    Neg,
    Add,
    Sub,
    Mul,
    Div,
    Norm,
    Abs,
    Dot,
    /// Pop n values of one shape, push the elementwise minimum.
    Min(u32),
    /// Pop n values of one shape, push the elementwise maximum.
    Max(u32),
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Program(pub Vec<Instr>);

#[derive(Clone, Debug, PartialEq)]
enum V {
    S(f64),
    Vec(Vec<f64>),
}

impl V {
    fn len(&self) -> usize {
        match self {
            V::S(_) => 1,
            V::Vec(v) => v.len(),
        }
    }

    fn at(&self, i: usize) -> f64 {
        match self {
            V::S(x) => *x,
            V::Vec(v) => v[i],
        }
    }

    fn is_scalar(&self) -> bool {
        matches!(self, V::S(_))
    }

    fn zeros_like(&self) -> V {
        match self {
            V::S(_) => V::S(0.0),
            V::Vec(v) => V::Vec(vec![0.0; v.len()]),
        }
    }

    fn add_at(&mut self, i: usize, d: f64) {
        match self {
            V::S(x) => *x += d,
            V::Vec(v) => v[i] += d,
        }
    }
}

/// Shape bookkeeping for [`Program::check`]: `None` is a scalar.
type Shape = Option<usize>;

impl Program {
    /// Compiles a resolved expression to postfix form.
    pub fn compile(e: &Expr) -> Program {
        let mut out = Vec::new();
        emit(e, &mut out);
        Program(out)
    }

    /// The program for a predicate's margin: positive iff the predicate holds
    /// (strictly for `<`, `>`), and its RTAMT robustness.
    pub fn margin(p: &super::Predicate) -> Program {
        let (a, b) = match p.cmp {
            super::Cmp::Lt | super::Cmp::Le => (&p.rhs, &p.lhs),
            super::Cmp::Gt | super::Cmp::Ge => (&p.lhs, &p.rhs),
        };
        let mut out = Vec::new();
        emit(a, &mut out);
        emit(b, &mut out);
        out.push(Instr::Sub);
        Program(out)
    }

    /// Checks stack discipline and shapes, and that every state index is below
    /// `state_dim` (when given). `Err` says which instruction is wrong.
    pub fn check(&self, state_dim: Option<usize>) -> Result<(), String> {
        let mut stack: Vec<Shape> = Vec::new();
        for (k, ins) in self.0.iter().enumerate() {
            let err = |m: &str| Err(format!("instruction {k} ({ins:?}): {m}"));
            let pop = |stack: &mut Vec<Shape>| stack.pop();
            match ins {
                Instr::State(i) => {
                    if state_dim.is_some_and(|d| *i as usize >= d) {
                        return err("state index outside the state vector");
                    }
                    stack.push(None);
                }
                Instr::Const(c) => {
                    if !c.is_finite() {
                        return err("constant is not finite");
                    }
                    stack.push(None);
                }
                Instr::Pack(n) => {
                    if *n == 0 || stack.len() < *n as usize {
                        return err("not enough scalars to pack");
                    }
                    for _ in 0..*n {
                        if pop(&mut stack) != Some(None) {
                            return err("a vector component is not a scalar");
                        }
                    }
                    stack.push(Some(*n as usize));
                }
                Instr::Index(i) => match pop(&mut stack) {
                    Some(Some(n)) if (*i as usize) < n => stack.push(None),
                    _ => return err("index of a non-vector or out of range"),
                },
                Instr::Neg | Instr::Abs => match pop(&mut stack) {
                    Some(s) => stack.push(s),
                    None => return err("empty stack"),
                },
                Instr::Norm => match pop(&mut stack) {
                    Some(_) => stack.push(None),
                    None => return err("empty stack"),
                },
                Instr::Add | Instr::Sub | Instr::Mul | Instr::Div | Instr::Dot => {
                    let (Some(b), Some(a)) = (pop(&mut stack), pop(&mut stack)) else {
                        return err("needs two operands");
                    };
                    let out = match ins {
                        Instr::Add | Instr::Sub => (a == b).then_some(a),
                        Instr::Mul => match (a, b) {
                            (x, y) if x == y => Some(x),
                            (None, y) => Some(y),
                            (x, None) => Some(x),
                            _ => None,
                        },
                        Instr::Div => match (a, b) {
                            (x, y) if x == y => Some(x),
                            (x, None) => Some(x),
                            _ => None,
                        },
                        _ => (a == b).then_some(None),
                    };
                    match out {
                        Some(s) => stack.push(s),
                        None => return err("operand shapes do not match"),
                    }
                }
                Instr::Min(n) | Instr::Max(n) => {
                    if *n < 2 || stack.len() < *n as usize {
                        return err("needs at least two operands");
                    }
                    let first = pop(&mut stack).flatten();
                    for _ in 1..*n {
                        if pop(&mut stack).flatten() != first {
                            return err("operand shapes do not match");
                        }
                    }
                    stack.push(first);
                }
            }
        }
        if stack != [None] {
            return Err(format!(
                "the program leaves {} values, not one scalar",
                stack.len()
            ));
        }
        Ok(())
    }

    /// The value on `state`. The program must be valid ([`Program::check`]);
    /// state indices beyond `state` read as NaN.
    pub fn eval(&self, state: &[f64]) -> f64 {
        // A plain stack machine (no record of operands, as `forward` keeps
        // for the gradient): scalars never allocate. Same arithmetic, in the
        // same order, as `forward`.
        let mut stack: Vec<V> = Vec::with_capacity(8);
        let scalar = |v: &V| v.at(0);
        for ins in &self.0 {
            let v = match ins {
                Instr::State(i) => V::S(state.get(*i as usize).copied().unwrap_or(f64::NAN)),
                Instr::Const(c) => V::S(*c),
                Instr::Pack(n) => {
                    let k = stack.len().saturating_sub(*n as usize);
                    V::Vec(stack.drain(k..).map(|v| scalar(&v)).collect())
                }
                Instr::Index(i) => {
                    let Some(x) = stack.pop() else {
                        return f64::NAN;
                    };
                    V::S(if (*i as usize) < x.len() {
                        x.at(*i as usize)
                    } else {
                        f64::NAN
                    })
                }
                Instr::Neg | Instr::Abs => {
                    let Some(x) = stack.pop() else {
                        return f64::NAN;
                    };
                    let f = if matches!(ins, Instr::Neg) {
                        |x: f64| -x
                    } else {
                        f64::abs
                    };
                    match x {
                        V::S(x) => V::S(f(x)),
                        V::Vec(xs) => V::Vec(xs.into_iter().map(f).collect()),
                    }
                }
                Instr::Norm => match stack.pop() {
                    Some(V::S(x)) => V::S(x.abs()),
                    Some(V::Vec(xs)) => V::S(xs.iter().map(|x| x * x).sum::<f64>().sqrt()),
                    None => return f64::NAN,
                },
                Instr::Add | Instr::Sub | Instr::Mul | Instr::Div | Instr::Dot => {
                    let (Some(y), Some(x)) = (stack.pop(), stack.pop()) else {
                        return f64::NAN;
                    };
                    let f = |a: f64, b: f64| match ins {
                        Instr::Add => a + b,
                        Instr::Sub => a - b,
                        Instr::Mul | Instr::Dot => a * b,
                        _ => a / b,
                    };
                    let len = x.len().max(y.len());
                    if matches!(ins, Instr::Dot) {
                        V::S((0..len).map(|j| f(at_bc(&x, j), at_bc(&y, j))).sum())
                    } else if x.is_scalar() && y.is_scalar() {
                        V::S(f(x.at(0), y.at(0)))
                    } else {
                        V::Vec((0..len).map(|j| f(at_bc(&x, j), at_bc(&y, j))).collect())
                    }
                }
                Instr::Min(n) | Instr::Max(n) => {
                    let k = stack.len().saturating_sub(*n as usize);
                    let ops: Vec<V> = stack.drain(k..).collect();
                    let Some(first) = ops.first() else {
                        return f64::NAN;
                    };
                    let pick = if matches!(ins, Instr::Min(_)) {
                        f64::min
                    } else {
                        f64::max
                    };
                    match first {
                        V::S(x) => V::S(ops[1..].iter().fold(*x, |acc, o| pick(acc, o.at(0)))),
                        V::Vec(xs) => V::Vec(
                            xs.iter()
                                .enumerate()
                                .map(|(j, &x)| ops[1..].iter().fold(x, |acc, o| pick(acc, o.at(j))))
                                .collect(),
                        ),
                    }
                }
            };
            stack.push(v);
        }
        match stack.last() {
            Some(V::S(x)) => *x,
            _ => f64::NAN,
        }
    }

    /// The value and its gradient with respect to `state` (same length).
    pub fn grad(&self, state: &[f64]) -> (f64, Vec<f64>) {
        let (vals, args) = self.forward(state);
        let n = vals.len();
        let mut adj: Vec<V> = vals.iter().map(V::zeros_like).collect();
        if n > 0 {
            adj[n - 1] = V::S(1.0);
        }
        let mut g = vec![0.0; state.len()];
        for k in (0..n).rev() {
            let a = adj[k].clone();
            let ops = &args[k];
            match &self.0[k] {
                Instr::State(i) => {
                    if let Some(x) = g.get_mut(*i as usize) {
                        *x += a.at(0);
                    }
                }
                Instr::Const(_) => {}
                Instr::Pack(_) => {
                    for (j, &o) in ops.iter().enumerate() {
                        adj[o].add_at(0, a.at(j));
                    }
                }
                Instr::Index(i) => adj[ops[0]].add_at(*i as usize, a.at(0)),
                Instr::Neg => {
                    for j in 0..a.len() {
                        adj[ops[0]].add_at(j, -a.at(j));
                    }
                }
                Instr::Abs => {
                    let x = vals[ops[0]].clone();
                    for j in 0..a.len() {
                        adj[ops[0]].add_at(j, a.at(j) * sign(x.at(j)));
                    }
                }
                Instr::Norm => {
                    let x = vals[ops[0]].clone();
                    let nv = vals[k].at(0);
                    for j in 0..x.len() {
                        let d = if x.is_scalar() {
                            sign(x.at(0))
                        } else if nv > 0.0 {
                            x.at(j) / nv
                        } else {
                            0.0
                        };
                        adj[ops[0]].add_at(j, a.at(0) * d);
                    }
                }
                Instr::Add | Instr::Sub | Instr::Mul | Instr::Div | Instr::Dot => {
                    let (x, y) = (vals[ops[0]].clone(), vals[ops[1]].clone());
                    let out_len = vals[k].len();
                    let is_dot = matches!(self.0[k], Instr::Dot);
                    let len = if is_dot { x.len() } else { out_len };
                    for j in 0..len {
                        let (xi, yi) = (at_bc(&x, j), at_bc(&y, j));
                        let aj = if is_dot { a.at(0) } else { a.at(j) };
                        let (dx, dy) = match self.0[k] {
                            Instr::Add => (aj, aj),
                            Instr::Sub => (aj, -aj),
                            Instr::Mul | Instr::Dot => (aj * yi, aj * xi),
                            _ => (aj / yi, -aj * xi / (yi * yi)),
                        };
                        add_bc(&mut adj[ops[0]], j, dx);
                        add_bc(&mut adj[ops[1]], j, dy);
                    }
                }
                Instr::Min(_) | Instr::Max(_) => {
                    let is_min = matches!(self.0[k], Instr::Min(_));
                    for j in 0..a.len() {
                        // The first operand reaching the extreme gets the gradient.
                        let best = ops
                            .iter()
                            .copied()
                            .reduce(|b, o| {
                                let (vb, vo) = (vals[b].at(j), vals[o].at(j));
                                if (is_min && vo < vb) || (!is_min && vo > vb) {
                                    o
                                } else {
                                    b
                                }
                            })
                            .expect("operands");
                        adj[best].add_at(j, a.at(j));
                    }
                }
            }
        }
        let value = match vals.last() {
            Some(V::S(x)) => *x,
            _ => f64::NAN,
        };
        (value, g)
    }

    /// Values of every instruction, and for each the indices of its operands.
    fn forward(&self, state: &[f64]) -> (Vec<V>, Vec<Vec<usize>>) {
        let mut vals: Vec<V> = Vec::with_capacity(self.0.len());
        let mut args: Vec<Vec<usize>> = Vec::with_capacity(self.0.len());
        let mut stack: Vec<usize> = Vec::new();
        for ins in &self.0 {
            let take = |stack: &mut Vec<usize>, n: usize| -> Vec<usize> {
                let k = stack.len().saturating_sub(n);
                stack.split_off(k)
            };
            let (v, ops) = match ins {
                Instr::State(i) => (
                    V::S(state.get(*i as usize).copied().unwrap_or(f64::NAN)),
                    vec![],
                ),
                Instr::Const(c) => (V::S(*c), vec![]),
                Instr::Pack(n) => {
                    let ops = take(&mut stack, *n as usize);
                    (V::Vec(ops.iter().map(|&o| vals[o].at(0)).collect()), ops)
                }
                Instr::Index(i) => {
                    let ops = take(&mut stack, 1);
                    let x = &vals[ops[0]];
                    (
                        V::S(if (*i as usize) < x.len() {
                            x.at(*i as usize)
                        } else {
                            f64::NAN
                        }),
                        ops,
                    )
                }
                Instr::Neg | Instr::Abs => {
                    let ops = take(&mut stack, 1);
                    let f = if matches!(ins, Instr::Neg) {
                        |x: f64| -x
                    } else {
                        f64::abs
                    };
                    let v = match &vals[ops[0]] {
                        V::S(x) => V::S(f(*x)),
                        V::Vec(xs) => V::Vec(xs.iter().map(|&x| f(x)).collect()),
                    };
                    (v, ops)
                }
                Instr::Norm => {
                    let ops = take(&mut stack, 1);
                    let v = match &vals[ops[0]] {
                        V::S(x) => x.abs(),
                        V::Vec(xs) => xs.iter().map(|x| x * x).sum::<f64>().sqrt(),
                    };
                    (V::S(v), ops)
                }
                Instr::Add | Instr::Sub | Instr::Mul | Instr::Div | Instr::Dot => {
                    let ops = take(&mut stack, 2);
                    let (x, y) = (&vals[ops[0]], &vals[ops[1]]);
                    let f = |a: f64, b: f64| match ins {
                        Instr::Add => a + b,
                        Instr::Sub => a - b,
                        Instr::Mul | Instr::Dot => a * b,
                        _ => a / b,
                    };
                    let len = x.len().max(y.len());
                    let v = if matches!(ins, Instr::Dot) {
                        V::S((0..len).map(|j| f(at_bc(x, j), at_bc(y, j))).sum())
                    } else if x.is_scalar() && y.is_scalar() {
                        V::S(f(x.at(0), y.at(0)))
                    } else {
                        V::Vec((0..len).map(|j| f(at_bc(x, j), at_bc(y, j))).collect())
                    };
                    (v, ops)
                }
                Instr::Min(n) | Instr::Max(n) => {
                    let ops = take(&mut stack, *n as usize);
                    let pick = if matches!(ins, Instr::Min(_)) {
                        f64::min
                    } else {
                        f64::max
                    };
                    let first = vals[ops[0]].clone();
                    let v = match first {
                        V::S(x) => {
                            V::S(ops[1..].iter().fold(x, |acc, &o| pick(acc, vals[o].at(0))))
                        }
                        V::Vec(xs) => V::Vec(
                            xs.iter()
                                .enumerate()
                                .map(|(j, &x)| {
                                    ops[1..].iter().fold(x, |acc, &o| pick(acc, vals[o].at(j)))
                                })
                                .collect(),
                        ),
                    };
                    (v, ops)
                }
            };
            stack.push(vals.len());
            vals.push(v);
            args.push(ops);
        }
        (vals, args)
    }
}

fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// Component j, broadcasting scalars.
fn at_bc(v: &V, j: usize) -> f64 {
    match v {
        V::S(x) => *x,
        V::Vec(xs) => xs[j],
    }
}

fn add_bc(v: &mut V, j: usize, d: f64) {
    match v {
        V::S(x) => *x += d,
        V::Vec(xs) => xs[j] += d,
    }
}

fn emit(e: &Expr, out: &mut Vec<Instr>) {
    match e {
        Expr::Const(c) => out.push(Instr::Const(*c)),
        Expr::State(i) => out.push(Instr::State(*i)),
        Expr::Vector(items) => {
            for it in items {
                emit(it, out);
            }
            out.push(Instr::Pack(items.len() as u32));
        }
        Expr::Index(b, i) => {
            emit(b, out);
            out.push(Instr::Index(*i));
        }
        Expr::Neg(x) => {
            emit(x, out);
            out.push(Instr::Neg);
        }
        Expr::Bin(op, a, b) => {
            emit(a, out);
            emit(b, out);
            out.push(match op {
                ArithOp::Add => Instr::Add,
                ArithOp::Sub => Instr::Sub,
                ArithOp::Mul => Instr::Mul,
                ArithOp::Div => Instr::Div,
            });
        }
        Expr::Call(f, args) => {
            for a in args {
                emit(a, out);
            }
            out.push(match f {
                Func::Norm => Instr::Norm,
                Func::Abs => Instr::Abs,
                Func::Dot => Instr::Dot,
                Func::Min => Instr::Min(args.len() as u32),
                Func::Max => Instr::Max(args.len() as u32),
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pos() -> Expr {
        Expr::Vector((0..3).map(Expr::State).collect())
    }

    #[test]
    fn compiled_programs_agree_with_the_expression() {
        let c = Expr::Vector([1.0, 2.0, 2.0].map(Expr::Const).to_vec());
        let d = Expr::Call(
            Func::Norm,
            vec![Expr::Bin(ArithOp::Sub, Box::new(pos()), Box::new(c))],
        );
        let e = Expr::Call(
            Func::Max,
            vec![
                Expr::Bin(
                    ArithOp::Mul,
                    Box::new(Expr::Const(2.0)),
                    Box::new(d.clone()),
                ),
                Expr::Call(Func::Dot, vec![pos(), pos()]),
                Expr::Neg(Box::new(Expr::Index(Box::new(pos()), 1))),
            ],
        );
        let p = Program::compile(&e);
        assert_eq!(p.check(Some(3)), Ok(()));
        assert!(p.check(Some(2)).is_err());
        for s in [[0.0, 0.0, 0.0], [0.3, -1.2, 2.0], [5.0, 1.0, -3.0]] {
            let want = match e.eval(&s) {
                super::super::Value::Scalar(x) => x,
                _ => unreachable!(),
            };
            assert!((p.eval(&s) - want).abs() < 1e-12);
        }
    }

    #[test]
    fn gradients_match_finite_differences() {
        let c = Expr::Vector([0.3, -0.1, 0.6].map(Expr::Const).to_vec());
        let d = Expr::Call(
            Func::Norm,
            vec![Expr::Bin(ArithOp::Sub, Box::new(pos()), Box::new(c))],
        );
        let e = Expr::Bin(
            ArithOp::Div,
            Box::new(Expr::Call(
                Func::Abs,
                vec![Expr::Bin(
                    ArithOp::Sub,
                    Box::new(d),
                    Box::new(Expr::State(3)),
                )],
            )),
            Box::new(Expr::Bin(
                ArithOp::Add,
                Box::new(Expr::Const(2.0)),
                Box::new(Expr::Index(Box::new(pos()), 2)),
            )),
        );
        let p = Program::compile(&e);
        let s = [0.5, 0.2, 0.1, 0.05];
        let (v, g) = p.grad(&s);
        assert!((v - p.eval(&s)).abs() < 1e-15);
        for i in 0..4 {
            let h = 1e-6;
            let (mut a, mut b) = (s, s);
            a[i] += h;
            b[i] -= h;
            let fd = (p.eval(&a) - p.eval(&b)) / (2.0 * h);
            assert!((fd - g[i]).abs() < 1e-6, "component {i}: {fd} vs {}", g[i]);
        }
    }

    /// A random expression over a 3-D state: a scalar (`vec` false) or a
    /// 3-vector (`vec` true).
    fn random_expr(r: &mut crate::rng::Rng, depth: u32, vec: bool) -> Expr {
        let leaf = depth == 0 || r.below(4) == 0;
        if vec {
            return match if leaf { 0 } else { r.below(5) } {
                0 => Expr::Vector(
                    (0..3)
                        .map(|_| random_expr(r, depth.saturating_sub(1), false))
                        .collect(),
                ),
                1 => Expr::Neg(Box::new(random_expr(r, depth - 1, true))),
                2 => {
                    let op = [ArithOp::Add, ArithOp::Sub, ArithOp::Mul][r.below(3)];
                    // Vectors add only to vectors; a product may scale by a scalar.
                    let rhs_vec = !matches!(op, ArithOp::Mul) || r.coin();
                    Expr::Bin(
                        op,
                        Box::new(random_expr(r, depth - 1, true)),
                        Box::new(random_expr(r, depth - 1, rhs_vec)),
                    )
                }
                3 => {
                    let f = [Func::Abs, Func::Min, Func::Max][r.below(3)];
                    let n = if f == Func::Abs { 1 } else { 2 };
                    Expr::Call(f, (0..n).map(|_| random_expr(r, depth - 1, true)).collect())
                }
                _ => pos(),
            };
        }
        if leaf {
            return if r.coin() {
                Expr::State(r.below(3) as u32)
            } else {
                Expr::Const(r.range(-2.0, 2.0))
            };
        }
        match r.below(7) {
            0 => Expr::Neg(Box::new(random_expr(r, depth - 1, false))),
            1 => Expr::Bin(
                [ArithOp::Add, ArithOp::Sub, ArithOp::Mul, ArithOp::Div][r.below(4)],
                Box::new(random_expr(r, depth - 1, false)),
                Box::new(random_expr(r, depth - 1, false)),
            ),
            2 => Expr::Call(Func::Norm, vec![random_expr(r, depth - 1, true)]),
            3 => Expr::Call(
                Func::Dot,
                vec![
                    random_expr(r, depth - 1, true),
                    random_expr(r, depth - 1, true),
                ],
            ),
            4 => Expr::Index(Box::new(random_expr(r, depth - 1, true)), r.below(3) as u32),
            5 => Expr::Call(
                [Func::Min, Func::Max][r.below(2)],
                (0..2 + r.below(2))
                    .map(|_| random_expr(r, depth - 1, false))
                    .collect(),
            ),
            _ => Expr::Call(Func::Abs, vec![random_expr(r, depth - 1, false)]),
        }
    }

    /// `eval` (the stack machine) and `grad`'s value (the recorded forward
    /// pass) are the same arithmetic: equal bit for bit, and equal to the
    /// expression's own evaluation.
    #[test]
    fn eval_and_the_recorded_forward_agree() {
        let mut r = crate::rng::Rng::new(11);
        let mut checked = 0;
        for _ in 0..2000 {
            let e = random_expr(&mut r, 4, false);
            let p = Program::compile(&e);
            assert_eq!(p.check(Some(3)), Ok(()), "{e:?}");
            for _ in 0..4 {
                let s = [r.range(-2.0, 2.0), r.range(-2.0, 2.0), r.range(-2.0, 2.0)];
                let (v, _) = p.grad(&s);
                let w = p.eval(&s);
                assert!(
                    v.to_bits() == w.to_bits() || (v.is_nan() && w.is_nan()),
                    "{e:?}: {v} vs {w}"
                );
                if let super::super::Value::Scalar(x) = e.eval(&s) {
                    assert!(
                        x == w
                            || (x - w).abs() <= 1e-9 * (1.0 + x.abs())
                            || (x.is_nan() && w.is_nan()),
                        "{e:?}: {x} vs {w}"
                    );
                    checked += 1;
                }
            }
        }
        assert!(checked > 7000);
    }

    #[test]
    fn bad_programs_are_refused() {
        assert!(Program(vec![Instr::Add]).check(None).is_err());
        assert!(
            Program(vec![Instr::Const(1.0), Instr::Const(2.0)])
                .check(None)
                .is_err()
        );
        assert!(
            Program(vec![Instr::State(0), Instr::Index(0)])
                .check(None)
                .is_err()
        );
        assert!(Program(vec![Instr::Const(f64::NAN)]).check(None).is_err());
        assert!(
            Program(vec![
                Instr::State(0),
                Instr::State(1),
                Instr::Pack(2),
                Instr::Const(1.0),
                Instr::Add
            ])
            .check(None)
            .is_err()
        );
    }
}
