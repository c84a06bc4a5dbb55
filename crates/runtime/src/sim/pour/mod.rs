//! ur5e-pour: the paper's real-robot pouring study (§5.3) in MuJoCo
//! (docs/ur5e-pour.md): the UR5e with the 2F-85 picks up a cereal-box-sized
//! box, pours into the left bowl, the right bowl or both, and puts it back.
//!
//! One concern per file: [`labels`] holds the state layout, the geometry and
//! the event labels, [`tasks`] the five behaviours, [`scene`] loads the
//! model, [`env`](mod@env) steps it (calvin-ur5e's 30 Hz relative actions
//! and controller, shared), [`expert`] scripts the demonstrations,
//! [`dataset`] writes them, [`plant`] is the runtime's view of an episode.
//!
//! Invariants shared by all files: the world frame is the table frame (the
//! same as calvin-ur5e's desk frame); the state layout is
//! `specs/ur5e-pour/env.json`'s; nothing panics on bad input. `labels`,
//! `tasks` and the dataset format build without the `mujoco` feature.

/// The env id (`specs/ur5e-pour/env.json`'s `id`).
pub const ID: &str = "ur5e-pour";

/// The default rollout step limit per unit of automaton distance: the
/// expert needs about 300 steps from a reset to a first pour.
pub const STEPS_PER_BEHAVIOUR: usize = 450;

pub mod dataset;
pub mod labels;
pub mod tasks;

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
