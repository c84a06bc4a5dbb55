//! The calvin-ur5e environment: one simulation (`MjData`) on a shared scene,
//! stepped at 30 Hz with CALVIN's relative actions, with the light logic
//! (switch → lightbulb, button presses → LED) and randomized resets.
//!
//! Invariants:
//! - One control step is [`SUBSTEPS`] physics steps of the scene's timestep,
//!   exactly 1/30 s.
//! - The lightbulb is on exactly while the switch is past its midpoint; the LED
//!   toggles once per button press (a press re-arms only after the button came
//!   back up past `BUTTON_RELEASE`); the lit shells in the scene follow both.
//! - [`CalvinEnv::step`] rejects a malformed action with an error and leaves
//!   the simulation untouched; a simulation that goes non-finite is an error.

use std::f64::consts::FRAC_PI_2;
use std::sync::Arc;

use mujoco_rs::prelude::*;

use super::control::{self, Ik, Mat3, Pose};
use super::labels::{
    BUTTON_PRESS, BUTTON_RELEASE, DOOR_RANGE, DRAWER_RANGE, STATE_DIM, SWITCH_ON_AT, SWITCH_RANGE,
};
use super::scene::{Ids, Scene, SimError, sim_err};
use super::state;

/// Physics steps per control step (timestep 1/480 s in the scene).
pub const SUBSTEPS: usize = 16;

/// The arm configuration the IK starts from at reset (Menagerie's `home`):
/// the TCP points straight down with the fingers closing along x.
pub const HOME_Q: [f64; 6] = [
    -FRAC_PI_2, -FRAC_PI_2, FRAC_PI_2, -FRAC_PI_2, -FRAC_PI_2, 0.0,
];

/// The neutral TCP position resets scatter around (desk frame, m).
pub const NEUTRAL_TCP: [f64; 3] = [0.0, 0.08, 0.82];

/// The expert's tool orientation: pointing straight down (tool z = −z), the
/// fingers closing along the desk's x axis (tool y = +x), tool x = +y.
pub const DOWN: Mat3 = [0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, -1.0];

pub use hint2_contract::rng::Rng;

/// An initial state for [`CalvinEnv::reset`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InitState {
    pub tcp: Pose,
    pub gripper_open: bool,
    pub door: f64,
    pub drawer: f64,
    pub switch: f64,
    pub led: bool,
}

impl InitState {
    /// The neutral state: TCP at [`NEUTRAL_TCP`] pointing down, gripper open,
    /// door right, drawer closed, switch off, LED off.
    pub fn neutral() -> InitState {
        InitState {
            tcp: Pose {
                pos: NEUTRAL_TCP,
                rot: DOWN,
            },
            gripper_open: true,
            door: 0.0,
            drawer: 0.0,
            switch: 0.0,
            led: false,
        }
    }

    /// A randomized state: the TCP up to ±8 cm / ±6 cm / ±5 cm from neutral
    /// with up to ±0.3 rad of yaw and ±0.12 rad of tilt; each object near one
    /// end of its range (so that some behaviour on it is feasible) and the LED
    /// on or off at random.
    pub fn random(rng: &mut Rng) -> InitState {
        let pos = [
            NEUTRAL_TCP[0] + rng.range(-0.08, 0.08),
            NEUTRAL_TCP[1] + rng.range(-0.06, 0.06),
            NEUTRAL_TCP[2] + rng.range(-0.05, 0.05),
        ];
        let r = [
            rng.range(-0.12, 0.12),
            rng.range(-0.12, 0.12),
            rng.range(-0.3, 0.3),
        ];
        let mut end = |range: f64, margin: f64| {
            if rng.coin() {
                rng.range(0.0, margin)
            } else {
                rng.range(range - margin, range)
            }
        };
        let door = end(DOOR_RANGE, 0.06);
        let drawer = end(DRAWER_RANGE, 0.02);
        let switch = end(SWITCH_RANGE, 0.02);
        InitState {
            tcp: Pose {
                pos,
                rot: control::mat_mul(&control::rot_exp(&r), &DOWN),
            },
            gripper_open: rng.unit() < 0.8,
            door,
            drawer,
            switch,
            led: rng.coin(),
        }
    }
}

/// The environment.
pub struct CalvinEnv {
    ids: Ids,
    data: MjData<Arc<MjModel>>,
    ik: Ik,
    q_cmd: [f64; 6],
    reference: Pose,
    gripper_closed: bool,
    lightbulb: bool,
    led: bool,
    button_armed: bool,
    steps: u64,
}

impl CalvinEnv {
    /// A new environment on `scene`, reset to [`InitState::neutral`].
    pub fn new(scene: &Scene) -> Result<CalvinEnv, SimError> {
        let mut env = CalvinEnv {
            ids: scene.ids.clone(),
            data: MjData::new(scene.model.clone()),
            ik: Ik::new(scene),
            q_cmd: HOME_Q,
            reference: Pose {
                pos: NEUTRAL_TCP,
                rot: DOWN,
            },
            gripper_closed: false,
            lightbulb: false,
            led: false,
            button_armed: true,
            steps: 0,
        };
        env.reset(&InitState::neutral())?;
        Ok(env)
    }

    pub fn ids(&self) -> &Ids {
        &self.ids
    }

    pub fn data(&self) -> &MjData<Arc<MjModel>> {
        &self.data
    }

    pub fn data_mut(&mut self) -> &mut MjData<Arc<MjModel>> {
        &mut self.data
    }

    pub fn ik(&mut self) -> &mut Ik {
        &mut self.ik
    }

    /// Control steps since the last reset.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The controller's reference TCP pose (where the arm is being driven).
    pub fn reference(&self) -> Pose {
        self.reference
    }

    /// The measured TCP pose.
    pub fn tcp(&self) -> Pose {
        Pose {
            pos: self.data.site_xpos()[self.ids.tcp_site],
            rot: self.data.site_xmat()[self.ids.tcp_site],
        }
    }

    /// The current joint targets of the arm's servos.
    pub fn joint_targets(&self) -> [f64; 6] {
        self.q_cmd
    }

    /// The state vector (layout in [`state`]).
    pub fn state(&self) -> [f64; STATE_DIM] {
        state::read(&self.data, &self.ids, self.lightbulb, self.led)
    }

    /// Resets to `init`: solves IK for the TCP pose from [`HOME_Q`], sets the
    /// objects and the LED, and lets the physics settle for a few steps.
    pub fn reset(&mut self, init: &InitState) -> Result<(), SimError> {
        let checks = [
            ("door", init.door, DOOR_RANGE),
            ("drawer", init.drawer, DRAWER_RANGE),
            ("switch", init.switch, SWITCH_RANGE),
        ];
        for (what, x, range) in checks {
            if !(0.0..=range).contains(&x) {
                return Err(sim_err(format!(
                    "initial {what} position {x} is outside 0..{range}"
                )));
            }
        }
        let ik = self.ik.solve(&init.tcp, &HOME_Q, 300);
        if ik.pos_err > 1e-3 || ik.rot_err > 1e-2 {
            return Err(sim_err(format!(
                "initial TCP pose {:?} is out of reach (IK error {:.4} m, {:.4} rad)",
                init.tcp.pos, ik.pos_err, ik.rot_err
            )));
        }
        self.data.reset();
        let ids = &self.ids;
        for k in 0..6 {
            self.data.qpos_mut()[ids.arm_qpos[k]] = ik.q[k];
            self.data.ctrl_mut()[ids.arm_act[k]] = ik.q[k];
        }
        for (k, x) in [init.door, init.drawer, init.switch, 0.0]
            .into_iter()
            .enumerate()
        {
            self.data.qpos_mut()[ids.obj_qpos[k]] = x;
        }
        self.gripper_closed = !init.gripper_open;
        self.data.ctrl_mut()[ids.grip_act] = if self.gripper_closed { 255.0 } else { 0.0 };
        self.q_cmd = ik.q;
        self.lightbulb = init.switch > SWITCH_ON_AT;
        self.led = init.led;
        self.button_armed = true;
        self.data.forward();
        self.update_lights();
        self.reference = self.tcp();
        for _ in 0..10 {
            self.physics()?;
        }
        self.reference = self.tcp();
        self.steps = 0;
        Ok(())
    }

    /// One control step with a 7-D relative action (see [`control`]).
    pub fn step(&mut self, action: &[f64]) -> Result<(), SimError> {
        let a = control::clip_action(action).map_err(sim_err)?;
        let measured = self.tcp();
        self.reference = control::advance_reference(&self.reference, &measured, &a);
        let r = self.ik.solve(&self.reference, &self.q_cmd, 6);
        self.q_cmd = r.q;
        let ids = &self.ids;
        for k in 0..6 {
            self.data.ctrl_mut()[ids.arm_act[k]] = self.q_cmd[k];
        }
        self.gripper_closed = a[6] < 0.0;
        self.data.ctrl_mut()[ids.grip_act] = if self.gripper_closed { 255.0 } else { 0.0 };
        self.physics()?;
        self.steps += 1;
        Ok(())
    }

    /// [`SUBSTEPS`] physics steps with the light logic after each.
    fn physics(&mut self) -> Result<(), SimError> {
        for _ in 0..SUBSTEPS {
            self.data.step();
            self.update_lights();
        }
        if self.data.qpos().iter().any(|x| !x.is_finite()) {
            return Err(sim_err(format!(
                "the simulation became unstable (non-finite state) after {} steps",
                self.steps
            )));
        }
        Ok(())
    }

    fn update_lights(&mut self) {
        let ids = &self.ids;
        let q = self.data.qpos();
        let switch = q[ids.obj_qpos[2]];
        let button = q[ids.obj_qpos[3]];
        self.lightbulb = switch > SWITCH_ON_AT;
        if self.button_armed && button > BUTTON_PRESS {
            self.led = !self.led;
            self.button_armed = false;
        } else if !self.button_armed && button < BUTTON_RELEASE {
            self.button_armed = true;
        }
        let hide = |p: [f64; 3], on: bool| if on { p } else { [p[0], p[1], -1.0] };
        let (lb, led) = (
            hide(ids.lightbulb_pos, self.lightbulb),
            hide(ids.led_pos, self.led),
        );
        let (mb, ml) = (ids.lightbulb_mocap, ids.led_mocap);
        self.data.mocap_pos_mut()[mb] = lb;
        self.data.mocap_pos_mut()[ml] = led;
    }
}
