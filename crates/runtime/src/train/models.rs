//! The project's reference architectures (MLPs, as in the paper's Toy
//! Squares and real-world setups), built as graphs that export to the bundle
//! contract of `docs/bundle.md`.

use crate::nn::Graph;
use crate::nn::builder::Builder;
use crate::nn::graph::{Op, Unary};
use hint2_contract::rng::Rng;

/// Sizes of the three models.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Sizes {
    pub policy_hidden: Vec<usize>,
    pub timestep_dim: usize,
    pub hi_hidden: Vec<usize>,
    pub lo_hidden: Vec<usize>,
}

/// The ε-prediction network: [flatten(obs), sinusoidal(t), flatten(sample)]
/// → MLP with Mish → reshape to [B, H, A].
pub fn policy(obs_h: usize, s: usize, h: usize, a: usize, sizes: &Sizes, rng: &mut Rng) -> Graph {
    let mut b = Builder::new();
    let obs = b.input("obs", &[None, Some(obs_h), Some(s)]);
    let sample = b.input("sample", &[None, Some(h), Some(a)]);
    let t = b.input("timestep", &[None]);
    let of = b.op(Op::Flatten { axis: 1 }, &[obs], "obs_flat");
    let sf = b.op(Op::Flatten { axis: 1 }, &[sample], "sample_flat");
    let te = b.timestep_embedding(t, sizes.timestep_dim, "temb");
    let x = b.op(Op::Concat { axis: 1 }, &[of, te, sf], "input");
    let mut dims = vec![obs_h * s + sizes.timestep_dim + h * a];
    dims.extend(&sizes.policy_hidden);
    dims.push(h * a);
    let y = b.mlp(x, &dims, Unary::Mish, "net", rng);
    let noise = b.op(Op::reshape(vec![-1, h as i64, a as i64]), &[y], "unflatten");
    b.output("noise", noise, &[None, Some(h), Some(a)]);
    b.finish()
}

/// The high-level world model: [state, label, flatten(actions)] → MLP →
/// logits [B, N, L].
pub fn hi(s: usize, l: usize, c: usize, a: usize, n: usize, sizes: &Sizes, rng: &mut Rng) -> Graph {
    let mut b = Builder::new();
    let st = b.input("state", &[None, Some(s)]);
    let lb = b.input("label", &[None, Some(l)]);
    let ac = b.input("actions", &[None, Some(c), Some(a)]);
    let af = b.op(Op::Flatten { axis: 1 }, &[ac], "actions_flat");
    let x = b.op(Op::Concat { axis: 1 }, &[st, lb, af], "input");
    let mut dims = vec![s + l + c * a];
    dims.extend(&sizes.hi_hidden);
    dims.push(n * l);
    let y = b.mlp(x, &dims, Unary::Mish, "net", rng);
    let logits = b.op(Op::reshape(vec![-1, n as i64, l as i64]), &[y], "unflatten");
    b.output("logits", logits, &[None, Some(n), Some(l)]);
    b.finish()
}

/// The low-level dynamics model: [state, action] → MLP → normalized delta.
pub fn lo(s: usize, a: usize, sizes: &Sizes, rng: &mut Rng) -> Graph {
    let mut b = Builder::new();
    let st = b.input("state", &[None, Some(s)]);
    let ac = b.input("action", &[None, Some(a)]);
    let x = b.op(Op::Concat { axis: 1 }, &[st, ac], "input");
    let mut dims = vec![s + a];
    dims.extend(&sizes.lo_hidden);
    dims.push(s);
    let y = b.mlp(x, &dims, Unary::Mish, "net", rng);
    b.output("delta", y, &[None, Some(s)]);
    b.finish()
}
