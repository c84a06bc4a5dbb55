//! Forward and backward (vector–Jacobian product) of every supported op.
//!
//! `forward` checks shapes and names the problem; `backward` receives the
//! op's inputs, its output, the gradient of the output and which inputs need
//! a gradient, and returns those (the others are `None`, and are not
//! computed: a constant weight costs no weight gradient).
//!
//! Mish uses one `exp`: with n = eˣ(eˣ + 2), tanh(softplus(x)) = n / (n + 2);
//! its derivative is w + x(1 − w²)σ(x) with w that ratio.

use super::gemm::{PackedB, View, gemm};
use super::graph::{Op, Unary};
use super::shape;
use super::tensor::{
    Tensor, broadcast_shape, broadcast_strides, for_each_broadcast, reduce_to, strides,
};

type R<T> = Result<T, String>;

/// Bound on the elements an Expand may create (a hostile shape is an error,
/// not an allocation failure).
const MAX_EXPAND: usize = 1 << 28;

fn shape_str(s: &[usize]) -> String {
    format!("{s:?}")
}

/// A possibly negative ONNX axis as an index below `rank`.
pub(super) fn axis(a: i64, rank: usize) -> R<usize> {
    let r = rank as i64;
    let x = if a < 0 { a + r } else { a };
    if x < 0 || x >= r {
        return Err(format!("axis {a} is out of range for rank {rank}"));
    }
    Ok(x as usize)
}

#[inline]
fn sigmoid(x: f32) -> f32 {
    if x >= 0.0 {
        1.0 / (1.0 + (-x).exp())
    } else {
        let e = x.exp();
        e / (1.0 + e)
    }
}

#[inline]
fn mish_w(x: f32) -> f32 {
    if x > 20.0 {
        1.0
    } else {
        let e = x.exp();
        let n = e * (e + 2.0);
        n / (n + 2.0)
    }
}

/// erf with absolute error below 1.5e-7 (Abramowitz & Stegun 7.1.26, in f64).
fn erf(x: f32) -> f32 {
    let z = f64::from(x).abs();
    let t = 1.0 / (1.0 + 0.327_591_1 * z);
    let poly = t
        * (0.254_829_592
            + t * (-0.284_496_736
                + t * (1.421_413_741 + t * (-1.453_152_027 + t * 1.061_405_429))));
    let y = 1.0 - poly * (-z * z).exp();
    (if x < 0.0 { -y } else { y }) as f32
}

#[inline]
fn softplus(x: f32) -> f32 {
    x.max(0.0) + (-x.abs()).exp().ln_1p()
}

fn unary_forward(u: Unary, x: &Tensor) -> Tensor {
    match u {
        Unary::Neg => x.map(|v| -v),
        Unary::Relu => x.map(|v| v.max(0.0)),
        Unary::LeakyRelu(a) => x.map(|v| if v > 0.0 { v } else { a * v }),
        Unary::Tanh => x.map(f32::tanh),
        Unary::Sigmoid => x.map(sigmoid),
        Unary::Softplus => x.map(softplus),
        Unary::Mish => x.map(|v| v * mish_w(v)),
        Unary::Exp => x.map(f32::exp),
        Unary::Log => x.map(f32::ln),
        Unary::Abs => x.map(f32::abs),
        Unary::Sin => x.map(f32::sin),
        Unary::Cos => x.map(f32::cos),
        Unary::Sqrt => x.map(f32::sqrt),
        Unary::Erf => x.map(erf),
        Unary::Identity => x.clone(),
    }
}

/// `f(x, y, g)` elementwise over equal-length slices (one loop per closure,
/// so each op's loop is specialized and vectorized).
#[inline(always)]
fn zip3(x: &[f32], y: &[f32], g: &[f32], f: impl Fn(f32, f32, f32) -> f32) -> Vec<f32> {
    x.iter()
        .zip(y)
        .zip(g)
        .map(|((&x, &y), &g)| f(x, y, g))
        .collect()
}

fn unary_backward(u: Unary, x: &Tensor, y: &Tensor, g: &Tensor) -> Tensor {
    let (xd, yd, gd) = (&x.data[..], &y.data[..], &g.data[..]);
    let d: Vec<f32> = match u {
        Unary::Neg => gd.iter().map(|&g| -g).collect(),
        Unary::Identity => gd.to_vec(),
        Unary::Relu => zip3(xd, yd, gd, |x, _, g| if x > 0.0 { g } else { 0.0 }),
        Unary::LeakyRelu(a) => zip3(xd, yd, gd, |x, _, g| if x > 0.0 { g } else { a * g }),
        Unary::Tanh => zip3(xd, yd, gd, |_, y, g| g * (1.0 - y * y)),
        Unary::Sigmoid => zip3(xd, yd, gd, |_, y, g| g * y * (1.0 - y)),
        Unary::Softplus => zip3(xd, yd, gd, |x, _, g| g * sigmoid(x)),
        Unary::Mish => zip3(xd, yd, gd, |x, _, g| {
            let w = mish_w(x);
            g * (w + x * (1.0 - w * w) * sigmoid(x))
        }),
        Unary::Exp => zip3(xd, yd, gd, |_, y, g| g * y),
        Unary::Log => zip3(xd, yd, gd, |x, _, g| g * (1.0 / x)),
        Unary::Abs => zip3(xd, yd, gd, |x, _, g| {
            g * if x > 0.0 {
                1.0
            } else if x < 0.0 {
                -1.0
            } else {
                0.0
            }
        }),
        Unary::Sin => zip3(xd, yd, gd, |x, _, g| g * x.cos()),
        Unary::Cos => zip3(xd, yd, gd, |x, _, g| g * -x.sin()),
        Unary::Sqrt => zip3(xd, yd, gd, |_, y, g| g * (0.5 / y)),
        Unary::Erf => zip3(xd, yd, gd, |x, _, g| {
            g * (std::f32::consts::FRAC_2_SQRT_PI * (-x * x).exp())
        }),
    };
    Tensor::new(x.shape.clone(), d)
}

#[derive(Clone, Copy)]
enum Bin {
    Add,
    Sub,
    Mul,
    Div,
}

fn bin_forward(b: Bin, x: &Tensor, y: &Tensor) -> R<Tensor> {
    let f = |a: f32, c: f32| match b {
        Bin::Add => a + c,
        Bin::Sub => a - c,
        Bin::Mul => a * c,
        Bin::Div => a / c,
    };
    if x.shape == y.shape {
        let d = x.data.iter().zip(&y.data).map(|(&a, &c)| f(a, c)).collect();
        return Ok(Tensor::new(x.shape.clone(), d));
    }
    let out = broadcast_shape(&x.shape, &y.shape).ok_or_else(|| {
        format!(
            "shapes {} and {} do not broadcast",
            shape_str(&x.shape),
            shape_str(&y.shape)
        )
    })?;
    // Fast path: y repeats along the leading axes (a bias row).
    if out == x.shape && y.numel() > 0 && x.numel() % y.numel() == 0 && {
        let k = y.shape.iter().rposition(|&d| d != 1).map_or(0, |p| p + 1);
        let ys = &y.shape[..k];
        x.shape.len() >= ys.len() && x.shape[x.shape.len() - ys.len()..] == *ys
    } {
        let n = y.numel();
        let mut d = Vec::with_capacity(x.numel());
        for row in x.data.chunks_exact(n) {
            d.extend(row.iter().zip(&y.data).map(|(&a, &c)| f(a, c)));
        }
        return Ok(Tensor::new(out, d));
    }
    let (sa, sb) = (
        broadcast_strides(&x.shape, &out),
        broadcast_strides(&y.shape, &out),
    );
    let mut d = vec![0.0; out.iter().product()];
    for_each_broadcast(&out, &sa, &sb, |k, i, j| d[k] = f(x.data[i], y.data[j]));
    Ok(Tensor::new(out, d))
}

fn bin_backward(b: Bin, x: &Tensor, y: &Tensor, g: &Tensor, need: &[bool]) -> Vec<Option<Tensor>> {
    let out = &g.shape;
    let (sa, sb) = (
        broadcast_strides(&x.shape, out),
        broadcast_strides(&y.shape, out),
    );
    let mut gx = need[0].then(|| Tensor::zeros(&x.shape));
    let mut gy = need[1].then(|| Tensor::zeros(&y.shape));
    match b {
        Bin::Add | Bin::Sub => {
            let sign = if matches!(b, Bin::Sub) { -1.0 } else { 1.0 };
            let gx = gx.take().map(|_| reduce_to(g, &x.shape));
            let gy = gy.take().map(|_| reduce_to(&g.map(|v| sign * v), &y.shape));
            return vec![gx, gy];
        }
        Bin::Mul | Bin::Div => {
            for_each_broadcast(out, &sa, &sb, |k, i, j| {
                let (a, c, gv) = (x.data[i], y.data[j], g.data[k]);
                match b {
                    Bin::Mul => {
                        if let Some(t) = gx.as_mut() {
                            t.data[i] += gv * c;
                        }
                        if let Some(t) = gy.as_mut() {
                            t.data[j] += gv * a;
                        }
                    }
                    _ => {
                        if let Some(t) = gx.as_mut() {
                            t.data[i] += gv / c;
                        }
                        if let Some(t) = gy.as_mut() {
                            t.data[j] -= gv * a / (c * c);
                        }
                    }
                }
            });
        }
    }
    vec![gx, gy]
}

/// Gemm's operand views: op(A) as [M, K] and op(B) as [K, N].
fn gemm_views(a: &Tensor, b: &Tensor, ta: bool, tb: bool) -> R<(View, View)> {
    if a.rank() != 2 || b.rank() != 2 {
        return Err(format!(
            "Gemm needs 2-D operands, got {} and {}",
            shape_str(&a.shape),
            shape_str(&b.shape)
        ));
    }
    let av = View::rows(a.shape[0], a.shape[1]);
    let bv = View::rows(b.shape[0], b.shape[1]);
    let av = if ta { av.t() } else { av };
    let bv = if tb { bv.t() } else { bv };
    if av.cols != bv.rows {
        return Err(format!(
            "Gemm inner dimensions differ: A{} B{} (transA {ta}, transB {tb})",
            shape_str(&a.shape),
            shape_str(&b.shape)
        ));
    }
    Ok((av, bv))
}

/// MatMul's dimensions: batches, M, K, N, the batch strides of A and B (0:
/// B is shared), and the output shape.
struct MatMulDims {
    batches: usize,
    m: usize,
    k: usize,
    n: usize,
    sa: usize,
    sb: usize,
    out: Vec<usize>,
}

fn matmul_dims(a: &Tensor, b: &Tensor) -> R<MatMulDims> {
    let msg = || {
        format!(
            "MatMul shapes {} and {} are not supported (A [..., M, K] × B [K, N], or equal batch dimensions)",
            shape_str(&a.shape),
            shape_str(&b.shape)
        )
    };
    if a.rank() < 2 || b.rank() < 2 {
        return Err(msg());
    }
    let (m, k) = (a.shape[a.rank() - 2], a.shape[a.rank() - 1]);
    let (kb, n) = (b.shape[b.rank() - 2], b.shape[b.rank() - 1]);
    if k != kb {
        return Err(msg());
    }
    let lead = &a.shape[..a.rank() - 2];
    let batches: usize = lead.iter().product();
    let mut out = lead.to_vec();
    out.extend([m, n]);
    let sb = if b.rank() == 2 {
        0
    } else if b.shape[..b.rank() - 2] == *lead {
        k * n
    } else {
        return Err(msg());
    };
    Ok(MatMulDims {
        batches,
        m,
        k,
        n,
        sa: m * k,
        sb,
        out,
    })
}

fn transpose(x: &Tensor, perm: &[usize]) -> Tensor {
    let out: Vec<usize> = perm.iter().map(|&p| x.shape[p]).collect();
    let xs = strides(&x.shape);
    let sa: Vec<usize> = perm.iter().map(|&p| xs[p]).collect();
    let zero = vec![0; out.len()];
    let mut d = vec![0.0; x.numel()];
    for_each_broadcast(&out, &sa, &zero, |k, i, _| d[k] = x.data[i]);
    Tensor::new(out, d)
}

fn default_perm(rank: usize, perm: &Option<Vec<usize>>) -> R<Vec<usize>> {
    match perm {
        Some(p) if p.len() == rank => Ok(p.clone()),
        Some(p) => Err(format!("perm {p:?} for a tensor of rank {rank}")),
        None => Ok((0..rank).rev().collect()),
    }
}

/// The output shape of a shape-only op (Reshape, Unsqueeze, Squeeze, Flatten).
fn view_shape(op: &Op, x: &[usize]) -> R<Vec<usize>> {
    match op {
        Op::Reshape { shape, allowzero } => shape::reshape_dims(shape, x, *allowzero),
        Op::Unsqueeze { axes } => shape::unsqueeze_dims(x, axes),
        Op::Squeeze { axes } => shape::squeeze_dims(x, axes.as_deref()),
        Op::Flatten { axis: a } => {
            let r = x.len() as i64;
            let a = if *a < 0 { a + r } else { *a };
            if a < 0 || a > r {
                return Err(format!("axis {a} is out of range for rank {r}"));
            }
            let a = a as usize;
            Ok(vec![x[..a].iter().product(), x[a..].iter().product()])
        }
        _ => unreachable!(),
    }
}

/// Runs one op.
pub fn forward(op: &Op, ins: &[&Tensor]) -> R<Tensor> {
    match op {
        Op::Gemm {
            alpha,
            beta,
            trans_a,
            trans_b,
        } => {
            let (a, b) = (ins[0], ins[1]);
            let (av, bv) = gemm_views(a, b, *trans_a, *trans_b)?;
            let (m, n) = (av.rows, bv.cols);
            let mut y = Tensor::zeros(&[m, n]);
            let mut cb = 0.0;
            if let Some(c) = ins.get(2) {
                let ok = broadcast_shape(&c.shape, &[m, n]).is_some_and(|s| s == [m, n]);
                if !ok {
                    return Err(format!(
                        "Gemm bias {} does not broadcast to [{m}, {n}]",
                        shape_str(&c.shape)
                    ));
                }
                let sc = broadcast_strides(&c.shape, &[m, n]);
                let zero = [0, 0];
                for_each_broadcast(&[m, n], &sc, &zero, |k, i, _| y.data[k] = beta * c.data[i]);
                cb = 1.0;
            }
            gemm(*alpha, &a.data, av, &b.data, bv, cb, &mut y.data);
            Ok(y)
        }
        Op::MatMul => {
            let (a, b) = (ins[0], ins[1]);
            let MatMulDims {
                batches,
                m,
                k,
                n,
                sa,
                sb,
                out,
            } = matmul_dims(a, b)?;
            let mut y = Tensor::zeros(&out);
            if sb == 0 {
                // Fold the batch into the rows.
                gemm(
                    1.0,
                    &a.data,
                    View::rows(batches * m, k),
                    &b.data,
                    View::rows(k, n),
                    0.0,
                    &mut y.data,
                );
            } else {
                for i in 0..batches {
                    gemm(
                        1.0,
                        &a.data[i * sa..],
                        View::rows(m, k),
                        &b.data[i * sb..],
                        View::rows(k, n),
                        0.0,
                        &mut y.data[i * m * n..],
                    );
                }
            }
            Ok(y)
        }
        Op::Add => bin_forward(Bin::Add, ins[0], ins[1]),
        Op::Sub => bin_forward(Bin::Sub, ins[0], ins[1]),
        Op::Mul => bin_forward(Bin::Mul, ins[0], ins[1]),
        Op::Div => bin_forward(Bin::Div, ins[0], ins[1]),
        Op::Unary(u) => Ok(unary_forward(*u, ins[0])),
        Op::Concat { axis: a } => {
            let r = ins[0].rank();
            let ax = axis(*a, r)?;
            for t in ins {
                if t.rank() != r || (0..r).any(|i| i != ax && t.shape[i] != ins[0].shape[i]) {
                    return Err(format!(
                        "Concat on axis {ax}: shapes {} and {} differ off that axis",
                        shape_str(&ins[0].shape),
                        shape_str(&t.shape)
                    ));
                }
            }
            let outer: usize = ins[0].shape[..ax].iter().product();
            let mut out = ins[0].shape.clone();
            out[ax] = ins.iter().map(|t| t.shape[ax]).sum();
            let mut d = Vec::with_capacity(out.iter().product());
            let chunks: Vec<usize> = ins.iter().map(|t| t.shape[ax..].iter().product()).collect();
            for o in 0..outer {
                for (t, &c) in ins.iter().zip(&chunks) {
                    d.extend_from_slice(&t.data[o * c..(o + 1) * c]);
                }
            }
            Ok(Tensor::new(out, d))
        }
        Op::Reshape { .. } | Op::Unsqueeze { .. } | Op::Squeeze { .. } | Op::Flatten { .. } => {
            let s = view_shape(op, &ins[0].shape)?;
            Ok(ins[0].clone().reshaped(s))
        }
        Op::Transpose { perm } => {
            let p = default_perm(ins[0].rank(), perm)?;
            Ok(transpose(ins[0], &p))
        }
        Op::Expand { shape } => {
            let x = ins[0];
            let out = shape::expand_dims(&x.shape, shape)?;
            if out == x.shape {
                return Ok(x.clone());
            }
            if out
                .iter()
                .try_fold(1usize, |a, &d| a.checked_mul(d))
                .is_none_or(|n| n > MAX_EXPAND)
            {
                return Err(format!(
                    "expanding {} to {shape:?} is too large",
                    shape_str(&x.shape)
                ));
            }
            let sa = broadcast_strides(&x.shape, &out);
            let zero = vec![0; out.len()];
            let mut d = vec![0.0; out.iter().product()];
            for_each_broadcast(&out, &sa, &zero, |k, i, _| d[k] = x.data[i]);
            Ok(Tensor::new(out, d))
        }
        Op::Slice { .. } | Op::Gather { .. } => {
            let (out, offs) = selection(op, &ins[0].shape)?;
            let d = offs.iter().map(|&o| ins[0].data[o]).collect();
            Ok(Tensor::new(out, d))
        }
        Op::Constant { value } => Ok(value.clone()),
        Op::ShapeDependent => Err("a shape-dependent step was run without its input shapes".into()),
    }
}

/// For Slice and Gather: the output shape and, per output element, the
/// offset of the input element it copies.
fn selection(op: &Op, x: &[usize]) -> R<(Vec<usize>, Vec<usize>)> {
    match op {
        Op::Slice {
            starts,
            ends,
            axes,
            steps,
        } => {
            let sel = shape::slice_plan(x, starts, ends, axes.as_deref(), steps.as_deref())?;
            let n: usize = x.iter().product();
            let offs = shape::gather_axes(&(0..n).collect::<Vec<usize>>(), x, &sel);
            Ok((sel.iter().map(Vec::len).collect(), offs))
        }
        Op::Gather {
            axis: a,
            indices,
            shape: ishape,
        } => {
            let ax = axis(*a, x.len())?;
            let dim = x[ax] as i64;
            let mut ids = Vec::with_capacity(indices.len());
            for &i in indices {
                let j = if i < 0 { i + dim } else { i };
                if j < 0 || j >= dim {
                    return Err(format!(
                        "index {i} is out of range for axis {ax} of size {dim}"
                    ));
                }
                ids.push(j as usize);
            }
            let mut out = x[..ax].to_vec();
            out.extend(ishape);
            out.extend(&x[ax + 1..]);
            let outer: usize = x[..ax].iter().product();
            let inner: usize = x[ax + 1..].iter().product();
            let mut offs = Vec::with_capacity(outer * ids.len() * inner);
            for o in 0..outer {
                for &j in &ids {
                    let base = (o * x[ax] + j) * inner;
                    offs.extend(base..base + inner);
                }
            }
            Ok((out, offs))
        }
        _ => unreachable!(),
    }
}

/// Vector–Jacobian product of one op: gradients of its inputs from the
/// gradient `g` of its output, for the inputs marked in `need`.
pub fn backward(
    op: &Op,
    ins: &[&Tensor],
    y: &Tensor,
    g: &Tensor,
    need: &[bool],
) -> Vec<Option<Tensor>> {
    match op {
        Op::Gemm {
            alpha,
            beta,
            trans_a,
            trans_b,
        } => {
            let (a, b) = (ins[0], ins[1]);
            let (av, bv) = gemm_views(a, b, *trans_a, *trans_b).expect("checked in forward");
            let (m, k, n) = (av.rows, av.cols, bv.cols);
            let gv = View::rows(m, n);
            let mut out = vec![None, None, None];
            if need[0] {
                let mut ga = Tensor::zeros(&a.shape);
                if *trans_a {
                    // dA [K, M] = α op(B) · dYᵀ
                    gemm(*alpha, &b.data, bv, &g.data, gv.t(), 0.0, &mut ga.data);
                } else {
                    // dA [M, K] = α dY · op(B)ᵀ
                    gemm(*alpha, &g.data, gv, &b.data, bv.t(), 0.0, &mut ga.data);
                }
                out[0] = Some(ga);
            }
            if need[1] {
                let mut gb = Tensor::zeros(&b.shape);
                if *trans_b {
                    // dB [N, K] = α dYᵀ · op(A)
                    gemm(*alpha, &g.data, gv.t(), &a.data, av, 0.0, &mut gb.data);
                } else {
                    // dB [K, N] = α op(A)ᵀ · dY
                    gemm(*alpha, &a.data, av.t(), &g.data, gv, 0.0, &mut gb.data);
                }
                out[1] = Some(gb);
            }
            let _ = k;
            if ins.len() > 2 && need.get(2) == Some(&true) {
                out[2] = Some(reduce_to(&g.map(|v| beta * v), &ins[2].shape));
            }
            out.truncate(ins.len());
            out
        }
        Op::MatMul => {
            let (a, b) = (ins[0], ins[1]);
            let MatMulDims {
                batches,
                m,
                k,
                n,
                sa,
                sb,
                ..
            } = matmul_dims(a, b).expect("checked in forward");
            let mut ga = need[0].then(|| Tensor::zeros(&a.shape));
            let mut gb = need[1].then(|| Tensor::zeros(&b.shape));
            if sb == 0 {
                let (rows, gv) = (batches * m, View::rows(batches * m, n));
                if let Some(t) = ga.as_mut() {
                    gemm(
                        1.0,
                        &g.data,
                        gv,
                        &b.data,
                        View::rows(k, n).t(),
                        0.0,
                        &mut t.data,
                    );
                }
                if let Some(t) = gb.as_mut() {
                    gemm(
                        1.0,
                        &a.data,
                        View::rows(rows, k).t(),
                        &g.data,
                        gv,
                        0.0,
                        &mut t.data,
                    );
                }
            } else {
                for i in 0..batches {
                    let gs = &g.data[i * m * n..];
                    if let Some(t) = ga.as_mut() {
                        gemm(
                            1.0,
                            gs,
                            View::rows(m, n),
                            &b.data[i * sb..],
                            View::rows(k, n).t(),
                            0.0,
                            &mut t.data[i * sa..],
                        );
                    }
                    if let Some(t) = gb.as_mut() {
                        gemm(
                            1.0,
                            &a.data[i * sa..],
                            View::rows(m, k).t(),
                            gs,
                            View::rows(m, n),
                            0.0,
                            &mut t.data[i * sb..],
                        );
                    }
                }
            }
            vec![ga, gb]
        }
        Op::Add => bin_backward(Bin::Add, ins[0], ins[1], g, need),
        Op::Sub => bin_backward(Bin::Sub, ins[0], ins[1], g, need),
        Op::Mul => bin_backward(Bin::Mul, ins[0], ins[1], g, need),
        Op::Div => bin_backward(Bin::Div, ins[0], ins[1], g, need),
        Op::Unary(u) => vec![need[0].then(|| unary_backward(*u, ins[0], y, g))],
        Op::Concat { axis: a } => {
            let ax = axis(*a, ins[0].rank()).expect("checked in forward");
            let outer: usize = ins[0].shape[..ax].iter().product();
            let chunks: Vec<usize> = ins.iter().map(|t| t.shape[ax..].iter().product()).collect();
            let total: usize = chunks.iter().sum();
            let mut out: Vec<Option<Tensor>> = ins
                .iter()
                .zip(need)
                .map(|(t, &nd)| nd.then(|| Tensor::zeros(&t.shape)))
                .collect();
            for o in 0..outer {
                let mut off = o * total;
                for (j, &c) in chunks.iter().enumerate() {
                    if let Some(t) = out[j].as_mut() {
                        t.data[o * c..(o + 1) * c].copy_from_slice(&g.data[off..off + c]);
                    }
                    off += c;
                }
            }
            out
        }
        Op::Reshape { .. } | Op::Unsqueeze { .. } | Op::Squeeze { .. } | Op::Flatten { .. } => {
            vec![need[0].then(|| g.clone().reshaped(ins[0].shape.clone()))]
        }
        Op::Transpose { perm } => {
            let p = default_perm(ins[0].rank(), perm).expect("checked in forward");
            let mut inv = vec![0; p.len()];
            for (i, &pi) in p.iter().enumerate() {
                inv[pi] = i;
            }
            vec![need[0].then(|| transpose(g, &inv))]
        }
        Op::Expand { .. } => vec![need[0].then(|| reduce_to(g, &ins[0].shape))],
        Op::Slice { .. } | Op::Gather { .. } => vec![need[0].then(|| {
            let (_, offs) = selection(op, &ins[0].shape).expect("checked in forward");
            let mut gx = Tensor::zeros(&ins[0].shape);
            for (&o, &v) in offs.iter().zip(&g.data) {
                gx.data[o] += v;
            }
            gx
        })],
        Op::Constant { .. } | Op::ShapeDependent => vec![None; ins.len()],
    }
}

/// The packed weight of a Gemm or MatMul step whose right operand is a
/// constant: op(B) for the forward, op(B)ᵀ for the gradient of the left operand.
#[derive(Clone, Debug)]
pub struct WeightPack {
    pub forward: PackedB,
    pub backward: PackedB,
}

impl WeightPack {
    /// The packs for step `op` with right operand `b`, or `None` where the
    /// step cannot use them (a transposed left operand, a batched MatMul
    /// weight, no packed kernel on this CPU).
    pub fn new(op: &Op, b: &Tensor) -> Option<WeightPack> {
        if b.rank() != 2 {
            return None;
        }
        let (r, c) = (b.shape[0], b.shape[1]);
        // (k, n, rs, cs) of op(B), then of op(B)ᵀ.
        let ((k, n, rs, cs), (rs_t, cs_t)) = match op {
            Op::Gemm {
                trans_a: false,
                trans_b: true,
                ..
            } => ((c, r, 1, c), (c, 1)),
            Op::Gemm { trans_a: false, .. } | Op::MatMul => ((r, c, c, 1), (1, c)),
            _ => return None,
        };
        Some(WeightPack {
            forward: PackedB::new(&b.data, k, n, rs, cs)?,
            backward: PackedB::new(&b.data, n, k, rs_t, cs_t)?,
        })
    }
}

/// A row bias: the data of a Gemm C of shape [n] or [1, n].
fn bias_row(c: &Tensor, n: usize) -> Option<&[f32]> {
    let row = match c.shape.as_slice() {
        [x] => *x == n,
        [1, x] => *x == n,
        _ => false,
    };
    row.then_some(&c.data[..])
}

/// Below this many rows the unpacked kernels are faster for forward +
/// gradient (they read the weight itself both ways, and the backward finds
/// the last layers' weights still in L2); measured on the lo-paper MLP.
pub const PACK_MIN_ROWS: usize = 8;

fn rows(a: &Tensor) -> usize {
    a.shape.iter().rev().skip(1).product()
}

/// [`forward`] of a Gemm or MatMul step with its weight packed.
pub fn forward_packed(op: &Op, ins: &[&Tensor], pack: &WeightPack) -> R<Tensor> {
    let a = ins[0];
    if rows(a) < PACK_MIN_ROWS {
        return forward(op, ins);
    }
    let (k, n) = (pack.forward.k, pack.forward.n);
    match op {
        Op::Gemm { alpha, beta, .. } => {
            if a.rank() != 2 || a.shape[1] != k {
                return forward(op, ins);
            }
            let m = a.shape[0];
            let bias = match ins.get(2) {
                None => None,
                Some(c) => match bias_row(c, n) {
                    Some(b) => Some(b),
                    None => return forward(op, ins),
                },
            };
            let y = pack.forward.product(*alpha, &a.data, m, *beta, bias);
            Ok(Tensor::new(vec![m, n], y))
        }
        Op::MatMul => {
            if a.rank() < 2 || a.shape[a.rank() - 1] != k {
                return forward(op, ins);
            }
            let m: usize = a.shape[..a.rank() - 1].iter().product();
            let mut out = a.shape.clone();
            *out.last_mut().unwrap() = n;
            Ok(Tensor::new(
                out,
                pack.forward.product(1.0, &a.data, m, 0.0, None),
            ))
        }
        _ => forward(op, ins),
    }
}

/// [`backward`] of a Gemm or MatMul step with its weight packed: the
/// gradient of the left operand through the pack, the others as usual.
pub fn backward_packed(
    op: &Op,
    ins: &[&Tensor],
    y: &Tensor,
    g: &Tensor,
    need: &[bool],
    pack: &WeightPack,
) -> Vec<Option<Tensor>> {
    let a = ins[0];
    let (k, n) = (pack.forward.k, pack.forward.n);
    let alpha = match op {
        Op::Gemm { alpha, .. } => *alpha,
        _ => 1.0,
    };
    let fits = need[0]
        && a.rank() >= 2
        && a.shape[a.rank() - 1] == k
        && rows(a) >= PACK_MIN_ROWS
        && g.numel() % n.max(1) == 0;
    if !fits {
        return backward(op, ins, y, g, need);
    }
    let mut rest = need.to_vec();
    rest[0] = false;
    let mut out = if rest.iter().any(|&x| x) {
        backward(op, ins, y, g, &rest)
    } else {
        vec![None; ins.len()]
    };
    let m = a.numel() / k;
    let ga = pack.backward.product(alpha, &g.data, m, 0.0, None);
    out[0] = Some(Tensor::new(a.shape.clone(), ga));
    out
}
