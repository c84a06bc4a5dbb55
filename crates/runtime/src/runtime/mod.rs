//! The guided runtime (the paper's §4): automaton tracking from real labels,
//! candidate chunks from the unconditioned diffusion policy, the high-level
//! score of Proposition 1 through the high-level world model, low-level
//! safety guidance through the dynamics model, and the baselines on the same
//! policy.
//!
//! Depends on the artifact and the bundle only (never on the compiler).
//!
//! One decision (every `exec_horizon` steps): sample K chunks of
//! `pred_horizon` actions; with `--guide hint2`, score each by J = Σ_k vᵀα_k
//! from f_hi's predicted label probabilities and keep the best (selection), or
//! steer the denoising by ∇ log J (gradient mode, Eq. 3). Safety guidance,
//! when the artifact has low-level atoms: at every denoising step, one step
//! along ∇ min(ρ − ε, 0) on each candidate's x̂₀ (batched over the K
//! candidates), then up to `safety_steps` such steps on the executed actions
//! of the chosen chunk; ρ is the safety robustness of the f_lo rollout along
//! the automaton. `none`
//! takes the first sample; `stl-gpc` keeps the sample whose f_lo rollout has
//! the highest STL robustness of the whole spec; `itps` and `dynaguide` steer
//! every candidate's x̂₀ at every denoising step up the gradient of their goal
//! objective ([`goal`]) through the f_lo rollout, then keep the candidate with
//! the best objective.

pub mod episode;
pub mod goal;

use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::bundle::{Bundle, Manifest};
use crate::diffusion::Method;
use crate::diffusion::sampler::Sampler;
use crate::engine::Forward;
use crate::nn::{NnError, Tensor};
use hint2_contract::artifact::Artifact;
use hint2_contract::artifact::safety::hinge;
use hint2_contract::rng::Rng;
use hint2_contract::stl::robustness::{Semantics, Trace, robustness};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Guide {
    Hint2,
    None,
    StlGpc,
    /// ITPS-style point steering (needs a [`goal::Goal`] with a point).
    Itps,
    /// DynaGuide-style goal-state steering (needs goal states).
    Dynaguide,
}

impl Mode {
    pub fn name(self) -> &'static str {
        match self {
            Mode::Select => "select",
            Mode::Gradient => "gradient",
        }
    }
}

impl Guide {
    pub fn parse(s: &str) -> Option<Guide> {
        match s {
            "hint2" => Some(Guide::Hint2),
            "none" => Some(Guide::None),
            "stl-gpc" => Some(Guide::StlGpc),
            "itps" => Some(Guide::Itps),
            "dynaguide" => Some(Guide::Dynaguide),
            _ => None,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Guide::Hint2 => "hint2",
            Guide::None => "none",
            Guide::StlGpc => "stl-gpc",
            Guide::Itps => "itps",
            Guide::Dynaguide => "dynaguide",
        }
    }

    /// Does this guide steer toward a goal (ITPS, DynaGuide)?
    pub fn needs_goal(self) -> bool {
        matches!(self, Guide::Itps | Guide::Dynaguide)
    }
}

/// How hint2 uses the high-level score.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Mode {
    /// Sample K chunks, keep the highest J (the paper's experiments).
    Select,
    /// Add ∇ log J (and the safety gradient) to the predicted clean chunk
    /// at every denoising step (Eq. 3), then select among the K.
    Gradient,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ControlOptions {
    pub guide: Guide,
    pub mode: Mode,
    /// Candidates per decision (K).
    pub candidates: usize,
    pub method: Method,
    /// Denoising steps (DDIM).
    pub denoise_steps: usize,
    /// Post-denoising safety gradient steps.
    pub safety_steps: usize,
    /// Safety guidance inside denoising: one step on every candidate's x̂₀
    /// at every denoising step.
    pub denoise_safety: bool,
    /// Safety step scale λ: 1 takes the first-order step to ρ = ε.
    pub lambda: f64,
    /// Largest change of one normalized action in one safety step.
    pub max_action_change: f64,
    /// Hinge margin ε of the safety robustness.
    pub epsilon: f64,
    /// Temperature of the smooth robustness used for safety gradients.
    pub temperature: f64,
    /// Gradient mode: scale of ∇ log J on x̂₀.
    pub guidance_scale: f64,
    /// itps / dynaguide: the largest change of one normalized action in one
    /// goal step on x̂₀ (the step is this times ∇/‖∇‖∞).
    pub goal_step: f64,
}

/// Why guided control stopped (what a caller, or a test, can match).
#[derive(Debug, thiserror::Error)]
pub enum ControlError {
    /// The guidance asked for needs a gradient the bundle's engine cannot give.
    #[error("{needs}: {why}")]
    NoGradients { needs: &'static str, why: String },
    /// The plant produced a label set outside the artifact's Σ_M.
    #[error("the env produced the label set {labels:?}, which is not in the artifact's Σ_M")]
    OutsideSigma { labels: Vec<String> },
    /// A model's forward pass or gradient failed.
    #[error(transparent)]
    Model(#[from] NnError),
    /// A control step of the plant failed (e.g. an unstable simulation).
    #[error("{0}")]
    Plant(String),
    /// A goal-steering guide has no goal of the kind it needs.
    #[error("{0}")]
    Goal(String),
}

/// Candidate chunks per decision (K) unless told otherwise: the paper's 32.
pub const DEFAULT_CANDIDATES: usize = 32;

/// Post-denoising safety gradient steps unless told otherwise.
pub const DEFAULT_SAFETY_STEPS: usize = 10;

/// The hinge margin ε of the safety robustness unless told otherwise (in
/// the units of the predicates; chosen on Toy Squares, where a step moves
/// the agent 0.05).
pub const DEFAULT_EPSILON: f64 = 0.05;

/// itps / dynaguide: the goal step on x̂₀ unless told otherwise (normalized
/// action units, per denoising step).
pub const DEFAULT_GOAL_STEP: f64 = 0.05;

impl ControlOptions {
    pub fn new(guide: Guide, b: &Bundle) -> ControlOptions {
        ControlOptions {
            guide,
            mode: Mode::Select,
            candidates: DEFAULT_CANDIDATES,
            method: b.manifest.scheduler.inference,
            denoise_steps: b.manifest.scheduler.inference_steps,
            safety_steps: DEFAULT_SAFETY_STEPS,
            denoise_safety: true,
            lambda: 1.0,
            max_action_change: 0.5,
            epsilon: DEFAULT_EPSILON,
            temperature: 0.02,
            guidance_scale: 0.1,
            goal_step: DEFAULT_GOAL_STEP,
        }
    }
}

/// Where the time of decisions went (seconds, summed), and each decision's
/// wall time (for medians and percentiles; not serialized).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Timings {
    pub decisions: u64,
    /// Denoising the K candidates (policy forward passes and sampler), less
    /// the guidance inside it.
    pub sampling: f64,
    /// f_hi on the K candidates, J and the choice (or the STL ranking for
    /// stl-gpc); in gradient mode also ∇ log J inside denoising.
    pub scoring: f64,
    /// Safety guidance inside denoising and after it, and the goal
    /// guidance of itps / dynaguide (f_lo rollouts forward and backward).
    pub low_level: f64,
    /// Seconds of each decision, in order.
    #[serde(skip)]
    pub per_decision: Vec<f64>,
}

impl std::ops::AddAssign for Timings {
    fn add_assign(&mut self, t: Timings) {
        self.decisions += t.decisions;
        self.sampling += t.sampling;
        self.scoring += t.scoring;
        self.low_level += t.low_level;
        self.per_decision.extend(t.per_decision);
    }
}

/// Labels of a (denormalized) state, as a bit set in the artifact's label order.
pub type Labeler<'a> = &'a dyn Fn(&[f64]) -> u64;

/// Per candidate, per segment, per label: the probabilities f_hi predicts.
pub type SegmentProbs = Vec<Vec<Vec<f64>>>;

/// Predicted raw states of B rollouts: [B][E][S].
pub type Rollouts = Vec<Vec<Vec<f64>>>;

/// An objective of one predicted trajectory (raw states [E][S]): its value
/// and, where a gradient is wanted, d value / d states.
pub type TrajectoryObjective<'f> = dyn Fn(&[Vec<f64>]) -> (f64, Option<Vec<Vec<f64>>>) + 'f;

/// What a controller remembers of its episode between calls: the automaton
/// state, the observation history, the last state and labels. A caller that
/// cannot keep a borrowing [`Controller`] alive (the Python package's
/// `Guide`) keeps this instead and resumes with [`Controller::with_memory`];
/// the decisions are the same as one controller's.
#[derive(Clone, Debug, PartialEq)]
pub struct Memory {
    pub q: u32,
    history: Vec<Vec<f32>>,
    state: Vec<f64>,
    labels: u64,
}

impl Memory {
    /// A fresh episode's memory: the initial state, nothing observed.
    pub fn new(artifact: &Artifact) -> Memory {
        Memory {
            q: artifact.automaton.initial,
            history: Vec::new(),
            state: Vec::new(),
            labels: 0,
        }
    }

    /// Has a state been observed yet (can the controller decide)?
    pub fn observed(&self) -> bool {
        !self.history.is_empty()
    }
}

/// The runtime state of one episode.
pub struct Controller<'a> {
    pub bundle: &'a Bundle,
    pub artifact: &'a Artifact,
    pub opts: ControlOptions,
    pub q: u32,
    /// Normalized recent states (oldest first), `obs_horizon` of them.
    history: Vec<Vec<f32>>,
    state: Vec<f64>,
    labels: u64,
    pub timings: Timings,
    /// Labels of a predicted state, for the stl-gpc baseline.
    labeler: Option<Labeler<'a>>,
    /// The goal of itps / dynaguide, and dynaguide's goal states normalized.
    goal: Option<goal::Goal>,
    goal_states_n: Vec<Vec<f64>>,
}

impl<'a> Controller<'a> {
    pub fn new(
        bundle: &'a Bundle,
        artifact: &'a Artifact,
        opts: ControlOptions,
        labeler: Option<Labeler<'a>>,
    ) -> Controller<'a> {
        Controller {
            bundle,
            artifact,
            opts,
            q: artifact.automaton.initial,
            history: Vec::new(),
            state: Vec::new(),
            labels: 0,
            timings: Timings::default(),
            labeler,
            goal: None,
            goal_states_n: Vec::new(),
        }
    }

    /// The controller resuming an episode from `memory` (see [`Memory`]).
    pub fn with_memory(mut self, memory: Memory) -> Controller<'a> {
        self.q = memory.q;
        self.history = memory.history;
        self.state = memory.state;
        self.labels = memory.labels;
        self
    }

    /// What this controller remembers of its episode.
    pub fn memory(&self) -> Memory {
        Memory {
            q: self.q,
            history: self.history.clone(),
            state: self.state.clone(),
            labels: self.labels,
        }
    }

    /// The controller steering toward `goal` (itps, dynaguide).
    pub fn with_goal(mut self, goal: Option<goal::Goal>) -> Controller<'a> {
        self.goal_states_n = goal.as_ref().map_or_else(Vec::new, |g| {
            goal::normalized_goals(&self.bundle.manifest.normalization.state, &g.states)
        });
        self.goal = goal;
        self
    }

    /// Does `goal` give `guide` what it steers toward? (A point for itps,
    /// goal states of the bundle's dimension for dynaguide.)
    pub fn check_goal(
        bundle: &Bundle,
        guide: Guide,
        goal: Option<&goal::Goal>,
    ) -> Result<(), ControlError> {
        let sd = bundle.manifest.state_dim;
        match (guide, goal) {
            (Guide::Itps, Some(g)) => match &g.point {
                Some(p)
                    if !p.at.is_empty()
                        && p.at.len() == p.xyz.len()
                        && p.at.iter().all(|&i| i < sd)
                        && p.xyz.iter().all(|x| x.is_finite()) =>
                {
                    Ok(())
                }
                Some(p) => Err(ControlError::Goal(format!(
                    "itps: the goal point {:?} on state components {:?} is not finite or not in the {sd}-D state",
                    p.xyz, p.at
                ))),
                None => Err(ControlError::Goal(
                    "itps steers toward a point: give a goal (--goal BEHAVIOUR)".into(),
                )),
            },
            (Guide::Dynaguide, Some(g)) => {
                if g.states.is_empty() {
                    return Err(ControlError::Goal(
                        "dynaguide steers toward goal states: the goal has none".into(),
                    ));
                }
                if let Some(s) = g.states.iter().find(|s| s.len() != sd) {
                    return Err(ControlError::Goal(format!(
                        "dynaguide: a goal state has {} numbers; the bundle's states have {sd}",
                        s.len()
                    )));
                }
                if !(g.sigma > 0.0 && g.sigma.is_finite()) {
                    return Err(ControlError::Goal(format!(
                        "dynaguide: σ = {} is not a positive number",
                        g.sigma
                    )));
                }
                Ok(())
            }
            (Guide::Itps | Guide::Dynaguide, None) => Err(ControlError::Goal(format!(
                "{} steers toward a goal: give one (--goal BEHAVIOUR, with --goals FILE for dynaguide)",
                guide.name()
            ))),
            _ => Ok(()),
        }
    }

    /// Can this bundle serve these options? Gradient mode needs f_hi on the
    /// gradient engine, safety guidance (a spec with low-level atoms) f_lo.
    pub fn check_engines(
        bundle: &Bundle,
        artifact: &Artifact,
        opts: &ControlOptions,
    ) -> Result<(), ControlError> {
        if opts.guide.needs_goal() {
            return bundle
                .lo
                .graph()
                .map(|_| ())
                .map_err(|e| ControlError::NoGradients {
                    needs: "goal steering needs gradients through lo.onnx",
                    why: e.to_string(),
                });
        }
        if opts.guide != Guide::Hint2 {
            return Ok(());
        }
        if opts.mode == Mode::Gradient {
            bundle.hi.graph().map_err(|e| ControlError::NoGradients {
                needs: "--mode gradient needs ∇ log J through hi.onnx",
                why: e.to_string(),
            })?;
        }
        if !artifact.atoms.is_empty() && (opts.denoise_safety || opts.safety_steps > 0) {
            bundle.lo.graph().map_err(|e| ControlError::NoGradients {
                needs: "the spec's low-level atoms need safety gradients through lo.onnx",
                why: e.to_string(),
            })?;
        }
        Ok(())
    }

    fn m(&self) -> &Manifest {
        &self.bundle.manifest
    }

    /// Reads the real state and labels: advances the automaton and the
    /// observation history. Errors on a label set outside Σ_M.
    pub fn observe(&mut self, state: &[f64], labels: u64) -> Result<(), ControlError> {
        let h = self
            .artifact
            .sigma_index(labels)
            .ok_or_else(|| ControlError::OutsideSigma {
                labels: self
                    .artifact
                    .label_names(labels)
                    .into_iter()
                    .map(String::from)
                    .collect(),
            })?;
        self.q = self.artifact.step(self.q, h, self.artifact.low_bits(state));
        let s = Manifest::normalize(&self.m().normalization.state, state);
        if self.history.is_empty() {
            self.history = vec![s; self.m().obs_horizon];
        } else {
            self.history.remove(0);
            self.history.push(s);
        }
        self.state = state.to_vec();
        self.labels = labels;
        Ok(())
    }

    fn obs_batch(&self, k: usize) -> Tensor {
        let flat: Vec<f32> = self.history.concat();
        let mut d = Vec::with_capacity(k * flat.len());
        for _ in 0..k {
            d.extend_from_slice(&flat);
        }
        Tensor::new(vec![k, self.m().obs_horizon, self.m().state_dim], d)
    }

    fn label_vec(&self) -> Vec<f32> {
        (0..self.m().labels.len())
            .map(|i| (self.labels >> i & 1) as f32)
            .collect()
    }

    /// f_hi's inputs for chunks [K, H, A] (normalized): the current state
    /// and labels, and each chunk's first `hi_chunk` actions.
    fn hi_inputs(&self, chunks: &Tensor) -> Vec<Tensor> {
        let m = self.m();
        let k = chunks.shape[0];
        let (c, a, l) = (m.hi_chunk, m.action_dim, m.labels.len());
        let s = Manifest::normalize(&m.normalization.state, &self.state);
        let lab = self.label_vec();
        let mut st = Vec::with_capacity(k * s.len());
        let mut lb = Vec::with_capacity(k * l);
        let mut ac = Vec::with_capacity(k * c * a);
        let h = m.pred_horizon;
        for i in 0..k {
            st.extend_from_slice(&s);
            lb.extend_from_slice(&lab);
            ac.extend_from_slice(&chunks.data[i * h * a..(i * h + c) * a]);
        }
        vec![
            Tensor::new(vec![k, s.len()], st),
            Tensor::new(vec![k, l], lb),
            Tensor::new(vec![k, c, a], ac),
        ]
    }

    /// Per candidate, the segment probabilities ℓ [N][L] from f_hi's logits [K, N, L].
    fn segment_probs(&self, logits: &Tensor) -> SegmentProbs {
        let (k, n, l) = (logits.shape[0], self.m().hi_segments, self.m().labels.len());
        (0..k)
            .map(|i| {
                (0..n)
                    .map(|j| {
                        (0..l)
                            .map(|x| {
                                let z = f64::from(logits.data[(i * n + j) * l + x]);
                                1.0 / (1.0 + (-z).exp())
                            })
                            .collect()
                    })
                    .collect()
            })
            .collect()
    }

    /// f_hi on chunks [K, H, A] (normalized), forward only (ONNX Runtime):
    /// per candidate, the segment probabilities ℓ [N][L].
    fn hi_probs(&self, chunks: &Tensor) -> Result<SegmentProbs, NnError> {
        let out = self.bundle.hi.forward(self.hi_inputs(chunks))?;
        Ok(self.segment_probs(&out[0]))
    }

    /// J of each candidate chunk [K, H, A] (normalized actions).
    pub fn scores(&self, chunks: &Tensor) -> Result<Vec<f64>, NnError> {
        let probs = self.hi_probs(chunks)?;
        Ok(probs
            .iter()
            .map(|p| self.artifact.score(self.q, p))
            .collect())
    }

    /// ∇ log J with respect to the chunks' first `hi_chunk` actions, per candidate.
    pub fn log_j_grad(&self, chunks: &Tensor) -> Result<Tensor, NnError> {
        let m = self.m();
        let hi = self.bundle.hi.graph()?;
        let tape = hi.forward_tape(self.hi_inputs(chunks))?;
        let logits = hi.outputs(&tape)[0];
        self.bundle.hi.check_outputs(chunks.shape[0], &[logits])?;
        let probs = self.segment_probs(logits);
        let (k, n, l) = (chunks.shape[0], m.hi_segments, m.labels.len());
        let mut gl = vec![0f32; k * n * l];
        for i in 0..k {
            let (j, g) = self.artifact.score_grad(self.q, &probs[i]);
            let j = j.max(1e-6);
            for s in 0..n {
                for x in 0..l {
                    let p = probs[i][s][x];
                    gl[(i * n + s) * l + x] = (g[s][x] / j * p * (1.0 - p)) as f32;
                }
            }
        }
        let grads = hi.backward(
            &tape,
            vec![Some(Tensor::new(vec![k, n, l], gl))],
            &[false, false, true],
            false,
        );
        let ga = grads.inputs[2].clone().unwrap();
        let (h, a, c) = (m.pred_horizon, m.action_dim, m.hi_chunk);
        let mut out = Tensor::zeros(&chunks.shape);
        for i in 0..k {
            out.data[i * h * a..(i * h + c) * a]
                .copy_from_slice(&ga.data[i * c * a..(i + 1) * c * a]);
        }
        Ok(out)
    }

    /// The f_lo rollouts of the first `exec_horizon` actions of B chunks at
    /// once (`actions` holds B chunks of `stride` normalized actions each, the
    /// executed ones first): raw predicted states [B][E][S], and, when
    /// `tapes` (for gradients), the gradient engine's tapes; otherwise the
    /// steps run on ONNX Runtime.
    fn rollouts(
        &self,
        actions: &[f32],
        stride: usize,
        tapes: bool,
    ) -> Result<(Rollouts, Vec<crate::nn::exec::Tape>), NnError> {
        let m = self.m();
        let (sd, a, e) = (m.state_dim, m.action_dim, m.exec_horizon);
        let b = actions.len() / (stride * a);
        let mut s: Vec<Vec<f64>> = vec![self.state.clone(); b];
        let mut states = vec![Vec::with_capacity(e); b];
        let lo = if tapes {
            Some(self.bundle.lo.graph()?)
        } else {
            None
        };
        let mut kept = Vec::with_capacity(e);
        for k in 0..e {
            let mut sn = Vec::with_capacity(b * sd);
            let mut ak = Vec::with_capacity(b * a);
            for (i, si) in s.iter().enumerate() {
                sn.extend(Manifest::normalize(&m.normalization.state, si));
                ak.extend_from_slice(&actions[(i * stride + k) * a..(i * stride + k + 1) * a]);
            }
            let ins = vec![Tensor::new(vec![b, sd], sn), Tensor::new(vec![b, a], ak)];
            let (out, tape) = match lo {
                Some(g) => {
                    let tape = g.forward_tape(ins)?;
                    let out = g.outputs(&tape)[0].clone();
                    self.bundle.lo.check_outputs(b, &[&out])?;
                    (out, Some(tape))
                }
                None => (self.bundle.lo.forward(ins)?.swap_remove(0), None),
            };
            let out = &out.data;
            for (i, si) in s.iter_mut().enumerate() {
                let d = Manifest::denormalize(&m.normalization.delta, &out[i * sd..(i + 1) * sd]);
                for (x, y) in si.iter_mut().zip(&d) {
                    *x += y;
                }
                states[i].push(si.clone());
            }
            kept.extend(tape);
        }
        Ok((states, kept))
    }

    /// ρ (smooth) of one chunk's executed actions and dρ/d(actions)
    /// (normalized); the gradient is zero when the chunk is safe by the
    /// margin ε (ρ ≥ ε: no step follows, so it is not computed).
    pub fn safety_grad(&self, actions: &[f32]) -> Result<(f64, Vec<f32>), NnError> {
        let e = self.m().exec_horizon;
        let mut r = self.safety_grads(&actions[..e * self.m().action_dim], e)?;
        Ok(r.pop().expect("one chunk"))
    }

    /// [`Self::safety_grad`] for B chunks at once (B chunks of `stride`
    /// normalized actions, the executed ones first); the gradients cover the
    /// executed actions, `exec_horizon × action_dim` per chunk.
    pub fn safety_grads(
        &self,
        actions: &[f32],
        stride: usize,
    ) -> Result<Vec<(f64, Vec<f32>)>, NnError> {
        let h = self.artifact.sigma_index(self.labels).unwrap_or(0);
        let sem = Semantics::Smooth {
            temperature: self.opts.temperature,
        };
        // ρ of every chunk first; the gradient only where a step will follow
        // (ρ < ε).
        let eps = self.opts.epsilon;
        self.objective_grads(actions, stride, &|t: &[Vec<f64>]| {
            let r = self.artifact.safety_value(self.q, h, t, sem);
            if r.is_finite() && hinge(r, eps) < 0.0 {
                (
                    r,
                    Some(self.artifact.safety_robustness(self.q, h, t, sem).1),
                )
            } else {
                (r, None)
            }
        })
    }

    /// An objective of each chunk's f_lo rollout and its gradient with
    /// respect to the chunk's executed actions (normalized), for B chunks at
    /// once (B chunks of `stride` normalized actions, the executed ones
    /// first). `f` maps a rollout (raw states [E][S]) to its value and, where
    /// a gradient is wanted, d value / d states; a chunk without one gets a
    /// zero gradient. The chunks are independent rows of one batched f_lo
    /// rollout, so one reverse pass gives every chunk's gradient.
    pub fn objective_grads(
        &self,
        actions: &[f32],
        stride: usize,
        f: &TrajectoryObjective<'_>,
    ) -> Result<Vec<(f64, Vec<f32>)>, NnError> {
        let m = self.m();
        let (sd, a, e) = (m.state_dim, m.action_dim, m.exec_horizon);
        let (trajs, tapes) = self.rollouts(actions, stride, true)?;
        let lo = self.bundle.lo.graph()?;
        let b = trajs.len();
        let evals: Vec<(f64, Option<Vec<Vec<f64>>>)> = trajs.iter().map(|t| f(t)).collect();
        if evals.iter().all(|(_, g)| g.is_none()) {
            return Ok(evals
                .into_iter()
                .map(|(r, _)| (r, vec![0f32; e * a]))
                .collect());
        }
        let zero = vec![vec![0.0; sd]; e];
        let gs: Vec<&Vec<Vec<f64>>> = evals
            .iter()
            .map(|(_, g)| g.as_ref().unwrap_or(&zero))
            .collect();
        // Backward through s_{k+1} = s_k + D(lo(N(s_k), a_k)), all rows at once.
        let s_scale = Manifest::scale(&m.normalization.state);
        let d_scale = Manifest::scale(&m.normalization.delta);
        let mut ga = vec![vec![0f32; e * a]; b];
        let mut carry = vec![vec![0.0f64; sd]; b]; // d/ds_{k+1} from later steps
        for k in (0..e).rev() {
            let g_next: Vec<Vec<f64>> = (0..b)
                .map(|r| (0..sd).map(|i| gs[r][k][i] + carry[r][i]).collect())
                .collect();
            let g_out: Vec<f32> = g_next
                .iter()
                .flat_map(|g| (0..sd).map(|i| (g[i] * d_scale[i]) as f32))
                .collect();
            let grads = lo.backward(
                &tapes[k],
                vec![Some(Tensor::new(vec![b, sd], g_out))],
                &[true, true],
                false,
            );
            let g_sn = grads.inputs[0].as_ref().expect("requested");
            let g_an = grads.inputs[1].as_ref().expect("requested");
            for r in 0..b {
                ga[r][k * a..(k + 1) * a].copy_from_slice(&g_an.data[r * a..(r + 1) * a]);
                carry[r] = (0..sd)
                    .map(|i| {
                        let through = if s_scale[i] > 0.0 {
                            f64::from(g_sn.data[r * sd + i]) / s_scale[i]
                        } else {
                            0.0
                        };
                        g_next[r][i] + through
                    })
                    .collect();
            }
        }
        Ok(evals.into_iter().map(|(r, _)| r).zip(ga).collect())
    }

    /// The goal objective of itps / dynaguide on one rollout (raw states),
    /// with its gradient.
    fn goal_objective(&self, traj: &[Vec<f64>]) -> (f64, Vec<Vec<f64>>) {
        let g = self.goal.as_ref();
        match (self.opts.guide, g) {
            (Guide::Itps, Some(goal::Goal { point: Some(p), .. })) => {
                goal::point_objective(p, traj)
            }
            (Guide::Dynaguide, Some(g)) => goal::goal_state_objective(
                &self.goal_states_n,
                &self.m().normalization.state,
                g.sigma,
                traj,
            ),
            _ => (0.0, vec![vec![0.0; self.m().state_dim]; traj.len()]),
        }
    }

    /// One goal step on every candidate of x̂₀ [K, H, A]: `goal_step` times
    /// the objective's gradient scaled to unit largest entry.
    fn denoise_goal_step(&self, x0: &Tensor) -> Result<Tensor, NnError> {
        let (h, a) = (x0.shape[1], x0.shape[2]);
        let mut d = Tensor::zeros(&x0.shape);
        let grads = self.objective_grads(&x0.data, h, &|t: &[Vec<f64>]| {
            let (v, g) = self.goal_objective(t);
            (v, Some(g))
        })?;
        for (i, (_, g)) in grads.into_iter().enumerate() {
            let gmax = g.iter().fold(0.0f32, |m, &x| m.max(x.abs()));
            if gmax > 0.0 && gmax.is_finite() {
                let step = self.opts.goal_step as f32 / gmax;
                for (j, v) in g.iter().enumerate() {
                    d.data[i * h * a + j] = step * v;
                }
            }
        }
        Ok(d)
    }

    /// The goal objective of each candidate chunk [K, H, A] (f_lo forward
    /// on ONNX Runtime), for the selection of itps / dynaguide.
    fn goal_scores(&self, chunks: &Tensor) -> Result<Vec<f64>, NnError> {
        let (trajs, _) = self.rollouts(&chunks.data, chunks.shape[1], false)?;
        Ok(trajs.iter().map(|t| self.goal_objective(t).0).collect())
    }

    /// Does the artifact constrain the low level at all?
    fn has_safety(&self) -> bool {
        !self.artifact.atoms.is_empty()
    }

    /// STL robustness of the whole spec on each chunk's f_lo rollout
    /// (chunks [K, H, A], normalized), for the stl-gpc baseline.
    fn stl_scores(&self, chunks: &Tensor) -> Result<Vec<f64>, NnError> {
        let stride = chunks.shape[1];
        let (trajs, _) = self.rollouts(&chunks.data, stride, false)?;
        let progs: Vec<_> = self
            .artifact
            .atoms
            .iter()
            .map(|a| a.margin.clone())
            .collect();
        Ok(trajs
            .into_iter()
            .map(|mut traj| {
                traj.insert(0, self.state.clone());
                let labels: Vec<u64> = match self.labeler {
                    Some(f) => traj.iter().map(|s| f(s)).collect(),
                    None => vec![self.labels; traj.len()],
                };
                let r = robustness(
                    &self.artifact.stl,
                    &progs,
                    &Trace {
                        states: &traj,
                        labels: Some(&labels),
                    },
                    Semantics::Exact,
                );
                r.first().copied().unwrap_or(f64::NEG_INFINITY)
            })
            .collect())
    }

    /// One safety step on every candidate of x̂₀ [K, H, A] that is not safe
    /// by the margin: the change to add (zero elsewhere).
    fn denoise_safety_step(&self, x0: &Tensor) -> Result<Tensor, NnError> {
        let (h, a) = (x0.shape[1], x0.shape[2]);
        let mut d = Tensor::zeros(&x0.shape);
        for (i, (rho, g)) in self.safety_grads(&x0.data, h)?.into_iter().enumerate() {
            if let Some(step) = safety_step(rho, &g, &self.opts) {
                for (j, v) in g.iter().enumerate() {
                    d.data[i * h * a + j] = (step * f64::from(*v)) as f32;
                }
            }
        }
        Ok(d)
    }

    /// One decision: the next `exec_horizon` raw actions.
    pub fn decide(&mut self, rng: &mut Rng) -> Result<Vec<Vec<f64>>, ControlError> {
        // The manifest lives in the bundle (borrowed for 'a), not in `self`.
        let bundle: &'a Bundle = self.bundle;
        let m = &bundle.manifest;
        let (h, a) = (m.pred_horizon, m.action_dim);
        let t0 = Instant::now();
        let (chunks, hook_hi, hook_lo) = self.sample_candidates(rng)?;
        let t1 = Instant::now();
        let best = self.select(&chunks)?;
        let t2 = Instant::now();
        let acts = self
            .refine_safety(chunks.data[best * h * a..(best * h + m.exec_horizon) * a].to_vec())?;
        let t3 = Instant::now();
        self.timings.decisions += 1;
        self.timings.sampling += ((t1 - t0).as_secs_f64() - hook_hi - hook_lo).max(0.0);
        self.timings.scoring += (t2 - t1).as_secs_f64() + hook_hi;
        self.timings.low_level += (t3 - t2).as_secs_f64() + hook_lo;
        self.timings.per_decision.push((t3 - t0).as_secs_f64());
        Ok((0..m.exec_horizon)
            .map(|j| Manifest::denormalize(&m.normalization.action, &acts[j * a..(j + 1) * a]))
            .collect())
    }

    /// The K candidate chunks (one without guidance), denoised with hint2's
    /// hook on x̂₀ where it acts (∇ log J in gradient mode, the safety step
    /// inside denoising); with the seconds spent in the hook's high- and
    /// low-level parts.
    fn sample_candidates(&self, rng: &mut Rng) -> Result<(Tensor, f64, f64), NnError> {
        let bundle: &'a Bundle = self.bundle;
        let (m, opts) = (&bundle.manifest, &self.opts);
        let (h, a) = (m.pred_horizon, m.action_dim);
        let k = if opts.guide == Guide::None {
            1
        } else {
            opts.candidates.max(1)
        };
        let sampler = Sampler {
            policy: &bundle.policy,
            schedule: &bundle.schedule,
            method: opts.method,
            steps: opts.denoise_steps,
        };
        let obs = self.obs_batch(k);
        if opts.guide.needs_goal() {
            let mut secs = 0.0f64;
            let mut hook = |_: usize, x0: &Tensor| -> Result<Option<Tensor>, NnError> {
                let t = Instant::now();
                let d = self.denoise_goal_step(x0)?;
                secs += t.elapsed().as_secs_f64();
                Ok(Some(d))
            };
            let chunks = sampler.sample(&obs, h, a, rng, Some(&mut hook))?;
            return Ok((chunks, 0.0, secs));
        }
        let gradient = opts.guide == Guide::Hint2 && opts.mode == Mode::Gradient;
        let safety = opts.guide == Guide::Hint2 && opts.denoise_safety && self.has_safety();
        if !gradient && !safety {
            return Ok((sampler.sample(&obs, h, a, rng, None)?, 0.0, 0.0));
        }
        let (mut hook_hi, mut hook_lo) = (0.0f64, 0.0f64);
        let mut hook = |_: usize, x0: &Tensor| -> Result<Option<Tensor>, NnError> {
            let t = Instant::now();
            let mut g = if gradient {
                let mut g = self.log_j_grad(x0)?;
                for v in &mut g.data {
                    *v *= opts.guidance_scale as f32;
                }
                g
            } else {
                Tensor::zeros(&x0.shape)
            };
            let t_hi = Instant::now();
            hook_hi += (t_hi - t).as_secs_f64();
            if safety {
                let d = self.denoise_safety_step(x0)?;
                for (x, y) in g.data.iter_mut().zip(&d.data) {
                    *x += y;
                }
            }
            hook_lo += t_hi.elapsed().as_secs_f64();
            Ok(Some(g))
        };
        let chunks = sampler.sample(&obs, h, a, rng, Some(&mut hook))?;
        Ok((chunks, hook_hi, hook_lo))
    }

    /// The candidate to execute: the best by J (hint2), by STL robustness
    /// (stl-gpc), by the goal objective (itps, dynaguide), or the only one
    /// (none).
    fn select(&self, chunks: &Tensor) -> Result<usize, NnError> {
        Ok(match self.opts.guide {
            Guide::None => 0,
            Guide::Hint2 => {
                let probs = self.hi_probs(chunks)?;
                let scores: Vec<f64> = probs
                    .iter()
                    .map(|p| self.artifact.score(self.q, p))
                    .collect();
                argmax(&scores)
            }
            Guide::StlGpc => argmax(&self.stl_scores(chunks)?),
            Guide::Itps | Guide::Dynaguide if chunks.shape[0] > 1 => {
                argmax(&self.goal_scores(chunks)?)
            }
            Guide::Itps | Guide::Dynaguide => 0,
        })
    }

    /// hint2's post-denoising safety steps on the executed actions.
    fn refine_safety(&self, mut acts: Vec<f32>) -> Result<Vec<f32>, NnError> {
        let opts = &self.opts;
        if opts.guide != Guide::Hint2 || !self.has_safety() {
            return Ok(acts);
        }
        for _ in 0..opts.safety_steps {
            let (rho, g) = self.safety_grad(&acts)?;
            let Some(step) = safety_step(rho, &g, opts) else {
                break;
            };
            for (x, d) in acts.iter_mut().zip(&g) {
                *x = (f64::from(*x) + step * f64::from(*d)).clamp(-1.0, 1.0) as f32;
            }
        }
        Ok(acts)
    }
}

/// The step size of one safety gradient step, or None when the chunk is
/// already safe by the margin (the hinge min(ρ − ε, 0) is 0). The step is
/// λ·(ε − ρ)/‖∇ρ‖²: λ = 1 is the first-order step onto ρ = ε (a fixed λ
/// would scale with the units of the state, and the action's effect on ρ
/// through the dynamics is small: a step moves the agent 0.05). The change of
/// any action is capped at `max_action_change` per step.
fn safety_step(rho: f64, g: &[f32], opts: &ControlOptions) -> Option<f64> {
    if hinge(rho, opts.epsilon) >= 0.0 || !rho.is_finite() {
        return None;
    }
    let n2: f64 = g.iter().map(|&x| f64::from(x) * f64::from(x)).sum();
    if n2 <= 1e-18 {
        return None;
    }
    let mut step = opts.lambda * (opts.epsilon - rho) / n2;
    let gmax = g.iter().fold(0.0f64, |m, &x| m.max(f64::from(x).abs()));
    if step * gmax > opts.max_action_change {
        step = opts.max_action_change / gmax;
    }
    Some(step)
}

/// Index of the largest score (the first on ties; NaN never wins).
fn argmax(xs: &[f64]) -> usize {
    let mut best = 0;
    for (i, &x) in xs.iter().enumerate() {
        if x > xs[best] || xs[best].is_nan() {
            best = i;
        }
    }
    best
}
