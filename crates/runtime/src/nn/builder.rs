//! Building graphs in Rust (the project's own models): inputs, parameters
//! and ops in any order, numbered into a [`Graph`]'s slot layout at the end,
//! plus the layers the models use (linear with PyTorch's initialization,
//! sinusoidal timestep embedding).

use super::graph::{Graph, Op, Param, Port, Step, Unary};
use super::tensor::Tensor;
use hint2_contract::rng::Rng;

/// A value under construction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum V {
    Input(usize),
    Param(usize),
    Step(usize),
}

pub struct Builder {
    inputs: Vec<Port>,
    params: Vec<Param>,
    steps: Vec<(Op, Vec<V>, String)>,
    outputs: Vec<(Port, V)>,
}

impl Default for Builder {
    fn default() -> Self {
        Builder::new()
    }
}

impl Builder {
    pub fn new() -> Builder {
        Builder {
            inputs: Vec::new(),
            params: Vec::new(),
            steps: Vec::new(),
            outputs: Vec::new(),
        }
    }

    pub fn input(&mut self, name: &str, dims: &[Option<usize>]) -> V {
        self.inputs.push(Port::batched(name, dims));
        V::Input(self.inputs.len() - 1)
    }

    pub fn param(&mut self, name: &str, t: Tensor, trainable: bool) -> V {
        self.params.push(Param {
            name: name.into(),
            tensor: t,
            trainable,
        });
        V::Param(self.params.len() - 1)
    }

    pub fn op(&mut self, op: Op, ins: &[V], name: &str) -> V {
        self.steps.push((op, ins.to_vec(), name.into()));
        V::Step(self.steps.len() - 1)
    }

    pub fn unary(&mut self, u: Unary, x: V, name: &str) -> V {
        self.op(Op::Unary(u), &[x], name)
    }

    /// `y = x Wᵀ + b`, W [out, in] and b [out] drawn from U(−1/√in, 1/√in)
    /// (PyTorch's `nn.Linear` default).
    pub fn linear(&mut self, x: V, fan_in: usize, fan_out: usize, name: &str, rng: &mut Rng) -> V {
        let bound = 1.0 / (fan_in as f64).sqrt();
        let mut u =
            |n: usize| -> Vec<f32> { (0..n).map(|_| rng.range(-bound, bound) as f32).collect() };
        let w = self.param(
            &format!("{name}.weight"),
            Tensor::new(vec![fan_out, fan_in], u(fan_in * fan_out)),
            true,
        );
        let b = self.param(
            &format!("{name}.bias"),
            Tensor::new(vec![fan_out], u(fan_out)),
            true,
        );
        self.op(
            Op::Gemm {
                alpha: 1.0,
                beta: 1.0,
                trans_a: false,
                trans_b: true,
            },
            &[x, w, b],
            name,
        )
    }

    /// An MLP on a [batch, in] value: linear layers with `act` between them.
    pub fn mlp(&mut self, x: V, dims: &[usize], act: Unary, name: &str, rng: &mut Rng) -> V {
        let mut h = x;
        for (i, w) in dims.windows(2).enumerate() {
            h = self.linear(h, w[0], w[1], &format!("{name}.{i}"), rng);
            if i + 2 < dims.len() {
                h = self.unary(act, h, &format!("{name}.{i}.act"));
            }
        }
        h
    }

    /// Sinusoidal embedding of a [batch] timestep into [batch, dim]:
    /// `[sin(t·f_i), cos(t·f_i)]` with f_i = exp(−ln(10000)·i/(dim/2 − 1))
    /// (diffusion_policy's `SinusoidalPosEmb`).
    pub fn timestep_embedding(&mut self, t: V, dim: usize, name: &str) -> V {
        let half = dim / 2;
        let f: Vec<f32> = (0..half)
            .map(|i| (-(10000f64.ln()) * i as f64 / (half.max(2) - 1) as f64).exp() as f32)
            .collect();
        let freqs = self.param(
            &format!("{name}.freqs"),
            Tensor::new(vec![1, half], f),
            false,
        );
        let t2 = self.op(
            Op::Unsqueeze { axes: vec![1] },
            &[t],
            &format!("{name}.unsqueeze"),
        );
        let arg = self.op(Op::Mul, &[t2, freqs], &format!("{name}.arg"));
        let s = self.unary(Unary::Sin, arg, &format!("{name}.sin"));
        let c = self.unary(Unary::Cos, arg, &format!("{name}.cos"));
        self.op(Op::Concat { axis: -1 }, &[s, c], &format!("{name}.cat"))
    }

    pub fn output(&mut self, name: &str, v: V, dims: &[Option<usize>]) {
        self.outputs.push((Port::batched(name, dims), v));
    }

    /// The graph, with slots numbered inputs, parameters, steps.
    pub fn finish(self) -> Graph {
        let (ni, np) = (self.inputs.len(), self.params.len());
        let slot = |v: V| match v {
            V::Input(i) => i,
            V::Param(i) => ni + i,
            V::Step(i) => ni + np + i,
        };
        let mut names: Vec<String> = self.inputs.iter().map(|p| p.name.clone()).collect();
        names.extend(self.params.iter().map(|p| p.name.clone()));
        // A step that is an output takes the output's name.
        let mut step_names: Vec<String> = self
            .steps
            .iter()
            .map(|(_, _, n)| format!("{n}.out"))
            .collect();
        for (p, v) in &self.outputs {
            if let V::Step(i) = v {
                step_names[*i] = p.name.clone();
            }
        }
        names.extend(step_names);
        let mut g = Graph::empty();
        g.inputs = self.inputs;
        g.params = self.params;
        g.names = names;
        g.steps = self
            .steps
            .into_iter()
            .map(|(op, ins, name)| Step {
                op,
                inputs: ins.into_iter().map(slot).collect(),
                name,
            })
            .collect();
        g.outputs = self
            .outputs
            .into_iter()
            .map(|(p, v)| (p, slot(v)))
            .collect();
        g
    }
}
