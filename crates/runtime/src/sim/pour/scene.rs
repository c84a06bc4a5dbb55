//! Scene loading for ur5e-pour: `scenes/ur5e_pour.xml` with the same UR5e
//! and 2F-85 as calvin-ur5e (built by [`calvin::scene::build_model`]), and
//! the indices of the box.
//!
//! Invariants: as calvin-ur5e's loader: never a panic on bad input (a
//! missing asset or corrupt scene is a [`SimError`] naming the file); a
//! loaded [`PourScene`] has every index of [`PourIds`].
//!
//! [`calvin::scene::build_model`]: crate::sim::calvin::scene::build_model

use std::fmt;
use std::sync::Arc;

use mujoco_rs::prelude::*;

use crate::sim::calvin::scene::{Assets, Robot, SimError, build_model, id, resolve_robot, sim_err};

/// The scene file under `scenes/`.
pub const SCENE_FILE: &str = "ur5e_pour.xml";

/// Indices of what the simulator touches.
#[derive(Clone, Debug)]
pub struct PourIds {
    pub robot: Robot,
    /// The box's body, the qpos address of its free joint (3 position + 4
    /// quaternion) and its dof address.
    pub box_body: usize,
    pub box_qpos: usize,
    pub box_dof: usize,
    /// The fixed camera for frames.
    pub camera: usize,
}

/// The compiled model with its name table.
pub struct PourScene {
    pub model: Arc<MjModel>,
    pub ids: PourIds,
}

impl fmt::Debug for PourScene {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("PourScene").field("ids", &self.ids).finish()
    }
}

impl PourScene {
    /// Loads `scenes/ur5e_pour.xml` of the default checkout
    /// ([`Assets::default_root`]).
    pub fn load_default() -> Result<PourScene, SimError> {
        PourScene::load(&Assets::scene_in_root(&Assets::default_root(), SCENE_FILE))
    }

    pub fn load(assets: &Assets) -> Result<PourScene, SimError> {
        let model = build_model(assets)?;
        let ids = resolve(&model)
            .map_err(|e| sim_err(format!("scene `{}`: {e}", assets.scene.display())))?;
        Ok(PourScene {
            model: Arc::new(model),
            ids,
        })
    }
}

fn resolve(m: &MjModel) -> Result<PourIds, String> {
    use MjtObjBase as O;
    let robot = resolve_robot(m)?;
    let box_body = id(m, O::mjOBJ_BODY, "box", "body")?;
    let j = id(m, O::mjOBJ_JOINT, "box", "joint")?;
    if m.jnt_type()[j] != MjtJoint::mjJNT_FREE {
        return Err("joint `box` is not a free joint".into());
    }
    Ok(PourIds {
        robot,
        box_body,
        box_qpos: m.jnt_qposadr()[j] as usize,
        box_dof: m.jnt_dofadr()[j] as usize,
        camera: id(m, O::mjOBJ_CAMERA, "front", "camera")?,
    })
}
