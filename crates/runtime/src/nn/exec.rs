//! Running a graph: forward (with a tape of every value) and reverse-mode
//! backward that computes only the gradients asked for — of chosen inputs
//! (guidance: d/d actions through a world model) and, for training, of the
//! trainable parameters.
//!
//! Cost: a forward is one pass over the steps; a backward with respect to the
//! inputs only skips every weight gradient, so it costs about one more forward
//! (two matrix products per layer instead of one, minus the weight product).
//!
//! Shape specialization: a graph with a shape program (integer values that
//! depend on the input shapes, see `shape.rs`) is specialized to each tuple
//! of input shapes it runs on. The first run on a new tuple evaluates the
//! program's integer nodes interleaved with the forward pass (a node that
//! reads the shape of an intermediate value waits for it) and resolves the
//! shape-dependent steps; the resolved ops are cached per tuple (at most
//! [`SPEC_CACHE`] tuples, the oldest dropped), so a later run on the same
//! shapes costs one lock and a comparison of the shapes. A graph without a
//! shape program (every graph hint2 builds, and static exports) skips all of
//! this. The tape keeps the ops it ran with, for the backward pass.

use std::sync::{Arc, Mutex};

use super::graph::{Graph, NnError, Op};
use super::ops::{self, WeightPack};
use super::shape::{self, IntTensor, Src};
use super::tensor::Tensor;

/// Every value of one forward run: the inputs, then the step outputs.
pub struct Tape {
    pub inputs: Vec<Tensor>,
    pub steps: Vec<Tensor>,
    /// The specialized ops of a graph with a shape program.
    ops: Option<Arc<[Op]>>,
}

/// How many input-shape tuples a graph keeps specializations for.
pub const SPEC_CACHE: usize = 16;

/// The specializations of a graph's shape program, per input-shape tuple.
/// Cloning a graph starts an empty cache; caches never make graphs unequal.
#[derive(Default)]
pub(crate) struct SpecCache(Mutex<Vec<(ShapeKey, Arc<[Op]>)>>);

/// The shapes of a graph's inputs, in input order.
type ShapeKey = Vec<Vec<usize>>;

impl Clone for SpecCache {
    fn clone(&self) -> SpecCache {
        SpecCache::default()
    }
}

impl PartialEq for SpecCache {
    fn eq(&self, _: &SpecCache) -> bool {
        true
    }
}

impl std::fmt::Debug for SpecCache {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let n = self.0.lock().map_or(0, |c| c.len());
        write!(f, "SpecCache({n} shape tuples)")
    }
}

impl SpecCache {
    /// The ops specialized to the inputs' shapes, if cached (no allocation).
    fn get(&self, inputs: &[Tensor]) -> Option<Arc<[Op]>> {
        let c = self.0.lock().ok()?;
        c.iter()
            .find(|(k, _)| k.iter().eq(inputs.iter().map(|t| &t.shape)))
            .map(|(_, o)| o.clone())
    }

    fn put(&self, key: Vec<Vec<usize>>, ops: Arc<[Op]>) {
        if let Ok(mut c) = self.0.lock() {
            if c.len() >= SPEC_CACHE {
                c.remove(0);
            }
            c.push((key, ops));
        }
    }
}

/// Gradients from [`Graph::backward`]: per input and per parameter
/// (`None` where not asked for or not reached).
pub struct Grads {
    pub inputs: Vec<Option<Tensor>>,
    pub params: Vec<Option<Tensor>>,
}

impl Graph {
    fn check_inputs(&self, inputs: &[Tensor]) -> Result<(), NnError> {
        if inputs.len() != self.inputs.len() {
            return Err(NnError(format!(
                "{} inputs given, the model has {}",
                inputs.len(),
                self.inputs.len()
            )));
        }
        for (t, p) in inputs.iter().zip(&self.inputs) {
            let ok = t.rank() == p.dims.len()
                && t.shape
                    .iter()
                    .zip(&p.dims)
                    .all(|(&d, e)| e.is_none_or(|e| e == d));
            if !ok {
                return Err(NnError(format!(
                    "input {p}: given a tensor of shape {:?}",
                    t.shape
                )));
            }
        }
        Ok(())
    }

    fn value<'a>(&'a self, tape: &'a Tape, slot: usize) -> &'a Tensor {
        let ni = self.inputs.len();
        let np = self.params.len();
        if slot < ni {
            &tape.inputs[slot]
        } else if slot < ni + np {
            &self.params[slot - ni].tensor
        } else {
            &tape.steps[slot - ni - np]
        }
    }

    /// The op step `k` runs with on this tape.
    fn op_of<'a>(&'a self, tape: &'a Tape, k: usize) -> &'a Op {
        match &tape.ops {
            Some(o) => &o[k],
            None => &self.steps[k].op,
        }
    }

    fn step_error(&self, op: &Op, k: usize, e: String) -> NnError {
        NnError(format!("{} `{}`: {e}", op.op_type(), self.steps[k].name))
    }

    /// Runs the graph and keeps every value.
    pub fn forward_tape(&self, inputs: Vec<Tensor>) -> Result<Tape, NnError> {
        self.forward_with(inputs, None)
    }

    /// One step forward, through its packed weight when there is one.
    fn step_forward(
        &self,
        op: &Op,
        ins: &[&Tensor],
        pack: Option<&WeightPack>,
    ) -> Result<Tensor, String> {
        match pack {
            Some(p) => ops::forward_packed(op, ins, p),
            None => ops::forward(op, ins),
        }
    }

    fn forward_with(
        &self,
        inputs: Vec<Tensor>,
        packs: Option<&[Option<WeightPack>]>,
    ) -> Result<Tape, NnError> {
        self.check_inputs(&inputs)?;
        let mut tape = Tape {
            inputs,
            steps: Vec::with_capacity(self.steps.len()),
            ops: None,
        };
        if !self.shape_program.is_empty() {
            match self.spec_cache.get(&tape.inputs) {
                Some(ops) => tape.ops = Some(ops),
                None => {
                    let key: Vec<Vec<usize>> =
                        tape.inputs.iter().map(|t| t.shape.clone()).collect();
                    let ops = self.specialize_run(&mut tape, packs)?;
                    self.spec_cache.put(key, ops.clone());
                    tape.ops = Some(ops);
                    return Ok(tape);
                }
            }
        }
        for k in 0..self.steps.len() {
            let s = &self.steps[k];
            let op = self.op_of(&tape, k);
            let ins: Vec<&Tensor> = s.inputs.iter().map(|&i| self.value(&tape, i)).collect();
            let pack = packs.and_then(|p| p[k].as_ref());
            let y = self
                .step_forward(op, &ins, pack)
                .map_err(|e| self.step_error(op, k, e))?;
            tape.steps.push(y);
        }
        Ok(tape)
    }

    /// The forward pass of a first run on new input shapes: evaluates the
    /// shape program as its values become available and resolves the
    /// shape-dependent steps; returns the resolved ops.
    fn specialize_run(
        &self,
        tape: &mut Tape,
        packs: Option<&[Option<WeightPack>]>,
    ) -> Result<Arc<[Op]>, NnError> {
        let p = &self.shape_program;
        let mut ops: Vec<Op> = self.steps.iter().map(|s| s.op.clone()).collect();
        let mut vals: Vec<Option<IntTensor>> = vec![None; p.nodes.len()];
        let (mut next_node, mut next_step) = (0, 0);
        for k in 0..=self.steps.len() {
            // Integer nodes that come before step k.
            while next_node < p.nodes.len() && p.nodes[next_node].at_step <= k {
                let n = &p.nodes[next_node];
                let shapes: Vec<Option<&[usize]>> = n
                    .inputs
                    .iter()
                    .map(|s| match s {
                        Src::Float(x) => Some(&self.value(tape, *x).shape[..]),
                        _ => None,
                    })
                    .collect();
                let ins: Vec<shape::In<'_>> = n
                    .inputs
                    .iter()
                    .zip(&shapes)
                    .map(|(s, sh)| match s {
                        Src::Float(_) => shape::In::ShapeOf(sh.unwrap()),
                        Src::Node(j) => vals[*j].as_ref().map_or(shape::In::Absent, shape::In::Int),
                        Src::Const(t) => shape::In::Int(t),
                        Src::Absent => shape::In::Absent,
                    })
                    .collect();
                let v =
                    shape::eval(&n.op, &ins).map_err(|e| NnError(format!("{}: {e}", n.label)))?;
                vals[next_node] = Some(v);
                next_node += 1;
            }
            if k == self.steps.len() {
                break;
            }
            if next_step < p.steps.len() && p.steps[next_step].step == k {
                let ss = &p.steps[next_step];
                let value = |s: &Src| match s {
                    Src::Node(j) => vals[*j].clone(),
                    Src::Const(t) => Some(t.clone()),
                    _ => None,
                };
                ops[k] = ss.resolve_with(p.opset, &value)?;
                next_step += 1;
            }
            let s = &self.steps[k];
            let ins: Vec<&Tensor> = s.inputs.iter().map(|&i| self.value(tape, i)).collect();
            let pack = packs.and_then(|p| p[k].as_ref());
            let y = self
                .step_forward(&ops[k], &ins, pack)
                .map_err(|e| self.step_error(&ops[k], k, e))?;
            tape.steps.push(y);
        }
        Ok(ops.into())
    }

    /// The output values of a tape, in output order.
    pub fn outputs<'a>(&'a self, tape: &'a Tape) -> Vec<&'a Tensor> {
        self.outputs
            .iter()
            .map(|(_, s)| self.value(tape, *s))
            .collect()
    }

    /// Runs the graph; returns its outputs.
    pub fn run(&self, inputs: Vec<Tensor>) -> Result<Vec<Tensor>, NnError> {
        let tape = self.forward_tape(inputs)?;
        Ok(self.outputs(&tape).into_iter().cloned().collect())
    }

    /// Reverse mode: given the gradient of a scalar objective with respect to
    /// each output (`None`: the objective does not read it), the gradients
    /// with respect to the inputs marked in `want_inputs` and, if
    /// `want_params`, every trainable parameter.
    pub fn backward(
        &self,
        tape: &Tape,
        out_grads: Vec<Option<Tensor>>,
        want_inputs: &[bool],
        want_params: bool,
    ) -> Grads {
        self.backward_with(tape, out_grads, want_inputs, want_params, None)
    }

    fn backward_with(
        &self,
        tape: &Tape,
        out_grads: Vec<Option<Tensor>>,
        want_inputs: &[bool],
        want_params: bool,
        packs: Option<&[Option<WeightPack>]>,
    ) -> Grads {
        let ni = self.inputs.len();
        let np = self.params.len();
        let n = ni + np + self.steps.len();
        // Which slots lie on a path from something we want a gradient for.
        let mut live = vec![false; n];
        for (i, &w) in want_inputs.iter().enumerate().take(ni) {
            live[i] = w;
        }
        if want_params {
            for (j, p) in self.params.iter().enumerate() {
                live[ni + j] = p.trainable;
            }
        }
        for (k, s) in self.steps.iter().enumerate() {
            live[ni + np + k] = s.inputs.iter().any(|&i| live[i]);
        }
        let mut grads: Vec<Option<Tensor>> = vec![None; n];
        for ((_, slot), g) in self.outputs.iter().zip(out_grads) {
            if let Some(g) = g {
                match grads[*slot].as_mut() {
                    Some(acc) => acc.add_assign(&g),
                    None => grads[*slot] = Some(g),
                }
            }
        }
        for k in (0..self.steps.len()).rev() {
            let slot = ni + np + k;
            if !live[slot] {
                continue;
            }
            let Some(g) = grads[slot].take() else {
                continue;
            };
            let s = &self.steps[k];
            let need: Vec<bool> = s.inputs.iter().map(|&i| live[i]).collect();
            let ins: Vec<&Tensor> = s.inputs.iter().map(|&i| self.value(tape, i)).collect();
            let op = self.op_of(tape, k);
            let gi = match packs.and_then(|p| p[k].as_ref()) {
                Some(p) => ops::backward_packed(op, &ins, &tape.steps[k], &g, &need, p),
                None => ops::backward(op, &ins, &tape.steps[k], &g, &need),
            };
            for (&i, gt) in s.inputs.iter().zip(gi) {
                if let Some(gt) = gt {
                    match grads[i].as_mut() {
                        Some(acc) => acc.add_assign(&gt),
                        None => grads[i] = Some(gt),
                    }
                }
            }
        }
        let mut it = grads.into_iter();
        let inputs: Vec<Option<Tensor>> = (0..ni)
            .map(|i| {
                let g = it.next().flatten();
                if want_inputs.get(i) == Some(&true) {
                    Some(g.unwrap_or_else(|| Tensor::zeros(&tape.inputs[i].shape)))
                } else {
                    None
                }
            })
            .collect();
        let params: Vec<Option<Tensor>> = (0..np)
            .map(|j| {
                let g = it.next().flatten();
                if want_params && self.params[j].trainable {
                    Some(g.unwrap_or_else(|| Tensor::zeros(&self.params[j].tensor.shape)))
                } else {
                    None
                }
            })
            .collect();
        Grads { inputs, params }
    }
}

/// A graph whose parameters are fixed, with the weight of every Gemm and
/// MatMul step packed once for the matrix kernels (twice: op(B) for the
/// forward, op(B)ᵀ for the gradient of the input), which is what guidance
/// runs: the same results as the graph's own methods up to the order of
/// the sums, faster at every batch size. It owns the graph and hands out
/// only `&Graph` (by `Deref`), so the packs cannot go stale; training keeps
/// using [`Graph`] itself. Cost: one copy of each packed weight, twice.
#[derive(Clone, Debug)]
pub struct FrozenGraph {
    graph: Graph,
    packs: Vec<Option<WeightPack>>,
}

impl FrozenGraph {
    pub fn new(graph: Graph) -> FrozenGraph {
        let first = graph.first_step_slot();
        let ni = graph.inputs.len();
        let packs = graph
            .steps
            .iter()
            .map(|s| {
                let &b = s.inputs.get(1)?;
                if b < ni || b >= first {
                    return None; // not a parameter
                }
                WeightPack::new(&s.op, &graph.params[b - ni].tensor)
            })
            .collect();
        FrozenGraph { graph, packs }
    }

    pub fn graph(&self) -> &Graph {
        &self.graph
    }

    pub fn into_graph(self) -> Graph {
        self.graph
    }

    /// How many steps run through packed weights.
    pub fn num_packed(&self) -> usize {
        self.packs.iter().filter(|p| p.is_some()).count()
    }

    /// [`Graph::forward_tape`] through the packed weights.
    pub fn forward_tape(&self, inputs: Vec<Tensor>) -> Result<Tape, NnError> {
        self.graph.forward_with(inputs, Some(&self.packs))
    }

    /// [`Graph::run`] through the packed weights.
    pub fn run(&self, inputs: Vec<Tensor>) -> Result<Vec<Tensor>, NnError> {
        let tape = self.forward_tape(inputs)?;
        Ok(self.graph.outputs(&tape).into_iter().cloned().collect())
    }

    /// [`Graph::backward`] through the packed weights.
    pub fn backward(
        &self,
        tape: &Tape,
        out_grads: Vec<Option<Tensor>>,
        want_inputs: &[bool],
        want_params: bool,
    ) -> Grads {
        self.graph
            .backward_with(tape, out_grads, want_inputs, want_params, Some(&self.packs))
    }
}

impl std::ops::Deref for FrozenGraph {
    type Target = Graph;

    fn deref(&self) -> &Graph {
        &self.graph
    }
}
