//! hint2's DDPM and DDIM steps against diffusers' `DDPMScheduler` and
//! `DDIMScheduler` (the ones diffusion_policy trains and samples with), on
//! vectors stored by `scripts/train_calvin.py scheduler-ref` (diffusers 0.43,
//! 100 steps, `squaredcos_cap_v2`, ε-prediction, clipping; DDIM with 10
//! steps, η = 0, `set_alpha_to_one`).

use hint2::diffusion::{Method, Schedule};
use hint2::nn::Tensor;

use crate::common::root;

fn reference() -> std::collections::HashMap<String, Tensor> {
    let bytes = std::fs::read(root().join("tests/data/diffusers-schedulers.npz")).unwrap();
    hint2::npy::read_npz(&bytes).unwrap().into_iter().collect()
}

fn close(what: &str, got: f32, want: f32, tol: f32) {
    assert!(
        (got - want).abs() <= tol * (1.0 + want.abs()),
        "{what}: hint2 {got} vs diffusers {want}"
    );
}

#[test]
fn the_schedule_and_the_ddim_timesteps_are_diffusers() {
    let r = reference();
    let s = Schedule::squaredcos_cap_v2(100);
    let ac = &r["alphas_cumprod"];
    assert_eq!(ac.data.len(), 100);
    for (t, (&got, &want)) in s.alphas_cumprod.iter().zip(&ac.data).enumerate() {
        close(&format!("alphas_cumprod[{t}]"), got as f32, want, 1e-6);
    }
    let ts: Vec<usize> = r["ddim_timesteps"]
        .data
        .iter()
        .map(|&t| t as usize)
        .collect();
    assert_eq!(s.timesteps(Method::Ddim, 10), ts);
    assert_eq!(ts.len(), 10);
}

#[test]
fn ddpm_steps_equal_diffusers() {
    let r = reference();
    let s = Schedule::squaredcos_cap_v2(100);
    let ts: Vec<usize> = r["ddpm_t"].data.iter().map(|&t| t as usize).collect();
    let (x, eps, z, prev) = (&r["ddpm_x"], &r["ddpm_eps"], &r["ddpm_z"], &r["ddpm_prev"]);
    let n = x.data.len() / ts.len();
    assert!(ts.contains(&0) && ts.contains(&99));
    for (k, &t) in ts.iter().enumerate() {
        let p = t.checked_sub(1);
        for i in k * n..(k + 1) * n {
            let x0 = s.predict_x0(x.data[i], eps.data[i], t);
            let got = s.step(Method::Ddpm, x.data[i], x0, eps.data[i], t, p, z.data[i]);
            close(&format!("DDPM t={t} element {i}"), got, prev.data[i], 1e-4);
        }
    }
}

#[test]
fn ddim_steps_equal_diffusers() {
    let r = reference();
    let s = Schedule::squaredcos_cap_v2(100);
    let ts = s.timesteps(Method::Ddim, 10);
    let (x, eps, x0s, prev) = (&r["ddim_x"], &r["ddim_eps"], &r["ddim_x0"], &r["ddim_prev"]);
    let n = x.data.len() / ts.len();
    let mut clipped = 0;
    for (k, &t) in ts.iter().enumerate() {
        let p = ts.get(k + 1).copied();
        for i in k * n..(k + 1) * n {
            let x0 = s.predict_x0(x.data[i], eps.data[i], t);
            close(&format!("DDIM x0 t={t} element {i}"), x0, x0s.data[i], 1e-4);
            clipped += usize::from(x0.abs() == 1.0);
            let got = s.step(Method::Ddim, x.data[i], x0, eps.data[i], t, p, 0.0);
            close(&format!("DDIM t={t} element {i}"), got, prev.data[i], 1e-4);
        }
    }
    // The vectors exercise the clipping of x̂₀ (diffusers recomputes ε from it).
    assert!(clipped > 0);
}
