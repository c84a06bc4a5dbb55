//! calvin-ur5e as the runtime's plant ([`crate::runtime::episode::Plant`]):
//! the simulation, its behaviour-event labeler, and a seeded reset.
//!
//! Invariants: the state is the 23-D vector of `specs/calvin/env.json` (the
//! STL atoms read it as recorded in play data); the labels are the labeler's
//! held set, bit i = `LABELS[i]`, the order of the env file and the bundle;
//! a reset depends on the seed only, so every guide sees the same starts.

use super::env::{CalvinEnv, Rng};
use super::expert::random_reachable_init;
use super::labels::{Label, Labeler};
use super::scene::{Scene, SimError, sim_err};
use super::tasks::Behaviour;

/// Draws before [`CalvinPlant::reset_feasible`] gives up.
pub const FEASIBLE_TRIES: usize = 1000;

/// Can a behaviour completing `label` be done from `state`? (For
/// `button_pressed`, pressing toggles the LED either way: always.)
pub fn label_feasible(label: Label, state: &[f64]) -> bool {
    Behaviour::ALL
        .into_iter()
        .any(|b| b.label() == label && b.feasible(state))
}

/// One episode's simulation and labels.
pub struct CalvinPlant {
    pub env: CalvinEnv,
    labeler: Labeler,
    labels: u64,
}

impl CalvinPlant {
    /// A plant on `scene`, reset from `rng` as play data is (randomized TCP
    /// pose, door, drawer, switch and LED; see docs/calvin.md).
    pub fn reset(scene: &Scene, rng: &mut Rng) -> Result<CalvinPlant, SimError> {
        CalvinPlant::reset_feasible(scene, rng, &[])
    }

    /// [`CalvinPlant::reset`], redrawn from the same stream until a behaviour
    /// completing each of `labels` is feasible at the reset (CALVIN-style
    /// matching start states: `F drawer_open` from a closed drawer); an
    /// error after [`FEASIBLE_TRIES`] draws.
    pub fn reset_feasible(
        scene: &Scene,
        rng: &mut Rng,
        labels: &[Label],
    ) -> Result<CalvinPlant, SimError> {
        let mut env = CalvinEnv::new(scene)?;
        let mut tries = 0;
        loop {
            random_reachable_init(&mut env, rng)?;
            let s = env.state();
            if labels.iter().all(|&l| label_feasible(l, &s)) {
                break;
            }
            tries += 1;
            if tries >= FEASIBLE_TRIES {
                return Err(sim_err(format!(
                    "no reset in {FEASIBLE_TRIES} draws makes all of [{}] feasible",
                    labels
                        .iter()
                        .map(|l| l.name())
                        .collect::<Vec<_>>()
                        .join(", ")
                )));
            }
        }
        let labeler = Labeler::new(&env.state());
        Ok(CalvinPlant {
            env,
            labeler,
            labels: 0,
        })
    }
}

impl crate::runtime::episode::Plant for CalvinPlant {
    fn state(&self) -> Vec<f64> {
        self.env.state().to_vec()
    }

    fn labels(&self) -> u64 {
        self.labels
    }

    fn step(&mut self, action: &[f64]) -> Result<(), String> {
        self.env.step(action).map_err(|e| e.to_string())?;
        self.labeler.update(&self.env.state());
        self.labels = self.labeler.current_set();
        Ok(())
    }
}
