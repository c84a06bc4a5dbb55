//! ur5e-pour's five behaviours (grab, pour left, pour right, pour both,
//! place back): names, the label each completes, when each can start, and
//! the success test the collection table reports. Builds without `mujoco`.

use super::labels::{self, BOX_HOME, BOX_POS, BOX_TILT, GRIPPER_WIDTH, Label, TCP_POS};

/// A behaviour of the scripted expert.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Behaviour {
    Grab,
    PourLeft,
    PourRight,
    PourBoth,
    PlaceBack,
}

impl Behaviour {
    pub const ALL: [Behaviour; 5] = [
        Behaviour::Grab,
        Behaviour::PourLeft,
        Behaviour::PourRight,
        Behaviour::PourBoth,
        Behaviour::PlaceBack,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Behaviour::Grab => "grab",
            Behaviour::PourLeft => "pour_left",
            Behaviour::PourRight => "pour_right",
            Behaviour::PourBoth => "pour_both",
            Behaviour::PlaceBack => "place_back",
        }
    }

    pub fn from_name(name: &str) -> Option<Behaviour> {
        Behaviour::ALL.into_iter().find(|b| b.name() == name)
    }

    /// The label the behaviour ends with (`pour_both`: the second bowl's,
    /// decided per attempt, so none here; `place_back`: none).
    pub fn label(self) -> Option<Label> {
        match self {
            Behaviour::Grab => Some(Label::BoxGrabbed),
            Behaviour::PourLeft => Some(Label::PourLeft),
            Behaviour::PourRight => Some(Label::PourRight),
            Behaviour::PourBoth | Behaviour::PlaceBack => None,
        }
    }

    /// Can it start at `s`? Grab: the box stands on the table; the others:
    /// the box is held up in the gripper.
    pub fn feasible(self, s: &[f64]) -> bool {
        match self {
            Behaviour::Grab => labels::at_rest(s) && s[GRIPPER_WIDTH] > labels::GRASP_WIDTH,
            _ => labels::grabbed(s),
        }
    }

    /// Did the attempt from `start` to `end` with these events succeed? Grab:
    /// `box_grabbed` happened and the box is still held; a pour: its
    /// event(s) happened (both bowls for pour_both) and the box is held
    /// upright again; place back: the box stands upright within 4 cm of its
    /// rest pose, released, with the TCP above it.
    pub fn succeeded(self, start: &[f64], end: &[f64], events: &[Label]) -> bool {
        let _ = start;
        let upright_held = labels::grabbed(end) && end[BOX_TILT] < labels::UPRIGHT_DEG;
        match self {
            Behaviour::Grab => events.contains(&Label::BoxGrabbed) && labels::grabbed(end),
            Behaviour::PourLeft => events.contains(&Label::PourLeft) && upright_held,
            Behaviour::PourRight => events.contains(&Label::PourRight) && upright_held,
            Behaviour::PourBoth => {
                events.contains(&Label::PourLeft)
                    && events.contains(&Label::PourRight)
                    && upright_held
            }
            Behaviour::PlaceBack => {
                let d = (end[BOX_POS] - BOX_HOME[0]).hypot(end[BOX_POS + 1] - BOX_HOME[1]);
                labels::at_rest(end)
                    && d < 0.04
                    && end[GRIPPER_WIDTH] > labels::GRASP_WIDTH
                    && end[TCP_POS + 2] > end[BOX_POS + 2] + 0.12
            }
        }
    }
}
