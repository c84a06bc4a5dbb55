//! An executable graph: ONNX nodes resolved into [`Op`]s over numbered value
//! slots, checked on load, and written back to ONNX.
//!
//! Slots: the graph's inputs first, then its parameters (float initializers
//! and float `Constant`s), then one slot per step, in order. Every runtime
//! value is an f32 [`Tensor`]. Integer tensors (shapes, axes, indices) are
//! not values: those computed from constants are folded into the ops that
//! read them when the graph is loaded; those computed from the shapes of the
//! inputs (an exporter's `Shape → Gather → Concat → Reshape` for a dynamic
//! batch) form the graph's [`ShapeProgram`], evaluated per tuple of input
//! shapes when the graph runs (see `exec.rs`), and the float steps that read
//! them hold [`Op::ShapeDependent`] until then.
//!
//! Invariants of a loaded graph: steps are in topological order (every input
//! slot is an input, a parameter or an earlier step); every op is one of the
//! supported set with its attributes resolved (or shape-dependent, with its
//! ONNX node kept in the program); every output names a slot. Shapes are
//! checked when the graph runs (each op names itself in its error).

use std::collections::HashMap;
use std::fmt;
use std::path::Path;

pub use super::error::NnError;
use super::error::{LoadError, UnsupportedNode, node_label};
use super::exec::SpecCache;
use super::onnx::{self, AttrValue, Dim};
use super::shape::{self, IntNode, IntOp, IntTensor, ShapeProgram, ShapedStep, Src};
use super::tensor::Tensor;

/// Operators hint2 evaluates on integer (shape) values only.
pub const SHAPE_ONLY: &[&str] = &[
    "Shape",
    "Size",
    "Equal",
    "Less",
    "Greater",
    "LessOrEqual",
    "GreaterOrEqual",
    "Not",
    "And",
    "Or",
    "Where",
    "Mod",
    "Max",
    "Min",
    "Range",
    "Tile",
    "ReduceProd",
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
    Erf,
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
    /// ONNX Reshape with a constant shape: −1 infers a dimension; 0 copies
    /// the input's dimension, or with `allowzero` is a literal 0.
    Reshape {
        shape: Vec<i64>,
        allowzero: bool,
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
    /// ONNX Expand: broadcast to `shape` (bidirectionally, as numpy).
    Expand {
        shape: Vec<i64>,
    },
    /// ONNX Slice with constant starts, ends, axes and steps.
    Slice {
        starts: Vec<i64>,
        ends: Vec<i64>,
        axes: Option<Vec<i64>>,
        steps: Option<Vec<i64>>,
    },
    /// ONNX Gather with constant indices (of shape `shape`) along `axis`.
    Gather {
        axis: i64,
        indices: Vec<i64>,
        shape: Vec<usize>,
    },
    /// A value that needs no input (ConstantOfShape, a Cast of integers).
    Constant {
        value: Tensor,
    },
    /// A step whose integer arguments depend on the input shapes; replaced
    /// by the resolved op when the graph is specialized to input shapes.
    ShapeDependent,
}

impl Op {
    /// Reshape to `shape` with ONNX's default convention (0 copies a dimension).
    pub fn reshape(shape: Vec<i64>) -> Op {
        Op::Reshape {
            shape,
            allowzero: false,
        }
    }

    /// Its ONNX operator name (the op-register tables' for element-wise and
    /// binary operators).
    pub fn op_type(&self) -> &'static str {
        use std::mem::discriminant;
        match self {
            Op::Gemm { .. } => "Gemm",
            Op::Unary(u) => UNARY_OPS
                .iter()
                .find(|e| discriminant(&e.1) == discriminant(u))
                .map_or("?", |e| e.0),
            Op::MatMul | Op::Add | Op::Sub | Op::Mul | Op::Div => BINARY_OPS
                .iter()
                .find(|e| discriminant(&e.1) == discriminant(self))
                .map_or("?", |e| e.0),
            Op::Concat { .. } => "Concat",
            Op::Reshape { .. } => "Reshape",
            Op::Unsqueeze { .. } => "Unsqueeze",
            Op::Squeeze { .. } => "Squeeze",
            Op::Flatten { .. } => "Flatten",
            Op::Transpose { .. } => "Transpose",
            Op::Expand { .. } => "Expand",
            Op::Slice { .. } => "Slice",
            Op::Gather { .. } => "Gather",
            Op::Constant { .. } => "Constant",
            Op::ShapeDependent => "ShapeDependent",
        }
    }
}

/// A graph input or output: its name and dims (`None` = not a constant:
/// symbolic, e.g. the batch, or unknown), with the symbolic names as the
/// model declares them (`symbols[i]` is `None` for a constant or unnamed dim).
#[derive(Clone, Debug, PartialEq)]
pub struct Port {
    pub name: String,
    pub dims: Vec<Option<usize>>,
    pub symbols: Vec<Option<String>>,
}

impl Port {
    /// A port whose free dims are all called `batch` (as hint2 writes them).
    pub fn batched(name: &str, dims: &[Option<usize>]) -> Port {
        Port {
            name: name.into(),
            dims: dims.to_vec(),
            symbols: dims
                .iter()
                .map(|d| d.is_none().then(|| "batch".to_string()))
                .collect(),
        }
    }

    /// The declared name of dim `i`: its value, its symbol, or `?`.
    pub fn dim_name(&self, i: usize) -> String {
        match (self.dims.get(i), self.symbols.get(i)) {
            (Some(Some(n)), _) => n.to_string(),
            (_, Some(Some(s))) => s.clone(),
            _ => "?".into(),
        }
    }

    fn from_value_info(v: &onnx::ValueInfo) -> Option<Port> {
        let d = v.shape.as_ref()?;
        Some(Port {
            name: v.name.clone(),
            dims: d
                .iter()
                .map(|d| match d {
                    Dim::Value(n) if *n >= 0 => Some(*n as usize),
                    _ => None,
                })
                .collect(),
            symbols: d
                .iter()
                .map(|d| match d {
                    Dim::Param(s) => Some(s.clone()),
                    _ => None,
                })
                .collect(),
        })
    }

    fn value_info(&self) -> onnx::ValueInfo {
        onnx::ValueInfo {
            name: self.name.clone(),
            elem_type: onnx::FLOAT,
            shape: Some(
                self.dims
                    .iter()
                    .enumerate()
                    .map(|(i, d)| match (d, self.symbols.get(i)) {
                        (Some(n), _) => Dim::Value(*n as i64),
                        (None, Some(Some(s))) => Dim::Param(s.clone()),
                        (None, _) => Dim::Unknown,
                    })
                    .collect(),
            ),
        }
    }
}

impl fmt::Display for Port {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let d: Vec<String> = (0..self.dims.len()).map(|i| self.dim_name(i)).collect();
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
    /// The integer nodes that depend on input shapes (empty for most graphs).
    pub shape_program: ShapeProgram,
    /// Specializations of the shape program, per tuple of input shapes.
    pub(crate) spec_cache: SpecCache,
}

/// Why one node cannot be resolved.
enum Refusal {
    /// hint2 does not implement it (the model may still be valid).
    Unsupported(String),
    /// The node is malformed.
    Invalid(String),
}

impl From<String> for Refusal {
    fn from(s: String) -> Refusal {
        Refusal::Invalid(s)
    }
}

impl From<&str> for Refusal {
    fn from(s: &str) -> Refusal {
        Refusal::Invalid(s.into())
    }
}

/// What an ONNX value name stands for while a model is loaded.
#[derive(Clone, Debug)]
enum Val {
    /// A float slot.
    Float(usize),
    /// A constant integer tensor.
    Int(IntTensor),
    /// An integer value of the shape program (node index).
    Dyn(usize),
}

/// Bound on the elements of a tensor an op creates from integer arguments.
const MAX_CONST_ELEMS: usize = 1 << 26;

impl Graph {
    /// An empty graph (the builder fills it).
    pub(crate) fn empty() -> Graph {
        Graph {
            inputs: Vec::new(),
            params: Vec::new(),
            steps: Vec::new(),
            outputs: Vec::new(),
            names: Vec::new(),
            shape_program: ShapeProgram::default(),
            spec_cache: SpecCache::default(),
        }
    }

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

    /// Puts the inputs in a new order: new input `i` is old input
    /// `order[i]` (`order` is a permutation), renumbering every reference.
    pub fn permute_inputs(&mut self, order: &[usize]) {
        let ni = self.inputs.len();
        assert_eq!(order.len(), ni, "a permutation of the inputs");
        let mut old_to_new = vec![0; ni];
        for (new, &old) in order.iter().enumerate() {
            old_to_new[old] = new;
        }
        let remap = |s: usize| if s < ni { old_to_new[s] } else { s };
        self.inputs = order.iter().map(|&o| self.inputs[o].clone()).collect();
        let names: Vec<String> = order.iter().map(|&o| self.names[o].clone()).collect();
        self.names.splice(0..ni, names);
        for s in &mut self.steps {
            for i in &mut s.inputs {
                *i = remap(*i);
            }
        }
        for (_, s) in &mut self.outputs {
            *s = remap(*s);
        }
        self.shape_program.remap_slots(remap);
        self.spec_cache = SpecCache::default();
    }

    /// Decodes ONNX bytes and loads the graph (weights must be inside).
    pub fn from_onnx_bytes(bytes: &[u8]) -> Result<Graph, NnError> {
        let m = onnx::Model::decode(bytes)
            .map_err(|e| NnError(format!("not a valid ONNX model: {e}")))?;
        Graph::from_onnx(&m)
    }

    /// Reads an ONNX file and the external data beside it (validated by
    /// [`onnx::external_data`]) and loads the graph.
    pub fn from_onnx_file(path: &Path) -> Result<Graph, LoadError> {
        let bytes = std::fs::read(path)
            .map_err(|e| NnError(format!("cannot read `{}`: {e}", path.display())))?;
        let mut m = onnx::Model::decode(&bytes).map_err(|e| {
            NnError(format!(
                "`{}` is not a valid ONNX model: {e}",
                path.display()
            ))
        })?;
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        onnx::load_external_data(&mut m, dir)
            .map_err(|e| NnError(format!("`{}`: {}", path.display(), e.0)))?;
        Graph::load(&m)
    }

    /// Loads an ONNX model (see [`Graph::load`]); every error as a message.
    pub fn from_onnx(m: &onnx::Model) -> Result<Graph, NnError> {
        Graph::load(m).map_err(NnError::from)
    }

    /// Loads an ONNX model: resolves every node to a supported op, folds
    /// integer constants, collects the shape program, and checks the order
    /// of the nodes. A node the engine cannot run is
    /// [`LoadError::Unsupported`], naming it.
    pub fn load(m: &onnx::Model) -> Result<Graph, LoadError> {
        let opset = m
            .opset()
            .ok_or_else(|| NnError("no opset for the default ONNX domain".into()))?;
        if opset < 7 {
            return Err(NnError(format!("opset {opset} is too old (7 or newer is needed)")).into());
        }
        Loader::new(m, opset).run()
    }

    /// The graph as an ONNX model (opset 18, IR 8; parameters as raw-data
    /// initializers, constant shapes and axes as int64 initializers). A
    /// graph with a shape program (loaded from a dynamic-shape export) is
    /// not written faithfully: its shape-dependent steps have no ONNX form
    /// here; write graphs built in Rust.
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
                Op::Reshape { shape, allowzero } => {
                    int_input(&mut inits, &mut inputs, "shape", shape);
                    if *allowzero {
                        attrs.push(onnx::Attribute {
                            name: "allowzero".into(),
                            value: AttrValue::Int(1),
                        });
                    }
                }
                Op::Expand { shape } => int_input(&mut inits, &mut inputs, "shape", shape),
                Op::Slice {
                    starts,
                    ends,
                    axes,
                    steps,
                } => {
                    int_input(&mut inits, &mut inputs, "starts", starts);
                    int_input(&mut inits, &mut inputs, "ends", ends);
                    let all: Vec<i64> = (0..starts.len() as i64).collect();
                    let axes = axes.clone().unwrap_or(all);
                    int_input(&mut inits, &mut inputs, "axes", &axes);
                    if let Some(st) = steps {
                        int_input(&mut inits, &mut inputs, "steps", st);
                    }
                }
                Op::Gather {
                    axis,
                    indices,
                    shape,
                } => {
                    let name = format!("{}_indices", self.names[first + k]);
                    inits.push(onnx::TensorProto::from_i64(&name, shape, indices));
                    inputs.push(name);
                    attrs.push(onnx::Attribute {
                        name: "axis".into(),
                        value: AttrValue::Int(*axis),
                    });
                }
                Op::Constant { value } => attrs.push(onnx::Attribute {
                    name: "value".into(),
                    value: AttrValue::Tensor(onnx::TensorProto::from_f32(
                        "",
                        &value.shape,
                        &value.data,
                    )),
                }),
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
            outputs.push(p.value_info());
        }
        onnx::Model {
            ir_version: 8,
            opsets: vec![(String::new(), OPSET)],
            producer_name: "hint2".into(),
            producer_version: env!("CARGO_PKG_VERSION").into(),
            doc_string: doc.into(),
            graph: onnx::GraphProto {
                name: "hint2".into(),
                nodes,
                initializers: inits,
                inputs: self.inputs.iter().map(Port::value_info).collect(),
                outputs,
            },
        }
    }
}

/// Loading one model: the state between the passes of [`Graph::load`].
struct Loader<'m> {
    m: &'m onnx::Model,
    opset: i64,
    vals: HashMap<String, Val>,
    out: Graph,
    /// The shape of a float slot when it is known before the graph runs.
    static_shapes: Vec<Option<Vec<usize>>>,
}

fn unsupported(k: usize, n: &onnx::Node, reason: impl Into<String>) -> LoadError {
    LoadError::Unsupported(UnsupportedNode {
        index: k,
        name: n.name.clone(),
        op_type: n.op_type.clone(),
        reason: reason.into(),
    })
}

fn invalid(k: usize, n: &onnx::Node, msg: impl fmt::Display) -> LoadError {
    LoadError::Invalid(NnError(format!(
        "{}: {msg}",
        node_label(k, &n.op_type, &n.name)
    )))
}

fn refusal(k: usize, n: &onnx::Node, r: Refusal) -> LoadError {
    match r {
        Refusal::Unsupported(s) => unsupported(k, n, s),
        Refusal::Invalid(s) => invalid(k, n, s),
    }
}

/// Float ops whose integer inputs may depend on the input shapes.
const SHAPE_ARG_OPS: &[&str] = &[
    "Reshape",
    "Expand",
    "Unsqueeze",
    "Squeeze",
    "Slice",
    "Gather",
    "ConstantOfShape",
    "Cast",
];

impl<'m> Loader<'m> {
    fn new(m: &'m onnx::Model, opset: i64) -> Loader<'m> {
        let mut out = Graph::empty();
        out.shape_program.opset = opset;
        Loader {
            m,
            opset,
            vals: HashMap::new(),
            out,
            static_shapes: Vec::new(),
        }
    }

    fn new_slot(&mut self, name: &str, shape: Option<Vec<usize>>) -> usize {
        let s = self.out.names.len();
        self.vals.insert(name.to_string(), Val::Float(s));
        self.out.names.push(name.to_string());
        self.static_shapes.push(shape);
        s
    }

    fn param(&mut self, name: &str, tensor: Tensor, trainable: bool) {
        self.new_slot(name, Some(tensor.shape.clone()));
        self.out.params.push(Param {
            name: name.to_string(),
            tensor,
            trainable,
        });
    }

    /// Uses of a value name by nodes and graph outputs.
    fn uses(&self, name: &str) -> usize {
        let g = &self.m.graph;
        g.nodes
            .iter()
            .flat_map(|n| &n.inputs)
            .filter(|i| *i == name)
            .count()
            + g.outputs.iter().filter(|o| o.name == name).count()
    }

    fn run(mut self) -> Result<Graph, LoadError> {
        let m = self.m;
        let g = &m.graph;
        let init_names: Vec<&str> = g.initializers.iter().map(|t| t.name.as_str()).collect();
        for v in &g.inputs {
            if init_names.contains(&v.name.as_str()) {
                continue; // old-style: initializers listed as inputs
            }
            if v.elem_type != onnx::FLOAT {
                return Err(NnError(format!(
                    "input `{}`: element type {} (only float inputs are supported)",
                    v.name, v.elem_type
                ))
                .into());
            }
            let Some(port) = Port::from_value_info(v) else {
                return Err(NnError(format!("input `{}` has no shape", v.name)).into());
            };
            let stat = port.dims.iter().copied().collect::<Option<Vec<usize>>>();
            self.new_slot(&v.name, stat);
            self.out.inputs.push(port);
        }
        // Float initializers become parameters; integer ones are folded.
        for t in &g.initializers {
            if shape::is_float_type(t.data_type) {
                let data = t.to_f32().map_err(|e| NnError(e.0))?;
                let shape = t.dims.iter().map(|&d| d as usize).collect();
                self.param(&t.name, Tensor::new(shape, data), true);
            } else if shape::is_int_type(t.data_type) {
                let v = int_tensor(t).map_err(NnError)?;
                self.vals.insert(t.name.clone(), Val::Int(v));
            } else {
                return Err(NnError(format!(
                    "initializer `{}`: element type {} is not supported",
                    t.name, t.data_type
                ))
                .into());
            }
        }
        // Constant nodes first: they may appear anywhere but only feed later nodes.
        let mut pending: Vec<(&onnx::Node, usize)> = Vec::new();
        for (k, n) in g.nodes.iter().enumerate() {
            if !(n.domain.is_empty() || n.domain == "ai.onnx") {
                return Err(unsupported(
                    k,
                    n,
                    format!("operator domain `{}` is not supported", n.domain),
                ));
            }
            if n.op_type == "Constant" {
                self.constant(k, n)?;
            } else {
                pending.push((n, k));
            }
        }
        let mut i = 0;
        while i < pending.len() {
            if self.fuse_mish(&pending[i..])? {
                i += 3;
                continue;
            }
            let (n, k) = pending[i];
            for name in n.inputs.iter().filter(|s| !s.is_empty()) {
                if !self.vals.contains_key(name) {
                    return Err(invalid(
                        k,
                        n,
                        format!("input `{name}` is not defined before it"),
                    ));
                }
            }
            let is_int = shape::output_is_int(n, &|j| {
                n.inputs
                    .get(j)
                    .and_then(|s| self.vals.get(s))
                    .map(|v| !matches!(v, Val::Float(_)))
            });
            let val = if is_int {
                self.int_node(k, n)?
            } else {
                self.float_node(k, n)?
            };
            let Some(name) = n.outputs.first().cloned() else {
                return Err(invalid(k, n, "no output"));
            };
            // Extra outputs (Dropout's mask) must be unused.
            for extra in n.outputs.iter().skip(1) {
                if !extra.is_empty() && self.uses(extra) > 0 {
                    return Err(unsupported(
                        k,
                        n,
                        format!("output `{extra}` is not supported"),
                    ));
                }
            }
            self.vals.insert(name, val);
            i += 1;
        }
        for v in &g.outputs {
            let s = match self.vals.get(&v.name) {
                Some(Val::Float(s)) => *s,
                Some(_) => {
                    return Err(NnError(format!(
                        "output `{}` is an integer tensor (only float outputs are supported)",
                        v.name
                    ))
                    .into());
                }
                None => {
                    return Err(NnError(format!(
                        "output `{}` is not computed by the graph",
                        v.name
                    ))
                    .into());
                }
            };
            let port = Port::from_value_info(v).unwrap_or(Port {
                name: v.name.clone(),
                dims: Vec::new(),
                symbols: Vec::new(),
            });
            self.out.outputs.push((port, s));
        }
        if self.out.outputs.is_empty() {
            return Err(NnError("the graph has no outputs".into()).into());
        }
        debug_assert_eq!(
            self.out.first_step_slot() + self.out.steps.len(),
            self.out.names.len()
        );
        Ok(self.out)
    }

    fn constant(&mut self, k: usize, n: &onnx::Node) -> Result<(), LoadError> {
        let Some(name) = n.outputs.first() else {
            return Err(invalid(k, n, "no output"));
        };
        let a = n
            .attributes
            .first()
            .ok_or_else(|| invalid(k, n, "no value"))?;
        match (&a.name[..], &a.value) {
            ("value", AttrValue::Tensor(t)) if shape::is_int_type(t.data_type) => {
                let v = int_tensor(t).map_err(|e| invalid(k, n, e))?;
                self.vals.insert(name.clone(), Val::Int(v));
            }
            ("value", AttrValue::Tensor(t)) => {
                let data = t.to_f32().map_err(|e| invalid(k, n, e.0))?;
                let shape = t.dims.iter().map(|&d| d as usize).collect();
                self.param(name, Tensor::new(shape, data), false);
            }
            ("value_float", AttrValue::Float(f)) => self.param(name, Tensor::scalar(*f), false),
            ("value_floats", AttrValue::Floats(v)) => {
                self.param(name, Tensor::new(vec![v.len()], v.clone()), false)
            }
            ("value_int", AttrValue::Int(i)) => {
                self.vals
                    .insert(name.clone(), Val::Int(IntTensor::scalar(*i)));
            }
            ("value_ints", AttrValue::Ints(v)) => {
                self.vals
                    .insert(name.clone(), Val::Int(IntTensor::vector(v.clone())));
            }
            (attr, _) => {
                return Err(unsupported(
                    k,
                    n,
                    format!("constant attribute `{attr}` is not supported"),
                ));
            }
        }
        Ok(())
    }

    /// Softplus → Tanh → Mul(x, ·) (PyTorch's Mish before opset 18) as one
    /// Mish step, when the intermediate values have no other use.
    fn fuse_mish(&mut self, rest: &[(&onnx::Node, usize)]) -> Result<bool, LoadError> {
        let [(n, k), (t, _), (mul, _), ..] = rest else {
            return Ok(false);
        };
        let (x, sp, th) = (n.inputs.first(), n.outputs.first(), t.outputs.first());
        let fits = n.op_type == "Softplus"
            && t.op_type == "Tanh"
            && mul.op_type == "Mul"
            && t.inputs.first() == sp
            && sp.is_some_and(|s| self.uses(s) == 1)
            && th.is_some_and(|s| self.uses(s) == 1)
            && mul.inputs.len() == 2
            && ((Some(&mul.inputs[0]) == x && Some(&mul.inputs[1]) == th)
                || (Some(&mul.inputs[1]) == x && Some(&mul.inputs[0]) == th));
        if !fits {
            return Ok(false);
        }
        let x = x.unwrap();
        let Some(Val::Float(xs)) = self.vals.get(x).cloned() else {
            return Err(invalid(
                *k,
                n,
                format!("input `{x}` is not a float value defined before it"),
            ));
        };
        let name = mul.outputs[0].clone();
        self.new_slot(&name, None);
        self.out.steps.push(Step {
            op: Op::Unary(Unary::Mish),
            inputs: vec![xs],
            name,
        });
        Ok(true)
    }

    /// An integer node: folded when its inputs are known, else added to the
    /// shape program.
    fn int_node(&mut self, k: usize, n: &onnx::Node) -> Result<Val, LoadError> {
        let op = IntOp::from_node(n, self.opset).map_err(|e| unsupported(k, n, e))?;
        let mut srcs = Vec::with_capacity(n.inputs.len());
        for (j, name) in n.inputs.iter().enumerate() {
            if name.is_empty() {
                srcs.push(Src::Absent);
                continue;
            }
            srcs.push(match &self.vals[name] {
                Val::Float(s) => {
                    if !(op.reads_shape_only() && j == 0) {
                        return Err(unsupported(
                            k,
                            n,
                            format!(
                                "integer values computed from float data (input `{name}` is a float tensor); hint2 computes integers from shapes only"
                            ),
                        ));
                    }
                    Src::Float(*s)
                }
                Val::Int(t) => Src::Const(t.clone()),
                Val::Dyn(d) => Src::Node(*d),
            });
        }
        // Fold when every input is known now.
        let known: Option<Vec<shape::In<'_>>> = srcs
            .iter()
            .map(|s| match s {
                Src::Float(x) => self.static_shapes[*x].as_deref().map(shape::In::ShapeOf),
                Src::Const(t) => Some(shape::In::Int(t)),
                Src::Absent => Some(shape::In::Absent),
                Src::Node(_) => None,
            })
            .collect();
        if let Some(ins) = known {
            let v = shape::eval(&op, &ins).map_err(|e| invalid(k, n, e))?;
            return Ok(Val::Int(v));
        }
        let p = &mut self.out.shape_program;
        p.nodes.push(IntNode {
            op,
            inputs: srcs,
            at_step: self.out.steps.len(),
            label: node_label(k, &n.op_type, &n.name),
        });
        Ok(Val::Dyn(p.nodes.len() - 1))
    }

    /// A float node: resolved now, or kept for specialization when an
    /// integer input depends on the input shapes.
    fn float_node(&mut self, k: usize, n: &onnx::Node) -> Result<Val, LoadError> {
        let dynamic: Vec<(String, Src)> = n
            .inputs
            .iter()
            .filter_map(|name| match self.vals.get(name) {
                Some(Val::Dyn(d)) => Some((name.clone(), Src::Node(*d))),
                _ => None,
            })
            .collect();
        let (op, data): (Op, Vec<String>) = if dynamic.is_empty() {
            let lookup = |name: &str| match self.vals.get(name) {
                Some(Val::Int(t)) => Some(t.clone()),
                _ => None,
            };
            let (op, data) = resolve(n, self.opset, &lookup).map_err(|r| refusal(k, n, r))?;
            (op, data.into_iter().map(String::from).collect())
        } else {
            if !SHAPE_ARG_OPS.contains(&n.op_type.as_str()) {
                return Err(unsupported(
                    k,
                    n,
                    format!(
                        "`{}` with shape-dependent integer inputs is not supported",
                        n.op_type
                    ),
                ));
            }
            let mut ints = dynamic;
            for name in &n.inputs {
                if let Some(Val::Int(t)) = self.vals.get(name) {
                    ints.push((name.clone(), Src::Const(t.clone())));
                }
            }
            self.out.shape_program.steps.push(ShapedStep {
                step: self.out.steps.len(),
                node: n.clone(),
                ints,
                label: node_label(k, &n.op_type, &n.name),
            });
            let data = n
                .inputs
                .iter()
                .filter(|s| matches!(self.vals.get(*s), Some(Val::Float(_))))
                .cloned()
                .collect();
            (Op::ShapeDependent, data)
        };
        let mut ins = Vec::with_capacity(data.len());
        for name in &data {
            match self.vals.get(name) {
                Some(Val::Float(s)) => ins.push(*s),
                Some(_) => {
                    return Err(invalid(
                        k,
                        n,
                        format!("integer tensor `{name}` used as data"),
                    ));
                }
                None => {
                    return Err(invalid(
                        k,
                        n,
                        format!("input `{name}` is not defined before it"),
                    ));
                }
            }
        }
        let out_name = n.outputs.first().cloned().unwrap_or_default();
        let slot_name = if out_name.is_empty() {
            format!("{}_{k}", n.op_type)
        } else {
            out_name.clone()
        };
        let s = self.new_slot(&slot_name, None);
        self.out.steps.push(Step {
            op,
            inputs: ins,
            name: if n.name.is_empty() {
                out_name
            } else {
                n.name.clone()
            },
        });
        Ok(Val::Float(s))
    }
}

/// An integer initializer or constant as an [`IntTensor`].
fn int_tensor(t: &onnx::TensorProto) -> Result<IntTensor, String> {
    let data = t.to_i64().map_err(|e| e.0)?;
    let shape = t
        .dims
        .iter()
        .map(|&d| {
            usize::try_from(d).map_err(|_| format!("tensor {}: bad dims {:?}", t.name, t.dims))
        })
        .collect::<Result<_, _>>()?;
    Ok(IntTensor { shape, data })
}

impl ShapedStep {
    /// The op of this step once its integer inputs have values.
    pub(crate) fn resolve_with(
        &self,
        opset: i64,
        values: &dyn Fn(&Src) -> Option<IntTensor>,
    ) -> Result<Op, NnError> {
        let lookup = |name: &str| {
            self.ints
                .iter()
                .find(|(n, _)| n == name)
                .and_then(|(_, s)| values(s))
        };
        match resolve(&self.node, opset, &lookup) {
            Ok((op, _)) => Ok(op),
            Err(Refusal::Unsupported(e) | Refusal::Invalid(e)) => {
                Err(NnError(format!("{}: {e}", self.label)))
            }
        }
    }
}

/// Reads one float node of the op-register tables: the op and the names of
/// its data inputs, or why not.
type Read<'n> = Result<(Op, Vec<&'n str>), Refusal>;

/// A node being read, with what its readers ask of it (attributes, arity,
/// integer inputs computed from constants and shapes).
struct Reader<'n, 'a> {
    n: &'n onnx::Node,
    opset: i64,
    ints: &'a dyn Fn(&str) -> Option<IntTensor>,
    ins: Vec<&'n str>,
}

impl<'n> Reader<'n, '_> {
    fn attr(&self, name: &str) -> Option<&'n AttrValue> {
        self.n
            .attributes
            .iter()
            .find(|a| a.name == name)
            .map(|a| &a.value)
    }

    fn f_attr(&self, name: &str, default: f32) -> Result<f32, String> {
        match self.attr(name) {
            None => Ok(default),
            Some(AttrValue::Float(f)) => Ok(*f),
            Some(_) => Err(format!("attribute `{name}` must be a float")),
        }
    }

    fn i_attr(&self, name: &str, default: i64) -> Result<i64, String> {
        match self.attr(name) {
            None => Ok(default),
            Some(AttrValue::Int(i)) => Ok(*i),
            Some(_) => Err(format!("attribute `{name}` must be an integer")),
        }
    }

    fn ints_attr(&self, name: &str) -> Result<Option<Vec<i64>>, String> {
        match self.attr(name) {
            None => Ok(None),
            Some(AttrValue::Ints(v)) => Ok(Some(v.clone())),
            Some(_) => Err(format!("attribute `{name}` must be integers")),
        }
    }

    /// The node has between `lo` and `hi` inputs (trailing empty ones unset).
    fn arity(&self, lo: usize, hi: usize) -> Result<(), Refusal> {
        let k = self
            .ins
            .iter()
            .rposition(|s| !s.is_empty())
            .map_or(0, |p| p + 1);
        if k < lo || k > hi {
            Err(Refusal::Invalid(format!(
                "{k} inputs, expected {lo}{}",
                if hi > lo {
                    format!("–{hi}")
                } else {
                    String::new()
                }
            )))
        } else {
            Ok(())
        }
    }

    fn int_tensor(&self, name: &str) -> Result<IntTensor, String> {
        (self.ints)(name).ok_or_else(|| {
            format!("`{name}` must be an integer tensor computed from constants and input shapes")
        })
    }

    fn const_ints(&self, name: &str) -> Result<Vec<i64>, String> {
        Ok(self.int_tensor(name)?.data)
    }

    /// Input `k` as constant integers, if it is set.
    fn opt_ints(&self, k: usize) -> Result<Option<Vec<i64>>, String> {
        match self.ins.get(k).filter(|s| !s.is_empty()) {
            Some(a) => self.const_ints(a).map(Some),
            None => Ok(None),
        }
    }
}

/// The op-register tables: every float operator the gradient engine runs,
/// by its ONNX name. Reading a node ([`resolve`]), writing one back
/// ([`Op::op_type`]), the supported list ([`supported_ops`]) and the
/// documentation check all read these; [`SHAPE_ONLY`] lists the operators
/// evaluated on integer (shape) values only (`shape.rs`).
///
/// Element-wise operators of one input.
const UNARY_OPS: &[(&str, Unary)] = &[
    ("Neg", Unary::Neg),
    ("Relu", Unary::Relu),
    ("Tanh", Unary::Tanh),
    ("Sigmoid", Unary::Sigmoid),
    ("Softplus", Unary::Softplus),
    ("Mish", Unary::Mish),
    ("Exp", Unary::Exp),
    ("Log", Unary::Log),
    ("Abs", Unary::Abs),
    ("Sin", Unary::Sin),
    ("Cos", Unary::Cos),
    ("Sqrt", Unary::Sqrt),
    ("Erf", Unary::Erf),
    ("Identity", Unary::Identity),
    ("LeakyRelu", Unary::LeakyRelu(0.01)),
];

/// Operators of two inputs (numpy broadcasting), without attributes.
const BINARY_OPS: &[(&str, Op)] = &[
    ("MatMul", Op::MatMul),
    ("Add", Op::Add),
    ("Sub", Op::Sub),
    ("Mul", Op::Mul),
    ("Div", Op::Div),
];

/// Operators with attributes or constant inputs, each with its reader.
#[allow(clippy::type_complexity)]
const READ_OPS: &[(&str, for<'n> fn(&Reader<'n, '_>) -> Read<'n>)] = &[
    ("Gemm", read_gemm),
    ("Dropout", read_dropout),
    ("Cast", read_cast),
    ("ConstantOfShape", read_constant_of_shape),
    ("Expand", read_expand),
    ("Slice", read_slice),
    ("Gather", read_gather),
    ("Concat", read_concat),
    ("Reshape", read_reshape),
    ("Unsqueeze", read_unsqueeze),
    ("Squeeze", read_squeeze),
    ("Flatten", read_flatten),
    ("Transpose", read_transpose),
];

fn read_gemm<'n>(r: &Reader<'n, '_>) -> Read<'n> {
    r.arity(2, 3)?;
    let op = Op::Gemm {
        alpha: r.f_attr("alpha", 1.0)?,
        beta: r.f_attr("beta", 1.0)?,
        trans_a: r.i_attr("transA", 0)? != 0,
        trans_b: r.i_attr("transB", 0)? != 0,
    };
    let mut v = vec![r.ins[0], r.ins[1]];
    if r.ins.len() > 2 && !r.ins[2].is_empty() {
        v.push(r.ins[2]);
    }
    Ok((op, v))
}

fn read_dropout<'n>(r: &Reader<'n, '_>) -> Read<'n> {
    r.arity(1, 3)?;
    if let Some(t) = r.ins.get(2).filter(|s| !s.is_empty()) {
        if r.const_ints(t).ok().is_some_and(|v| v.first() == Some(&1)) {
            return Err(Refusal::Unsupported(
                "training_mode is true; export the model in eval mode".into(),
            ));
        }
    }
    Ok((Op::Unary(Unary::Identity), vec![r.ins[0]]))
}

fn read_cast<'n>(r: &Reader<'n, '_>) -> Read<'n> {
    r.arity(1, 1)?;
    let to = r.i_attr("to", 0)?;
    if !shape::is_float_type(to as i32) {
        return Err(format!("cast of a float tensor to element type {to}").into());
    }
    match (r.ints)(r.ins[0]) {
        // Integers (shapes) to float: a value computed before the graph runs.
        Some(t) => Ok((
            Op::Constant {
                value: Tensor::new(t.shape, t.data.iter().map(|&v| v as f32).collect()),
            },
            vec![],
        )),
        None => Ok((Op::Unary(Unary::Identity), vec![r.ins[0]])),
    }
}

fn read_constant_of_shape<'n>(r: &Reader<'n, '_>) -> Read<'n> {
    r.arity(1, 1)?;
    let shape = r.const_ints(r.ins[0])?;
    let dims: Vec<usize> = shape
        .iter()
        .map(|&d| usize::try_from(d))
        .collect::<Result<_, _>>()
        .map_err(|_| format!("negative dimension in {shape:?}"))?;
    let count = dims
        .iter()
        .try_fold(1usize, |a, &d| a.checked_mul(d))
        .filter(|&c| c <= MAX_CONST_ELEMS)
        .ok_or_else(|| format!("shape {shape:?} is too large"))?;
    let v = match r.attr("value") {
        None => 0.0,
        Some(AttrValue::Tensor(t)) => {
            let v = t.to_f32().map_err(|e| e.0)?;
            *v.first().ok_or("`value` is empty")?
        }
        Some(_) => return Err("attribute `value` must be a tensor".into()),
    };
    Ok((
        Op::Constant {
            value: Tensor::new(dims, vec![v; count]),
        },
        vec![],
    ))
}

fn read_expand<'n>(r: &Reader<'n, '_>) -> Read<'n> {
    r.arity(2, 2)?;
    Ok((
        Op::Expand {
            shape: r.const_ints(r.ins[1])?,
        },
        vec![r.ins[0]],
    ))
}

fn read_slice<'n>(r: &Reader<'n, '_>) -> Read<'n> {
    let op = if r.opset >= 10 {
        r.arity(3, 5)?;
        Op::Slice {
            starts: r.const_ints(r.ins[1])?,
            ends: r.const_ints(r.ins[2])?,
            axes: r.opt_ints(3)?,
            steps: r.opt_ints(4)?,
        }
    } else {
        r.arity(1, 1)?;
        Op::Slice {
            starts: r
                .ints_attr("starts")?
                .ok_or("attribute `starts` is required")?,
            ends: r.ints_attr("ends")?.ok_or("attribute `ends` is required")?,
            axes: r.ints_attr("axes")?,
            steps: None,
        }
    };
    if let Op::Slice { starts, ends, .. } = &op {
        if starts.len() != ends.len() {
            return Err(format!("{} starts but {} ends", starts.len(), ends.len()).into());
        }
    }
    Ok((op, vec![r.ins[0]]))
}

fn read_gather<'n>(r: &Reader<'n, '_>) -> Read<'n> {
    r.arity(2, 2)?;
    let t = r.int_tensor(r.ins[1])?;
    Ok((
        Op::Gather {
            axis: r.i_attr("axis", 0)?,
            indices: t.data,
            shape: t.shape,
        },
        vec![r.ins[0]],
    ))
}

fn read_concat<'n>(r: &Reader<'n, '_>) -> Read<'n> {
    if r.ins.is_empty() {
        return Err(Refusal::Invalid("no inputs".into()));
    }
    let axis = match r.attr("axis") {
        Some(AttrValue::Int(a)) => *a,
        _ => return Err("attribute `axis` is required".into()),
    };
    Ok((Op::Concat { axis }, r.ins.clone()))
}

fn read_reshape<'n>(r: &Reader<'n, '_>) -> Read<'n> {
    r.arity(2, 2)?;
    let allowzero = r.i_attr("allowzero", 0)? != 0;
    let shape = r.const_ints(r.ins[1])?;
    if shape.iter().filter(|&&d| d == -1).count() > 1 || shape.iter().any(|&d| d < -1) {
        return Err(format!("bad target shape {shape:?}").into());
    }
    if allowzero && shape.contains(&0) && shape.contains(&-1) {
        return Err(format!("target shape {shape:?} has both 0 and −1 with allowzero = 1").into());
    }
    // Without a 0 in the shape, allowzero changes nothing.
    let allowzero = allowzero && shape.contains(&0);
    Ok((Op::Reshape { shape, allowzero }, vec![r.ins[0]]))
}

fn read_unsqueeze<'n>(r: &Reader<'n, '_>) -> Read<'n> {
    let axes = if r.opset >= 13 {
        r.arity(2, 2)?;
        r.const_ints(r.ins[1])?
    } else {
        r.arity(1, 1)?;
        match r.attr("axes") {
            Some(AttrValue::Ints(v)) => v.clone(),
            _ => return Err("attribute `axes` is required".into()),
        }
    };
    Ok((Op::Unsqueeze { axes }, vec![r.ins[0]]))
}

fn read_squeeze<'n>(r: &Reader<'n, '_>) -> Read<'n> {
    let axes = if r.opset >= 13 {
        r.arity(1, 2)?;
        match r.ins.get(1).filter(|s| !s.is_empty()) {
            Some(a) => Some(r.const_ints(a)?),
            None => None,
        }
    } else {
        r.arity(1, 1)?;
        match r.attr("axes") {
            Some(AttrValue::Ints(v)) => Some(v.clone()),
            _ => None,
        }
    };
    Ok((Op::Squeeze { axes }, vec![r.ins[0]]))
}

fn read_flatten<'n>(r: &Reader<'n, '_>) -> Read<'n> {
    r.arity(1, 1)?;
    Ok((
        Op::Flatten {
            axis: r.i_attr("axis", 1)?,
        },
        vec![r.ins[0]],
    ))
}

fn read_transpose<'n>(r: &Reader<'n, '_>) -> Read<'n> {
    r.arity(1, 1)?;
    let perm = match r.attr("perm") {
        Some(AttrValue::Ints(v)) => {
            let p: Vec<usize> = v.iter().map(|&x| x as usize).collect();
            let mut s = p.clone();
            s.sort_unstable();
            if s != (0..p.len()).collect::<Vec<_>>() {
                return Err(format!("`perm` {v:?} is not a permutation").into());
            }
            Some(p)
        }
        None => None,
        Some(_) => return Err("attribute `perm` must be integers".into()),
    };
    Ok((Op::Transpose { perm }, vec![r.ins[0]]))
}

/// Every float operator the gradient engine runs (`docs/bundle.md` lists
/// them; a test checks), `Constant` included.
pub fn supported_ops() -> Vec<&'static str> {
    UNARY_OPS
        .iter()
        .map(|e| e.0)
        .chain(BINARY_OPS.iter().map(|e| e.0))
        .chain(READ_OPS.iter().map(|e| e.0))
        .chain(["Constant"])
        .collect()
}

/// Resolves one node through the op-register tables: its op and the names
/// of its data inputs.
fn resolve<'n>(
    n: &'n onnx::Node,
    opset: i64,
    ints: &dyn Fn(&str) -> Option<IntTensor>,
) -> Result<(Op, Vec<&'n str>), Refusal> {
    let r = Reader {
        n,
        opset,
        ints,
        ins: n.inputs.iter().map(String::as_str).collect(),
    };
    let name = n.op_type.as_str();
    if let Some(&(_, u)) = UNARY_OPS.iter().find(|e| e.0 == name) {
        r.arity(1, 1)?;
        let u = match u {
            Unary::LeakyRelu(a) => Unary::LeakyRelu(r.f_attr("alpha", a)?),
            u => u,
        };
        return Ok((Op::Unary(u), vec![r.ins[0]]));
    }
    if let Some((_, op)) = BINARY_OPS.iter().find(|e| e.0 == name) {
        r.arity(2, 2)?;
        return Ok((op.clone(), vec![r.ins[0], r.ins[1]]));
    }
    if let Some((_, read)) = READ_OPS.iter().find(|e| e.0 == name) {
        return read(&r);
    }
    if SHAPE_ONLY.contains(&name) {
        return Err(Refusal::Unsupported(format!(
            "`{name}` on float tensors is not supported (hint2 evaluates it on shapes only)"
        )));
    }
    Err(Refusal::Unsupported(format!(
        "operator `{name}` is not supported (the operators hint2 runs are listed in docs/bundle.md)"
    )))
}

#[cfg(test)]
mod registry_tests {
    use super::*;

    #[test]
    fn the_op_tables_name_each_operator_once_both_ways() {
        for (name, u) in UNARY_OPS {
            assert_eq!(Op::Unary(*u).op_type(), *name);
        }
        for (name, op) in BINARY_OPS {
            assert_eq!(op.op_type(), *name);
        }
        let all = supported_ops();
        for (i, n) in all.iter().enumerate() {
            assert!(!all[..i].contains(n), "{n} listed twice");
            assert!(!SHAPE_ONLY.contains(n), "{n} is both float and shape-only");
        }
    }

    #[test]
    fn docs_list_every_operator() {
        let doc =
            std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/bundle.md"))
                .unwrap();
        for n in supported_ops()
            .into_iter()
            .chain(SHAPE_ONLY.iter().copied())
        {
            assert!(
                doc.contains(&format!("`{n}`")),
                "docs/bundle.md does not list `{n}`"
            );
        }
    }
}
