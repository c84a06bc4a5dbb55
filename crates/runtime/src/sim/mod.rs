//! Simulated environments: [`calvin`] (calvin-ur5e, MuJoCo), [`pour`]
//! (ur5e-pour, MuJoCo) and [`toy`] (toy-squares), and [`World`], which
//! picks the plant for a bundle's env.

pub mod calvin;
pub mod pour;
pub mod toy;

use crate::bundle::Bundle;
use crate::runtime::episode::{self, Episode, Plant};
use crate::runtime::goal::{DEFAULT_SIGMA, Goal, Point};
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

/// What one episode of [`World::run_episode`] needs besides the models.
#[derive(Clone, Copy, Debug)]
pub struct EpisodeSetup<'s> {
    /// Episode k of a batch from seed S uses S + k.
    pub seed: u64,
    pub max_steps: usize,
    /// Start conditions (`--feasible`).
    pub feasible: &'s [String],
    /// For itps / dynaguide: the goal's behaviour and its goal states (from
    /// a goals file; may be empty for itps).
    pub goal: Option<(&'s str, &'s [Vec<f64>])>,
}

/// Envs whose resets have no start conditions refuse every `--feasible`.
fn no_start_conditions(id: &str, labels: &[String]) -> Result<(), String> {
    match labels.first() {
        Some(l) => Err(format!(
            "--feasible `{l}`: {id} resets have no start conditions"
        )),
        None => Ok(()),
    }
}

/// The env ids the runtime can roll out.
pub const ROLLOUT_ENVS: [&str; 3] = [toy::ID, calvin::ID, pour::ID];

/// A simulated env, ready to reset episodes from seeds.
pub enum World {
    Toy,
    #[cfg(feature = "mujoco")]
    Calvin(Box<calvin::scene::Scene>),
    #[cfg(feature = "mujoco")]
    Pour(Box<pour::scene::PourScene>),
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
            #[cfg(feature = "mujoco")]
            pour::ID => pour::scene::PourScene::load_default()
                .map(|s| World::Pour(Box::new(s)))
                .map_err(|e| e.to_string()),
            #[cfg(not(feature = "mujoco"))]
            calvin::ID | pour::ID => Err(format!(
                "rollouts on {env_id} need MuJoCo: run scripts/setup-mujoco.sh and build with --features mujoco"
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
            #[cfg(feature = "mujoco")]
            World::Pour(_) => pour::ID,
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
                &self.start_conditions(labels)?,
            )
            .map(|p| Box::new(p) as Box<dyn Plant>)
            .map_err(|e| e.to_string()),
            #[cfg(feature = "mujoco")]
            World::Pour(scene) => {
                self.check_feasible(labels)?;
                pour::plant::PourPlant::reset(scene, rng)
                    .map(|p| Box::new(p) as Box<dyn Plant>)
                    .map_err(|e| e.to_string())
            }
        }
    }

    /// Are these `--feasible` names start conditions of this env? Toy
    /// Squares has none; calvin-ur5e's are its label names and its eight
    /// behaviours' names.
    pub fn check_feasible(&self, labels: &[String]) -> Result<(), String> {
        match self {
            World::Toy => no_start_conditions(self.id(), labels),
            #[cfg(feature = "mujoco")]
            World::Pour(_) => no_start_conditions(self.id(), labels),
            #[cfg(feature = "mujoco")]
            World::Calvin(_) => self.start_conditions(labels).map(|_| ()),
        }
    }

    /// The `--feasible` names as calvin-ur5e start conditions: a behaviour
    /// (`button_on`: the LED is off) or a label (some behaviour completing it
    /// can be done); unknown names refused.
    #[cfg(feature = "mujoco")]
    pub fn start_conditions(
        &self,
        names: &[String],
    ) -> Result<Vec<calvin::plant::StartCondition>, String> {
        names
            .iter()
            .map(|n| {
                calvin::plant::StartCondition::from_name(n).ok_or_else(|| {
                    format!(
                        "--feasible `{n}`: not a label or behaviour of {}; the labels are: {}; the behaviours: {}",
                        self.id(),
                        calvin::labels::LABELS.join(", "),
                        calvin::tasks::Behaviour::ALL.map(|b| b.name()).join(", ")
                    )
                })
            })
            .collect()
    }

    /// The names a goal can give (`--goal`): calvin-ur5e's eight behaviours,
    /// toy-squares' squares (its labels); ur5e-pour has none (the paper
    /// compares it with none and stl-gpc only).
    pub fn goal_names(&self) -> Vec<&'static str> {
        match self {
            World::Toy => toy::LABELS.to_vec(),
            #[cfg(feature = "mujoco")]
            World::Calvin(_) => calvin::tasks::Behaviour::ALL.map(|b| b.name()).to_vec(),
            #[cfg(feature = "mujoco")]
            World::Pour(_) => Vec::new(),
        }
    }

    /// Is `behaviour` a goal of this env ([`World::goal_names`])? The error
    /// names the ones there are.
    pub fn check_goal_name(&self, behaviour: &str) -> Result<(), String> {
        if self.goal_names().contains(&behaviour) {
            Ok(())
        } else {
            Err(format!(
                "--goal `{behaviour}`: not a behaviour of {}; the goals are: {}",
                self.id(),
                self.goal_names().join(", ")
            ))
        }
    }

    /// Does [`World::goal`] give goal states of its own when none are given
    /// (toy-squares: the square's centre)? Elsewhere dynaguide needs a goals
    /// file.
    pub fn has_built_in_goal_states(&self) -> bool {
        matches!(self, World::Toy)
    }

    /// The goal of `behaviour` for an episode starting at `start`: the ITPS
    /// point (calvin-ur5e: the expert's grasp point for the behaviour's
    /// object as it is at the start, on the TCP position; toy-squares: the
    /// square's centre) and the DynaGuide goal `states` (from a goals file;
    /// toy-squares without one: the square's centre).
    pub fn goal(
        &self,
        behaviour: &str,
        start: &[f64],
        states: &[Vec<f64>],
    ) -> Result<Goal, String> {
        self.check_goal_name(behaviour)?;
        match self {
            World::Toy => {
                let _ = start; // a square's centre does not depend on the start
                let i = toy::LABELS
                    .iter()
                    .position(|l| *l == behaviour)
                    .expect("checked");
                let c = toy::CENTRES[i].to_vec();
                Ok(Goal {
                    point: Some(Point {
                        at: vec![0, 1],
                        xyz: c.clone(),
                    }),
                    states: if states.is_empty() {
                        vec![c]
                    } else {
                        states.to_vec()
                    },
                    sigma: DEFAULT_SIGMA,
                })
            }
            #[cfg(feature = "mujoco")]
            World::Pour(_) => Err(format!("{} has no goals", self.id())),
            #[cfg(feature = "mujoco")]
            World::Calvin(_) => {
                let b = calvin::tasks::Behaviour::from_name(behaviour).expect("checked");
                Ok(Goal {
                    point: Some(Point {
                        at: vec![0, 1, 2],
                        xyz: calvin::expert::grasp_point(b, start).to_vec(),
                    }),
                    states: states.to_vec(),
                    sigma: DEFAULT_SIGMA,
                })
            }
        }
    }

    /// Labels of a single state, where they are a function of the state
    /// (Toy Squares); `None` where labels are events of a history
    /// (calvin-ur5e), so predicted rollouts keep the current label set.
    pub fn state_labeler(&self) -> Option<Labeler<'static>> {
        match self {
            World::Toy => Some(&toy_labels),
            #[cfg(feature = "mujoco")]
            World::Calvin(_) | World::Pour(_) => None,
        }
    }

    /// One guided episode from `seed`: the start from [`reset_rng`] (so every
    /// guide sees the same starts), the policy's noise from the seed's
    /// `fork(2)`; with the time its decisions took. What `hint2 run`,
    /// `hint2 eval` and the rollout tests run. Goal-steering guides get the
    /// goal of `setup.goal` at the episode's start ([`World::goal`]).
    pub fn run_episode(
        &self,
        bundle: &Bundle,
        artifact: &Artifact,
        opts: &ControlOptions,
        setup: &EpisodeSetup<'_>,
    ) -> Result<(Episode, Timings), String> {
        let EpisodeSetup {
            seed,
            max_steps,
            feasible,
            goal,
        } = *setup;
        let mut plant = self.reset_feasible(&mut reset_rng(seed), feasible)?;
        let goal = match goal {
            Some((name, states)) if opts.guide.needs_goal() => {
                Some(self.goal(name, &plant.state(), states)?)
            }
            _ => None,
        };
        Controller::check_goal(bundle, opts.guide, goal.as_ref()).map_err(|e| e.to_string())?;
        let mut ctrl =
            Controller::new(bundle, artifact, opts.clone(), self.state_labeler()).with_goal(goal);
        let ep = episode::run(
            &mut ctrl,
            plant.as_mut(),
            max_steps,
            &mut Rng::new(seed).fork(2),
        )
        .map_err(|e| e.to_string())?;
        Ok((ep, ctrl.timings))
    }

    /// A renderer for this world's scene (MuJoCo envs; a build with
    /// `render`).
    #[cfg(feature = "render")]
    pub fn frames(&self) -> Result<calvin::render::Frames, String> {
        match self {
            World::Toy => Err("frames are drawn for MuJoCo envs; toy-squares has none".into()),
            World::Calvin(scene) => calvin::render::Frames::new(scene).map_err(|e| e.to_string()),
            World::Pour(scene) => pour::render::frames(scene).map_err(|e| e.to_string()),
        }
    }

    /// Frames of a recorded rollout, replayed from its `seed` (with the
    /// same start conditions) and `actions`: every `every` steps and the
    /// last; an error if the replay does not end in `last_state`.
    #[cfg(feature = "render")]
    pub fn replay(
        &self,
        frames: &mut calvin::render::Frames,
        seed: u64,
        feasible: &[String],
        actions: &[Vec<f64>],
        last_state: &[f64],
        every: usize,
    ) -> Result<Vec<(usize, crate::plot::Canvas)>, String> {
        match self {
            World::Toy => Err("frames are drawn for MuJoCo envs; toy-squares has none".into()),
            World::Calvin(scene) => {
                let feasible = self.start_conditions(feasible)?;
                calvin::render::replay(frames, scene, seed, &feasible, actions, last_state, every)
                    .map_err(|e| e.to_string())
            }
            World::Pour(scene) => {
                self.check_feasible(feasible)?;
                pour::render::replay(frames, scene, seed, actions, last_state, every)
                    .map_err(|e| e.to_string())
            }
        }
    }

    /// Default step limit per unit of automaton distance from the initial
    /// state to acceptance (docs/calvin.md, "Step limits").
    pub fn steps_per_distance(&self) -> usize {
        match self {
            World::Toy => 100,
            #[cfg(feature = "mujoco")]
            World::Calvin(_) => calvin::STEPS_PER_BEHAVIOUR,
            #[cfg(feature = "mujoco")]
            World::Pour(_) => pour::STEPS_PER_BEHAVIOUR,
        }
    }
}
