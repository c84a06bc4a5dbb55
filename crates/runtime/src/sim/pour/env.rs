//! The ur5e-pour environment: one simulation on a shared [`PourScene`],
//! stepped at 30 Hz with calvin-ur5e's 7-D relative actions and controller
//! (`calvin::control`), with randomized resets of the arm and the box.
//!
//! Invariants:
//! - One control step is [`SUBSTEPS`] physics steps, exactly 1/30 s (the
//!   scene's timestep is calvin-ur5e's).
//! - [`PourEnv::step`] rejects a malformed action with an error and leaves
//!   the simulation untouched; a simulation that goes non-finite is an error.

use std::sync::Arc;

use mujoco_rs::prelude::*;

use super::labels::{BOX_HOME, BOX_POS, BOX_TILT, BOX_UP, STATE_DIM};
use super::scene::{PourIds, PourScene};
use crate::sim::calvin::control::{self, Ik, Pose};
use crate::sim::calvin::env::{DOWN, HOME_Q, NEUTRAL_TCP};
use crate::sim::calvin::scene::{SimError, sim_err};
use crate::sim::calvin::state::{pad_opening, tilt_deg};
pub use hint2_contract::rng::Rng;

/// Physics steps per control step.
pub const SUBSTEPS: usize = crate::sim::calvin::env::SUBSTEPS;

/// An initial state for [`PourEnv::reset`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InitState {
    pub tcp: Pose,
    pub gripper_open: bool,
    /// The box's centre in the table plane and its yaw (rad); it stands
    /// upright on the table.
    pub box_xy: [f64; 2],
    pub box_yaw: f64,
}

impl InitState {
    /// The TCP at calvin-ur5e's neutral pose, gripper open, the box at home.
    pub fn neutral() -> InitState {
        InitState {
            tcp: Pose {
                pos: NEUTRAL_TCP,
                rot: DOWN,
            },
            gripper_open: true,
            box_xy: [BOX_HOME[0], BOX_HOME[1]],
            box_yaw: 0.0,
        }
    }

    /// A randomized state: the TCP up to ±10 cm / ±5 cm / ±4 cm from
    /// neutral with up to ±0.25 rad of yaw and ±0.1 rad of tilt, the gripper
    /// open; the box up to ±2 cm from home with up to ±0.1 rad of yaw.
    pub fn random(rng: &mut Rng) -> InitState {
        let pos = [
            NEUTRAL_TCP[0] + rng.range(-0.10, 0.10),
            NEUTRAL_TCP[1] + rng.range(-0.05, 0.05),
            NEUTRAL_TCP[2] + rng.range(-0.04, 0.04),
        ];
        let r = [
            rng.range(-0.1, 0.1),
            rng.range(-0.1, 0.1),
            rng.range(-0.25, 0.25),
        ];
        InitState {
            tcp: Pose {
                pos,
                rot: control::mat_mul(&control::rot_exp(&r), &DOWN),
            },
            gripper_open: true,
            box_xy: [
                BOX_HOME[0] + rng.range(-0.02, 0.02),
                BOX_HOME[1] + rng.range(-0.02, 0.02),
            ],
            box_yaw: rng.range(-0.1, 0.1),
        }
    }
}

/// The environment.
pub struct PourEnv {
    ids: PourIds,
    data: MjData<Arc<MjModel>>,
    ik: Ik,
    q_cmd: [f64; 6],
    reference: Pose,
    steps: u64,
}

impl PourEnv {
    /// A new environment on `scene`, reset to [`InitState::neutral`].
    pub fn new(scene: &PourScene) -> Result<PourEnv, SimError> {
        let mut env = PourEnv {
            ids: scene.ids.clone(),
            data: MjData::new(scene.model.clone()),
            ik: Ik::for_robot(&scene.model, scene.ids.robot.clone()),
            q_cmd: HOME_Q,
            reference: Pose {
                pos: NEUTRAL_TCP,
                rot: DOWN,
            },
            steps: 0,
        };
        env.reset(&InitState::neutral())?;
        Ok(env)
    }

    pub fn data_mut(&mut self) -> &mut MjData<Arc<MjModel>> {
        &mut self.data
    }

    /// Control steps since the last reset.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The controller's reference TCP pose.
    pub fn reference(&self) -> Pose {
        self.reference
    }

    /// The measured TCP pose.
    pub fn tcp(&self) -> Pose {
        let t = self.ids.robot.tcp_site;
        Pose {
            pos: self.data.site_xpos()[t],
            rot: self.data.site_xmat()[t],
        }
    }

    /// The box's yaw about the vertical (rad), from its x axis; what the
    /// expert aligns the gripper with (not in the state vector).
    pub fn box_yaw(&self) -> f64 {
        let m = self.data.xmat()[self.ids.box_body];
        m[3].atan2(m[0])
    }

    /// The state vector (layout in [`super::labels`]).
    pub fn state(&self) -> [f64; STATE_DIM] {
        let mut s = [0.0; STATE_DIM];
        let tcp = self.tcp();
        let r = tcp.rot;
        s[0..3].copy_from_slice(&tcp.pos);
        s[3..9].copy_from_slice(&[r[0], r[3], r[6], r[1], r[4], r[7]]);
        s[9] = tilt_deg(&r);
        s[10] = pad_opening(&self.data, self.ids.robot.pads);
        let q = self.data.qpos();
        for k in 0..6 {
            s[11 + k] = q[self.ids.robot.arm_qpos[k]];
        }
        let b = self.ids.box_body;
        s[BOX_POS..BOX_POS + 3].copy_from_slice(&self.data.xpos()[b]);
        let m = self.data.xmat()[b];
        let up = [m[2], m[5], m[8]];
        s[BOX_UP..BOX_UP + 3].copy_from_slice(&up);
        s[BOX_TILT] = up[2].clamp(-1.0, 1.0).acos().to_degrees();
        s
    }

    /// Resets to `init`: solves IK for the TCP pose from [`HOME_Q`], places
    /// the box, and lets the physics settle for a few steps.
    pub fn reset(&mut self, init: &InitState) -> Result<(), SimError> {
        let ik = self.ik.solve(&init.tcp, &HOME_Q, 300);
        if ik.pos_err > 1e-3 || ik.rot_err > 1e-2 {
            return Err(sim_err(format!(
                "initial TCP pose {:?} is out of reach (IK error {:.4} m, {:.4} rad)",
                init.tcp.pos, ik.pos_err, ik.rot_err
            )));
        }
        if !init
            .box_xy
            .iter()
            .chain([&init.box_yaw])
            .all(|x| x.is_finite())
        {
            return Err(sim_err("the initial box pose is not finite"));
        }
        self.data.reset();
        let r = &self.ids.robot;
        for k in 0..6 {
            self.data.qpos_mut()[r.arm_qpos[k]] = ik.q[k];
            self.data.ctrl_mut()[r.arm_act[k]] = ik.q[k];
        }
        let b = self.ids.box_qpos;
        let (c, s) = ((init.box_yaw / 2.0).cos(), (init.box_yaw / 2.0).sin());
        let pose = [init.box_xy[0], init.box_xy[1], BOX_HOME[2], c, 0.0, 0.0, s];
        self.data.qpos_mut()[b..b + 7].copy_from_slice(&pose);
        self.data.ctrl_mut()[r.grip_act] = if init.gripper_open { 0.0 } else { 255.0 };
        self.q_cmd = ik.q;
        self.data.forward();
        self.reference = self.tcp();
        for _ in 0..10 {
            self.physics()?;
        }
        self.reference = self.tcp();
        self.steps = 0;
        Ok(())
    }

    /// One control step with a 7-D relative action (`calvin::control`).
    pub fn step(&mut self, action: &[f64]) -> Result<(), SimError> {
        let a = control::clip_action(action).map_err(sim_err)?;
        let measured = self.tcp();
        self.reference = control::advance_reference(&self.reference, &measured, &a);
        let r = self.ik.solve(&self.reference, &self.q_cmd, 6);
        self.q_cmd = r.q;
        let ids = &self.ids.robot;
        for k in 0..6 {
            self.data.ctrl_mut()[ids.arm_act[k]] = self.q_cmd[k];
        }
        self.data.ctrl_mut()[ids.grip_act] = if a[6] < 0.0 { 255.0 } else { 0.0 };
        self.physics()?;
        self.steps += 1;
        Ok(())
    }

    fn physics(&mut self) -> Result<(), SimError> {
        for _ in 0..SUBSTEPS {
            self.data.step();
        }
        if self.data.qpos().iter().any(|x| !x.is_finite()) {
            return Err(sim_err(format!(
                "the simulation became unstable (non-finite state) after {} steps",
                self.steps
            )));
        }
        Ok(())
    }
}
