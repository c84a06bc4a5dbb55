//! The low-dimensional state vector of calvin-ur5e, read from the simulation.
//!
//! Invariant: the layout is the one declared in `specs/calvin/env.json`
//! ([`LAYOUT`] lists it; a test checks the two agree):
//!
//! | index | signal | unit |
//! |---|---|---|
//! | 0..=2 | tcp_pos (desk frame) | m |
//! | 3..=8 | tcp_rot6d: first two columns of the TCP rotation matrix | |
//! | 9 | tcp_tilt: angle between the tool axis and straight down | deg |
//! | 10 | gripper_width: inner distance of the finger pads | m |
//! | 11..=16 | joints (UR5e, base to wrist) | rad |
//! | 17 | door | m |
//! | 18 | drawer | m |
//! | 19 | switch | m |
//! | 20 | button (depression) | m |
//! | 21 | lightbulb (1 on, 0 off) | |
//! | 22 | led (1 on, 0 off) | |

use mujoco_rs::prelude::*;
use mujoco_rs::wrappers::mj_model::traits::ModelType;

use super::scene::Ids;

pub use super::labels::{
    BUTTON, DOOR, DRAWER, GRIPPER_WIDTH, JOINTS, LAYOUT, LED, LIGHTBULB, STATE_DIM, SWITCH,
    TCP_POS, TCP_ROT6D, TCP_TILT,
};

/// Half the thickness of a 2F-85 pad box (m): pad centres minus this twice
/// give the inner opening.
const PAD_HALF_THICKNESS: f64 = 0.004;

/// The tilt (degrees) of a TCP rotation: the angle between its z axis (the
/// tool axis, pointing out of the fingers) and straight down.
pub fn tilt_deg(rot: &[f64; 9]) -> f64 {
    (-rot[8]).clamp(-1.0, 1.0).acos().to_degrees()
}

/// The finger opening (m) from the pad geoms.
pub fn gripper_width<M: ModelType>(d: &MjData<M>, ids: &Ids) -> f64 {
    pad_opening(d, ids.pads)
}

/// The inner distance of the two pad geoms `pads` (m).
pub fn pad_opening<M: ModelType>(d: &MjData<M>, pads: [usize; 2]) -> f64 {
    let a = d.geom_xpos()[pads[0]];
    let b = d.geom_xpos()[pads[1]];
    let dist = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt();
    (dist - 2.0 * PAD_HALF_THICKNESS).max(0.0)
}

/// Reads the state vector; `lightbulb` and `led` come from the simulator's
/// light logic (they are not MuJoCo state).
pub fn read<M: ModelType>(
    d: &MjData<M>,
    ids: &Ids,
    lightbulb: bool,
    led: bool,
) -> [f64; STATE_DIM] {
    let mut s = [0.0; STATE_DIM];
    let p = d.site_xpos()[ids.tcp_site];
    let r = d.site_xmat()[ids.tcp_site];
    s[TCP_POS..TCP_POS + 3].copy_from_slice(&p);
    // Columns 0 and 1 of the row-major matrix.
    s[TCP_ROT6D..TCP_ROT6D + 6].copy_from_slice(&[r[0], r[3], r[6], r[1], r[4], r[7]]);
    s[TCP_TILT] = tilt_deg(&r);
    s[GRIPPER_WIDTH] = gripper_width(d, ids);
    let q = d.qpos();
    for k in 0..6 {
        s[JOINTS + k] = q[ids.arm_qpos[k]];
    }
    for (k, idx) in [DOOR, DRAWER, SWITCH, BUTTON].into_iter().enumerate() {
        s[idx] = q[ids.obj_qpos[k]];
    }
    s[LIGHTBULB] = f64::from(u8::from(lightbulb));
    s[LED] = f64::from(u8::from(led));
    s
}
