//! calvin-ur5e: the MuJoCo UR5e tabletop after CALVIN (docs/calvin.md).
//!
//! Files, one concern each: [`scene`] loads the model, [`control`] turns 7-D
//! relative actions into joint targets, [`state`] reads the state vector,
//! [`labels`] turns states into behaviour-event labels, [`expert`] scripts the
//! eight behaviours, [`dataset`] writes play data. The MuJoCo-free parts
//! (labels, dataset format) compile without the `mujoco` feature.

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
