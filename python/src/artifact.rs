//! `hint2.Artifact` and `hint2.Tracker`: the guidance artifact loaded and
//! validated (`hint2_contract::artifact`), its automaton shown as DOT/HOA,
//! tracked on real labels, and the two guidance signals over numpy arrays:
//! J of Proposition 1 with dJ/dℓ (`score`, `score_grad`, `[K, N, L]`) and the
//! safety robustness ρ with dρ/ds (`safety`, `[K, H, S]`).
//!
//! Cost per call: K · N · |Σ_M| · (|AP_hi| + |Q|) for the score (its gradient
//! about twice that, plus K · N · |Σ_M| · |AP_hi|²); K · H · (atoms' programs)
//! for the safety robustness.

use std::path::PathBuf;
use std::sync::Arc;

use hint2_compiler::compile::guidance::{
    artifact_dba, liveness_automaton, safety_automaton, sigma_output,
};
use hint2_contract::artifact::Artifact as Inner;
use hint2_contract::fsutil::{MAX_TEXT_INPUT, read_text_limited, write_atomic};
use hint2_contract::stl::robustness::Semantics;
use hint2_runtime::runtime::episode::required_visits;
use numpy::PyArray1;
use pyo3::prelude::*;

use crate::arrays;
use crate::errors::{self, ArtifactError};

/// A compiled spec: the automaton, its potentials, the labels and low-level
/// atoms, and the analysis. Immutable; shared by its trackers and guides.
#[pyclass(module = "hint2", name = "Artifact", frozen)]
#[derive(Clone)]
pub struct Artifact {
    pub inner: Arc<Inner>,
}

impl Artifact {
    pub fn new(a: Inner) -> Artifact {
        Artifact { inner: Arc::new(a) }
    }

    fn check_q(&self, q: i64) -> PyResult<u32> {
        let n = self.inner.num_states();
        if q < 0 || q as u64 >= n as u64 {
            return Err(errors::value(format!(
                "q = {q} is not a state of this automaton (0..{n})"
            )));
        }
        Ok(q as u32)
    }

    /// A `label_probs` argument: float32/64 of shape [K, N, L].
    fn label_probs<'py>(&self, obj: &Bound<'py, PyAny>) -> PyResult<arrays::Floats<'py>> {
        let l = self.inner.labels.len();
        arrays::floats(obj, "label_probs", &[None, None, Some(l)], "[K, N, L]")
    }

    fn part(&self, part: &str) -> PyResult<hint2_compiler::automata::dba::Dba> {
        let d = artifact_dba(&self.inner);
        match part {
            "whole" => Ok(d),
            "safety" => Ok(safety_automaton(&d)),
            "liveness" => Ok(liveness_automaton(&d)),
            _ => Err(errors::value(format!(
                "part = {part:?}: expected \"whole\", \"safety\" or \"liveness\""
            ))),
        }
    }

    /// The label set `h` held for the safety robustness, as an index into Σ_M.
    fn sigma_of(&self, labels: Option<&Bound<'_, PyAny>>) -> PyResult<usize> {
        let a = &self.inner;
        let bits = match labels {
            Some(l) => arrays::label_set(l, &a.labels, "labels")?,
            None => 0,
        };
        feasible(a, bits)
    }
}

#[pymethods]
impl Artifact {
    /// Reads and validates an artifact file (`hint2c compile -o`).
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Artifact> {
        let text = read_text_limited(&path, MAX_TEXT_INPUT)
            .map_err(|e| errors::read("artifact", &path, e))?;
        Inner::from_json(&text)
            .map(Artifact::new)
            .map_err(|e| ArtifactError::new_err(format!("artifact `{}`: {e}", path.display())))
    }

    /// Parses and validates artifact JSON text.
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Artifact> {
        Inner::from_json(text)
            .map(Artifact::new)
            .map_err(|e| ArtifactError::new_err(format!("artifact: {e}")))
    }

    /// Writes the artifact (the bytes `hint2c compile -o` writes), through a
    /// temporary file and a rename.
    fn save(&self, path: PathBuf) -> PyResult<()> {
        write_atomic(&path, self.inner.to_json().as_bytes()).map_err(|e| errors::write(&path, e))
    }

    /// The artifact as compact JSON text, with a final newline.
    fn to_json(&self) -> String {
        self.inner.to_json()
    }

    /// The automaton over the artifact's letters as DOT (Graphviz); `part`:
    /// "whole", "safety" or "liveness". The text of `hint2c inspect ARTIFACT --dot`.
    #[pyo3(signature = (part="whole"))]
    fn to_dot(&self, part: &str) -> PyResult<String> {
        let d = self.part(part)?;
        Ok(sigma_output(
            &self.inner,
            &d,
            &self.inner.analysis.formula,
            false,
        ))
    }

    /// The automaton as HOA (the Hanoi Omega-Automata format); as `to_dot`.
    #[pyo3(signature = (part="whole"))]
    fn to_hoa(&self, part: &str) -> PyResult<String> {
        let d = self.part(part)?;
        Ok(sigma_output(
            &self.inner,
            &d,
            &self.inner.analysis.formula,
            true,
        ))
    }

    /// AP_hi, the high-level labels, in model order (the last axis of `score`).
    #[getter]
    fn labels(&self) -> Vec<String> {
        self.inner.labels.clone()
    }

    /// The low-level atoms' names, in bit order.
    #[getter]
    fn atoms(&self) -> Vec<String> {
        self.inner.atoms.iter().map(|a| a.name.clone()).collect()
    }

    /// Σ_M: the feasible label sets, as tuples of names, in letter order.
    #[getter]
    fn sigma_m(&self) -> Vec<Vec<String>> {
        let a = &self.inner;
        a.sigma_m
            .iter()
            .map(|s| s.iter().map(|&i| a.labels[i as usize].clone()).collect())
            .collect()
    }

    /// The number of automaton states.
    #[getter]
    fn states(&self) -> usize {
        self.inner.num_states()
    }

    #[getter]
    fn initial(&self) -> u32 {
        self.inner.automaton.initial
    }

    /// The accepting states, increasing.
    #[getter]
    fn accepting(&self) -> Vec<u32> {
        self.inner.automaton.accepting.clone()
    }

    /// v_q for every state (float64).
    #[getter]
    fn potentials<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.inner.potentials.clone())
    }

    /// The discount γ of the potentials.
    #[getter]
    fn gamma(&self) -> f64 {
        self.inner.gamma
    }

    #[getter]
    fn formula(&self) -> String {
        self.inner.analysis.formula.clone()
    }

    #[getter]
    fn syntactic_class(&self) -> String {
        self.inner.analysis.syntactic_class.clone()
    }

    #[getter]
    fn semantic_class(&self) -> String {
        self.inner.analysis.semantic_class.clone()
    }

    /// Definition 1: stutter invariance relative to the env.
    #[getter]
    fn stutter_invariant_env(&self) -> bool {
        self.inner.stutter.invariant_env
    }

    /// The env id the spec was compiled against, if any.
    #[getter]
    fn env_id(&self) -> Option<String> {
        self.inner.source.env_id.clone()
    }

    /// The compiler's warnings, as recorded in the artifact.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.inner.analysis.warnings.clone()
    }

    /// A fresh tracker of the automaton at its initial state.
    fn tracker(&self) -> Tracker {
        Tracker::new(self.inner.clone())
    }

    /// J = Σ_k vᵀα_k for each of K candidates from state `q`:
    /// `label_probs[c, k, i]` is ℓ_k(label i), the probability that label i
    /// holds in the k-th predicted segment of candidate c (values in [0, 1]).
    /// Returns J, shape [K], in the input's dtype.
    fn score<'py>(
        &self,
        py: Python<'py>,
        q: i64,
        label_probs: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let q = self.check_q(q)?;
        let l = self.inner.labels.len();
        let probs = self.label_probs(label_probs)?;
        let vals = probs.checked("label_probs", Some((0.0, 1.0)))?;
        let shape = probs.shape().to_vec();
        let (k, n) = (shape[0], shape[1]);
        let a = &*self.inner;
        let j = py.detach(|| {
            (0..k)
                .map(|c| {
                    let rows = rows(&vals[c * n * l..(c + 1) * n * l], n, l);
                    a.score(q, &rows)
                })
                .collect::<Vec<f64>>()
        });
        arrays::to_numpy(py, &[k], j, probs.dtype())
    }

    /// `score` and its gradient: returns (J [K], dJ/dℓ [K, N, L]), in the
    /// input's dtype.
    fn score_grad<'py>(
        &self,
        py: Python<'py>,
        q: i64,
        label_probs: &Bound<'py, PyAny>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let q = self.check_q(q)?;
        let l = self.inner.labels.len();
        let probs = self.label_probs(label_probs)?;
        let vals = probs.checked("label_probs", Some((0.0, 1.0)))?;
        let shape = probs.shape().to_vec();
        let (k, n) = (shape[0], shape[1]);
        let a = &*self.inner;
        let dtype = probs.dtype();
        let mut grad = vec![0.0; k * n * l];
        let j = py.detach(|| {
            (0..k)
                .map(|c| {
                    let block = c * n * l..(c + 1) * n * l;
                    let rows = rows(&vals[block.clone()], n, l);
                    a.score_grad_into(q, &rows, &mut grad[block])
                })
                .collect::<Vec<f64>>()
        });
        Ok((
            arrays::to_numpy(py, &[k], j, dtype)?,
            arrays::to_numpy(py, &shape, grad, dtype)?,
        ))
    }

    /// The safety robustness ρ of K predicted trajectories from state `q`
    /// with the label set `labels` held (default: the empty set), and dρ/ds:
    /// `states[c, t]` is the state after t + 1 steps of candidate c. Exact
    /// (sub)gradients by default; `temperature` > 0 gives the smooth
    /// (log-sum-exp) robustness the runtime steers with. Returns
    /// (ρ [K], dρ/dstates [K, H, S]) in the input's dtype.
    #[pyo3(signature = (q, states, labels=None, temperature=None))]
    fn safety<'py>(
        &self,
        py: Python<'py>,
        q: i64,
        states: &Bound<'py, PyAny>,
        labels: Option<&Bound<'py, PyAny>>,
        temperature: Option<f64>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let q = self.check_q(q)?;
        let h = self.sigma_of(labels)?;
        let sem = match temperature {
            None => Semantics::Exact,
            Some(t) if t > 0.0 && t.is_finite() => Semantics::Smooth { temperature: t },
            Some(t) => {
                return Err(errors::value(format!(
                    "temperature = {t} is not a positive number"
                )));
            }
        };
        let need = self.inner.state_len_needed();
        let st = arrays::floats(states, "states", &[None, None, None], "[K, H, S]")?;
        let shape = st.shape().to_vec();
        let (k, hz, s) = (shape[0], shape[1], shape[2]);
        if s < need {
            return Err(errors::value(format!(
                "states: the atoms read state index {} but the states have {s} components",
                need - 1
            )));
        }
        let vals = st.checked("states", None)?;
        let a = &*self.inner;
        let dtype = st.dtype();
        let (rho, grad) = py.detach(|| {
            let mut rho = Vec::with_capacity(k);
            let mut grad = Vec::with_capacity(k * hz * s);
            for c in 0..k {
                let traj = rows(&vals[c * hz * s..(c + 1) * hz * s], hz, s);
                let (r, g) = a.safety_robustness(q, h, &traj, sem);
                rho.push(r);
                for row in g {
                    grad.extend(row);
                }
            }
            (rho, grad)
        });
        Ok((
            arrays::to_numpy(py, &[k], rho, dtype)?,
            arrays::to_numpy(py, &shape, grad, dtype)?,
        ))
    }

    fn __repr__(&self) -> String {
        let a = &self.inner;
        format!(
            "<hint2.Artifact {:?}: {} states, labels [{}], atoms [{}], class {}>",
            a.analysis.formula,
            a.num_states(),
            a.labels.join(", "),
            a.atoms
                .iter()
                .map(|x| x.name.as_str())
                .collect::<Vec<_>>()
                .join(", "),
            a.analysis.semantic_class
        )
    }
}

/// The index in Σ_M of the label set `bits`, or why it has none.
fn feasible(a: &Inner, bits: u64) -> PyResult<usize> {
    a.sigma_index(bits).ok_or_else(|| {
        errors::value(format!(
            "labels: the label set {{{}}} is not feasible in the env (not in Σ_M)",
            a.label_names(bits).join(", ")
        ))
    })
}

/// `n` rows of `l` values borrowed from one candidate's block.
fn rows(block: &[f64], n: usize, l: usize) -> Vec<&[f64]> {
    (0..n).map(|k| &block[k * l..(k + 1) * l]).collect()
}

/// In-Rust timing of `score` on the same input, for the package's
/// benchmark (python/bench/bench_score.py): seconds per call of the K
/// candidates' J, the mean of `repeats` calls, with no Python in the loop.
#[pyfunction]
pub fn bench_score_rust(
    py: Python<'_>,
    artifact: &Artifact,
    q: i64,
    label_probs: &Bound<'_, PyAny>,
    repeats: usize,
) -> PyResult<f64> {
    let q = artifact.check_q(q)?;
    let l = artifact.inner.labels.len();
    let probs = artifact.label_probs(label_probs)?;
    let vals = probs.checked("label_probs", Some((0.0, 1.0)))?;
    let shape = probs.shape().to_vec();
    let (k, n) = (shape[0], shape[1]);
    let a = &*artifact.inner;
    let repeats = repeats.clamp(1, 1_000_000);
    Ok(py.detach(|| {
        let t = std::time::Instant::now();
        let mut sink = 0.0;
        for _ in 0..repeats {
            for c in 0..k {
                sink += a.score(q, &rows(&vals[c * n * l..(c + 1) * n * l], n, l));
            }
        }
        std::hint::black_box(sink);
        t.elapsed().as_secs_f64() / repeats as f64
    }))
}

/// The automaton run on real labels: `step` reads the label set (and the
/// low-level atoms from the state vector) of each state, the first included.
/// `accepted`: the current state is accepting; `violated`: no accepting
/// cycle is reachable any more; `satisfied`: the episode's rule of
/// `hint2 run` (one arrival at an accepting state, two for recurrence specs).
#[pyclass(module = "hint2", name = "Tracker")]
pub struct Tracker {
    artifact: Arc<Inner>,
    q: u32,
    visits: usize,
    prev_accepting: bool,
    steps: usize,
}

impl Tracker {
    fn new(artifact: Arc<Inner>) -> Tracker {
        Tracker {
            q: artifact.automaton.initial,
            artifact,
            visits: 0,
            prev_accepting: false,
            steps: 0,
        }
    }
}

/// The low-level valuation of `state` for the artifact's atoms (checked).
pub fn low_bits(a: &Inner, state: Option<&Bound<'_, PyAny>>) -> PyResult<u64> {
    if a.atoms.is_empty() {
        return Ok(0);
    }
    let Some(state) = state else {
        let names: Vec<&str> = a.atoms.iter().map(|x| x.name.as_str()).collect();
        return Err(errors::value(format!(
            "this artifact has low-level atoms ({}): give the state vector too",
            names.join(", ")
        )));
    };
    let st = arrays::floats(state, "state", &[None], "[S]")?;
    let vals = st.checked("state", None)?;
    let need = a.state_len_needed();
    if vals.len() < need {
        return Err(errors::value(format!(
            "state: the atoms read state index {} but the state has {} components",
            need - 1,
            vals.len()
        )));
    }
    Ok(a.low_bits(&vals))
}

#[pymethods]
impl Tracker {
    /// Reads one state's labels (a set of names, or bools in label order)
    /// and, when the spec has low-level atoms, its state vector; returns the
    /// new automaton state.
    #[pyo3(signature = (labels, state=None))]
    fn step(
        &mut self,
        labels: &Bound<'_, PyAny>,
        state: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<u32> {
        let a = &*self.artifact;
        let bits = arrays::label_set(labels, &a.labels, "labels")?;
        let h = feasible(a, bits)?;
        let lo = low_bits(a, state)?;
        self.q = a.step(self.q, h, lo);
        let acc = a.is_accepting(self.q);
        if acc && !self.prev_accepting {
            self.visits += 1;
        }
        self.prev_accepting = acc;
        self.steps += 1;
        Ok(self.q)
    }

    /// Back to the initial state, nothing read.
    fn reset(&mut self) {
        *self = Tracker::new(self.artifact.clone());
    }

    /// The current automaton state.
    #[getter]
    fn state(&self) -> u32 {
        self.q
    }

    /// States read so far.
    #[getter]
    fn steps(&self) -> usize {
        self.steps
    }

    #[getter]
    fn accepted(&self) -> bool {
        self.artifact.is_accepting(self.q)
    }

    #[getter]
    fn violated(&self) -> bool {
        !self.artifact.automaton.live[self.q as usize]
    }

    /// Arrivals at accepting states so far.
    #[getter]
    fn visits(&self) -> usize {
        self.visits
    }

    /// `hint2 run`'s satisfaction rule (see the class doc).
    #[getter]
    fn satisfied(&self) -> bool {
        self.visits >= required_visits(&self.artifact.analysis.semantic_class)
    }

    /// The potential v_q of the current state.
    #[getter]
    fn potential(&self) -> f64 {
        self.artifact.potentials[self.q as usize]
    }

    fn __repr__(&self) -> String {
        format!(
            "<hint2.Tracker state {} after {} steps: accepted {}, violated {}>",
            self.q,
            self.steps,
            self.accepted(),
            self.violated()
        )
    }
}
