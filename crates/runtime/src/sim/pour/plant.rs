//! ur5e-pour as the runtime's plant: the simulation, its event labeler and
//! a seeded reset (the box at rest near home, the arm scattered; every
//! guide sees the same starts).

use super::env::{PourEnv, Rng};
use super::expert::random_reachable_init;
use super::labels::Labeler;
use super::scene::PourScene;
use crate::sim::calvin::scene::SimError;

/// One episode's simulation and labels.
pub struct PourPlant {
    pub env: PourEnv,
    labeler: Labeler,
    labels: u64,
}

impl PourPlant {
    /// A plant on `scene`, reset from `rng` as demonstrations are.
    pub fn reset(scene: &PourScene, rng: &mut Rng) -> Result<PourPlant, SimError> {
        let mut env = PourEnv::new(scene)?;
        random_reachable_init(&mut env, rng)?;
        Ok(PourPlant {
            labeler: Labeler::new(&env.state()),
            env,
            labels: 0,
        })
    }
}

impl crate::runtime::episode::Plant for PourPlant {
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
