//! ur5e-pour's state layout, scene geometry and behaviour-event labels:
//! `box_grabbed`, `pour_left`, `pour_right`, one at a time.
//!
//! The state vector (`specs/ur5e-pour/env.json`; [`LAYOUT`] lists it and a
//! test checks the two agree):
//!
//! | index | signal | unit |
//! |---|---|---|
//! | 0..=2 | tcp_pos (table frame) | m |
//! | 3..=8 | tcp_rot6d: first two columns of the TCP rotation matrix | |
//! | 9 | tcp_tilt: angle between the tool axis and straight down | deg |
//! | 10 | gripper_width: inner distance of the finger pads | m |
//! | 11..=16 | joints (UR5e, base to wrist) | rad |
//! | 17..=19 | box_pos: the box's centre | m |
//! | 20..=22 | box_up: the box's up axis (unit vector) | |
//! | 23 | box_tilt: angle between the box's up axis and vertical | deg |
//!
//! Labels are events of the state history, as on calvin-ur5e: an event
//! happens when its condition starts to hold ([`grabbed`], [`pouring`]), and
//! the label of the last event is held until the next one. The conditions
//! are functions of one state, so they can be recomputed from a dataset:
//! - `box_grabbed`: the box is [`LIFT`] above its rest height with the
//!   gripper closed on it;
//! - `pour_left` / `pour_right`: the box is tilted past [`POUR_TILT_DEG`] and
//!   its spout (the centre of its top face) is inside the bowl's circle,
//!   above its rim.
//!
//! No granular contents are simulated (the scene says so): "poured into the
//! bowl" is this geometric test. Builds without the `mujoco` feature.

/// State layout (indices into the state vector).
pub const TCP_POS: usize = 0;
pub const TCP_ROT6D: usize = 3;
pub const TCP_TILT: usize = 9;
pub const GRIPPER_WIDTH: usize = 10;
pub const JOINTS: usize = 11;
pub const BOX_POS: usize = 17;
pub const BOX_UP: usize = 20;
pub const BOX_TILT: usize = 23;
pub const STATE_DIM: usize = 24;

/// (signal, first index, length), in the order of `specs/ur5e-pour/env.json`.
pub const LAYOUT: [(&str, usize, usize); 8] = [
    ("tcp_pos", TCP_POS, 3),
    ("tcp_rot6d", TCP_ROT6D, 6),
    ("tcp_tilt", TCP_TILT, 1),
    ("gripper_width", GRIPPER_WIDTH, 1),
    ("joints", JOINTS, 6),
    ("box_pos", BOX_POS, 3),
    ("box_up", BOX_UP, 3),
    ("box_tilt", BOX_TILT, 1),
];

/// Control period (s): CALVIN's 30 Hz, shared with calvin-ur5e.
pub const DT: f64 = 1.0 / 30.0;

/// Scene geometry (scenes/ur5e_pour.xml; keep in sync).
pub const TABLE_Z: f64 = 0.60;
/// Half-sizes of the box (m): thin side along x at rest.
pub const BOX_HALF: [f64; 3] = [0.0265, 0.075, 0.10];
/// The box's rest pose: centre on the table.
pub const BOX_HOME: [f64; 3] = [0.0, 0.30, TABLE_Z + BOX_HALF[2]];
/// Bowl centres in the table plane (left, right) and their size.
pub const BOWLS: [[f64; 2]; 2] = [[-0.28, 0.30], [0.28, 0.30]];
pub const BOWL_RADIUS: f64 = 0.08;
pub const BOWL_HEIGHT: f64 = 0.06;
/// The unsafe disc of `specs/ur5e-pour/region.spec` (centre, radius, m).
pub const UNSAFE_CENTRE: [f64; 2] = [0.14, 0.30];
pub const UNSAFE_RADIUS: f64 = 0.05;

/// The box counts as lifted this far above its rest height (m).
pub const LIFT: f64 = 0.04;
/// The gripper is closed on the box below this opening (m; the box is
/// 0.053 m thick, the open gripper 0.085 m).
pub const GRASP_WIDTH: f64 = 0.062;
/// A pour needs the box tilted past this (degrees from upright).
pub const POUR_TILT_DEG: f64 = 60.0;
/// The tilt below which the box counts as upright again (degrees).
pub const UPRIGHT_DEG: f64 = 15.0;

/// The label names in the order of the env file and the bundle.
pub const LABELS: [&str; 3] = ["box_grabbed", "pour_left", "pour_right"];

/// A behaviour-event label.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Label {
    BoxGrabbed,
    PourLeft,
    PourRight,
}

impl Label {
    pub const ALL: [Label; 3] = [Label::BoxGrabbed, Label::PourLeft, Label::PourRight];

    pub fn name(self) -> &'static str {
        LABELS[self.index()]
    }

    pub fn index(self) -> usize {
        self as usize
    }

    /// The label's bit in a label set.
    pub fn bit(self) -> u64 {
        1 << self.index()
    }
}

fn v3(s: &[f64], at: usize) -> [f64; 3] {
    [s[at], s[at + 1], s[at + 2]]
}

/// The centre of the box's top face (where the contents pour out).
pub fn spout(s: &[f64]) -> [f64; 3] {
    let (p, u) = (v3(s, BOX_POS), v3(s, BOX_UP));
    [
        p[0] + BOX_HALF[2] * u[0],
        p[1] + BOX_HALF[2] * u[1],
        p[2] + BOX_HALF[2] * u[2],
    ]
}

/// Is the box lifted off the table?
pub fn lifted(s: &[f64]) -> bool {
    s[BOX_POS + 2] > BOX_HOME[2] + LIFT
}

/// Is the box held up in the gripper (lifted, gripper closed, TCP on it)?
pub fn grabbed(s: &[f64]) -> bool {
    let (t, b) = (v3(s, TCP_POS), v3(s, BOX_POS));
    let d = ((t[0] - b[0]).powi(2) + (t[1] - b[1]).powi(2) + (t[2] - b[2]).powi(2)).sqrt();
    lifted(s) && s[GRIPPER_WIDTH] < GRASP_WIDTH && d < 0.16
}

/// Which bowl the box is pouring into at `s`, if any.
pub fn pouring(s: &[f64]) -> Option<Label> {
    if s[BOX_TILT] < POUR_TILT_DEG || !lifted(s) {
        return None;
    }
    let p = spout(s);
    if p[2] < TABLE_Z + BOWL_HEIGHT {
        return None;
    }
    for (k, c) in BOWLS.iter().enumerate() {
        if (p[0] - c[0]).hypot(p[1] - c[1]) < BOWL_RADIUS {
            return Some(if k == 0 {
                Label::PourLeft
            } else {
                Label::PourRight
            });
        }
    }
    None
}

/// Is the box standing upright on the table, not in the gripper?
pub fn at_rest(s: &[f64]) -> bool {
    !lifted(s) && s[BOX_TILT] < 10.0 && s[BOX_POS + 2] > TABLE_Z + BOX_HALF[2] - 0.01
}

/// The event labeler: tracks which conditions hold and the held label.
#[derive(Clone, Debug)]
pub struct Labeler {
    active: [bool; 3],
    current: Option<Label>,
}

impl Labeler {
    /// A labeler whose conditions start as they are at `state` (a condition
    /// that holds at the start is not an event) with no label held.
    pub fn new(state: &[f64]) -> Labeler {
        Labeler {
            active: conditions(state),
            current: None,
        }
    }

    /// The held label.
    pub fn current(&self) -> Option<Label> {
        self.current
    }

    /// The held label as a set (bit i = `LABELS[i]`).
    pub fn current_set(&self) -> u64 {
        self.current.map_or(0, Label::bit)
    }

    /// Takes the next state; returns the event that happened at it, if any
    /// (a pour wins over a grab when both start at once).
    pub fn update(&mut self, state: &[f64]) -> Option<Label> {
        let now = conditions(state);
        let mut event = None;
        for l in Label::ALL {
            if now[l.index()] && !self.active[l.index()] {
                event = Some(l);
            }
        }
        self.active = now;
        if event.is_some() {
            self.current = event;
        }
        event
    }
}

fn conditions(s: &[f64]) -> [bool; 3] {
    let p = pouring(s);
    [
        grabbed(s),
        p == Some(Label::PourLeft),
        p == Some(Label::PourRight),
    ]
}

/// The held label set at each state of a recorded sequence.
pub fn label_sequence(states: &[Vec<f64>]) -> Vec<u64> {
    let Some(first) = states.first() else {
        return Vec::new();
    };
    let mut l = Labeler::new(first);
    let mut out = vec![0];
    for s in &states[1..] {
        l.update(s);
        out.push(l.current_set());
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state(tcp: [f64; 3], width: f64, bx: [f64; 3], up: [f64; 3]) -> Vec<f64> {
        let mut s = vec![0.0; STATE_DIM];
        s[TCP_POS..TCP_POS + 3].copy_from_slice(&tcp);
        s[GRIPPER_WIDTH] = width;
        s[BOX_POS..BOX_POS + 3].copy_from_slice(&bx);
        s[BOX_UP..BOX_UP + 3].copy_from_slice(&up);
        s[BOX_TILT] = up[2].clamp(-1.0, 1.0).acos().to_degrees();
        s
    }

    #[test]
    fn grab_then_pour_left_then_right() {
        let rest = state([0.0, 0.3, 0.9], 0.085, BOX_HOME, [0.0, 0.0, 1.0]);
        assert!(at_rest(&rest));
        let mut l = Labeler::new(&rest);
        assert_eq!(l.update(&rest), None);
        let held = state([0.0, 0.3, 0.9], 0.053, [0.0, 0.3, 0.81], [0.0, 0.0, 1.0]);
        assert_eq!(l.update(&held), Some(Label::BoxGrabbed));
        assert_eq!(l.update(&held), None);
        // Tilted 80° toward -x with the spout over the left bowl.
        let t = 80f64.to_radians();
        let up = [-t.sin(), 0.0, t.cos()];
        let c = [-0.28 - 0.1 * up[0], 0.30, 0.86 - 0.1 * up[2]];
        let pour = state([-0.26, 0.3, 0.86], 0.053, c, up);
        assert_eq!(pouring(&pour), Some(Label::PourLeft));
        assert_eq!(l.update(&pour), Some(Label::PourLeft));
        assert_eq!(l.current_set(), Label::PourLeft.bit());
        // Upright again: still held, no event.
        assert_eq!(l.update(&held), None);
        assert_eq!(l.current(), Some(Label::PourLeft));
        let right = state(
            [0.26, 0.3, 0.86],
            0.053,
            [0.28 + 0.1 * up[0], 0.30, c[2]],
            [-up[0], 0.0, up[2]],
        );
        assert_eq!(l.update(&right), Some(Label::PourRight));
    }

    #[test]
    fn pour_needs_tilt_bowl_and_height() {
        let t = 50f64.to_radians();
        let up = [-t.sin(), 0.0, t.cos()];
        let s = state([-0.26, 0.3, 0.86], 0.053, [-0.22, 0.3, 0.80], up);
        assert_eq!(pouring(&s), None, "50° is below the pouring angle");
        let up = [-1.0, 0.0, 0.0];
        let s = state([0.0, 0.3, 0.86], 0.053, [0.1, 0.3, 0.86], up);
        assert_eq!(pouring(&s), None, "the spout is between the bowls");
        let s = state([-0.26, 0.3, 0.64], 0.053, [-0.18, 0.3, 0.645], up);
        assert_eq!(pouring(&s), None, "the box is not lifted");
    }
}
