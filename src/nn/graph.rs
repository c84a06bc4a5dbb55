//! An executable graph: ONNX nodes resolved into [`Op`]s over numbered value
//! slots, checked on load, and written back to ONNX.
//!
//! Slots: the graph's inputs first, then its parameters (float initializers
//! and float `Constant`s), then one slot per step, in order. Integer
//! constants (shapes, axes) are not values: they are folded into the ops that
//! read them, so every runtime value is an f32 [`Tensor`].
//!
//! Invariants of a loaded graph: steps are in topological order (every input
//! slot is an input, a parameter or an earlier step); every op is one of the
//! supported set with its attributes resolved; every output names a slot.
//! Shapes are checked when the graph runs (each op names itself in its error).

use std::collections::HashMap;
use std::fmt;

use super::onnx::{self, AttrValue, Dim};
use super::tensor::Tensor;

/// The supported ONNX operators (listed in `docs/bundle.md`).
pub const SUPPORTED: &[&str] = &[
    "Gemm",
    "MatMul",
    "Add",
    "Sub",
    "Mul",
    "Div",
    "Neg",
    "Relu",
    "LeakyRelu",
    "Tanh",
    "Sigmoid",
    "Softplus",
    "Mish",
    "Exp",
    "Log",
    "Abs",
    "Sin",
    "Cos",
    "Sqrt",
    "Identity",
    "Dropout",
    "Concat",
    "Reshape",
    "Unsqueeze",
    "Squeeze",
    "Flatten",
    "Transpose",
    "Constant",
];

/// The opset hint2 writes.
pub const OPSET: i64 = 18;

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Unary {
    Neg,
    Relu,
    LeakyRelu(f32),
    Tanh,
    Sigmoid,
    Softplus,
    Mish,
    Exp,
    Log,
    Abs,
    Sin,
    Cos,
    Sqrt,
    Identity,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Op {
    Gemm {
        alpha: f32,
        beta: f32,
        trans_a: bool,
        trans_b: bool,
    },
    MatMul,
    Add,
    Sub,
    Mul,
    Div,
    Unary(Unary),
    Concat {
        axis: i64,
    },
    /// ONNX Reshape with a constant shape (0 copies a dimension, −1 infers one).
    Reshape {
        shape: Vec<i64>,
    },
    Unsqueeze {
        axes: Vec<i64>,
    },
    /// No axes: every dimension of size 1.
    Squeeze {
        axes: Option<Vec<i64>>,
    },
    Flatten {
        axis: i64,
    },
    /// No permutation: reverse the axes.
    Transpose {
        perm: Option<Vec<usize>>,
    },
}

impl Op {
    pub fn op_type(&self) -> &'static str {
        match self {
            Op::Gemm { .. } => "Gemm",
            Op::MatMul => "MatMul",
            Op::Add => "Add",
            Op::Sub => "Sub",
            Op::Mul => "Mul",
            Op::Div => "Div",
            Op::Unary(u) => match u {
                Unary::Neg => "Neg",
                Unary::Relu => "Relu",
                Unary::LeakyRelu(_) => "LeakyRelu",
                Unary::Tanh => "Tanh",
                Unary::Sigmoid => "Sigmoid",
                Unary::Softplus => "Softplus",
                Unary::Mish => "Mish",
                Unary::Exp => "Exp",
                Unary::Log => "Log",
                Unary::Abs => "Abs",
                Unary::Sin => "Sin",
                Unary::Cos => "Cos",
                Unary::Sqrt => "Sqrt",
                Unary::Identity => "Identity",
            },
            Op::Concat { .. } => "Concat",
            Op::Reshape { .. } => "Reshape",
            Op::Unsqueeze { .. } => "Unsqueeze",
            Op::Squeeze { .. } => "Squeeze",
            Op::Flatten { .. } => "Flatten",
            Op::Transpose { .. } => "Transpose",
        }
    }
}

/// A graph input or output: its name and dims (`None` = symbolic, e.g. batch).
#[derive(Clone, Debug, PartialEq)]
pub struct Port {
    pub name: String,
    pub dims: Vec<Option<usize>>,
}

impl fmt::Display for Port {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let d: Vec<String> = self
            .dims
            .iter()
            .map(|d| d.map_or("batch".to_string(), |n| n.to_string()))
            .collect();
        write!(f, "{} [{}]", self.name, d.join(", "))
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Param {
    pub name: String,
    pub tensor: Tensor,
    /// Initializers are trainable; `Constant` nodes are not.
    pub trainable: bool,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Step {
    pub op: Op,
    pub inputs: Vec<usize>,
    /// The node's name (or its output's) for messages.
    pub name: String,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Graph {
    pub inputs: Vec<Port>,
    pub params: Vec<Param>,
    pub steps: Vec<Step>,
    /// Output ports and their slots.
    pub outputs: Vec<(Port, usize)>,
    /// The name of every slot.
    pub names: Vec<String>,
}

/// A problem loading or running a model, with where it is.
#[derive(Clone, Debug, PartialEq)]
pub struct NnError(pub String);

impl fmt::Display for NnError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.0)
    }
}

impl std::error::Error for NnError {}

fn err<T>(msg: impl Into<String>) -> Result<T, NnError> {
    Err(NnError(msg.into()))
}

impl Graph {
    pub fn num_inputs(&self) -> usize {
        self.inputs.len()
    }

    /// The first slot of the steps.
    pub fn first_step_slot(&self) -> usize {
        self.inputs.len() + self.params.len()
    }

    pub fn input_index(&self, name: &str) -> Option<usize> {
        self.inputs.iter().position(|p| p.name == name)
    }

    pub fn output_index(&self, name: &str) -> Option<usize> {
        self.outputs.iter().position(|(p, _)| p.name == name)
    }

    /// Number of trainable scalars.
    pub fn num_trainable(&self) -> usize {
        self.params
            .iter()
            .filter(|p| p.trainable)
            .map(|p| p.tensor.numel())
            .sum()
    }

    /// Decodes ONNX bytes and loads the graph.
    pub fn from_onnx_bytes(bytes: &[u8]) -> Result<Graph, NnError> {
        let m = onnx::Model::decode(bytes)
            .map_err(|e| NnError(format!("not a valid ONNX model: {e}")))?;
        Graph::from_onnx(&m)
    }

    /// Loads an ONNX model: resolves every node to a supported op, folds
    /// integer constants, and checks the order of the nodes.
    pub fn from_onnx(m: &onnx::Model) -> Result<Graph, NnError> {
        let opset = m
            .opset()
            .ok_or_else(|| NnError("no opset for the default ONNX domain".into()))?;
        if opset < 7 {
            return err(format!("opset {opset} is too old (7 or newer is needed)"));
        }
        let g = &m.graph;
        let mut slots: HashMap<String, usize> = HashMap::new();
        let mut ints: HashMap<String, Vec<i64>> = HashMap::new();
        let mut out = Graph {
            inputs: Vec::new(),
            params: Vec::new(),
            steps: Vec::new(),
            outputs: Vec::new(),
            names: Vec::new(),
        };
        let init_names: Vec<&str> = g.initializers.iter().map(|t| t.name.as_str()).collect();
        for v in &g.inputs {
            if init_names.contains(&v.name.as_str()) {
                continue; // old-style: initializers listed as inputs
            }
            if v.elem_type != onnx::FLOAT {
                return err(format!(
                    "input `{}`: element type {} (only float inputs are supported)",
                    v.name, v.elem_type
                ));
            }
            let dims = match &v.shape {
                Some(d) => d
                    .iter()
                    .map(|d| match d {
                        Dim::Value(n) if *n >= 0 => Some(*n as usize),
                        _ => None,
                    })
                    .collect(),
                None => return err(format!("input `{}` has no shape", v.name)),
            };
            slots.insert(v.name.clone(), out.names.len());
            out.names.push(v.name.clone());
            out.inputs.push(Port {
                name: v.name.clone(),
                dims,
            });
        }
        // Float initializers become parameters; integer ones are folded.
        for t in &g.initializers {
            match t.data_type {
                onnx::FLOAT | onnx::DOUBLE => {
                    let data = t.to_f32().map_err(|e| NnError(e.0))?;
                    let shape = t.dims.iter().map(|&d| d as usize).collect();
                    slots.insert(t.name.clone(), out.names.len());
                    out.names.push(t.name.clone());
                    out.params.push(Param {
                        name: t.name.clone(),
                        tensor: Tensor::new(shape, data),
                        trainable: true,
                    });
                }
                onnx::INT64 | onnx::INT32 => {
                    ints.insert(t.name.clone(), t.to_i64().map_err(|e| NnError(e.0))?);
                }
                other => {
                    return err(format!(
                        "initializer `{}`: element type {other} is not supported",
                        t.name
                    ));
                }
            }
        }
        // Constant nodes first pass: they may appear anywhere but only feed later nodes.
        let mut pending: Vec<(&onnx::Node, usize)> = Vec::new();
        for (k, n) in g.nodes.iter().enumerate() {
            let here = || {
                if n.name.is_empty() {
                    format!("node {k} ({})", n.op_type)
                } else {
                    format!("node {k} ({} `{}`)", n.op_type, n.name)
                }
            };
            if !(n.domain.is_empty() || n.domain == "ai.onnx") {
                return err(format!(
                    "{}: operator domain `{}` is not supported",
                    here(),
                    n.domain
                ));
            }
            if n.op_type == "Constant" {
                let Some(name) = n.outputs.first() else {
                    return err(format!("{}: no output", here()));
                };
                let a = n
                    .attributes
                    .first()
                    .ok_or_else(|| NnError(format!("{}: no value", here())))?;
                match (&a.name[..], &a.value) {
                    ("value", AttrValue::Tensor(t))
                        if matches!(t.data_type, onnx::INT64 | onnx::INT32) =>
                    {
                        ints.insert(
                            name.clone(),
                            t.to_i64()
                                .map_err(|e| NnError(format!("{}: {}", here(), e.0)))?,
                        );
                    }
                    ("value", AttrValue::Tensor(t)) => {
                        let data = t
                            .to_f32()
                            .map_err(|e| NnError(format!("{}: {}", here(), e.0)))?;
                        let shape = t.dims.iter().map(|&d| d as usize).collect();
                        slots.insert(name.clone(), out.names.len());
                        out.names.push(name.clone());
                        out.params.push(Param {
                            name: name.clone(),
                            tensor: Tensor::new(shape, data),
                            trainable: false,
                        });
                    }
                    ("value_float", AttrValue::Float(f)) => {
                        slots.insert(name.clone(), out.names.len());
                        out.names.push(name.clone());
                        out.params.push(Param {
                            name: name.clone(),
                            tensor: Tensor::scalar(*f),
                            trainable: false,
                        });
                    }
                    ("value_floats", AttrValue::Floats(v)) => {
                        slots.insert(name.clone(), out.names.len());
                        out.names.push(name.clone());
                        out.params.push(Param {
                            name: name.clone(),
                            tensor: Tensor::new(vec![v.len()], v.clone()),
                            trainable: false,
                        });
                    }
                    ("value_int", AttrValue::Int(i)) => {
                        ints.insert(name.clone(), vec![*i]);
                    }
                    ("value_ints", AttrValue::Ints(v)) => {
                        ints.insert(name.clone(), v.clone());
                    }
                    (attr, _) => {
                        return err(format!(
                            "{}: constant attribute `{attr}` is not supported",
                            here()
                        ));
                    }
                }
                continue;
            }
            pending.push((n, k));
        }
        // The steps, with a peephole fusion of Softplus → Tanh → Mul(x, ·) into Mish.
        let first_step = out.names.len();
        let uses = |name: &str| -> usize {
            g.nodes
                .iter()
                .flat_map(|n| &n.inputs)
                .filter(|i| *i == name)
                .count()
                + g.outputs.iter().filter(|o| o.name == name).count()
        };
        let mut i = 0;
        while i < pending.len() {
            let (n, k) = pending[i];
            let here = || {
                if n.name.is_empty() {
                    format!("node {k} ({})", n.op_type)
                } else {
                    format!("node {k} ({} `{}`)", n.op_type, n.name)
                }
            };
            if n.op_type == "Softplus" && i + 2 < pending.len() {
                let (t, _) = pending[i + 1];
                let (mul, _) = pending[i + 2];
                let x = n.inputs.first();
                let sp = n.outputs.first();
                let th = t.outputs.first();
                if t.op_type == "Tanh"
                    && mul.op_type == "Mul"
                    && t.inputs.first() == sp
                    && sp.is_some_and(|s| uses(s) == 1)
                    && th.is_some_and(|s| uses(s) == 1)
                    && mul.inputs.len() == 2
                    && ((Some(&mul.inputs[0]) == x && Some(&mul.inputs[1]) == th)
                        || (Some(&mul.inputs[1]) == x && Some(&mul.inputs[0]) == th))
                {
                    let xs = *slots.get(x.unwrap()).ok_or_else(|| {
                        NnError(format!(
                            "{}: input `{}` is not defined before it",
                            here(),
                            x.unwrap()
                        ))
                    })?;
                    let name = mul.outputs[0].clone();
                    slots.insert(name.clone(), out.names.len());
                    out.names.push(name.clone());
                    out.steps.push(Step {
                        op: Op::Unary(Unary::Mish),
                        inputs: vec![xs],
                        name,
                    });
                    i += 3;
                    continue;
                }
            }
            let (op, data_inputs) =
                resolve(n, opset, &ints).map_err(|e| NnError(format!("{}: {e}", here())))?;
            let mut ins = Vec::with_capacity(data_inputs.len());
            for name in data_inputs {
                let s = *slots.get(name).ok_or_else(|| {
                    if ints.contains_key(name) {
                        NnError(format!("{}: integer tensor `{name}` used as data", here()))
                    } else {
                        NnError(format!(
                            "{}: input `{name}` is not defined before it",
                            here()
                        ))
                    }
                })?;
                ins.push(s);
            }
            let Some(name) = n.outputs.first().cloned() else {
                return err(format!("{}: no output", here()));
            };
            // Extra outputs (Dropout's mask) must be unused.
            for extra in n.outputs.iter().skip(1) {
                if !extra.is_empty() && uses(extra) > 0 {
                    return err(format!("{}: output `{extra}` is not supported", here()));
                }
            }
            slots.insert(name.clone(), out.names.len());
            out.names.push(if name.is_empty() {
                format!("{}_{k}", n.op_type)
            } else {
                name.clone()
            });
            out.steps.push(Step {
                op,
                inputs: ins,
                name: if n.name.is_empty() {
                    name
                } else {
                    n.name.clone()
                },
            });
            i += 1;
        }
        debug_assert_eq!(first_step + out.steps.len(), out.names.len());
        for v in &g.outputs {
            let Some(&s) = slots.get(&v.name) else {
                return err(format!("output `{}` is not computed by the graph", v.name));
            };
            let dims = v
                .shape
                .as_ref()
                .map(|d| {
                    d.iter()
                        .map(|d| match d {
                            Dim::Value(n) if *n >= 0 => Some(*n as usize),
                            _ => None,
                        })
                        .collect()
                })
                .unwrap_or_default();
            out.outputs.push((
                Port {
                    name: v.name.clone(),
                    dims,
                },
                s,
            ));
        }
        if out.outputs.is_empty() {
            return err("the graph has no outputs");
        }
        Ok(out)
    }

    /// The graph as an ONNX model (opset 18, IR 8; parameters as raw-data
    /// initializers, constant shapes and axes as int64 initializers).
    pub fn to_onnx(&self, doc: &str) -> onnx::Model {
        let mut nodes = Vec::new();
        let mut inits: Vec<onnx::TensorProto> = self
            .params
            .iter()
            .map(|p| onnx::TensorProto::from_f32(&p.name, &p.tensor.shape, &p.tensor.data))
            .collect();
        let first = self.first_step_slot();
        for (k, s) in self.steps.iter().enumerate() {
            let mut inputs: Vec<String> = s.inputs.iter().map(|&i| self.names[i].clone()).collect();
            let mut attrs = Vec::new();
            let int_input = |inits: &mut Vec<onnx::TensorProto>,
                             inputs: &mut Vec<String>,
                             tag: &str,
                             v: &[i64]| {
                let name = format!("{}_{tag}", self.names[first + k]);
                inits.push(onnx::TensorProto::from_i64(&name, &[v.len()], v));
                inputs.push(name);
            };
            match &s.op {
                Op::Gemm {
                    alpha,
                    beta,
                    trans_a,
                    trans_b,
                } => {
                    let f = |n: &str, v: f32| onnx::Attribute {
                        name: n.into(),
                        value: AttrValue::Float(v),
                    };
                    let i = |n: &str, v: bool| onnx::Attribute {
                        name: n.into(),
                        value: AttrValue::Int(i64::from(v)),
                    };
                    attrs = vec![
                        f("alpha", *alpha),
                        f("beta", *beta),
                        i("transA", *trans_a),
                        i("transB", *trans_b),
                    ];
                }
                Op::Unary(Unary::LeakyRelu(a)) => {
                    attrs.push(onnx::Attribute {
                        name: "alpha".into(),
                        value: AttrValue::Float(*a),
                    });
                }
                Op::Concat { axis } | Op::Flatten { axis } => attrs.push(onnx::Attribute {
                    name: "axis".into(),
                    value: AttrValue::Int(*axis),
                }),
                Op::Reshape { shape } => int_input(&mut inits, &mut inputs, "shape", shape),
                Op::Unsqueeze { axes } => int_input(&mut inits, &mut inputs, "axes", axes),
                Op::Squeeze { axes: Some(axes) } => {
                    int_input(&mut inits, &mut inputs, "axes", axes)
                }
                Op::Transpose { perm: Some(p) } => attrs.push(onnx::Attribute {
                    name: "perm".into(),
                    value: AttrValue::Ints(p.iter().map(|&x| x as i64).collect()),
                }),
                _ => {}
            }
            nodes.push(onnx::Node {
                name: s.name.clone(),
                op_type: s.op.op_type().into(),
                domain: String::new(),
                inputs,
                outputs: vec![self.names[first + k].clone()],
                attributes: attrs,
            });
        }
        // An output that is not a step's slot goes through an Identity node.
        let mut outputs = Vec::new();
        for (p, s) in &self.outputs {
            if self.names[*s] != p.name {
                nodes.push(onnx::Node {
                    name: format!("{}_identity", p.name),
                    op_type: "Identity".into(),
                    domain: String::new(),
                    inputs: vec![self.names[*s].clone()],
                    outputs: vec![p.name.clone()],
                    attributes: vec![],
                });
            }
            outputs.push(onnx::ValueInfo::float(&p.name, &p.dims));
        }
        onnx::Model {
            ir_version: 8,
            opsets: vec![(String::new(), OPSET)],
            producer_name: "hint2".into(),
            producer_version: env!("CARGO_PKG_VERSION").into(),
            doc_string: doc.into(),
            graph: onnx::Graph {
                name: "hint2".into(),
                nodes,
                initializers: inits,
                inputs: self
                    .inputs
                    .iter()
                    .map(|p| onnx::ValueInfo::float(&p.name, &p.dims))
                    .collect(),
                outputs,
            },
        }
    }
}

/// Resolves one node: its op and the names of its data inputs.
fn resolve<'n>(
    n: &'n onnx::Node,
    opset: i64,
    ints: &HashMap<String, Vec<i64>>,
) -> Result<(Op, Vec<&'n str>), String> {
    let attr = |name: &str| {
        n.attributes
            .iter()
            .find(|a| a.name == name)
            .map(|a| &a.value)
    };
    let f_attr = |name: &str, default: f32| -> Result<f32, String> {
        match attr(name) {
            None => Ok(default),
            Some(AttrValue::Float(f)) => Ok(*f),
            Some(_) => Err(format!("attribute `{name}` must be a float")),
        }
    };
    let i_attr = |name: &str, default: i64| -> Result<i64, String> {
        match attr(name) {
            None => Ok(default),
            Some(AttrValue::Int(i)) => Ok(*i),
            Some(_) => Err(format!("attribute `{name}` must be an integer")),
        }
    };
    let ins: Vec<&str> = n.inputs.iter().map(String::as_str).collect();
    let arity = |lo: usize, hi: usize| -> Result<(), String> {
        let k = ins.iter().rposition(|s| !s.is_empty()).map_or(0, |p| p + 1);
        if k < lo || k > hi {
            Err(format!(
                "{k} inputs, expected {lo}{}",
                if hi > lo {
                    format!("–{hi}")
                } else {
                    String::new()
                }
            ))
        } else {
            Ok(())
        }
    };
    let const_ints = |name: &str| -> Result<Vec<i64>, String> {
        ints.get(name)
            .cloned()
            .ok_or_else(|| format!("`{name}` must be a constant integer tensor (hint2 does not compute shapes at run time)"))
    };
    let unary = |u: Unary| -> Result<(Op, Vec<&str>), String> {
        arity(1, 1)?;
        Ok((Op::Unary(u), vec![ins[0]]))
    };
    let binary = |op: Op| -> Result<(Op, Vec<&str>), String> {
        arity(2, 2)?;
        Ok((op, vec![ins[0], ins[1]]))
    };
    match n.op_type.as_str() {
        "Gemm" => {
            arity(2, 3)?;
            let op = Op::Gemm {
                alpha: f_attr("alpha", 1.0)?,
                beta: f_attr("beta", 1.0)?,
                trans_a: i_attr("transA", 0)? != 0,
                trans_b: i_attr("transB", 0)? != 0,
            };
            let mut v = vec![ins[0], ins[1]];
            if ins.len() > 2 && !ins[2].is_empty() {
                v.push(ins[2]);
            }
            Ok((op, v))
        }
        "MatMul" => binary(Op::MatMul),
        "Add" => binary(Op::Add),
        "Sub" => binary(Op::Sub),
        "Mul" => binary(Op::Mul),
        "Div" => binary(Op::Div),
        "Neg" => unary(Unary::Neg),
        "Relu" => unary(Unary::Relu),
        "LeakyRelu" => unary(Unary::LeakyRelu(f_attr("alpha", 0.01)?)),
        "Tanh" => unary(Unary::Tanh),
        "Sigmoid" => unary(Unary::Sigmoid),
        "Softplus" => unary(Unary::Softplus),
        "Mish" => unary(Unary::Mish),
        "Exp" => unary(Unary::Exp),
        "Log" => unary(Unary::Log),
        "Abs" => unary(Unary::Abs),
        "Sin" => unary(Unary::Sin),
        "Cos" => unary(Unary::Cos),
        "Sqrt" => unary(Unary::Sqrt),
        "Identity" => unary(Unary::Identity),
        "Dropout" => {
            arity(1, 3)?;
            if let Some(t) = ins.get(2).filter(|s| !s.is_empty()) {
                if const_ints(t).ok().is_some_and(|v| v.first() == Some(&1)) {
                    return Err("training_mode is true; export the model in eval mode".into());
                }
            }
            Ok((Op::Unary(Unary::Identity), vec![ins[0]]))
        }
        "Concat" => {
            if ins.is_empty() {
                return Err("no inputs".into());
            }
            let axis = match attr("axis") {
                Some(AttrValue::Int(a)) => *a,
                _ => return Err("attribute `axis` is required".into()),
            };
            Ok((Op::Concat { axis }, ins.clone()))
        }
        "Reshape" => {
            arity(2, 2)?;
            if i_attr("allowzero", 0)? != 0 {
                return Err("allowzero = 1 is not supported".into());
            }
            let shape = const_ints(ins[1])?;
            if shape.iter().filter(|&&d| d == -1).count() > 1 || shape.iter().any(|&d| d < -1) {
                return Err(format!("bad target shape {shape:?}"));
            }
            Ok((Op::Reshape { shape }, vec![ins[0]]))
        }
        "Unsqueeze" => {
            let axes = if opset >= 13 {
                arity(2, 2)?;
                const_ints(ins[1])?
            } else {
                arity(1, 1)?;
                match attr("axes") {
                    Some(AttrValue::Ints(v)) => v.clone(),
                    _ => return Err("attribute `axes` is required".into()),
                }
            };
            Ok((Op::Unsqueeze { axes }, vec![ins[0]]))
        }
        "Squeeze" => {
            let axes = if opset >= 13 {
                arity(1, 2)?;
                match ins.get(1).filter(|s| !s.is_empty()) {
                    Some(a) => Some(const_ints(a)?),
                    None => None,
                }
            } else {
                arity(1, 1)?;
                match attr("axes") {
                    Some(AttrValue::Ints(v)) => Some(v.clone()),
                    _ => None,
                }
            };
            Ok((Op::Squeeze { axes }, vec![ins[0]]))
        }
        "Flatten" => {
            arity(1, 1)?;
            Ok((
                Op::Flatten {
                    axis: i_attr("axis", 1)?,
                },
                vec![ins[0]],
            ))
        }
        "Transpose" => {
            arity(1, 1)?;
            let perm = match attr("perm") {
                Some(AttrValue::Ints(v)) => {
                    let p: Vec<usize> = v.iter().map(|&x| x as usize).collect();
                    let mut s = p.clone();
                    s.sort_unstable();
                    if s != (0..p.len()).collect::<Vec<_>>() {
                        return Err(format!("`perm` {v:?} is not a permutation"));
                    }
                    Some(p)
                }
                None => None,
                Some(_) => return Err("attribute `perm` must be integers".into()),
            };
            Ok((Op::Transpose { perm }, vec![ins[0]]))
        }
        other => Err(format!(
            "operator `{other}` is not supported (hint2 runs: {})",
            SUPPORTED.join(", ")
        )),
    }
}
