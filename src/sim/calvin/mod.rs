//! calvin-ur5e: the MuJoCo UR5e tabletop after CALVIN (docs/calvin.md).
//!
//! One concern per file: [`scene`] finds the assets and builds the model,
//! [`control`] turns 7-D relative actions into joint targets (DLS IK),
//! [`env`](mod@env) steps the simulation at 30 Hz with the light logic and randomized
//! resets, [`state`] reads the state vector, [`labels`] turns states into
//! behaviour-event labels, [`tasks`] holds the eight behaviours and CALVIN's
//! oracle, [`expert`] scripts them and chains play episodes, [`dataset`]
//! writes play data, [`render`] writes frames.
//!
//! Invariants shared by all files: the world frame is the desk frame; the
//! state layout is `specs/calvin/env.json`'s; nothing here panics on bad
//! input (errors are `SimError` or `String` messages naming the problem).
//! `labels`, `tasks` and the `dataset` format build without the `mujoco`
//! feature, so labels can be recomputed from a dataset anywhere.

pub mod dataset;
pub mod labels;
pub mod tasks;

#[cfg(feature = "mujoco")]
pub mod control;
#[cfg(feature = "mujoco")]
pub mod env;
#[cfg(feature = "mujoco")]
pub mod expert;
#[cfg(feature = "render")]
pub mod render;
#[cfg(feature = "mujoco")]
pub mod scene;
#[cfg(feature = "mujoco")]
pub mod state;
