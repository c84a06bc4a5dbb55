//! Scene and model loading for calvin-ur5e: finds the assets, builds the MuJoCo
//! model (scene MJCF + Menagerie UR5e + Robotiq 2F-85) and resolves every name
//! the simulator uses into indices once.
//!
//! Invariants:
//! - [`Scene::load`] never panics on bad input: a missing asset, a corrupt
//!   scene file or a wrong libmujoco version is a [`SimError`] naming the file
//!   or the problem.
//! - A loaded [`Scene`] has every joint, actuator, site and mocap body listed in
//!   [`Ids`]; code that holds a `Scene` may index with them without checks.
//! - The model is immutable after loading and shared (`Arc`), so one scene can
//!   serve many environments (one `MjData` each).

use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use mujoco_rs::prelude::*;

/// The environment id of this simulator (as in `specs/calvin/env.json`).
pub const ENV_ID: &str = super::ID;

/// The MuJoCo version mujoco-rs 7.0.0 requires (`mj_version()`).
const MUJOCO_VERSION: i32 = 3017000;

/// An error from loading or running the simulator, with a message for people.
#[derive(Clone, Debug, PartialEq)]
pub struct SimError(pub String);

impl fmt::Display for SimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for SimError {}

pub(crate) fn sim_err(message: impl Into<String>) -> SimError {
    SimError(message.into())
}

/// Where the scene and the third-party models are.
#[derive(Clone, Debug)]
pub struct Assets {
    /// The scene MJCF (`scenes/calvin_ur5e.xml`); it refers to the UR5e model
    /// by a path relative to itself.
    pub scene: PathBuf,
    /// The UR5e model the scene refers to (checked before loading).
    pub ur5e: PathBuf,
    /// The 2F-85 gripper model.
    pub gripper: PathBuf,
}

impl Assets {
    /// The assets of a checkout at `root` (scenes/ and third_party/).
    pub fn in_root(root: &Path) -> Assets {
        Assets::scene_in_root(root, "calvin_ur5e.xml")
    }

    /// The assets of a checkout at `root` with the scene `scenes/FILE` (the
    /// UR5e and the gripper are the same for every scene).
    pub fn scene_in_root(root: &Path, file: &str) -> Assets {
        let menagerie = root.join("third_party/menagerie");
        Assets {
            scene: root.join("scenes").join(file),
            ur5e: menagerie.join("universal_robots_ur5e/ur5e.xml"),
            gripper: menagerie.join("robotiq_2f85/2f85.xml"),
        }
    }

    /// The checkout the assets are in: the folder in `HINT2_ROOT` when set,
    /// else the current folder (never the folder the binary was built in: an
    /// installed binary must not depend on it).
    pub fn default_root() -> PathBuf {
        match std::env::var_os("HINT2_ROOT") {
            Some(r) => PathBuf::from(r),
            None => PathBuf::from("."),
        }
    }

    pub fn default_assets() -> Assets {
        Assets::in_root(&Assets::default_root())
    }

    /// Checks that every file exists, naming the first missing one.
    pub fn check(&self) -> Result<(), SimError> {
        if !self.scene.is_file() {
            return Err(sim_err(format!(
                "scene file `{}` not found (run from the repository root, or set HINT2_ROOT to it)",
                self.scene.display()
            )));
        }
        for (what, p) in [
            ("UR5e model", &self.ur5e),
            ("2F-85 gripper model", &self.gripper),
        ] {
            if !p.is_file() {
                return Err(sim_err(format!(
                    "missing asset: {what} `{}` not found; run `bash scripts/setup-mujoco.sh`",
                    p.display()
                )));
            }
        }
        Ok(())
    }
}

/// Names of the arm's joints (and, without `_joint`, of its actuators).
pub const ARM_JOINTS: [&str; 6] = [
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "elbow_joint",
    "wrist_1_joint",
    "wrist_2_joint",
    "wrist_3_joint",
];

/// Indices of the robot (UR5e + 2F-85) in a compiled model: what the IK,
/// the servos and the state reader need in every scene with this robot.
#[derive(Clone, Debug)]
pub struct Robot {
    pub arm_qpos: [usize; 6],
    pub arm_dof: [usize; 6],
    pub arm_range: [[f64; 2]; 6],
    pub arm_act: [usize; 6],
    pub grip_act: usize,
    pub grip_driver_qpos: usize,
    pub tcp_site: usize,
    pub pads: [usize; 2],
}

/// Indices into the model of everything the simulator touches.
#[derive(Clone, Debug)]
pub struct Ids {
    /// qpos addresses of the six arm joints.
    pub arm_qpos: [usize; 6],
    /// dof addresses of the six arm joints.
    pub arm_dof: [usize; 6],
    /// Joint ranges of the arm (lower, upper) in radians.
    pub arm_range: [[f64; 2]; 6],
    /// Actuator ids of the arm's position servos.
    pub arm_act: [usize; 6],
    /// The gripper actuator (ctrl 0 open .. 255 closed).
    pub grip_act: usize,
    /// qpos address of the gripper's right driver joint (0 open .. 0.8 closed).
    pub grip_driver_qpos: usize,
    /// The TCP site (between the finger pads).
    pub tcp_site: usize,
    /// The inner pad geoms (left, right) whose distance gives the opening.
    pub pads: [usize; 2],
    /// qpos and dof addresses of door, drawer, switch, button.
    pub obj_qpos: [usize; 4],
    pub obj_dof: [usize; 4],
    /// Mocap indices of the lit lightbulb and the lit LED.
    pub lightbulb_mocap: usize,
    pub led_mocap: usize,
    /// Where the lit shells sit when on (the off shells' positions).
    pub lightbulb_pos: [f64; 3],
    pub led_pos: [f64; 3],
    /// The fixed camera for frames.
    pub camera: usize,
    /// Centre and half-sizes of the unsafe-region marker.
    pub unsafe_center: [f64; 3],
    pub unsafe_half: [f64; 3],
}

/// The compiled model with its name table.
pub struct Scene {
    pub model: Arc<MjModel>,
    pub ids: Ids,
}

impl fmt::Debug for Scene {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Scene").field("ids", &self.ids).finish()
    }
}

/// Checks the linked libmujoco before anything calls into mujoco-rs's loaders
/// (which panic on a mismatch).
pub fn check_mujoco_version() -> Result<(), SimError> {
    // SAFETY: mj_version has no preconditions.
    let v = unsafe { mujoco_rs::mujoco_c::mj_version() };
    if v != MUJOCO_VERSION {
        return Err(sim_err(format!(
            "linked libmujoco is version {v}, but 3.17.0 ({MUJOCO_VERSION}) is required; run `bash scripts/setup-mujoco.sh`"
        )));
    }
    Ok(())
}

pub(crate) fn path_str(p: &Path) -> Result<&str, SimError> {
    p.to_str()
        .ok_or_else(|| sim_err(format!("path `{}` is not valid UTF-8", p.display())))
}

impl Ids {
    /// The robot's part.
    pub fn robot(&self) -> Robot {
        Robot {
            arm_qpos: self.arm_qpos,
            arm_dof: self.arm_dof,
            arm_range: self.arm_range,
            arm_act: self.arm_act,
            grip_act: self.grip_act,
            grip_driver_qpos: self.grip_driver_qpos,
            tcp_site: self.tcp_site,
            pads: self.pads,
        }
    }
}

impl Scene {
    /// Loads the default assets.
    pub fn load_default() -> Result<Scene, SimError> {
        Scene::load(&Assets::default_assets())
    }

    /// Builds the model: parses the scene (which attaches the arm), attaches
    /// the gripper to the arm's flange, turns on gravity compensation for the
    /// robot and compiles.
    pub fn load(assets: &Assets) -> Result<Scene, SimError> {
        let model = build_model(assets)?;
        let ids = resolve(&model)
            .map_err(|e| sim_err(format!("scene `{}`: {e}", assets.scene.display())))?;
        Ok(Scene {
            model: Arc::new(model),
            ids,
        })
    }
}

/// Builds a model with the robot: parses the scene (which attaches the arm
/// with prefix `ur5e/`), attaches the gripper to the arm's flange with
/// prefix `gripper/`, turns on gravity compensation for the robot and
/// compiles. Every scene with this robot loads through here.
pub fn build_model(assets: &Assets) -> Result<MjModel, SimError> {
    assets.check()?;
    check_mujoco_version()?;
    let scene_path = path_str(&assets.scene)?;
    let mut spec = MjSpec::from_xml(scene_path).map_err(|e| {
        sim_err(format!(
            "cannot load scene `{}`: {e}",
            assets.scene.display()
        ))
    })?;
    let mut gripper = MjSpec::from_xml(path_str(&assets.gripper)?).map_err(|e| {
        sim_err(format!(
            "cannot load gripper model `{}`: {e}",
            assets.gripper.display()
        ))
    })?;
    let flange = spec.site_mut("ur5e/attachment_site").ok_or_else(|| {
        sim_err(format!(
            "scene `{}` has no site `ur5e/attachment_site` (the UR5e must be attached with prefix `ur5e/`)",
            assets.scene.display()
        ))
    })?;
    flange
        .attach_by_deep_copy(&mut gripper, "gripper/", "")
        .map_err(|e| sim_err(format!("cannot attach the gripper: {e}")))?;
    let robot_bodies: Vec<String> = spec
        .body_iter()
        .map(|b| b.name().to_string())
        .filter(|n| n.starts_with("ur5e/") || n.starts_with("gripper/"))
        .collect();
    for name in &robot_bodies {
        if let Some(b) = spec.body_mut(name) {
            b.set_gravcomp(1.0);
        }
    }
    spec.compile().map_err(|e| {
        sim_err(format!(
            "cannot compile scene `{}`: {e}",
            assets.scene.display()
        ))
    })
}

/// The robot's indices in a model built by [`build_model`].
pub fn resolve_robot(m: &MjModel) -> Result<Robot, String> {
    use MjtObjBase as O;
    let joint = |n: &str| id(m, O::mjOBJ_JOINT, n, "joint");
    let mut arm_qpos = [0; 6];
    let mut arm_dof = [0; 6];
    let mut arm_range = [[0.0; 2]; 6];
    let mut arm_act = [0; 6];
    for (k, j) in ARM_JOINTS.iter().enumerate() {
        let jid = joint(&format!("ur5e/{j}"))?;
        arm_qpos[k] = m.jnt_qposadr()[jid] as usize;
        arm_dof[k] = m.jnt_dofadr()[jid] as usize;
        arm_range[k] = m.jnt_range()[jid];
        let act = format!("ur5e/{}", j.trim_end_matches("_joint"));
        arm_act[k] = id(m, O::mjOBJ_ACTUATOR, &act, "actuator")?;
    }
    let grip_driver = joint("gripper/right_driver_joint")?;
    Ok(Robot {
        arm_qpos,
        arm_dof,
        arm_range,
        arm_act,
        grip_act: id(m, O::mjOBJ_ACTUATOR, "gripper/fingers_actuator", "actuator")?,
        grip_driver_qpos: m.jnt_qposadr()[grip_driver] as usize,
        tcp_site: id(m, O::mjOBJ_SITE, "gripper/pinch", "site")?,
        pads: [
            id(m, O::mjOBJ_GEOM, "gripper/left_pad1", "geom")?,
            id(m, O::mjOBJ_GEOM, "gripper/right_pad1", "geom")?,
        ],
    })
}

pub(crate) fn id(m: &MjModel, ty: MjtObjBase, name: &str, what: &str) -> Result<usize, String> {
    m.name_to_id(ty, name)
        .ok_or_else(|| format!("the model has no {what} `{name}`"))
}

fn resolve(m: &MjModel) -> Result<Ids, String> {
    use MjtObjBase as O;
    let joint = |n: &str| id(m, O::mjOBJ_JOINT, n, "joint");
    let robot = resolve_robot(m)?;
    let mut obj_qpos = [0; 4];
    let mut obj_dof = [0; 4];
    for (k, j) in ["door", "drawer", "switch", "button"].iter().enumerate() {
        let jid = joint(j)?;
        obj_qpos[k] = m.jnt_qposadr()[jid] as usize;
        obj_dof[k] = m.jnt_dofadr()[jid] as usize;
    }
    let mocap = |body: &str| -> Result<usize, String> {
        let b = id(m, O::mjOBJ_BODY, body, "body")?;
        let k = m.body_mocapid()[b];
        usize::try_from(k).map_err(|_| format!("body `{body}` is not a mocap body"))
    };
    let geom_pos = |g: &str| -> Result<[f64; 3], String> {
        Ok(m.geom_pos()[id(m, O::mjOBJ_GEOM, g, "geom")?])
    };
    let unsafe_geom = id(m, O::mjOBJ_GEOM, "unsafe_region", "geom")?;
    Ok(Ids {
        arm_qpos: robot.arm_qpos,
        arm_dof: robot.arm_dof,
        arm_range: robot.arm_range,
        arm_act: robot.arm_act,
        grip_act: robot.grip_act,
        grip_driver_qpos: robot.grip_driver_qpos,
        tcp_site: robot.tcp_site,
        pads: robot.pads,
        obj_qpos,
        obj_dof,
        lightbulb_mocap: mocap("lightbulb_lit")?,
        led_mocap: mocap("led_lit")?,
        lightbulb_pos: geom_pos("lightbulb")?,
        led_pos: geom_pos("led")?,
        camera: id(m, O::mjOBJ_CAMERA, "front", "camera")?,
        unsafe_center: m.geom_pos()[unsafe_geom],
        unsafe_half: m.geom_size()[unsafe_geom],
    })
}
