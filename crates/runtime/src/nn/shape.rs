//! Integer tensors and the shape arithmetic that exporters build around
//! dynamic batch sizes (`Shape → Gather → Unsqueeze → Concat → Reshape`,
//! `ConstantOfShape`, `Equal`, `Where`, `Expand`, `Cast`, int64 `Mul`/`Add`,
//! …): the integer ops hint2 evaluates ([`IntOp`]), and the
//! [`ShapeProgram`] of a loaded graph, the integer nodes whose values depend
//! on the shapes of the inputs.
//!
//! Integer nodes whose inputs are all constants are folded when the graph
//! is loaded; the others form the program, which is evaluated from concrete
//! input shapes when the graph is specialized (see `exec.rs`). An integer
//! value computed from float *data* (not shapes) cannot be evaluated this
//! way, and the loader refuses it naming the node.
//!
//! Semantics follow the ONNX operator specification: integer `Div`
//! truncates toward zero (as ONNX Runtime's does), `Mod` follows `fmod`,
//! booleans are 0 and 1, and negative axes and indices count from the end.

use super::onnx::{self, AttrValue};
use super::tensor::{broadcast_shape, broadcast_strides, for_each_broadcast, strides};

/// A dense int64 tensor (booleans as 0/1), row-major.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct IntTensor {
    pub shape: Vec<usize>,
    pub data: Vec<i64>,
}

impl IntTensor {
    pub fn vector(v: Vec<i64>) -> IntTensor {
        IntTensor {
            shape: vec![v.len()],
            data: v,
        }
    }

    pub fn scalar(x: i64) -> IntTensor {
        IntTensor {
            shape: vec![],
            data: vec![x],
        }
    }

    fn numel(&self) -> usize {
        self.data.len()
    }
}

type R<T> = Result<T, String>;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IntBin {
    Add,
    Sub,
    Mul,
    Div,
    Mod,
    Equal,
    Less,
    Greater,
    LessOrEqual,
    GreaterOrEqual,
    And,
    Or,
    Max,
    Min,
}

/// An integer op, with its attributes resolved.
#[derive(Clone, Debug, PartialEq)]
pub enum IntOp {
    /// The shape of input 0 (which may be a float value), `[start, end)`.
    Shape {
        start: i64,
        end: Option<i64>,
    },
    /// The element count of input 0.
    Size,
    Gather {
        axis: i64,
    },
    /// Inputs: data, starts, ends, [axes], [steps].
    Slice,
    /// Opset < 10: starts, ends and axes are attributes.
    SliceAttrs {
        starts: Vec<i64>,
        ends: Vec<i64>,
        axes: Option<Vec<i64>>,
    },
    Concat {
        axis: i64,
    },
    /// `None`: the axes are input 1.
    Unsqueeze {
        axes: Option<Vec<i64>>,
    },
    /// `None`: the axes are input 1, or every axis of size 1 without it.
    Squeeze {
        axes: Option<Vec<i64>>,
    },
    Reshape {
        allowzero: bool,
    },
    Flatten {
        axis: i64,
    },
    Transpose {
        perm: Option<Vec<usize>>,
    },
    /// Identity, and Cast between integer types.
    Identity,
    /// Cast to bool: nonzero → 1.
    CastBool,
    Bin(IntBin),
    Neg,
    Abs,
    Not,
    Where,
    ConstantOfShape {
        value: i64,
    },
    Expand,
    Range,
    Tile,
    ReduceProd {
        keepdims: bool,
        axes: Option<Vec<i64>>,
    },
}

/// Whether an ONNX element type is an integer or boolean type hint2 keeps as i64.
pub fn is_int_type(t: i32) -> bool {
    matches!(t, 2 | 3 | 4 | 5 | onnx::INT32 | onnx::INT64 | 9 | 12 | 13)
}

/// Whether an ONNX element type is a float type hint2 computes in f32.
pub fn is_float_type(t: i32) -> bool {
    matches!(t, onnx::FLOAT | onnx::DOUBLE | 10 | 16)
}

/// The kind of value a node's output is, from the kinds of its inputs
/// (`true` = integer); `None` when the op is not one hint2 knows the typing
/// of (then it is treated as float and refused later if unsupported).
pub fn output_is_int(n: &onnx::Node, input_is_int: &dyn Fn(usize) -> Option<bool>) -> bool {
    let attr_int = |name: &str| {
        n.attributes
            .iter()
            .find(|a| a.name == name)
            .and_then(|a| match &a.value {
                AttrValue::Int(i) => Some(*i),
                _ => None,
            })
    };
    match n.op_type.as_str() {
        "Shape" | "Size" | "Equal" | "Less" | "Greater" | "LessOrEqual" | "GreaterOrEqual"
        | "Not" | "And" | "Or" | "Xor" | "NonZero" | "ArgMax" | "ArgMin" => true,
        "Cast" => attr_int("to").is_some_and(|t| is_int_type(t as i32)),
        "ConstantOfShape" => n.attributes.iter().any(|a| {
            a.name == "value"
                && matches!(&a.value, AttrValue::Tensor(t) if is_int_type(t.data_type))
        }),
        "Where" => input_is_int(1).unwrap_or(false),
        "Gather" | "Slice" | "Unsqueeze" | "Squeeze" | "Reshape" | "Expand" | "Identity"
        | "Flatten" | "Transpose" | "Neg" | "Abs" | "Tile" | "ReduceProd" | "ReduceSum"
        | "Split" => input_is_int(0).unwrap_or(false),
        "Add" | "Sub" | "Mul" | "Div" | "Mod" | "Max" | "Min" | "Concat" | "Range" => {
            (0..n.inputs.len()).any(|i| input_is_int(i).unwrap_or(false))
        }
        _ => false,
    }
}

fn attr<'a>(n: &'a onnx::Node, name: &str) -> Option<&'a AttrValue> {
    n.attributes
        .iter()
        .find(|a| a.name == name)
        .map(|a| &a.value)
}

fn i_attr(n: &onnx::Node, name: &str, default: i64) -> R<i64> {
    match attr(n, name) {
        None => Ok(default),
        Some(AttrValue::Int(i)) => Ok(*i),
        Some(_) => Err(format!("attribute `{name}` must be an integer")),
    }
}

fn ints_attr(n: &onnx::Node, name: &str) -> R<Option<Vec<i64>>> {
    match attr(n, name) {
        None => Ok(None),
        Some(AttrValue::Ints(v)) => Ok(Some(v.clone())),
        Some(_) => Err(format!("attribute `{name}` must be integers")),
    }
}

impl IntOp {
    /// The integer op of a node whose output is an integer tensor; `Err`
    /// when hint2 does not evaluate it.
    pub fn from_node(n: &onnx::Node, opset: i64) -> R<IntOp> {
        let bin = |b| Ok(IntOp::Bin(b));
        match n.op_type.as_str() {
            "Shape" => Ok(IntOp::Shape {
                start: i_attr(n, "start", 0)?,
                end: match attr(n, "end") {
                    Some(AttrValue::Int(e)) => Some(*e),
                    _ => None,
                },
            }),
            "Size" => Ok(IntOp::Size),
            "Gather" => Ok(IntOp::Gather {
                axis: i_attr(n, "axis", 0)?,
            }),
            "Slice" if opset >= 10 => Ok(IntOp::Slice),
            "Slice" => Ok(IntOp::SliceAttrs {
                starts: ints_attr(n, "starts")?.ok_or("attribute `starts` is required")?,
                ends: ints_attr(n, "ends")?.ok_or("attribute `ends` is required")?,
                axes: ints_attr(n, "axes")?,
            }),
            "Concat" => Ok(IntOp::Concat {
                axis: i_attr(n, "axis", i64::MIN).and_then(|a| {
                    if a == i64::MIN {
                        Err("attribute `axis` is required".into())
                    } else {
                        Ok(a)
                    }
                })?,
            }),
            "Unsqueeze" if opset >= 13 => Ok(IntOp::Unsqueeze { axes: None }),
            "Unsqueeze" => Ok(IntOp::Unsqueeze {
                axes: Some(ints_attr(n, "axes")?.ok_or("attribute `axes` is required")?),
            }),
            "Squeeze" if opset >= 13 => Ok(IntOp::Squeeze { axes: None }),
            "Squeeze" => Ok(IntOp::Squeeze {
                axes: Some(ints_attr(n, "axes")?.unwrap_or_default()),
            }),
            "Reshape" => Ok(IntOp::Reshape {
                allowzero: i_attr(n, "allowzero", 0)? != 0,
            }),
            "Flatten" => Ok(IntOp::Flatten {
                axis: i_attr(n, "axis", 1)?,
            }),
            "Transpose" => Ok(IntOp::Transpose {
                perm: ints_attr(n, "perm")?.map(|v| v.iter().map(|&x| x as usize).collect()),
            }),
            "Identity" => Ok(IntOp::Identity),
            "Cast" => {
                if i_attr(n, "to", 0)? == 9 {
                    Ok(IntOp::CastBool)
                } else {
                    Ok(IntOp::Identity)
                }
            }
            "Add" => bin(IntBin::Add),
            "Sub" => bin(IntBin::Sub),
            "Mul" => bin(IntBin::Mul),
            "Div" => bin(IntBin::Div),
            "Mod" => bin(IntBin::Mod),
            "Equal" => bin(IntBin::Equal),
            "Less" => bin(IntBin::Less),
            "Greater" => bin(IntBin::Greater),
            "LessOrEqual" => bin(IntBin::LessOrEqual),
            "GreaterOrEqual" => bin(IntBin::GreaterOrEqual),
            "And" => bin(IntBin::And),
            "Or" => bin(IntBin::Or),
            "Max" if n.inputs.len() == 2 => bin(IntBin::Max),
            "Min" if n.inputs.len() == 2 => bin(IntBin::Min),
            "Neg" => Ok(IntOp::Neg),
            "Abs" => Ok(IntOp::Abs),
            "Not" => Ok(IntOp::Not),
            "Where" => Ok(IntOp::Where),
            "ConstantOfShape" => {
                let value = match attr(n, "value") {
                    Some(AttrValue::Tensor(t)) => {
                        let v = t.to_i64().map_err(|e| e.0)?;
                        *v.first().ok_or("`value` is empty")?
                    }
                    _ => 0,
                };
                Ok(IntOp::ConstantOfShape { value })
            }
            "Expand" => Ok(IntOp::Expand),
            "Range" => Ok(IntOp::Range),
            "Tile" => Ok(IntOp::Tile),
            "ReduceProd" => Ok(IntOp::ReduceProd {
                keepdims: i_attr(n, "keepdims", 1)? != 0,
                axes: if opset >= 18 {
                    None
                } else {
                    ints_attr(n, "axes")?
                },
            }),
            other => Err(format!(
                "integer operator `{other}` is not supported in shape computations"
            )),
        }
    }

    /// Whether the op reads only the shape of input 0 (so it may be a float value).
    pub fn reads_shape_only(&self) -> bool {
        matches!(self, IntOp::Shape { .. } | IntOp::Size)
    }
}

/// An input of an integer op: an integer tensor, the shape of a float
/// value (for `Shape` and `Size`), or absent (an optional input left out).
#[derive(Clone, Copy, Debug)]
pub enum In<'a> {
    Int(&'a IntTensor),
    ShapeOf(&'a [usize]),
    Absent,
}

fn to_dims(v: &[i64], what: &str) -> R<Vec<usize>> {
    v.iter()
        .map(|&d| usize::try_from(d).map_err(|_| format!("{what}: negative dimension {d}")))
        .collect()
}

/// A bound on the element count of any integer tensor hint2 computes
/// (shapes are small; this keeps a hostile model from allocating).
const MAX_INT_ELEMS: usize = 1 << 20;

fn check_size(shape: &[usize]) -> R<usize> {
    shape
        .iter()
        .try_fold(1usize, |a, &d| a.checked_mul(d))
        .filter(|&n| n <= MAX_INT_ELEMS)
        .ok_or_else(|| format!("an integer tensor of shape {shape:?} is too large"))
}

/// `Slice` index arithmetic for one axis of size `dim` (ONNX's clamping
/// rules): the selected indices.
pub fn slice_indices(dim: usize, start: i64, end: i64, step: i64) -> R<Vec<usize>> {
    if step == 0 {
        return Err("slice step 0".into());
    }
    let d = dim as i64;
    let clamp = |x: i64, lo: i64, hi: i64| x.max(lo).min(hi);
    let adj = |x: i64| if x < 0 { x.saturating_add(d) } else { x };
    let mut out = Vec::new();
    if step > 0 {
        let (s, e) = (clamp(adj(start), 0, d), clamp(adj(end), 0, d));
        let mut i = s;
        while i < e {
            out.push(i as usize);
            i += step;
        }
    } else {
        let (s, e) = (clamp(adj(start), 0, d - 1), clamp(adj(end), -1, d - 1));
        let mut i = s;
        while i > e {
            out.push(i as usize);
            i += step;
        }
    }
    Ok(out)
}

/// The per-axis selections of a Slice on a tensor of `shape`.
pub fn slice_plan(
    shape: &[usize],
    starts: &[i64],
    ends: &[i64],
    axes: Option<&[i64]>,
    steps: Option<&[i64]>,
) -> R<Vec<Vec<usize>>> {
    if starts.len() != ends.len() {
        return Err(format!("{} starts but {} ends", starts.len(), ends.len()));
    }
    let mut sel: Vec<Vec<usize>> = shape.iter().map(|&d| (0..d).collect()).collect();
    let mut seen = vec![false; shape.len()];
    for i in 0..starts.len() {
        let ax = match axes {
            Some(a) => super::ops::axis(*a.get(i).ok_or("fewer axes than starts")?, shape.len())?,
            None => i,
        };
        if ax >= shape.len() {
            return Err(format!("slice axis {ax} for rank {}", shape.len()));
        }
        if seen[ax] {
            return Err(format!("slice axis {ax} repeated"));
        }
        seen[ax] = true;
        let step = match steps {
            Some(s) => *s.get(i).ok_or("fewer steps than starts")?,
            None => 1,
        };
        sel[ax] = slice_indices(shape[ax], starts[i], ends[i], step)?;
    }
    Ok(sel)
}

/// Gathers `src` (of `shape`) at the per-axis selections into a new row-major buffer.
pub fn gather_axes<T: Copy>(src: &[T], shape: &[usize], sel: &[Vec<usize>]) -> Vec<T> {
    let st = strides(shape);
    let out: Vec<usize> = sel.iter().map(Vec::len).collect();
    let n: usize = out.iter().product();
    let mut v = Vec::with_capacity(n);
    if n == 0 {
        return v;
    }
    let mut idx = vec![0usize; out.len()];
    loop {
        let off: usize = idx
            .iter()
            .enumerate()
            .map(|(a, &i)| sel[a][i] * st[a])
            .sum();
        v.push(src[off]);
        let mut a = out.len();
        loop {
            if a == 0 {
                return v;
            }
            a -= 1;
            idx[a] += 1;
            if idx[a] < out[a] {
                break;
            }
            idx[a] = 0;
        }
    }
}

/// The output shape of Reshape: `spec` with −1 inferred and, unless
/// `allowzero`, 0 copying the input's dimension.
pub fn reshape_dims(spec: &[i64], x: &[usize], allowzero: bool) -> R<Vec<usize>> {
    let total: usize = x.iter().product();
    let mut out = Vec::with_capacity(spec.len());
    let mut infer = None;
    if spec.iter().filter(|&&d| d == -1).count() > 1 {
        return Err(format!("shape {spec:?}: more than one −1"));
    }
    if allowzero && spec.contains(&0) && spec.contains(&-1) {
        return Err(format!(
            "shape {spec:?}: 0 and −1 together with allowzero = 1"
        ));
    }
    for (i, &d) in spec.iter().enumerate() {
        match d {
            0 if !allowzero => out.push(*x.get(i).ok_or_else(|| {
                format!(
                    "shape {spec:?}: 0 at axis {i} but the input has rank {}",
                    x.len()
                )
            })?),
            -1 => {
                infer = Some(i);
                out.push(1);
            }
            d if d < -1 => {
                return Err(format!(
                    "shape {spec:?}: negative dimension {d} at axis {i}"
                ));
            }
            d => {
                out.push(usize::try_from(d).map_err(|_| {
                    format!("shape {spec:?}: dimension {d} at axis {i} is too large")
                })?)
            }
        }
    }
    let bad = || format!("cannot reshape {x:?} to {spec:?}");
    let known = out
        .iter()
        .try_fold(1usize, |a, &d| a.checked_mul(d))
        .ok_or_else(bad)?;
    if let Some(i) = infer {
        if known == 0 || total % known != 0 {
            return Err(bad());
        }
        out[i] = total / known;
    } else if known != total {
        return Err(bad());
    }
    Ok(out)
}

/// The output shape of Unsqueeze.
pub fn unsqueeze_dims(x: &[usize], axes: &[i64]) -> R<Vec<usize>> {
    let r = x.len() + axes.len();
    let mut ax: Vec<usize> = axes
        .iter()
        .map(|&a| super::ops::axis(a, r))
        .collect::<R<_>>()?;
    ax.sort_unstable();
    if ax.windows(2).any(|w| w[0] == w[1]) {
        return Err(format!("repeated axes {axes:?}"));
    }
    let mut it = x.iter();
    Ok((0..r)
        .map(|i| {
            if ax.contains(&i) {
                1
            } else {
                *it.next().unwrap()
            }
        })
        .collect())
}

/// The output shape of Squeeze (`None`: every axis of size 1).
pub fn squeeze_dims(x: &[usize], axes: Option<&[i64]>) -> R<Vec<usize>> {
    let ax: Vec<usize> = match axes {
        Some(a) if !a.is_empty() => a
            .iter()
            .map(|&a| super::ops::axis(a, x.len()))
            .collect::<R<_>>()?,
        _ => (0..x.len()).filter(|&i| x[i] == 1).collect(),
    };
    for &a in &ax {
        if x[a] != 1 {
            return Err(format!("cannot squeeze axis {a} of size {}", x[a]));
        }
    }
    Ok((0..x.len())
        .filter(|i| !ax.contains(i))
        .map(|i| x[i])
        .collect())
}

/// ONNX Expand's output shape: the bidirectional broadcast of `x` and `shape`.
pub fn expand_dims(x: &[usize], shape: &[i64]) -> R<Vec<usize>> {
    let s = to_dims(shape, "Expand shape")?;
    broadcast_shape(x, &s).ok_or_else(|| format!("cannot expand {x:?} to {shape:?}"))
}

fn int_of(i: &In<'_>, what: &str) -> R<IntTensor> {
    match i {
        In::Int(t) => Ok((*t).clone()),
        In::ShapeOf(_) => Err(format!("{what}: a float tensor where integers are needed")),
        In::Absent => Err(format!("{what}: missing")),
    }
}

fn vec_of(i: &In<'_>, what: &str) -> R<Vec<i64>> {
    Ok(int_of(i, what)?.data)
}

fn shape_of(i: &In<'_>) -> R<Vec<usize>> {
    match i {
        In::Int(t) => Ok(t.shape.clone()),
        In::ShapeOf(s) => Ok(s.to_vec()),
        In::Absent => Err("missing input".into()),
    }
}

fn opt_vec(ins: &[In<'_>], k: usize, what: &str) -> R<Option<Vec<i64>>> {
    match ins.get(k) {
        None | Some(In::Absent) => Ok(None),
        Some(i) => vec_of(i, what).map(Some),
    }
}

fn binary(b: IntBin, x: &IntTensor, y: &IntTensor) -> R<IntTensor> {
    let out = broadcast_shape(&x.shape, &y.shape)
        .ok_or_else(|| format!("shapes {:?} and {:?} do not broadcast", x.shape, y.shape))?;
    check_size(&out)?;
    let (sa, sb) = (
        broadcast_strides(&x.shape, &out),
        broadcast_strides(&y.shape, &out),
    );
    let mut d = vec![0i64; out.iter().product()];
    let mut bad = None;
    for_each_broadcast(&out, &sa, &sb, |k, i, j| {
        let (a, c) = (x.data[i], y.data[j]);
        d[k] = match b {
            IntBin::Add => a.wrapping_add(c),
            IntBin::Sub => a.wrapping_sub(c),
            IntBin::Mul => a.wrapping_mul(c),
            IntBin::Div | IntBin::Mod if c == 0 => {
                bad = Some("integer division by zero");
                0
            }
            IntBin::Div => a.wrapping_div(c),
            IntBin::Mod => a.wrapping_rem(c),
            IntBin::Equal => i64::from(a == c),
            IntBin::Less => i64::from(a < c),
            IntBin::Greater => i64::from(a > c),
            IntBin::LessOrEqual => i64::from(a <= c),
            IntBin::GreaterOrEqual => i64::from(a >= c),
            IntBin::And => i64::from(a != 0 && c != 0),
            IntBin::Or => i64::from(a != 0 || c != 0),
            IntBin::Max => a.max(c),
            IntBin::Min => a.min(c),
        }
    });
    if let Some(e) = bad {
        return Err(e.into());
    }
    Ok(IntTensor {
        shape: out,
        data: d,
    })
}

fn map(x: &IntTensor, f: impl Fn(i64) -> i64) -> IntTensor {
    IntTensor {
        shape: x.shape.clone(),
        data: x.data.iter().map(|&v| f(v)).collect(),
    }
}

/// Broadcasts `x` to `out` (which it must broadcast to).
fn broadcast_to(x: &IntTensor, out: &[usize]) -> IntTensor {
    let sa = broadcast_strides(&x.shape, out);
    let zero = vec![0; out.len()];
    let mut d = vec![0i64; out.iter().product()];
    for_each_broadcast(out, &sa, &zero, |k, i, _| d[k] = x.data[i]);
    IntTensor {
        shape: out.to_vec(),
        data: d,
    }
}

/// Runs one integer op.
pub fn eval(op: &IntOp, ins: &[In<'_>]) -> R<IntTensor> {
    let first = || ins.first().copied().unwrap_or(In::Absent);
    let x = || int_of(&first(), "input 0");
    let y = |k: usize| int_of(ins.get(k).unwrap_or(&In::Absent), &format!("input {k}"));
    let out = match op {
        IntOp::Shape { start, end } => {
            let s = shape_of(&first())?;
            let r = s.len() as i64;
            let c = |v: i64| (if v < 0 { v + r } else { v }).clamp(0, r) as usize;
            let (a, b) = (c(*start), c(end.unwrap_or(r)));
            IntTensor::vector(s[a..b.max(a)].iter().map(|&d| d as i64).collect())
        }
        IntOp::Size => IntTensor::scalar(shape_of(&first())?.iter().product::<usize>() as i64),
        IntOp::Gather { axis } => {
            let (x, idx) = (x()?, y(1)?);
            let ax = super::ops::axis(*axis, x.shape.len())?;
            let dim = x.shape[ax] as i64;
            let mut ids = Vec::with_capacity(idx.numel());
            for &i in &idx.data {
                let j = if i < 0 { i + dim } else { i };
                if j < 0 || j >= dim {
                    return Err(format!(
                        "index {i} is out of range for axis {ax} of size {dim}"
                    ));
                }
                ids.push(j as usize);
            }
            let mut shape = x.shape[..ax].to_vec();
            shape.extend(&idx.shape);
            shape.extend(&x.shape[ax + 1..]);
            check_size(&shape)?;
            let outer: usize = x.shape[..ax].iter().product();
            let inner: usize = x.shape[ax + 1..].iter().product();
            let mut d = Vec::with_capacity(shape.iter().product());
            for o in 0..outer {
                for &j in &ids {
                    let base = (o * x.shape[ax] + j) * inner;
                    d.extend_from_slice(&x.data[base..base + inner]);
                }
            }
            IntTensor { shape, data: d }
        }
        IntOp::Slice | IntOp::SliceAttrs { .. } => {
            let x = x()?;
            let (starts, ends, axes, steps) = match op {
                IntOp::SliceAttrs { starts, ends, axes } => {
                    (starts.clone(), ends.clone(), axes.clone(), None)
                }
                _ => (
                    y(1)?.data,
                    y(2)?.data,
                    opt_vec(ins, 3, "axes")?,
                    opt_vec(ins, 4, "steps")?,
                ),
            };
            let sel = slice_plan(&x.shape, &starts, &ends, axes.as_deref(), steps.as_deref())?;
            IntTensor {
                shape: sel.iter().map(Vec::len).collect(),
                data: gather_axes(&x.data, &x.shape, &sel),
            }
        }
        IntOp::Concat { axis } => {
            let ts: Vec<IntTensor> = (0..ins.len()).map(y).collect::<R<_>>()?;
            let r = ts.first().ok_or("no inputs")?.shape.len();
            let ax = super::ops::axis(*axis, r)?;
            for t in &ts {
                if t.shape.len() != r || (0..r).any(|i| i != ax && t.shape[i] != ts[0].shape[i]) {
                    return Err(format!(
                        "Concat on axis {ax}: shapes {:?} and {:?} differ off that axis",
                        ts[0].shape, t.shape
                    ));
                }
            }
            let mut shape = ts[0].shape.clone();
            shape[ax] = ts.iter().map(|t| t.shape[ax]).sum();
            check_size(&shape)?;
            let outer: usize = shape[..ax].iter().product();
            let mut d = Vec::new();
            for o in 0..outer {
                for t in &ts {
                    let c: usize = t.shape[ax..].iter().product();
                    d.extend_from_slice(&t.data[o * c..(o + 1) * c]);
                }
            }
            IntTensor { shape, data: d }
        }
        IntOp::Unsqueeze { axes } => {
            let x = x()?;
            let axes = match axes {
                Some(a) => a.clone(),
                None => y(1)?.data,
            };
            IntTensor {
                shape: unsqueeze_dims(&x.shape, &axes)?,
                data: x.data,
            }
        }
        IntOp::Squeeze { axes } => {
            let x = x()?;
            let axes = match axes {
                Some(a) => Some(a.clone()),
                None => opt_vec(ins, 1, "axes")?,
            };
            IntTensor {
                shape: squeeze_dims(&x.shape, axes.as_deref())?,
                data: x.data,
            }
        }
        IntOp::Reshape { allowzero } => {
            let x = x()?;
            IntTensor {
                shape: reshape_dims(&y(1)?.data, &x.shape, *allowzero)?,
                data: x.data,
            }
        }
        IntOp::Flatten { axis } => {
            let x = x()?;
            let r = x.shape.len() as i64;
            let a = if *axis < 0 { axis + r } else { *axis };
            if a < 0 || a > r {
                return Err(format!("axis {axis} is out of range for rank {r}"));
            }
            let a = a as usize;
            IntTensor {
                shape: vec![x.shape[..a].iter().product(), x.shape[a..].iter().product()],
                data: x.data,
            }
        }
        IntOp::Transpose { perm } => {
            let x = x()?;
            let r = x.shape.len();
            let p: Vec<usize> = perm.clone().unwrap_or_else(|| (0..r).rev().collect());
            let mut s = p.clone();
            s.sort_unstable();
            if s != (0..r).collect::<Vec<_>>() {
                return Err(format!("perm {p:?} for rank {r}"));
            }
            let st = strides(&x.shape);
            let shape: Vec<usize> = p.iter().map(|&a| x.shape[a]).collect();
            let pst: Vec<usize> = p.iter().map(|&a| st[a]).collect();
            let zero = vec![0; r];
            let mut d = vec![0i64; x.numel()];
            for_each_broadcast(&shape, &pst, &zero, |k, i, _| d[k] = x.data[i]);
            IntTensor { shape, data: d }
        }
        IntOp::Identity => x()?,
        IntOp::CastBool => map(&x()?, |v| i64::from(v != 0)),
        IntOp::Bin(b) => binary(*b, &x()?, &y(1)?)?,
        IntOp::Neg => map(&x()?, i64::wrapping_neg),
        IntOp::Abs => map(&x()?, i64::wrapping_abs),
        IntOp::Not => map(&x()?, |v| i64::from(v == 0)),
        IntOp::Where => {
            let (c, a, b) = (x()?, y(1)?, y(2)?);
            let s1 = broadcast_shape(&c.shape, &a.shape);
            let out = s1
                .and_then(|s| broadcast_shape(&s, &b.shape))
                .ok_or_else(|| {
                    format!(
                        "Where shapes {:?}, {:?}, {:?} do not broadcast",
                        c.shape, a.shape, b.shape
                    )
                })?;
            check_size(&out)?;
            let (c, a, b) = (
                broadcast_to(&c, &out),
                broadcast_to(&a, &out),
                broadcast_to(&b, &out),
            );
            IntTensor {
                data: (0..c.numel())
                    .map(|k| if c.data[k] != 0 { a.data[k] } else { b.data[k] })
                    .collect(),
                shape: out,
            }
        }
        IntOp::ConstantOfShape { value } => {
            let shape = to_dims(&x()?.data, "ConstantOfShape")?;
            let n = check_size(&shape)?;
            IntTensor {
                shape,
                data: vec![*value; n],
            }
        }
        IntOp::Expand => {
            let x = x()?;
            let out = expand_dims(&x.shape, &y(1)?.data)?;
            check_size(&out)?;
            broadcast_to(&x, &out)
        }
        IntOp::Range => {
            let (s, l, d) = (y(0)?, y(1)?, y(2)?);
            let one = |t: &IntTensor| t.data.first().copied().filter(|_| t.numel() == 1);
            let (Some(s), Some(l), Some(d)) = (one(&s), one(&l), one(&d)) else {
                return Err("Range needs scalar start, limit and delta".into());
            };
            if d == 0 {
                return Err("Range with delta 0".into());
            }
            let n = ((l - s) as f64 / d as f64).ceil().max(0.0) as usize;
            check_size(&[n])?;
            IntTensor::vector((0..n as i64).map(|i| s + i * d).collect())
        }
        IntOp::Tile => {
            let (x, reps) = (x()?, y(1)?.data);
            if reps.len() != x.shape.len() {
                return Err(format!("Tile repeats {reps:?} for rank {}", x.shape.len()));
            }
            let reps = to_dims(&reps, "Tile")?;
            let shape: Vec<usize> = x.shape.iter().zip(&reps).map(|(a, b)| a * b).collect();
            check_size(&shape)?;
            let sel: Vec<Vec<usize>> = shape
                .iter()
                .zip(&x.shape)
                .map(|(&n, &d)| (0..n).map(|i| i % d.max(1)).collect())
                .collect();
            IntTensor {
                data: gather_axes(&x.data, &x.shape, &sel),
                shape,
            }
        }
        IntOp::ReduceProd { keepdims, axes } => {
            let x = x()?;
            let axes = match axes {
                Some(a) => Some(a.clone()),
                None => opt_vec(ins, 1, "axes")?,
            };
            let r = x.shape.len();
            let ax: Vec<usize> = match axes {
                Some(a) if !a.is_empty() => a
                    .iter()
                    .map(|&a| super::ops::axis(a, r))
                    .collect::<R<_>>()?,
                _ => (0..r).collect(),
            };
            let kept: Vec<usize> = (0..r)
                .map(|i| if ax.contains(&i) { 1 } else { x.shape[i] })
                .collect();
            let mut acc = IntTensor {
                data: vec![1; kept.iter().product()],
                shape: kept.clone(),
            };
            let s = broadcast_strides(&kept, &x.shape);
            let zero = vec![0; r];
            for_each_broadcast(&x.shape, &s, &zero, |k, o, _| {
                acc.data[o] = acc.data[o].wrapping_mul(x.data[k])
            });
            if !keepdims {
                acc.shape = (0..r)
                    .filter(|i| !ax.contains(i))
                    .map(|i| kept[i])
                    .collect();
            }
            acc
        }
    };
    check_size(&out.shape)?;
    Ok(out)
}

/// Where an integer op's input comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum Src {
    /// A float slot of the graph (only its shape is read).
    Float(usize),
    /// The value of an earlier node of the program.
    Node(usize),
    Const(IntTensor),
    Absent,
}

/// One integer node of the program.
#[derive(Clone, Debug, PartialEq)]
pub struct IntNode {
    pub op: IntOp,
    pub inputs: Vec<Src>,
    /// How many float steps precede the node: it reads only slots before
    /// `first_step_slot + at_step`.
    pub at_step: usize,
    /// The ONNX node, for messages ("node 7 (Gather `/Gather_1`)").
    pub label: String,
}

/// A float step whose integer arguments depend on the input shapes: the ONNX
/// node is resolved again, with those arguments, at specialization.
#[derive(Clone, Debug, PartialEq)]
pub struct ShapedStep {
    pub step: usize,
    pub node: onnx::Node,
    /// The integer inputs of the node, by name.
    pub ints: Vec<(String, Src)>,
    pub label: String,
}

/// The integer nodes of a graph that depend on input shapes, and the float
/// steps that read them. Empty for a graph whose shapes are all constant.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ShapeProgram {
    pub nodes: Vec<IntNode>,
    pub steps: Vec<ShapedStep>,
    pub opset: i64,
}

impl ShapeProgram {
    pub fn is_empty(&self) -> bool {
        self.steps.is_empty()
    }

    /// Renumbers float slots (after a permutation of the graph's inputs).
    pub fn remap_slots(&mut self, f: impl Fn(usize) -> usize) {
        let fix = |s: &mut Src| {
            if let Src::Float(x) = s {
                *x = f(*x);
            }
        };
        for n in &mut self.nodes {
            n.inputs.iter_mut().for_each(fix);
        }
        for s in &mut self.steps {
            s.ints.iter_mut().for_each(|(_, s)| fix(s));
        }
    }
}
