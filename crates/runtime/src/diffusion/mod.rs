//! Diffusion sampling with diffusion_policy's conventions (Chi et al.,
//! "Diffusion Policy", RSS 2023, using the schedulers of Ho et al., DDPM,
//! NeurIPS 2020 and Song et al., DDIM, ICLR 2021): 100 training steps, the
//! `squaredcos_cap_v2` schedule (Nichol & Dhariwal 2021), ε-prediction, and
//! the predicted clean sample clipped to [−1, 1].
//!
//! Notation: ᾱ_t = Π_{s ≤ t} (1 − β_s); x_t = √ᾱ_t x₀ + √(1 − ᾱ_t) ε.
//! DDPM step (posterior mean, "fixed small" variance
//! β̃_t = β_t (1 − ᾱ_{t−1}) / (1 − ᾱ_t)); DDIM step with η = 0 and "leading"
//! timestep spacing, ᾱ of the final step taken as 1 (`set_alpha_to_one`).

pub mod sampler;

use serde::{Deserialize, Serialize};

/// The noise schedule.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Schedule {
    pub train_steps: usize,
    pub betas: Vec<f64>,
    pub alphas_cumprod: Vec<f64>,
}

/// How a chunk is denoised at run time.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    Ddpm,
    Ddim,
}

impl Method {
    pub fn name(self) -> &'static str {
        match self {
            Method::Ddpm => "DDPM",
            Method::Ddim => "DDIM",
        }
    }
}

impl Schedule {
    /// `squaredcos_cap_v2`: β_t = min(1 − ā(t+1)/ā(t), 0.999) with
    /// ā(t) = cos²(((t/T) + 0.008)/1.008 · π/2).
    pub fn squaredcos_cap_v2(train_steps: usize) -> Schedule {
        let t = train_steps as f64;
        let abar = |x: f64| {
            ((x / t + 0.008) / 1.008 * std::f64::consts::FRAC_PI_2)
                .cos()
                .powi(2)
        };
        let betas: Vec<f64> = (0..train_steps)
            .map(|i| (1.0 - abar(i as f64 + 1.0) / abar(i as f64)).min(0.999))
            .collect();
        let mut acc = 1.0;
        let alphas_cumprod = betas
            .iter()
            .map(|b| {
                acc *= 1.0 - b;
                acc
            })
            .collect();
        Schedule {
            train_steps,
            betas,
            alphas_cumprod,
        }
    }

    /// x_t from x₀ and ε (for training).
    pub fn add_noise(&self, x0: f32, eps: f32, t: usize) -> f32 {
        let a = self.alphas_cumprod[t];
        (a.sqrt() * f64::from(x0) + (1.0 - a).sqrt() * f64::from(eps)) as f32
    }

    /// The timesteps visited at inference, from noisiest to cleanest: every
    /// step for DDPM; `steps` evenly spaced ("leading") for DDIM.
    pub fn timesteps(&self, method: Method, steps: usize) -> Vec<usize> {
        match method {
            Method::Ddpm => (0..self.train_steps).rev().collect(),
            Method::Ddim => {
                let steps = steps.clamp(1, self.train_steps);
                let ratio = self.train_steps / steps;
                (0..steps).rev().map(|i| i * ratio).collect()
            }
        }
    }

    /// x̂₀ from x_t and ε̂, clipped to [−1, 1].
    pub fn predict_x0(&self, xt: f32, eps: f32, t: usize) -> f32 {
        let a = self.alphas_cumprod[t];
        let x0 = (f64::from(xt) - (1.0 - a).sqrt() * f64::from(eps)) / a.sqrt();
        x0.clamp(-1.0, 1.0) as f32
    }

    /// One reverse step from t to `prev` (None: the last step) for one
    /// element, given the (clipped, possibly guided) x̂₀, the policy's ε̂ and,
    /// for DDPM, a standard normal draw `z`.
    ///
    /// As diffusers' schedulers step (`use_clipped_model_output=False`, what
    /// diffusion_policy calls): DDPM's posterior mean uses x̂₀ and x_t; DDIM's
    /// direction term uses the policy's ε̂ as it came, not one recomputed
    /// from the clipped x̂₀ (checked against diffusers 0.43 by
    /// `tests/it/schedulers.rs`).
    #[allow(clippy::too_many_arguments)]
    pub fn step(
        &self,
        method: Method,
        xt: f32,
        x0: f32,
        eps: f32,
        t: usize,
        prev: Option<usize>,
        z: f32,
    ) -> f32 {
        let (x0, xt) = (f64::from(x0), f64::from(xt));
        let a_t = self.alphas_cumprod[t];
        let a_prev = prev.map_or(1.0, |p| self.alphas_cumprod[p]);
        match method {
            Method::Ddpm => {
                let beta_t = 1.0 - a_t / a_prev;
                let alpha_t = 1.0 - beta_t;
                let mean = (a_prev.sqrt() * beta_t / (1.0 - a_t)) * x0
                    + (alpha_t.sqrt() * (1.0 - a_prev) / (1.0 - a_t)) * xt;
                let var = (beta_t * (1.0 - a_prev) / (1.0 - a_t)).max(1e-20);
                let noise = if prev.is_some() {
                    var.sqrt() * f64::from(z)
                } else {
                    0.0
                };
                (mean + noise) as f32
            }
            Method::Ddim => (a_prev.sqrt() * x0 + (1.0 - a_prev).sqrt() * f64::from(eps)) as f32,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_schedule_has_its_closed_form() {
        let s = Schedule::squaredcos_cap_v2(100);
        assert_eq!(s.betas.len(), 100);
        // ᾱ_t = ā(t+1)/ā(0) wherever the cap does not bind.
        let abar = |x: f64| {
            ((x / 100.0 + 0.008) / 1.008 * std::f64::consts::FRAC_PI_2)
                .cos()
                .powi(2)
        };
        for t in 0..90 {
            assert!(
                (s.alphas_cumprod[t] - abar(t as f64 + 1.0) / abar(0.0)).abs() < 1e-12,
                "t {t}"
            );
        }
        assert!(s.betas.iter().all(|&b| b > 0.0 && b <= 0.999));
        assert!(s.alphas_cumprod[99] < 1e-3 && s.alphas_cumprod[0] > 0.999);
        assert_eq!(
            s.timesteps(Method::Ddim, 10),
            vec![90, 80, 70, 60, 50, 40, 30, 20, 10, 0]
        );
        assert_eq!(s.timesteps(Method::Ddpm, 0).len(), 100);
    }

    #[test]
    fn with_the_true_noise_both_samplers_recover_the_clean_sample() {
        let s = Schedule::squaredcos_cap_v2(100);
        for method in [Method::Ddpm, Method::Ddim] {
            let (x0, eps) = (0.37f32, -1.2f32);
            let ts = s.timesteps(method, 8);
            let mut x = s.add_noise(x0, eps, ts[0]);
            for (i, &t) in ts.iter().enumerate() {
                // The exact ε of the current x_t for this x₀.
                let a = s.alphas_cumprod[t];
                let e = ((f64::from(x) - a.sqrt() * f64::from(x0)) / (1.0 - a).sqrt()) as f32;
                let x0_hat = s.predict_x0(x, e, t);
                x = s.step(method, x, x0_hat, e, t, ts.get(i + 1).copied(), 0.0);
            }
            assert!((x - x0).abs() < 1e-4, "{method:?}: {x}");
        }
    }
}
