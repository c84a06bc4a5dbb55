//! STL predicates over state signals, after name resolution: the low-level atoms.
//!
//! This module is shared by the compiler and the runtime, so it depends on
//! nothing of the parser: signal names are already resolved to indices into the
//! state vector, and every expression has a known [`Shape`].
//!
//! Invariants of a resolved [`Expr`] (checked by the compiler's name resolution when it builds
//! one): the operands of `+ - * /` have equal shapes, or one is a scalar on the
//! side where broadcasting is allowed (`s * v`, `v * s`, `v / s`); `Index` is in
//! range; `norm` and `dot` take vectors (or scalars); both sides of a
//! [`Predicate`] are scalars.

pub mod program;
pub mod robustness;

use std::fmt;

/// Comparison of a predicate.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Cmp {
    Lt,
    Le,
    Gt,
    Ge,
}

impl Cmp {
    pub fn symbol(self) -> &'static str {
        match self {
            Cmp::Lt => "<",
            Cmp::Le => "<=",
            Cmp::Gt => ">",
            Cmp::Ge => ">=",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ArithOp {
    Add,
    Sub,
    Mul,
    Div,
}

impl ArithOp {
    pub fn symbol(self) -> &'static str {
        match self {
            ArithOp::Add => "+",
            ArithOp::Sub => "-",
            ArithOp::Mul => "*",
            ArithOp::Div => "/",
        }
    }

    /// 1 for `+ -`, 2 for `* /`; unary minus is 3, postfix and primaries 4.
    pub fn level(self) -> u8 {
        match self {
            ArithOp::Add | ArithOp::Sub => 1,
            ArithOp::Mul | ArithOp::Div => 2,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Func {
    Norm,
    Abs,
    Dot,
    Min,
    Max,
}

impl Func {
    pub const ALL: [Func; 5] = [Func::Norm, Func::Abs, Func::Dot, Func::Min, Func::Max];

    pub fn name(self) -> &'static str {
        match self {
            Func::Norm => "norm",
            Func::Abs => "abs",
            Func::Dot => "dot",
            Func::Min => "min",
            Func::Max => "max",
        }
    }

    pub fn from_name(name: &str) -> Option<Func> {
        Func::ALL.into_iter().find(|f| f.name() == name)
    }

    /// Allowed argument counts: `(min, max)`; `max == None` means any number.
    pub fn arity(self) -> (usize, Option<usize>) {
        match self {
            Func::Norm | Func::Abs => (1, Some(1)),
            Func::Dot => (2, Some(2)),
            Func::Min | Func::Max => (2, None),
        }
    }
}

/// The shape of a value: a scalar or a vector of `n ≥ 1` components.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Shape {
    Scalar,
    Vector(usize),
}

impl fmt::Display for Shape {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Shape::Scalar => write!(f, "a scalar"),
            Shape::Vector(n) => write!(f, "a vector of {n}"),
        }
    }
}

/// A resolved arithmetic expression over the state vector.
#[derive(Clone, Debug, PartialEq)]
pub enum Expr {
    Const(f64),
    /// One component of the state vector.
    State(u32),
    /// Scalars gathered into a vector.
    Vector(Vec<Expr>),
    Index(Box<Expr>, u32),
    Neg(Box<Expr>),
    Bin(ArithOp, Box<Expr>, Box<Expr>),
    Call(Func, Vec<Expr>),
}

/// A value: a scalar or a vector.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    Scalar(f64),
    Vector(Vec<f64>),
}

impl Value {
    fn scalar(&self) -> f64 {
        match self {
            Value::Scalar(x) => *x,
            Value::Vector(v) => v.first().copied().unwrap_or(f64::NAN),
        }
    }

    fn map(self, f: impl Fn(f64) -> f64) -> Value {
        match self {
            Value::Scalar(x) => Value::Scalar(f(x)),
            Value::Vector(v) => Value::Vector(v.into_iter().map(f).collect()),
        }
    }

    fn zip(self, other: Value, f: impl Fn(f64, f64) -> f64) -> Value {
        match (self, other) {
            (Value::Scalar(a), Value::Scalar(b)) => Value::Scalar(f(a, b)),
            (Value::Scalar(a), Value::Vector(b)) => {
                Value::Vector(b.into_iter().map(|y| f(a, y)).collect())
            }
            (Value::Vector(a), Value::Scalar(b)) => {
                Value::Vector(a.into_iter().map(|x| f(x, b)).collect())
            }
            (Value::Vector(a), Value::Vector(b)) => {
                Value::Vector(a.into_iter().zip(b).map(|(x, y)| f(x, y)).collect())
            }
        }
    }
}

impl Expr {
    /// The shape of a well-formed expression.
    pub fn shape(&self) -> Shape {
        match self {
            Expr::Const(_) | Expr::State(_) | Expr::Index(..) => Shape::Scalar,
            Expr::Vector(items) => Shape::Vector(items.len()),
            Expr::Neg(e) => e.shape(),
            Expr::Bin(_, a, b) => match (a.shape(), b.shape()) {
                (Shape::Scalar, s) | (s, Shape::Scalar) => s,
                (s, _) => s,
            },
            Expr::Call(Func::Norm | Func::Dot, _) => Shape::Scalar,
            Expr::Call(_, args) => args.first().map_or(Shape::Scalar, Expr::shape),
        }
    }

    /// The value of the expression on a state vector. Indices outside `state` read
    /// as NaN.
    pub fn eval(&self, state: &[f64]) -> Value {
        match self {
            Expr::Const(c) => Value::Scalar(*c),
            Expr::State(i) => Value::Scalar(state.get(*i as usize).copied().unwrap_or(f64::NAN)),
            Expr::Vector(items) => {
                Value::Vector(items.iter().map(|e| e.eval(state).scalar()).collect())
            }
            Expr::Index(e, i) => match e.eval(state) {
                Value::Vector(v) => Value::Scalar(v.get(*i as usize).copied().unwrap_or(f64::NAN)),
                s => s,
            },
            Expr::Neg(e) => e.eval(state).map(|x| -x),
            Expr::Bin(op, a, b) => {
                let (a, b) = (a.eval(state), b.eval(state));
                match op {
                    ArithOp::Add => a.zip(b, |x, y| x + y),
                    ArithOp::Sub => a.zip(b, |x, y| x - y),
                    ArithOp::Mul => a.zip(b, |x, y| x * y),
                    ArithOp::Div => a.zip(b, |x, y| x / y),
                }
            }
            Expr::Call(f, args) => {
                let vals: Vec<Value> = args.iter().map(|e| e.eval(state)).collect();
                match f {
                    Func::Norm => Value::Scalar(match &vals[0] {
                        Value::Scalar(x) => x.abs(),
                        Value::Vector(v) => v.iter().map(|x| x * x).sum::<f64>().sqrt(),
                    }),
                    Func::Abs => vals[0].clone().map(f64::abs),
                    Func::Dot => Value::Scalar(match (&vals[0], &vals[1]) {
                        (Value::Vector(a), Value::Vector(b)) => {
                            a.iter().zip(b).map(|(x, y)| x * y).sum()
                        }
                        (a, b) => a.scalar() * b.scalar(),
                    }),
                    Func::Min | Func::Max => {
                        let pick = if *f == Func::Min { f64::min } else { f64::max };
                        let mut it = vals.into_iter();
                        let first = it.next().unwrap_or(Value::Scalar(f64::NAN));
                        it.fold(first, |acc, v| acc.zip(v, pick))
                    }
                }
            }
        }
    }
}

/// A low-level atom: `lhs cmp rhs`, both scalar.
#[derive(Clone, Debug, PartialEq)]
pub struct Predicate {
    pub lhs: Expr,
    pub cmp: Cmp,
    pub rhs: Expr,
}

impl Predicate {
    /// Does the predicate hold on `state`?
    pub fn holds(&self, state: &[f64]) -> bool {
        let (a, b) = (self.lhs.eval(state).scalar(), self.rhs.eval(state).scalar());
        match self.cmp {
            Cmp::Lt => a < b,
            Cmp::Le => a <= b,
            Cmp::Gt => a > b,
            Cmp::Ge => a >= b,
        }
    }

    /// Robustness of the atom (RTAMT's convention): `b - a` for `a < b` and
    /// `a <= b`, `a - b` for `a > b` and `a >= b`.
    pub fn robustness(&self, state: &[f64]) -> f64 {
        let (a, b) = (self.lhs.eval(state).scalar(), self.rhs.eval(state).scalar());
        match self.cmp {
            Cmp::Lt | Cmp::Le => b - a,
            Cmp::Gt | Cmp::Ge => a - b,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn norm_of_an_offset() {
        // norm([s0, s1, s2] - [1, 2, 2]) < 3.5 at the origin: norm = 3.
        let pos = Expr::Vector((0..3).map(Expr::State).collect());
        let c = Expr::Vector([1.0, 2.0, 2.0].map(Expr::Const).to_vec());
        let d = Expr::Call(
            Func::Norm,
            vec![Expr::Bin(ArithOp::Sub, Box::new(pos), Box::new(c))],
        );
        let p = Predicate {
            lhs: d,
            cmp: Cmp::Lt,
            rhs: Expr::Const(3.5),
        };
        assert!(p.holds(&[0.0, 0.0, 0.0]));
        assert!((p.robustness(&[0.0, 0.0, 0.0]) - 0.5).abs() < 1e-12);
        assert!(!p.holds(&[-2.0, 0.0, 0.0]));
    }

    #[test]
    fn shapes_broadcast_scalars() {
        let v = Expr::Vector(vec![Expr::State(0), Expr::State(1)]);
        let s = Expr::Bin(
            ArithOp::Mul,
            Box::new(Expr::Const(2.0)),
            Box::new(v.clone()),
        );
        assert_eq!(s.shape(), Shape::Vector(2));
        assert_eq!(
            Expr::Call(Func::Dot, vec![v.clone(), v]).shape(),
            Shape::Scalar
        );
        let m = Expr::Call(Func::Max, vec![Expr::State(0), Expr::Const(1.0)]);
        assert_eq!(m.eval(&[0.5]), Value::Scalar(1.0));
    }
}
