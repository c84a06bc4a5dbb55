//! Behaviour-event labels of calvin-ur5e, computed from state vectors alone
//! (no MuJoCo needed, so a dataset's labels can be recomputed anywhere), and
//! the state layout they read.
//!
//! Semantics (docs/calvin.md): a label names the most recently *completed*
//! behaviour and holds until the next one completes, so at most one label
//! holds at a time (Σ_M = the singletons plus the empty set, as
//! `specs/calvin/env.json` declares). Completion follows CALVIN's task oracle:
//!
//! - `drawer_open` / `drawer_close`: the drawer moved out / in by at least
//!   [`DRAWER_DELTA`] (0.12 m) since the start of the behaviour;
//! - `door_left` / `door_right`: the sliding door moved left / right by at
//!   least [`DOOR_DELTA`] (0.15 m) since the start of the behaviour;
//! - `switch_on` / `switch_off`: the lightbulb turned on / off;
//! - `button_pressed`: the LED toggled (each press toggles it).
//!
//! "The start of the behaviour" is, for the drawer and the door, the extreme
//! position reached since the object's last event (or the episode start): the
//! tracker keeps the running minimum and maximum, fires when the current
//! value is `delta` past one of them, and then restarts both at the current
//! value. So a drawer opened from 0.01 to 0.16 fires `drawer_open` once, when
//! it passes 0.13, and pushing it back fires `drawer_close` when it is 0.12
//! below its furthest-out position.
//!
//! Invariants: [`Labeler::update`] reports at most one event per call (if two
//! objects complete in the same step, which needs two objects moving at once,
//! the later one in [`LABELS`] order is reported and held);
//! [`Labeler::current`] is `None` until the first event and then always the
//! last reported event.

/// Indices into the state vector (see [`LAYOUT`]).
pub const TCP_POS: usize = 0;
pub const TCP_ROT6D: usize = 3;
pub const TCP_TILT: usize = 9;
pub const GRIPPER_WIDTH: usize = 10;
pub const JOINTS: usize = 11;
pub const DOOR: usize = 17;
pub const DRAWER: usize = 18;
pub const SWITCH: usize = 19;
pub const BUTTON: usize = 20;
pub const LIGHTBULB: usize = 21;
pub const LED: usize = 22;
pub const STATE_DIM: usize = 23;

/// Signal name → state indices, as in `specs/calvin/env.json`.
pub const LAYOUT: [(&str, usize, usize); 11] = [
    ("tcp_pos", TCP_POS, 3),
    ("tcp_rot6d", TCP_ROT6D, 6),
    ("tcp_tilt", TCP_TILT, 1),
    ("gripper_width", GRIPPER_WIDTH, 1),
    ("joints", JOINTS, 6),
    ("door", DOOR, 1),
    ("drawer", DRAWER, 1),
    ("switch", SWITCH, 1),
    ("button", BUTTON, 1),
    ("lightbulb", LIGHTBULB, 1),
    ("led", LED, 1),
];

/// Control period (s): 30 Hz, as CALVIN.
pub const DT: f64 = 1.0 / 30.0;

/// Object ranges (m): CALVIN's effective ranges.
pub const DOOR_RANGE: f64 = 0.27;
pub const DRAWER_RANGE: f64 = 0.16;
pub const SWITCH_RANGE: f64 = 0.09;
/// The lightbulb is on while the switch is past this (its midpoint).
pub const SWITCH_ON_AT: f64 = SWITCH_RANGE / 2.0;
/// Button travel (m); a press registers past [`BUTTON_PRESS`] and re-arms
/// below [`BUTTON_RELEASE`].
pub const BUTTON_RANGE: f64 = 0.012;
pub const BUTTON_PRESS: f64 = 0.008;
pub const BUTTON_RELEASE: f64 = 0.003;

/// Completion thresholds (m), after CALVIN's task oracle.
pub const DRAWER_DELTA: f64 = 0.12;
pub const DOOR_DELTA: f64 = 0.15;

/// The labels, in the order of `specs/calvin/env.json` (bit i of a label set).
pub const LABELS: [&str; 7] = [
    "switch_on",
    "switch_off",
    "button_pressed",
    "drawer_open",
    "drawer_close",
    "door_left",
    "door_right",
];

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Label {
    SwitchOn = 0,
    SwitchOff = 1,
    ButtonPressed = 2,
    DrawerOpen = 3,
    DrawerClose = 4,
    DoorLeft = 5,
    DoorRight = 6,
}

impl Label {
    pub const ALL: [Label; 7] = [
        Label::SwitchOn,
        Label::SwitchOff,
        Label::ButtonPressed,
        Label::DrawerOpen,
        Label::DrawerClose,
        Label::DoorLeft,
        Label::DoorRight,
    ];

    pub fn name(self) -> &'static str {
        LABELS[self as usize]
    }

    pub fn index(self) -> usize {
        self as usize
    }

    /// The label set (bit set over [`LABELS`]) holding only this label.
    pub fn bit(self) -> u64 {
        1 << (self as u64)
    }
}

/// Running extremes of one articulated object since its last event.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Extent {
    min: f64,
    max: f64,
}

impl Extent {
    fn at(x: f64) -> Extent {
        Extent { min: x, max: x }
    }

    /// Updates with `x`; `Some(true)` if it rose `delta` above the minimum,
    /// `Some(false)` if it fell `delta` below the maximum.
    fn update(&mut self, x: f64, delta: f64) -> Option<bool> {
        self.min = self.min.min(x);
        self.max = self.max.max(x);
        if x - self.min >= delta {
            *self = Extent::at(x);
            Some(true)
        } else if self.max - x >= delta {
            *self = Extent::at(x);
            Some(false)
        } else {
            None
        }
    }
}

/// Turns a stream of states into behaviour events and the held label.
#[derive(Clone, Debug, PartialEq)]
pub struct Labeler {
    door: Extent,
    drawer: Extent,
    lightbulb: bool,
    led: bool,
    current: Option<Label>,
}

impl Labeler {
    /// Starts tracking at the episode's first state; no label holds.
    pub fn new(state: &[f64]) -> Labeler {
        Labeler {
            door: Extent::at(state[DOOR]),
            drawer: Extent::at(state[DRAWER]),
            lightbulb: state[LIGHTBULB] > 0.5,
            led: state[LED] > 0.5,
            current: None,
        }
    }

    /// The label that holds now (the last completed behaviour).
    pub fn current(&self) -> Option<Label> {
        self.current
    }

    /// The held label as a label set (0 when none holds).
    pub fn current_set(&self) -> u64 {
        self.current.map_or(0, Label::bit)
    }

    /// Feeds the next state; returns the event completed at this state, if any.
    pub fn update(&mut self, state: &[f64]) -> Option<Label> {
        let mut events: Vec<Label> = Vec::new();
        let light = state[LIGHTBULB] > 0.5;
        if light != self.lightbulb {
            self.lightbulb = light;
            events.push(if light {
                Label::SwitchOn
            } else {
                Label::SwitchOff
            });
        }
        let led = state[LED] > 0.5;
        if led != self.led {
            self.led = led;
            events.push(Label::ButtonPressed);
        }
        match self.drawer.update(state[DRAWER], DRAWER_DELTA - 1e-9) {
            Some(true) => events.push(Label::DrawerOpen),
            Some(false) => events.push(Label::DrawerClose),
            None => {}
        }
        match self.door.update(state[DOOR], DOOR_DELTA - 1e-9) {
            Some(true) => events.push(Label::DoorLeft),
            Some(false) => events.push(Label::DoorRight),
            None => {}
        }
        let last = events.iter().copied().max();
        if let Some(l) = last {
            self.current = Some(l);
        }
        last
    }
}

/// Labels of a whole state sequence: the held label set at each step (the
/// first state starts the tracker and has the empty set).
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

    fn state(door: f64, drawer: f64, light: bool, led: bool) -> Vec<f64> {
        let mut s = vec![0.0; STATE_DIM];
        s[DOOR] = door;
        s[DRAWER] = drawer;
        s[LIGHTBULB] = f64::from(u8::from(light));
        s[LED] = f64::from(u8::from(led));
        s
    }

    #[test]
    fn drawer_fires_at_threshold_from_its_extreme() {
        let mut l = Labeler::new(&state(0.0, 0.01, false, false));
        assert_eq!(l.update(&state(0.0, 0.12, false, false)), None);
        assert_eq!(
            l.update(&state(0.0, 0.131, false, false)),
            Some(Label::DrawerOpen)
        );
        assert_eq!(l.update(&state(0.0, 0.16, false, false)), None);
        assert_eq!(l.update(&state(0.0, 0.045, false, false)), None);
        assert_eq!(
            l.update(&state(0.0, 0.039, false, false)),
            Some(Label::DrawerClose)
        );
        assert_eq!(l.current(), Some(Label::DrawerClose));
    }
}
