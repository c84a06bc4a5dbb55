//! calvin-ur5e: the MuJoCo UR5e tabletop after CALVIN (docs/calvin.md).
//!
//! One concern per file: [`scene`] finds the assets and builds the model,
//! [`control`] turns 7-D relative actions into joint targets (DLS IK),
//! [`env`](mod@env) steps the simulation at 30 Hz with the light logic and randomized
//! resets, [`state`] reads the state vector, [`labels`] turns states into
//! behaviour-event labels, [`tasks`] holds the eight behaviours and CALVIN's
//! oracle, [`expert`] scripts them and chains play episodes, [`dataset`]
//! writes play data, [`render`] writes frames, [`plant`] is the runtime's
//! view of an episode (state, labels, seeded reset).
//!
//! Invariants shared by all files: the world frame is the desk frame; the
//! state layout is `specs/calvin/env.json`'s; nothing here panics on bad
//! input (errors are `SimError` or `String` messages naming the problem).
//! `labels`, `tasks` and the `dataset` format build without the `mujoco`
//! feature, so labels can be recomputed from a dataset anywhere.

/// The env id (`specs/calvin/env.json`'s `id`).
pub const ID: &str = "calvin-ur5e";

/// The default rollout step limit per behaviour the spec needs (per unit of
/// automaton distance): CALVIN's own evaluation gives each subtask 360 steps
/// (`EP_LEN`, 12 s at 30 Hz); the scripted expert needs 150 on average.
pub const STEPS_PER_BEHAVIOUR: usize = 360;

pub mod dataset;
pub mod labels;
pub mod tasks;

#[cfg(feature = "mujoco")]
pub mod control;
#[cfg(feature = "mujoco")]
pub mod env;
#[cfg(feature = "mujoco")]
pub mod expert;
#[cfg(feature = "mujoco")]
pub mod plant;
#[cfg(feature = "render")]
pub mod render;
#[cfg(feature = "mujoco")]
pub mod scene;
#[cfg(feature = "mujoco")]
pub mod state;
