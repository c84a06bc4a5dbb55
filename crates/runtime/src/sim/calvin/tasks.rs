//! The eight behaviours of calvin-ur5e (CALVIN's articulated-object tasks)
//! and their task oracle: when a behaviour makes sense from a state and when
//! it succeeded, judged from states and label events alone (no MuJoCo).
//!
//! Invariant: `succeeded` requires the behaviour's own label event, so an
//! attempt counts as a success exactly when the dataset's labels show it.

use super::labels::{
    DOOR, DOOR_DELTA, DOOR_RANGE, DRAWER, DRAWER_DELTA, DRAWER_RANGE, LED, LIGHTBULB, Label,
};

/// The eight behaviours (CALVIN's articulated-object tasks).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Behaviour {
    ButtonOn,
    ButtonOff,
    SwitchOn,
    SwitchOff,
    DrawerOpen,
    DrawerClose,
    DoorLeft,
    DoorRight,
}

impl Behaviour {
    pub const ALL: [Behaviour; 8] = [
        Behaviour::ButtonOn,
        Behaviour::ButtonOff,
        Behaviour::SwitchOn,
        Behaviour::SwitchOff,
        Behaviour::DrawerOpen,
        Behaviour::DrawerClose,
        Behaviour::DoorLeft,
        Behaviour::DoorRight,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Behaviour::ButtonOn => "button_on",
            Behaviour::ButtonOff => "button_off",
            Behaviour::SwitchOn => "switch_on",
            Behaviour::SwitchOff => "switch_off",
            Behaviour::DrawerOpen => "drawer_open",
            Behaviour::DrawerClose => "drawer_close",
            Behaviour::DoorLeft => "door_left",
            Behaviour::DoorRight => "door_right",
        }
    }

    pub fn from_name(name: &str) -> Option<Behaviour> {
        Behaviour::ALL.into_iter().find(|b| b.name() == name)
    }

    /// The label that completing this behaviour makes hold.
    pub fn label(self) -> Label {
        match self {
            Behaviour::ButtonOn | Behaviour::ButtonOff => Label::ButtonPressed,
            Behaviour::SwitchOn => Label::SwitchOn,
            Behaviour::SwitchOff => Label::SwitchOff,
            Behaviour::DrawerOpen => Label::DrawerOpen,
            Behaviour::DrawerClose => Label::DrawerClose,
            Behaviour::DoorLeft => Label::DoorLeft,
            Behaviour::DoorRight => Label::DoorRight,
        }
    }

    /// Does the behaviour make sense from `state` (can its oracle be met)?
    pub fn feasible(self, s: &[f64]) -> bool {
        let margin = 0.01;
        match self {
            Behaviour::ButtonOn => s[LED] < 0.5,
            Behaviour::ButtonOff => s[LED] > 0.5,
            Behaviour::SwitchOn => s[LIGHTBULB] < 0.5,
            Behaviour::SwitchOff => s[LIGHTBULB] > 0.5,
            Behaviour::DrawerOpen => s[DRAWER] <= DRAWER_RANGE - DRAWER_DELTA - margin,
            Behaviour::DrawerClose => s[DRAWER] >= DRAWER_DELTA + margin,
            Behaviour::DoorLeft => s[DOOR] <= DOOR_RANGE - DOOR_DELTA - margin,
            Behaviour::DoorRight => s[DOOR] >= DOOR_DELTA + margin,
        }
    }

    /// CALVIN's oracle on the start and end states, plus the label event.
    pub fn succeeded(self, start: &[f64], end: &[f64], events: &[Label]) -> bool {
        let fired = events.contains(&self.label());
        let ok = match self {
            Behaviour::ButtonOn => start[LED] < 0.5 && end[LED] > 0.5,
            Behaviour::ButtonOff => start[LED] > 0.5 && end[LED] < 0.5,
            Behaviour::SwitchOn => start[LIGHTBULB] < 0.5 && end[LIGHTBULB] > 0.5,
            Behaviour::SwitchOff => start[LIGHTBULB] > 0.5 && end[LIGHTBULB] < 0.5,
            Behaviour::DrawerOpen => end[DRAWER] - start[DRAWER] >= DRAWER_DELTA - 1e-9,
            Behaviour::DrawerClose => start[DRAWER] - end[DRAWER] >= DRAWER_DELTA - 1e-9,
            Behaviour::DoorLeft => end[DOOR] - start[DOOR] >= DOOR_DELTA - 1e-9,
            Behaviour::DoorRight => start[DOOR] - end[DOOR] >= DOOR_DELTA - 1e-9,
        };
        fired && ok
    }
}
