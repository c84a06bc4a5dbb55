//! Denoising a batch of action chunks with the policy network, with an
//! optional guidance hook on the predicted clean chunk x̂₀ at every step.
//!
//! The policy graph's contract (docs/bundle.md): inputs `obs` [B, T_o,
//! obs_dim], `sample` [B, H, act_dim], `timestep` [B] (float), output `noise`
//! [B, H, act_dim]; everything normalized to [−1, 1].

use super::{Method, Schedule};
use crate::engine::Forward;
use crate::nn::{NnError, Tensor};
use hint2_contract::rng::Rng;

/// A guidance hook: given the step index and x̂₀ [B, H, A], returns the
/// change to apply to x̂₀ (same shape), or None; an error (a world model's
/// forward pass failing) ends the sampling with that error.
pub type Hook<'g> = dyn FnMut(usize, &Tensor) -> Result<Option<Tensor>, NnError> + 'g;

pub struct Sampler<'a> {
    /// The policy: ONNX Runtime in the runtime, the training graph in tests.
    pub policy: &'a dyn Forward,
    pub schedule: &'a Schedule,
    pub method: Method,
    /// Denoising steps for DDIM (DDPM visits every training step).
    pub steps: usize,
}

impl Sampler<'_> {
    /// Samples chunks [B, H, A] for observations `obs` [B, T_o, D], starting
    /// from standard normal noise drawn from `rng`.
    pub fn sample(
        &self,
        obs: &Tensor,
        horizon: usize,
        act_dim: usize,
        rng: &mut Rng,
        mut hook: Option<&mut Hook<'_>>,
    ) -> Result<Tensor, NnError> {
        let b = obs.shape[0];
        let shape = vec![b, horizon, act_dim];
        let n = b * horizon * act_dim;
        let mut x = Tensor::new(shape.clone(), (0..n).map(|_| rng.normal_f32()).collect());
        let ts = self.schedule.timesteps(self.method, self.steps);
        for (i, &t) in ts.iter().enumerate() {
            let tt = Tensor::new(vec![b], vec![t as f32; b]);
            let out = self.policy.forward(vec![obs.clone(), x.clone(), tt])?;
            let eps = &out[0];
            if eps.shape != shape {
                return Err(NnError(format!(
                    "policy output `noise` has shape {:?}, expected {shape:?}",
                    eps.shape
                )));
            }
            let mut x0 = Tensor::new(
                shape.clone(),
                (0..n)
                    .map(|k| self.schedule.predict_x0(x.data[k], eps.data[k], t))
                    .collect(),
            );
            if let Some(g) = hook.as_mut() {
                if let Some(d) = g(i, &x0)? {
                    for (a, b) in x0.data.iter_mut().zip(&d.data) {
                        *a = (*a + b).clamp(-1.0, 1.0);
                    }
                }
            }
            let prev = ts.get(i + 1).copied();
            for k in 0..n {
                let z = if self.method == Method::Ddpm && prev.is_some() {
                    rng.normal_f32()
                } else {
                    0.0
                };
                x.data[k] =
                    self.schedule
                        .step(self.method, x.data[k], x0.data[k], eps.data[k], t, prev, z);
            }
        }
        Ok(x)
    }
}
