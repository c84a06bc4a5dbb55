//! Simulated environments: [`calvin`] (calvin-ur5e, MuJoCo) and [`toy`]
//! (toy-squares), and [`World`], which picks the plant for a bundle's env.

pub mod calvin;
pub mod toy;

use crate::bundle::Bundle;
use crate::runtime::episode::{self, Episode, Plant};
use crate::runtime::{ControlOptions, Controller, Labeler, Timings};
use hint2_contract::artifact::Artifact;
use hint2_contract::rng::Rng;

/// What a build without the `render` feature says to `--render`.
pub const NO_RENDER: &str =
    "built without rendering support; build with --features render to use --render";

fn toy_labels(s: &[f64]) -> u64 {
    toy::labels_at([s[0], s[1]])
}

/// The generator of episode `seed`'s start: the seed's `fork(1)`, so the
/// start depends on the seed alone (the policy's noise is its `fork(2)`).
/// [`World::run_episode`] and the replay of rendered episodes use it.
pub fn reset_rng(seed: u64) -> Rng {
    Rng::new(seed).fork(1)
}

/// The env ids the runtime can roll out.
pub const ROLLOUT_ENVS: [&str; 2] = [toy::ID, calvin::ID];

/// A simulated env, ready to reset episodes from seeds.
pub enum World {
    Toy,
    #[cfg(feature = "mujoco")]
    Calvin(Box<calvin::scene::Scene>),
}

impl World {
    /// The world for an env id (`toy-squares`, or `calvin-ur5e` with the
    /// `mujoco` feature: loads the scene once).
    pub fn new(env_id: &str) -> Result<World, String> {
        match env_id {
            toy::ID => Ok(World::Toy),
            #[cfg(feature = "mujoco")]
            calvin::ID => calvin::scene::Scene::load_default()
                .map(|s| World::Calvin(Box::new(s)))
                .map_err(|e| e.to_string()),
            #[cfg(not(feature = "mujoco"))]
            calvin::ID => Err(format!(
                "rollouts on {} need MuJoCo: run scripts/setup-mujoco.sh and build with --features mujoco",
                calvin::ID
            )),
            other => Err(format!(
                "no simulator for env `{other}`; rollouts run on: {}",
                ROLLOUT_ENVS.join(", ")
            )),
        }
    }

    /// The env id.
    pub fn id(&self) -> &'static str {
        match self {
            World::Toy => toy::ID,
            #[cfg(feature = "mujoco")]
            World::Calvin(_) => calvin::ID,
        }
    }

    /// A fresh episode's plant, reset from `rng` (a function of the seed only).
    pub fn reset(&self, rng: &mut Rng) -> Result<Box<dyn Plant>, String> {
        self.reset_feasible(rng, &[])
    }

    /// [`World::reset`] where a behaviour completing each of `labels` can be
    /// done first (calvin-ur5e: redrawn until it can; see
    /// [`World::check_feasible`] for the labels allowed).
    pub fn reset_feasible(
        &self,
        rng: &mut Rng,
        labels: &[String],
    ) -> Result<Box<dyn Plant>, String> {
        match self {
            World::Toy => {
                self.check_feasible(labels)?;
                Ok(Box::new(toy::ToySquares::reset(rng)))
            }
            #[cfg(feature = "mujoco")]
            World::Calvin(scene) => calvin::plant::CalvinPlant::reset_feasible(
                scene,
                rng,
                &self.feasible_labels(labels)?,
            )
            .map(|p| Box::new(p) as Box<dyn Plant>)
            .map_err(|e| e.to_string()),
        }
    }

    /// Are these `--feasible` labels start conditions of this env? Toy
    /// Squares has none; calvin-ur5e's are its label names.
    pub fn check_feasible(&self, labels: &[String]) -> Result<(), String> {
        match self {
            World::Toy => match labels.first() {
                Some(l) => Err(format!(
                    "--feasible `{l}`: toy-squares resets have no start conditions"
                )),
                None => Ok(()),
            },
            #[cfg(feature = "mujoco")]
            World::Calvin(_) => self.feasible_labels(labels).map(|_| ()),
        }
    }

    /// The `--feasible` labels as calvin-ur5e labels (unknown names refused).
    #[cfg(feature = "mujoco")]
    pub fn feasible_labels(&self, labels: &[String]) -> Result<Vec<calvin::labels::Label>, String> {
        use calvin::labels::Label;
        labels
            .iter()
            .map(|n| {
                Label::ALL
                    .into_iter()
                    .find(|l| l.name() == n)
                    .ok_or_else(|| {
                        format!(
                            "--feasible `{n}`: not a label of {}; the labels are: {}",
                            self.id(),
                            calvin::labels::LABELS.join(", ")
                        )
                    })
            })
            .collect()
    }

    /// Labels of a single state, where they are a function of the state
    /// (Toy Squares); `None` where labels are events of a history
    /// (calvin-ur5e), so predicted rollouts keep the current label set.
    pub fn state_labeler(&self) -> Option<Labeler<'static>> {
        match self {
            World::Toy => Some(&toy_labels),
            #[cfg(feature = "mujoco")]
            World::Calvin(_) => None,
        }
    }

    /// One guided episode from `seed`: the start from [`reset_rng`] (so every
    /// guide sees the same starts), the policy's noise from the seed's
    /// `fork(2)`; with the time its decisions took. What `hint2 run`,
    /// `hint2 eval` and the rollout tests run.
    pub fn run_episode(
        &self,
        bundle: &Bundle,
        artifact: &Artifact,
        opts: &ControlOptions,
        seed: u64,
        max_steps: usize,
        feasible: &[String],
    ) -> Result<(Episode, Timings), String> {
        let mut plant = self.reset_feasible(&mut reset_rng(seed), feasible)?;
        let mut ctrl = Controller::new(bundle, artifact, opts.clone(), self.state_labeler());
        let ep = episode::run(
            &mut ctrl,
            plant.as_mut(),
            max_steps,
            &mut Rng::new(seed).fork(2),
        )
        .map_err(|e| e.to_string())?;
        Ok((ep, ctrl.timings))
    }

    /// Default step limit per unit of automaton distance from the initial
    /// state to acceptance (docs/calvin.md, "Step limits").
    pub fn steps_per_distance(&self) -> usize {
        match self {
            World::Toy => 100,
            #[cfg(feature = "mujoco")]
            World::Calvin(_) => calvin::STEPS_PER_BEHAVIOUR,
        }
    }
}
