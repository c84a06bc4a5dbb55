//! Episodes: the control loop that observes the env, tracks the automaton,
//! replans every `exec_horizon` steps and decides the outcome.
//!
//! Outcomes on a finite run: *violated* as soon as the automaton enters a
//! state from which no accepting cycle is reachable (no continuation can
//! satisfy the spec); *satisfied* once the automaton has arrived at accepting
//! states `required` times (1, or 2 for specs whose semantic class is
//! recurrence, after the paper: "we terminate evaluation after two full
//! cycles"); *undecided* at the step limit.

use serde::{Deserialize, Serialize};

use super::{ControlError, Controller};
use hint2_contract::rng::Rng;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Outcome {
    Satisfied,
    Violated,
    Undecided,
}

/// The plant: an environment as the runtime sees it (a state, the labels that
/// hold, a control step). Not to be confused with the env *description*
/// (`hint2-env` JSON), which the compiler reads.
pub trait Plant {
    fn state(&self) -> Vec<f64>;
    /// The label set (bit i = label i of the artifact).
    fn labels(&self) -> u64;
    /// One control step; an error (e.g. an unstable simulation) ends the run.
    fn step(&mut self, action: &[f64]) -> Result<(), String>;
}

impl Plant for crate::sim::toy::ToySquares {
    fn state(&self) -> Vec<f64> {
        self.pos.to_vec()
    }
    fn labels(&self) -> u64 {
        crate::sim::toy::ToySquares::labels(self)
    }
    fn step(&mut self, a: &[f64]) -> Result<(), String> {
        crate::sim::toy::ToySquares::step(self, [a[0], a[1]]);
        Ok(())
    }
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Episode {
    pub outcome: Outcome,
    pub steps: usize,
    pub decisions: usize,
    /// Arrivals at accepting states.
    pub accepting_visits: usize,
    pub states: Vec<Vec<f64>>,
    /// The executed actions (`states.len() == actions.len() + 1`).
    pub actions: Vec<Vec<f64>>,
    /// The label set the env reported at each state (bit i = label i).
    pub labels: Vec<u64>,
}

impl Episode {
    /// The label sets the run went through, consecutive repeats merged and
    /// the empty set left out: for behaviour-event labels, the behaviours
    /// completed, in order.
    pub fn events(&self) -> Vec<u64> {
        let mut out: Vec<u64> = Vec::new();
        let mut last = None;
        for &l in &self.labels {
            if Some(l) != last && l != 0 {
                out.push(l);
            }
            last = Some(l);
        }
        out
    }
}

/// How many accepting arrivals count as satisfaction for this artifact.
pub fn required_visits(semantic_class: &str) -> usize {
    if semantic_class == "R" { 2 } else { 1 }
}

/// Runs one episode from the env's current state.
pub fn run(
    ctrl: &mut Controller<'_>,
    env: &mut dyn Plant,
    max_steps: usize,
    rng: &mut Rng,
) -> Result<Episode, ControlError> {
    let required = required_visits(&ctrl.artifact.analysis.semantic_class);
    let mut states = vec![env.state()];
    let mut labels = vec![env.labels()];
    let mut actions = Vec::new();
    let mut visits = 0;
    let mut decisions = 0;
    let mut prev_accepting = false;
    let mut plan: Vec<Vec<f64>> = Vec::new();
    let mut outcome = Outcome::Undecided;
    let mut steps = 0;
    let a = ctrl.artifact;
    // Observe s₀, then act.
    let observe = |ctrl: &mut Controller<'_>,
                   env: &dyn Plant,
                   visits: &mut usize,
                   prev: &mut bool|
     -> Result<Option<Outcome>, ControlError> {
        ctrl.observe(&env.state(), env.labels())?;
        let q = ctrl.q;
        let acc = a.is_accepting(q);
        if acc && !*prev {
            *visits += 1;
        }
        *prev = acc;
        if !a.automaton.live[q as usize] {
            return Ok(Some(Outcome::Violated));
        }
        if *visits >= required {
            return Ok(Some(Outcome::Satisfied));
        }
        Ok(None)
    };
    if let Some(o) = observe(ctrl, env, &mut visits, &mut prev_accepting)? {
        outcome = o;
    } else {
        while steps < max_steps {
            if plan.is_empty() {
                plan = ctrl.decide(rng)?;
                plan.reverse();
                decisions += 1;
            }
            let act = plan.pop().expect("a plan");
            env.step(&act).map_err(ControlError::Plant)?;
            actions.push(act);
            steps += 1;
            states.push(env.state());
            labels.push(env.labels());
            if let Some(o) = observe(ctrl, env, &mut visits, &mut prev_accepting)? {
                outcome = o;
                break;
            }
        }
    }
    Ok(Episode {
        outcome,
        steps,
        decisions,
        accepting_visits: visits,
        states,
        actions,
        labels,
    })
}
