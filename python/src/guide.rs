//! `hint2.Guide`, the ONNX-bundle controller (`hint2_runtime::runtime`) for
//! users who export their models, and `hint2.World` / `hint2.Env`, the
//! runtime's simulators that need no MuJoCo (Toy Squares), so that an episode
//! can be driven from Python exactly as `hint2 run` drives it.
//!
//! A [`Controller`] borrows its bundle and artifact, which a Python object
//! cannot hold; the guide owns both and keeps the controller's
//! [`Memory`] between calls, so its decisions are one controller's.

use std::path::PathBuf;
use std::sync::Arc;

use hint2_contract::artifact::Artifact as Inner;
use hint2_contract::rng::Rng;
use hint2_runtime::bundle::Bundle;
use hint2_runtime::engine::{Provider, SessionOptions};
use hint2_runtime::runtime::episode::Plant;
use hint2_runtime::runtime::{
    ControlError, ControlOptions, Controller, Guide as GuideKind, Memory,
};
use hint2_runtime::sim;
use numpy::PyArray1;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::PyFrozenSet;

use crate::arrays;
use crate::artifact::Artifact;
use crate::errors::{self, BundleError};

fn control_error(e: ControlError) -> PyErr {
    match e {
        ControlError::OutsideSigma { .. } | ControlError::Goal(_) => errors::value(e.to_string()),
        ControlError::NoGradients { .. } => BundleError::new_err(e.to_string()),
        ControlError::Model(_) | ControlError::Plant(_) => PyRuntimeError::new_err(e.to_string()),
    }
}

/// The guided controller of a model bundle (`hint2 bundle new`) for an
/// artifact: `act(state, labels)` returns the next action, replanning every
/// `exec_horizon` steps as `hint2 run` does; `decide(state, labels)` returns a
/// whole executed chunk. The policy's noise comes from `seed` as in
/// `hint2 run --seed` (so the same seed gives the same episode).
#[pyclass(module = "hint2", name = "Guide")]
pub struct Guide {
    artifact: Arc<Inner>,
    bundle: Bundle,
    opts: ControlOptions,
    memory: Memory,
    plan: Vec<Vec<f64>>,
    rng: Rng,
    seed: u64,
    decisions: u64,
    seconds: f64,
}

impl Guide {
    /// Runs `f` on a controller resumed from the guide's memory, with the
    /// interpreter detached (the models run inside), and keeps the memory
    /// and the timings it leaves.
    fn with_controller<T: Send>(
        &mut self,
        py: Python<'_>,
        f: impl FnOnce(&mut Controller<'_>, &mut Rng) -> Result<T, ControlError> + Send,
    ) -> PyResult<T> {
        let (bundle, artifact, opts) = (&self.bundle, &*self.artifact, self.opts.clone());
        let (memory, rng) = (self.memory.clone(), &mut self.rng);
        let (out, memory, timings) = py.detach(|| {
            let labeler = sim::World::new(&bundle.manifest.env_id)
                .ok()
                .and_then(|w| w.state_labeler());
            let mut ctrl = Controller::new(bundle, artifact, opts, labeler).with_memory(memory);
            let out = f(&mut ctrl, rng);
            (out, ctrl.memory(), ctrl.timings)
        });
        self.memory = memory;
        self.decisions += timings.decisions;
        self.seconds += timings.per_decision.iter().sum::<f64>();
        out.map_err(control_error)
    }

    fn observe_inner(
        &mut self,
        py: Python<'_>,
        state: &Bound<'_, PyAny>,
        labels: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        let sd = self.bundle.manifest.state_dim;
        let st = arrays::floats(state, "state", &[Some(sd)], "[S]")?;
        let vals = st.checked("state", None)?.into_owned();
        let bits = arrays::label_set(labels, &self.artifact.labels, "labels")?;
        self.with_controller(py, move |c, _| c.observe(&vals, bits))
    }

    fn decide_inner(&mut self, py: Python<'_>) -> PyResult<Vec<Vec<f64>>> {
        if !self.memory.observed() {
            return Err(errors::value(
                "observe a state before deciding (observe, act or decide with a state)",
            ));
        }
        self.with_controller(py, |c, rng| c.decide(rng))
    }
}

fn actions_array<'py>(py: Python<'py>, rows: &[Vec<f64>]) -> PyResult<Bound<'py, PyAny>> {
    let a = rows.first().map_or(0, Vec::len);
    arrays::to_numpy(py, &[rows.len(), a], rows.concat(), arrays::Dtype::F64)
}

#[pymethods]
impl Guide {
    /// `guide`: "hint2" (the default), "none" or "stl-gpc" (the goal-steering
    /// baselines need goals: use `hint2 run`). `candidates`: K (default 32).
    /// `threads`: ONNX Runtime intra-op threads.
    #[new]
    #[pyo3(signature = (artifact, bundle_dir, guide="hint2", candidates=None, seed=0, threads=1))]
    fn new(
        py: Python<'_>,
        artifact: &Artifact,
        bundle_dir: PathBuf,
        guide: &str,
        candidates: Option<usize>,
        seed: u64,
        threads: usize,
    ) -> PyResult<Guide> {
        let kind = match GuideKind::parse(guide) {
            Some(g) if g.needs_goal() => {
                return Err(errors::value(format!(
                    "guide = {guide:?} steers toward a goal, which hint2.Guide does not take; use `hint2 run --guide {guide} --goal ...`"
                )));
            }
            Some(g) => g,
            None => {
                return Err(errors::value(format!(
                    "guide = {guide:?}: expected \"hint2\", \"none\" or \"stl-gpc\""
                )));
            }
        };
        if !(1..=256).contains(&threads) {
            return Err(errors::value(format!(
                "threads = {threads}: expected 1..=256"
            )));
        }
        let session = SessionOptions {
            threads,
            provider: Provider::Cpu,
        };
        let bundle = py
            .detach(|| Bundle::load_with(&bundle_dir, session))
            .map_err(|e| BundleError::new_err(format!("bundle `{}`: {e}", bundle_dir.display())))?;
        let art = artifact.inner.clone();
        bundle.check_artifact(&art).map_err(|e| {
            BundleError::new_err(format!(
                "the artifact with bundle `{}`: {e}",
                bundle_dir.display()
            ))
        })?;
        let mut opts = ControlOptions::new(kind, &bundle);
        if let Some(k) = candidates {
            if !(1..=4096).contains(&k) {
                return Err(errors::value(format!(
                    "candidates = {k}: expected 1..=4096"
                )));
            }
            opts.candidates = k;
        }
        Controller::check_engines(&bundle, &art, &opts).map_err(control_error)?;
        Ok(Guide {
            memory: Memory::new(&art),
            artifact: art,
            bundle,
            opts,
            plan: Vec::new(),
            rng: Rng::new(seed).fork(2),
            seed,
            decisions: 0,
            seconds: 0.0,
        })
    }

    /// A new episode: the automaton at its initial state, nothing observed,
    /// no plan; the policy's noise restarted from `seed` (default: the
    /// guide's seed).
    #[pyo3(signature = (seed=None))]
    fn reset(&mut self, seed: Option<u64>) {
        let seed = seed.unwrap_or(self.seed);
        self.seed = seed;
        self.memory = Memory::new(&self.artifact);
        self.plan.clear();
        self.rng = Rng::new(seed).fork(2);
    }

    /// Reads the real state (denormalized, `[S]`) and labels: advances the
    /// automaton and the observation history. Call it on every state you do
    /// not `act` or `decide` on.
    fn observe(
        &mut self,
        py: Python<'_>,
        state: &Bound<'_, PyAny>,
        labels: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        self.observe_inner(py, state, labels)
    }

    /// Observes, then plans: the `exec_horizon` actions to execute, `[E, A]`
    /// (denormalized). Any plan left from `act` is dropped.
    fn decide<'py>(
        &mut self,
        py: Python<'py>,
        state: &Bound<'py, PyAny>,
        labels: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.observe_inner(py, state, labels)?;
        self.plan.clear();
        let acts = self.decide_inner(py)?;
        actions_array(py, &acts)
    }

    /// Observes, then returns the next action `[A]`, planning a new chunk
    /// when the last one is used up (what `hint2 run` executes).
    fn act<'py>(
        &mut self,
        py: Python<'py>,
        state: &Bound<'py, PyAny>,
        labels: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.observe_inner(py, state, labels)?;
        if self.plan.is_empty() {
            let mut acts = self.decide_inner(py)?;
            acts.reverse();
            self.plan = acts;
        }
        let a = self.plan.pop().unwrap_or_default();
        Ok(PyArray1::from_vec(py, a))
    }

    /// The automaton state the guide tracks.
    #[getter]
    fn q(&self) -> u32 {
        self.memory.q
    }

    /// Actions executed per decision.
    #[getter]
    fn exec_horizon(&self) -> usize {
        self.bundle.manifest.exec_horizon
    }

    #[getter]
    fn action_dim(&self) -> usize {
        self.bundle.manifest.action_dim
    }

    #[getter]
    fn state_dim(&self) -> usize {
        self.bundle.manifest.state_dim
    }

    #[getter]
    fn candidates(&self) -> usize {
        self.opts.candidates
    }

    /// Decisions made, and their total wall time in seconds.
    #[getter]
    fn decisions(&self) -> u64 {
        self.decisions
    }

    #[getter]
    fn decision_seconds(&self) -> f64 {
        self.seconds
    }

    fn __repr__(&self) -> String {
        format!(
            "<hint2.Guide {} for {:?}: K = {}, env {}>",
            self.opts.guide.name(),
            self.artifact.analysis.formula,
            self.opts.candidates,
            self.bundle.manifest.env_id
        )
    }
}

/// A simulator of the runtime's (those that need no MuJoCo: toy-squares).
#[pyclass(module = "hint2", name = "World", frozen)]
pub struct World {
    id: String,
}

#[pymethods]
impl World {
    #[new]
    fn new(env_id: &str) -> PyResult<World> {
        match env_id {
            sim::toy::ID => Ok(World { id: env_id.into() }),
            other => Err(errors::value(format!(
                "env {other:?}: the Python package simulates {:?} only (calvin-ur5e needs MuJoCo: drive it with `hint2 run`)",
                sim::toy::ID
            ))),
        }
    }

    /// The label names, in the order of the env's label sets.
    #[getter]
    fn labels(&self) -> Vec<String> {
        sim::toy::LABELS.iter().map(|s| s.to_string()).collect()
    }

    #[getter]
    fn id(&self) -> String {
        self.id.clone()
    }

    /// A fresh episode from `seed`: the start `hint2 run --seed` uses.
    fn reset(&self, seed: u64) -> PyResult<Env> {
        let world = sim::World::new(&self.id).map_err(errors::value)?;
        let plant = world
            .reset(&mut sim::reset_rng(seed))
            .map_err(errors::value)?;
        Ok(Env {
            plant,
            labels: self.labels(),
        })
    }

    fn __repr__(&self) -> String {
        format!("<hint2.World {}>", self.id)
    }
}

/// One episode of a [`World`]: its state, its labels, a control step.
#[pyclass(module = "hint2", name = "Env", unsendable)]
pub struct Env {
    plant: Box<dyn Plant>,
    labels: Vec<String>,
}

#[pymethods]
impl Env {
    /// The state vector (float64).
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.plant.state())
    }

    /// The labels that hold now, as a frozenset of names.
    #[getter]
    fn labels<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyFrozenSet>> {
        let bits = self.plant.labels();
        let names: Vec<&str> = self
            .labels
            .iter()
            .enumerate()
            .filter(|(i, _)| bits >> i & 1 == 1)
            .map(|(_, n)| n.as_str())
            .collect();
        PyFrozenSet::new(py, names)
    }

    /// One control step with `action` (`[A]`, denormalized).
    fn step(&mut self, action: &Bound<'_, PyAny>) -> PyResult<()> {
        let a = arrays::floats(action, "action", &[None], "[A]")?;
        let vals = a.checked("action", None)?.into_owned();
        if vals.len() < 2 {
            return Err(errors::value(format!(
                "action: a toy-squares action has 2 components, got {}",
                vals.len()
            )));
        }
        self.plant.step(&vals).map_err(PyRuntimeError::new_err)
    }
}
