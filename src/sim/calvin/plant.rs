//! calvin-ur5e as the runtime's plant ([`crate::runtime::episode::Env`]):
//! the simulation, its behaviour-event labeler, and a seeded reset.
//!
//! Invariants: the state is the 23-D vector of `specs/calvin/env.json` (the
//! STL atoms read it as recorded in play data); the labels are the labeler's
//! held set, bit i = `LABELS[i]`, the order of the env file and the bundle;
//! a reset depends on the seed only, so every guide sees the same starts.

use super::env::{CalvinEnv, Rng};
use super::expert::random_reachable_init;
use super::labels::Labeler;
use super::scene::{Scene, SimError};

/// One episode's simulation and labels.
pub struct Plant {
    pub env: CalvinEnv,
    labeler: Labeler,
    labels: u64,
}

impl Plant {
    /// A plant on `scene`, reset from `rng` as play data is (randomized TCP
    /// pose, door, drawer, switch and LED; see docs/calvin.md).
    pub fn reset(scene: &Scene, rng: &mut Rng) -> Result<Plant, SimError> {
        let mut env = CalvinEnv::new(scene)?;
        random_reachable_init(&mut env, rng)?;
        let labeler = Labeler::new(&env.state());
        Ok(Plant {
            env,
            labeler,
            labels: 0,
        })
    }
}

impl crate::runtime::episode::Env for Plant {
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
