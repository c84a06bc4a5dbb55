//! `hint2 train`: scripted demonstrations → datasets → the policy (ε-MSE),
//! the high-level world model (binary cross-entropy on the next N distinct
//! label sets) and the low-level dynamics model (MSE on normalized deltas),
//! trained in Rust with AdamW, exported as a model bundle.
//!
//! Everything is seeded and single-threaded, so the same configuration
//! reproduces the same bytes.

pub mod models;

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::bundle::{Bundle, Manifest, Models, Normalization, Range, Role, SchedulerSpec};
use crate::diffusion::Schedule;
use crate::nn::adam::AdamW;
use crate::nn::{Graph, Tensor};
use crate::sim::toy;
use hint2_contract::rng::Rng;

/// What `hint2 train --env toy-squares` does.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Config {
    pub seed: u64,
    pub demos: usize,
    pub policy_steps: usize,
    pub hi_steps: usize,
    pub lo_steps: usize,
    pub batch: usize,
    pub lr: f64,
    pub sizes: models::Sizes,
    pub obs_horizon: usize,
    pub pred_horizon: usize,
    pub exec_horizon: usize,
    pub hi_chunk: usize,
    pub hi_segments: usize,
    pub inference_steps: usize,
}

impl Config {
    /// The committed Toy Squares bundle's configuration.
    pub fn toy_squares() -> Config {
        Config {
            seed: 0,
            demos: 3000,
            policy_steps: 20_000,
            hi_steps: 8_000,
            lo_steps: 4_000,
            batch: 256,
            lr: 3e-3,
            sizes: models::Sizes {
                policy_hidden: vec![256, 256, 256],
                timestep_dim: 32,
                hi_hidden: vec![128, 128],
                lo_hidden: vec![64, 64],
            },
            obs_horizon: 1,
            pred_horizon: 16,
            exec_horizon: 8,
            hi_chunk: 8,
            hi_segments: 2,
            inference_steps: 10,
        }
    }

    /// A configuration small enough for tests (seconds, not minutes).
    pub fn tiny() -> Config {
        Config {
            demos: 200,
            policy_steps: 300,
            hi_steps: 200,
            lo_steps: 200,
            batch: 64,
            sizes: models::Sizes {
                policy_hidden: vec![64, 64],
                timestep_dim: 16,
                hi_hidden: vec![32],
                lo_hidden: vec![32],
            },
            ..Config::toy_squares()
        }
    }
}

/// One training sample set: inputs per model input, and the targets.
struct Data {
    inputs: Vec<Vec<f32>>,
    /// Per-sample size of each input.
    widths: Vec<usize>,
    targets: Vec<f32>,
    target_width: usize,
    n: usize,
}

impl Data {
    fn new(widths: Vec<usize>, target_width: usize) -> Data {
        Data {
            inputs: vec![Vec::new(); widths.len()],
            widths,
            targets: Vec::new(),
            target_width,
            n: 0,
        }
    }

    fn push(&mut self, inputs: &[&[f32]], target: &[f32]) {
        for (k, x) in inputs.iter().enumerate() {
            debug_assert_eq!(x.len(), self.widths[k]);
            self.inputs[k].extend_from_slice(x);
        }
        debug_assert_eq!(target.len(), self.target_width);
        self.targets.extend_from_slice(target);
        self.n += 1;
    }

    /// A random batch: its inputs shaped as the graph wants, and targets.
    fn batch(&self, g: &Graph, size: usize, rng: &mut Rng) -> (Vec<Tensor>, Vec<f32>) {
        let idx: Vec<usize> = (0..size).map(|_| rng.below(self.n)).collect();
        let inputs = g
            .inputs
            .iter()
            .take(self.widths.len())
            .enumerate()
            .map(|(k, p)| {
                let w = self.widths[k];
                let mut d = Vec::with_capacity(size * w);
                for &i in &idx {
                    d.extend_from_slice(&self.inputs[k][i * w..(i + 1) * w]);
                }
                let shape: Vec<usize> = p.dims.iter().map(|x| x.unwrap_or(size)).collect();
                Tensor::new(shape, d)
            })
            .collect();
        let mut t = Vec::with_capacity(size * self.target_width);
        for &i in &idx {
            t.extend_from_slice(&self.targets[i * self.target_width..(i + 1) * self.target_width]);
        }
        (inputs, t)
    }
}

/// Learning rate: linear warm-up over 200 steps, then cosine decay to 0.
fn lr_at(base: f64, step: usize, total: usize) -> f64 {
    let warm = 200.min(total / 10).max(1);
    if step < warm {
        base * (step + 1) as f64 / warm as f64
    } else {
        let p = (step - warm) as f64 / (total - warm).max(1) as f64;
        base * 0.5 * (1.0 + (std::f64::consts::PI * p).cos())
    }
}

/// The loss of a batch and its gradient with respect to the model output.
/// Draws a batch: the graph's inputs and the regression targets.
type Batcher<'a> = dyn FnMut(&Graph, &mut Rng) -> (Vec<Tensor>, Vec<f32>) + 'a;

type Loss<'a> = dyn Fn(&Tensor, &[f32]) -> (f64, Tensor) + 'a;

/// What one [`fit`] run is: its length, peak learning rate, and the names in
/// its progress lines.
struct Fit<'a> {
    steps: usize,
    lr: f64,
    label: &'a str,
    metric: &'a str,
}

/// Trains `g` for `steps` AdamW steps on batches from `next`; keeps an
/// exponential moving average of the weights (decay min(0.999, (1+t)/(10+t)))
/// and returns it with the last reported loss. Reports the mean loss of
/// every tenth of the run through `log`, as `{label} step N  {metric} L`.
fn fit(
    g: &mut Graph,
    f: Fit<'_>,
    next: &mut Batcher<'_>,
    loss: &Loss<'_>,
    rng: &mut Rng,
    log: &mut dyn FnMut(&str),
) -> Result<(Graph, f64), String> {
    let Fit {
        steps,
        lr,
        label,
        metric,
    } = f;
    let mut opt = AdamW::new(g, lr, 1e-6);
    let mut ema = g.clone();
    let mut acc = (0.0, 0usize);
    let mut last = 0.0;
    let every = (steps / 10).max(1);
    for step in 0..steps {
        let (inputs, targets) = next(g, rng);
        let tape = g.forward_tape(inputs).map_err(|e| e.0)?;
        let (l, dy) = loss(g.outputs(&tape)[0], &targets);
        let grads = g.backward(&tape, vec![Some(dy)], &vec![false; g.inputs.len()], true);
        opt.lr = lr_at(lr, step, steps);
        opt.step(g, &grads.params);
        let decay = (0.999f32).min((1.0 + step as f32) / (10.0 + step as f32));
        for (e, p) in ema.params.iter_mut().zip(&g.params) {
            if p.trainable {
                for (a, b) in e.tensor.data.iter_mut().zip(&p.tensor.data) {
                    *a = decay * *a + (1.0 - decay) * b;
                }
            }
        }
        acc.0 += l;
        acc.1 += 1;
        if (step + 1) % every == 0 || step + 1 == steps {
            last = acc.0 / acc.1 as f64;
            log(&format!(
                "{label:<7} step {:>6}  {metric} {last:.6}",
                step + 1
            ));
            acc = (0.0, 0);
        }
    }
    Ok((ema, last))
}

fn mse(y: &Tensor, t: &[f32]) -> (f64, Tensor) {
    let n = y.numel() as f64;
    let mut l = 0.0;
    let g: Vec<f32> = y
        .data
        .iter()
        .zip(t)
        .map(|(&a, &b)| {
            let d = f64::from(a - b);
            l += d * d;
            (2.0 * d / n) as f32
        })
        .collect();
    (l / n, Tensor::new(y.shape.clone(), g))
}

fn bce_logits(y: &Tensor, t: &[f32]) -> (f64, Tensor) {
    let n = y.numel() as f64;
    let mut l = 0.0;
    let g: Vec<f32> = y
        .data
        .iter()
        .zip(t)
        .map(|(&z, &y)| {
            let z = f64::from(z);
            let sp = z.max(0.0) + (-z.abs()).exp().ln_1p();
            l += sp - f64::from(y) * z;
            let s = 1.0 / (1.0 + (-z).exp());
            ((s - f64::from(y)) / n) as f32
        })
        .collect();
    (l / n, Tensor::new(y.shape.clone(), g))
}

fn min_max(rows: impl Iterator<Item = Vec<f64>>, dim: usize) -> Range {
    let mut min = vec![f64::INFINITY; dim];
    let mut max = vec![f64::NEG_INFINITY; dim];
    for r in rows {
        for i in 0..dim {
            min[i] = min[i].min(r[i]);
            max[i] = max[i].max(r[i]);
        }
    }
    Range {
        min: min.iter().map(|&x| x as f32).collect(),
        max: max.iter().map(|&x| x as f32).collect(),
    }
}

/// The next `n` distinct label sets after `labels[t]` along `labels[t+1..]`,
/// padded with the last one found (stuttering does not change Definition 1
/// automata, so a repeat is harmless).
pub fn next_segments(labels: &[u64], t: usize, n: usize) -> Vec<u64> {
    let mut out = Vec::with_capacity(n);
    let mut cur = labels[t];
    for &l in &labels[t + 1..] {
        if out.len() == n {
            break;
        }
        if l != cur {
            out.push(l);
            cur = l;
        }
    }
    while out.len() < n {
        out.push(cur);
    }
    out
}

/// Summary of a training run (stored in the manifest's `training`).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Summary {
    pub config: Config,
    pub samples: serde_json::Value,
    pub final_loss: serde_json::Value,
    pub seconds: f64,
}

/// Trains the Toy Squares bundle and writes it to `out`.
pub fn toy_squares(cfg: &Config, out: &Path, log: &mut dyn FnMut(&str)) -> Result<Summary, String> {
    let t0 = std::time::Instant::now();
    let mut rng = Rng::new(cfg.seed);
    let (s_dim, a_dim, l_n) = (2usize, 2usize, toy::LABELS.len());
    // Play data: chains of `PLAY` demonstrations, each joined into one episode.
    const PLAY: usize = 6;
    let chains: Vec<Vec<toy::Demo>> = (0..cfg.demos.div_ceil(PLAY))
        .map(|_| toy::play(&mut rng, PLAY))
        .collect();
    let demos: Vec<toy::Demo> = chains
        .iter()
        .map(|c| {
            let mut states = vec![c[0].states[0]];
            let mut actions = Vec::new();
            for d in c {
                states.extend_from_slice(&d.states[1..]);
                actions.extend_from_slice(&d.actions);
            }
            toy::Demo {
                states,
                actions,
                target: c.last().map_or(0, |d| d.target),
            }
        })
        .collect();
    log(&format!(
        "{} demonstrations in {} play episodes, {} steps",
        chains.iter().map(Vec::len).sum::<usize>(),
        demos.len(),
        demos.iter().map(|d| d.actions.len()).sum::<usize>()
    ));
    // The world models also learn from perturbed play (wanders between
    // demonstrations: chunks that miss, leave or hit a wall, and what followed).
    let perturbed: Vec<toy::Demo> = (0..cfg.demos.div_ceil(PLAY))
        .map(|_| toy::play_perturbed(&mut rng, PLAY))
        .collect();
    let world: Vec<&toy::Demo> = demos.iter().chain(&perturbed).collect();
    // Low-level transitions: all play, plus random ones for coverage.
    let mut trans: Vec<([f64; 2], [f64; 2], [f64; 2])> = Vec::new();
    for d in &world {
        for (t, a) in d.actions.iter().enumerate() {
            trans.push((d.states[t], *a, d.states[t + 1]));
        }
    }
    for _ in 0..trans.len() / 2 {
        let s = [rng.range(-1.0, 1.0), rng.range(-1.0, 1.0)];
        let a = [rng.range(-1.0, 1.0), rng.range(-1.0, 1.0)];
        let mut e = toy::ToySquares::at(s);
        e.step(a);
        trans.push((s, a, e.pos));
    }
    let norm = Normalization {
        state: min_max(
            world
                .iter()
                .flat_map(|d| d.states.iter().map(|s| s.to_vec()))
                .chain(trans.iter().map(|t| t.0.to_vec())),
            s_dim,
        ),
        action: min_max(trans.iter().map(|t| t.1.to_vec()), a_dim),
        delta: min_max(
            trans.iter().map(|t| vec![t.2[0] - t.0[0], t.2[1] - t.0[1]]),
            s_dim,
        ),
    };
    let ns = |s: &[f64]| Manifest::normalize(&norm.state, s);
    let na = |a: &[f64]| Manifest::normalize(&norm.action, a);

    // Policy data: obs history and the next H actions (the last action
    // repeated past the end, as diffusion_policy pads).
    let (oh, ph, hc) = (cfg.obs_horizon, cfg.pred_horizon, cfg.hi_chunk);
    let mut pol = Data::new(vec![oh * s_dim, ph * a_dim], 0);
    let mut hi_data = Data::new(vec![s_dim, l_n, hc * a_dim], cfg.hi_segments * l_n);
    let chunk_of = |d: &toy::Demo, t: usize, len: usize| -> Vec<f32> {
        let mut c = Vec::with_capacity(len * a_dim);
        for k in 0..len {
            let a = d
                .actions
                .get(t + k)
                .or(d.actions.last())
                .expect("an action");
            c.extend(na(a));
        }
        c
    };
    for d in &demos {
        for t in 0..d.actions.len() {
            let mut obs = Vec::with_capacity(oh * s_dim);
            for k in 0..oh {
                let i = (t + k + 1).saturating_sub(oh);
                obs.extend(ns(&d.states[i]));
            }
            pol.push(&[&obs, &chunk_of(d, t, ph)], &[]);
        }
    }
    for d in &world {
        let labels: Vec<u64> = d.states.iter().map(|&s| toy::labels_at(s)).collect();
        for t in 0..d.actions.len() {
            let lab: Vec<f32> = (0..l_n).map(|i| (labels[t] >> i & 1) as f32).collect();
            let segs = next_segments(&labels, t, cfg.hi_segments);
            let target: Vec<f32> = segs
                .iter()
                .flat_map(|&s| (0..l_n).map(move |i| (s >> i & 1) as f32))
                .collect();
            hi_data.push(&[&ns(&d.states[t]), &lab, &chunk_of(d, t, hc)], &target);
        }
    }
    let mut lo_data = Data::new(vec![s_dim, a_dim], s_dim);
    for (s, a, s2) in &trans {
        let delta = Manifest::normalize(&norm.delta, &[s2[0] - s[0], s2[1] - s[1]]);
        lo_data.push(&[&ns(s), &na(a)], &delta);
    }
    log(&format!(
        "samples: policy {}, hi {}, lo {}",
        pol.n, hi_data.n, lo_data.n
    ));

    let schedule = Schedule::squaredcos_cap_v2(100);
    let mut policy = models::policy(oh, s_dim, ph, a_dim, &cfg.sizes, &mut rng);
    let mut hi = models::hi(s_dim, l_n, hc, a_dim, cfg.hi_segments, &cfg.sizes, &mut rng);
    let mut lo = models::lo(s_dim, a_dim, &cfg.sizes, &mut rng);
    let mut losses = serde_json::Map::new();

    // The policy: x_t = √ᾱ x₀ + √(1−ᾱ) ε, predict ε.
    let mut next_policy = |g: &Graph, rng: &mut Rng| {
        let (mut ins, _) = pol.batch(g, cfg.batch, rng);
        let b = cfg.batch;
        let x0 = ins[1].data.clone();
        let per = x0.len() / b;
        let mut eps = Vec::with_capacity(x0.len());
        let mut ts = Vec::with_capacity(b);
        for i in 0..b {
            let t = rng.below(schedule.train_steps);
            ts.push(t as f32);
            for k in 0..per {
                let e = rng.normal_f32();
                eps.push(e);
                ins[1].data[i * per + k] = schedule.add_noise(x0[i * per + k], e, t);
            }
        }
        ins.push(Tensor::new(vec![b], ts));
        (ins, eps)
    };
    let fit_for = |steps, label, metric| Fit {
        steps,
        lr: cfg.lr,
        label,
        metric,
    };
    let (policy_ema, l) = fit(
        &mut policy,
        fit_for(cfg.policy_steps, "policy", "ε-MSE"),
        &mut next_policy,
        &mse,
        &mut rng,
        log,
    )?;
    losses.insert("policy_eps_mse".into(), l.into());
    let mut next_hi = |g: &Graph, rng: &mut Rng| hi_data.batch(g, cfg.batch, rng);
    let (hi_ema, l) = fit(
        &mut hi,
        fit_for(cfg.hi_steps, "hi", "BCE"),
        &mut next_hi,
        &bce_logits,
        &mut rng,
        log,
    )?;
    losses.insert("hi_bce".into(), l.into());
    let mut next_lo = |g: &Graph, rng: &mut Rng| lo_data.batch(g, cfg.batch, rng);
    let (lo_ema, l) = fit(
        &mut lo,
        fit_for(cfg.lo_steps, "lo", "MSE"),
        &mut next_lo,
        &mse,
        &mut rng,
        log,
    )?;
    losses.insert("lo_mse".into(), l.into());

    let seconds = t0.elapsed().as_secs_f64();
    let summary = Summary {
        config: cfg.clone(),
        samples: serde_json::json!({"play_episodes": demos.len(), "perturbed_play_episodes": perturbed.len(), "policy": pol.n, "hi": hi_data.n, "lo": lo_data.n}),
        final_loss: serde_json::Value::Object(losses),
        seconds,
    };
    let manifest = Manifest {
        format: crate::bundle::FORMAT.into(),
        version: crate::bundle::VERSION,
        env_id: toy::ID.into(),
        description: "Toy Squares: an unconditioned diffusion policy trained on single-target demonstrations, with its high- and low-level world models (hint2 train --env toy-squares)".into(),
        labels: toy::LABELS.iter().map(|s| s.to_string()).collect(),
        sigma_m: std::iter::once(vec![]).chain((0..l_n as u32).map(|i| vec![i])).collect(),
        state_dim: s_dim,
        action_dim: a_dim,
        obs_horizon: oh,
        pred_horizon: ph,
        exec_horizon: cfg.exec_horizon,
        hi_chunk: hc,
        hi_segments: cfg.hi_segments,
        normalization: norm,
        scheduler: SchedulerSpec {
            train_steps: schedule.train_steps,
            ..SchedulerSpec::diffusion_policy(cfg.inference_steps)
        },
        models: Models::default(),
        training: serde_json::json!({
            "command": "hint2 train --env toy-squares",
            "config": cfg,
            "samples": summary.samples,
            "final_loss": summary.final_loss,
        }),
    };
    Bundle::write(
        out,
        manifest,
        [
            (Role::Policy, &policy_ema),
            (Role::Hi, &hi_ema),
            (Role::Lo, &lo_ema),
        ],
    )
    .map_err(|e| format!("cannot write the bundle to `{}`: {e}", out.display()))?;
    Ok(summary)
}
