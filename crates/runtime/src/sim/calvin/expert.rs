//! The scripted expert of calvin-ur5e: the eight behaviours as closed-loop
//! phase scripts, their feasibility and success tests, and play episodes that
//! chain random feasible behaviours.
//!
//! Each behaviour is a list of phases (move to a point that may follow the
//! object, close or open the gripper, press), computed afresh from the state
//! at every step, so it works from any scene state where the behaviour makes
//! sense ([`Behaviour::feasible`]) and from randomized robot poses. The expert
//! drives the controller's reference pose (privileged, see
//! [`CalvinEnv::reference`]) and checks progress on the measured state.
//!
//! Invariants:
//! - Every action the expert emits is inside [-1, 1]^7 (noise included).
//! - A behaviour ends after at most [`MAX_BEHAVIOUR_STEPS`] control steps.
//! - Success is judged only from the state sequence, with the same
//!   [`Labeler`] the dataset labels come from: the behaviour's label must have
//!   completed during the behaviour and its end condition must hold.

use super::control::{self, Mat3};
use super::dataset::{Episode, Segment, Tally};
use super::env::{CalvinEnv, DOWN, InitState, Rng};
use super::labels::{
    BUTTON, BUTTON_PRESS, DOOR, DOOR_RANGE, DRAWER, DRAWER_RANGE, GRIPPER_WIDTH, Label, Labeler,
    SWITCH, SWITCH_RANGE, TCP_POS,
};
use super::scene::SimError;
pub use super::tasks::Behaviour;

/// The longest a behaviour may run (control steps; 20 s).
pub const MAX_BEHAVIOUR_STEPS: usize = 600;

/// Travel height above the desk for moves between objects (m).
const Z_TRAVEL: f64 = 0.84;

/// Object geometry in the desk frame (scenes/calvin_ur5e.xml), as grasp
/// points of the TCP.
const DOOR_HANDLE_X0: f64 = 0.15; // handle x at door = 0; the door moves along -x
const DOOR_HANDLE_Y: f64 = 0.272;
const DOOR_HANDLE_Z: f64 = 0.735;
const DRAWER_STEM_X: f64 = 0.28;
const DRAWER_STEM_Y0: f64 = -0.055; // stem middle at drawer = 0; the drawer moves along -y
const DRAWER_STEM_Z: f64 = 0.51;
const SWITCH_KNOB_X0: f64 = -0.40; // knob x at switch = 0; it moves along +x
const SWITCH_KNOB_Y: f64 = 0.15;
const SWITCH_KNOB_Z: f64 = 0.672;
const BUTTON_XY: [f64; 2] = [0.12, 0.12];
const BUTTON_ABOVE_Z: f64 = 0.70;

/// One step of a script.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Phase {
    /// Rise straight up to the travel height.
    Lift,
    /// Travel at height above the object's grasp point.
    Above,
    /// Go down to the grasp point.
    Descend,
    /// Close (true) or open (false) the gripper and wait.
    Grip(bool),
    /// Move the grasped object to its goal.
    Slide,
    /// Press the button down until it registers, then release.
    Press,
    /// Rise back to the travel height; the last phase.
    Retreat,
}

fn script(b: Behaviour) -> &'static [Phase] {
    use Phase::*;
    match b {
        Behaviour::ButtonOn | Behaviour::ButtonOff => &[Lift, Grip(true), Above, Press, Retreat],
        _ => &[
            Lift,
            Grip(false),
            Above,
            Descend,
            Grip(true),
            Slide,
            Grip(false),
            Retreat,
        ],
    }
}

/// Knobs of the expert's play style.
#[derive(Clone, Copy, Debug)]
pub struct Style {
    /// Speed in transit, as a fraction of the largest action (0..1].
    pub speed: f64,
    /// Standard deviation of the noise added to position actions in transit.
    pub noise: f64,
    /// Largest tilt of the tool in transit (degrees): each behaviour travels
    /// with the tool tilted by a random angle up to this about a random
    /// horizontal axis (and a random yaw up to ±0.3 rad), so that play data
    /// covers tilted poses; it turns back to straight down before it descends.
    pub max_tilt_deg: f64,
}

impl Default for Style {
    fn default() -> Style {
        Style {
            speed: 0.6,
            noise: 0.1,
            max_tilt_deg: 25.0,
        }
    }
}

/// A running behaviour.
pub struct Expert {
    behaviour: Behaviour,
    phase: usize,
    phase_steps: usize,
    steps: usize,
    style: Style,
    /// Random offsets of this attempt: travel height, approach offset.
    z_travel: f64,
    /// The object's goal position for `Slide`.
    goal: f64,
    pressed: bool,
    /// The travel has been through [`HUB`] already.
    hub_passed: bool,
    /// The tool's turn in transit (rotation vector applied to [`DOWN`]).
    transit_turn: [f64; 3],
}

/// The robot base's axis in the desk plane (scenes/calvin_ur5e.xml).
const BASE_XY: [f64; 2] = [0.0, -0.20];
/// Paths that pass closer than this to the base axis go through [`HUB`].
const BASE_CLEARANCE: f64 = 0.26;
/// The transit tilt fades in between these distances from the base axis (m).
const TILT_FADE: [f64; 2] = [0.32, 0.42];
/// A point in front of the desk, well away from the base axis.
const HUB: [f64; 2] = [0.0, 0.10];

/// The next point on the way from `from` to `to` at travel height: `to`
/// itself, unless the straight path passes near the base axis (where the arm
/// would have to swing its shoulder fast), then [`HUB`] first.
fn route(from: &[f64; 3], to: &[f64; 3], z: f64) -> [f64; 3] {
    let p = [from[0] - BASE_XY[0], from[1] - BASE_XY[1]];
    let d = [to[0] - from[0], to[1] - from[1]];
    let len2 = d[0] * d[0] + d[1] * d[1];
    if len2 < 1e-6 {
        return *to;
    }
    let t = (-(p[0] * d[0] + p[1] * d[1]) / len2).clamp(0.0, 1.0);
    let c = [p[0] + t * d[0], p[1] + t * d[1]];
    if (c[0] * c[0] + c[1] * c[1]).sqrt() < BASE_CLEARANCE {
        [HUB[0], HUB[1], z]
    } else {
        *to
    }
}

/// The grasp point of the TCP for `b`'s object at state `s` (above the
/// button for the button): where the expert goes to do `b`, and the ITPS
/// baseline's goal point.
pub fn grasp_point(b: Behaviour, s: &[f64]) -> [f64; 3] {
    match b {
        Behaviour::DoorLeft | Behaviour::DoorRight => {
            [DOOR_HANDLE_X0 - s[DOOR], DOOR_HANDLE_Y, DOOR_HANDLE_Z]
        }
        Behaviour::DrawerOpen | Behaviour::DrawerClose => {
            [DRAWER_STEM_X, DRAWER_STEM_Y0 - s[DRAWER], DRAWER_STEM_Z]
        }
        Behaviour::SwitchOn | Behaviour::SwitchOff => {
            [SWITCH_KNOB_X0 + s[SWITCH], SWITCH_KNOB_Y, SWITCH_KNOB_Z]
        }
        Behaviour::ButtonOn | Behaviour::ButtonOff => [BUTTON_XY[0], BUTTON_XY[1], BUTTON_ABOVE_Z],
    }
}

/// Where the TCP must be to leave `b`'s object at `goal`.
fn slide_point(b: Behaviour, goal: f64) -> [f64; 3] {
    match b {
        Behaviour::DoorLeft | Behaviour::DoorRight => {
            [DOOR_HANDLE_X0 - goal, DOOR_HANDLE_Y, DOOR_HANDLE_Z]
        }
        Behaviour::DrawerOpen | Behaviour::DrawerClose => {
            [DRAWER_STEM_X, DRAWER_STEM_Y0 - goal, DRAWER_STEM_Z]
        }
        _ => [SWITCH_KNOB_X0 + goal, SWITCH_KNOB_Y, SWITCH_KNOB_Z],
    }
}

/// The object coordinate a behaviour moves, and where the behaviour takes it.
fn object_and_goal(b: Behaviour) -> Option<(usize, f64)> {
    match b {
        Behaviour::DoorLeft => Some((DOOR, DOOR_RANGE - 0.01)),
        Behaviour::DoorRight => Some((DOOR, 0.01)),
        Behaviour::DrawerOpen => Some((DRAWER, DRAWER_RANGE - 0.005)),
        Behaviour::DrawerClose => Some((DRAWER, 0.005)),
        Behaviour::SwitchOn => Some((SWITCH, SWITCH_RANGE - 0.005)),
        Behaviour::SwitchOff => Some((SWITCH, 0.005)),
        _ => None,
    }
}

impl Expert {
    pub fn new(behaviour: Behaviour, style: Style, rng: &mut Rng) -> Expert {
        let tilt = rng.range(0.0, style.max_tilt_deg.max(0.0)).to_radians();
        let axis = rng.range(0.0, 2.0 * std::f64::consts::PI);
        let yaw = if style.max_tilt_deg > 0.0 {
            rng.range(-0.3, 0.3)
        } else {
            0.0
        };
        let r = [tilt * axis.cos(), tilt * axis.sin(), yaw];
        Expert {
            transit_turn: r,
            behaviour,
            phase: 0,
            phase_steps: 0,
            steps: 0,
            style,
            z_travel: Z_TRAVEL + rng.range(-0.02, 0.03),
            goal: object_and_goal(behaviour).map_or(0.0, |(_, g)| g),
            pressed: false,
            hub_passed: false,
        }
    }

    pub fn behaviour(&self) -> Behaviour {
        self.behaviour
    }

    /// The tool orientation in transit at `tcp`: the full turn away from the
    /// robot's base, fading to straight down close to it (where a tilted
    /// tool would need the shoulder past its limit).
    fn transit_rot(&self, tcp: &[f64; 3]) -> Mat3 {
        let r = (tcp[0] - BASE_XY[0]).hypot(tcp[1] - BASE_XY[1]);
        let f = ((r - TILT_FADE[0]) / (TILT_FADE[1] - TILT_FADE[0])).clamp(0.0, 1.0);
        control::mat_mul(
            &control::rot_exp(&control::scale(&self.transit_turn, f)),
            &DOWN,
        )
    }

    /// The next action, or `None` when the script has finished (or timed
    /// out after [`MAX_BEHAVIOUR_STEPS`]).
    pub fn act(&mut self, env: &CalvinEnv, rng: &mut Rng) -> Option<[f64; 7]> {
        let phases = script(self.behaviour);
        if self.steps >= MAX_BEHAVIOUR_STEPS {
            return None;
        }
        loop {
            let phase = *phases.get(self.phase)?;
            match self.plan(phase, env) {
                Plan::Done => {
                    self.phase += 1;
                    self.phase_steps = 0;
                }
                Plan::Go {
                    target,
                    closed,
                    speed,
                    noisy,
                } => {
                    self.steps += 1;
                    self.phase_steps += 1;
                    let in_transit = phases[..=self.phase]
                        .iter()
                        .all(|p| matches!(p, Phase::Lift | Phase::Above | Phase::Grip(_)));
                    let rot = if in_transit {
                        self.transit_rot(&env.tcp().pos)
                    } else {
                        DOWN
                    };
                    return Some(self.action_towards(env, target, rot, closed, speed, noisy, rng));
                }
            }
        }
    }

    fn plan(&mut self, phase: Phase, env: &CalvinEnv) -> Plan {
        let s = env.state();
        let tcp = [s[TCP_POS], s[TCP_POS + 1], s[TCP_POS + 2]];
        let b = self.behaviour;
        let grasp = grasp_point(b, &s);
        let closed_now = matches!(b, Behaviour::ButtonOn | Behaviour::ButtonOff);
        let reached = |p: [f64; 3], tol: f64| control::norm(&control::sub(&p, &tcp)) < tol;
        let upright = control::norm(&control::rot_error(&DOWN, &env.tcp().rot)) < 0.06
            || self.phase_steps > 60;
        let fast = self.style.speed;
        match phase {
            Phase::Lift => {
                let target = [tcp[0], tcp[1], self.z_travel];
                if tcp[2] >= self.z_travel - 0.03 || self.phase_steps > 90 {
                    Plan::Done
                } else {
                    // Keep the grip as it is while lifting off something.
                    let closed = env.state()[GRIPPER_WIDTH] < 0.06;
                    Plan::go(target, closed, fast, false)
                }
            }
            Phase::Grip(close) => {
                let width = s[GRIPPER_WIDTH];
                let settled = self.phase_steps >= 8
                    && if close {
                        self.phase_steps >= 12
                    } else {
                        width > 0.08
                    };
                if settled || self.phase_steps > 45 {
                    Plan::Done
                } else {
                    Plan::go(env.reference().pos, close, fast, false)
                }
            }
            Phase::Above => {
                let target = [grasp[0], grasp[1], self.z_travel];
                if reached(target, 0.02) {
                    Plan::Done
                } else {
                    let via = if self.hub_passed {
                        target
                    } else {
                        route(&tcp, &target, self.z_travel)
                    };
                    if via != target && reached(via, 0.04) {
                        self.hub_passed = true;
                    }
                    Plan::go(via, closed_now, fast, true)
                }
            }
            Phase::Descend | Phase::Press if !upright => {
                // Turn the tool back to straight down before going near anything.
                Plan::go(env.reference().pos, closed_now, fast, false)
            }
            Phase::Descend => {
                if reached(grasp, 0.006) || self.phase_steps > 120 {
                    Plan::Done
                } else {
                    let speed = if tcp[2] - grasp[2] > 0.05 { fast } else { 0.25 };
                    Plan::go(grasp, false, speed, false)
                }
            }
            Phase::Slide => {
                let (obj, goal) = object_and_goal(b).unwrap_or((DOOR, 0.0));
                let target = slide_point(b, self.goal);
                let there = (s[obj] - goal).abs() < 0.006;
                if there || self.phase_steps > 240 {
                    Plan::Done
                } else {
                    Plan::go(target, true, 0.35, false)
                }
            }
            Phase::Press => {
                if s[BUTTON] > BUTTON_PRESS + 0.002 {
                    self.pressed = true;
                }
                if self.pressed || self.phase_steps > 150 {
                    Plan::Done
                } else if !reached([grasp[0], grasp[1], tcp[2]], 0.006) && tcp[2] > 0.68 {
                    Plan::go([grasp[0], grasp[1], BUTTON_ABOVE_Z], true, 0.35, false)
                } else {
                    Plan::go([grasp[0], grasp[1], 0.60], true, 0.15, false)
                }
            }
            Phase::Retreat => {
                let target = [tcp[0], tcp[1], self.z_travel];
                if tcp[2] >= self.z_travel - 0.04 || self.phase_steps > 90 {
                    Plan::Done
                } else {
                    Plan::go(target, closed_now, fast, false)
                }
            }
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn action_towards(
        &self,
        env: &CalvinEnv,
        target: [f64; 3],
        rot: Mat3,
        closed: bool,
        speed: f64,
        noisy: bool,
        rng: &mut Rng,
    ) -> [f64; 7] {
        let noise = if noisy { self.style.noise } else { 0.0 };
        control::relative_action(&env.reference(), target, rot, closed, speed, noise, rng)
    }
}

enum Plan {
    Done,
    Go {
        target: [f64; 3],
        closed: bool,
        speed: f64,
        noisy: bool,
    },
}

impl Plan {
    fn go(target: [f64; 3], closed: bool, speed: f64, noisy: bool) -> Plan {
        Plan::Go {
            target,
            closed,
            speed,
            noisy,
        }
    }
}

/// Records an episode while behaviours run; keeps the labeler in step.
pub struct Recorder {
    pub episode: Episode,
    labeler: Labeler,
}

impl Recorder {
    pub fn new(env: &CalvinEnv) -> Recorder {
        let s = env.state();
        Recorder {
            labeler: Labeler::new(&s),
            episode: Episode {
                states: vec![s],
                actions: Vec::new(),
                labels: vec![0],
                segments: Vec::new(),
            },
        }
    }

    /// Steps the env with `a` and records the result; returns the event.
    pub fn step(&mut self, env: &mut CalvinEnv, a: [f64; 7]) -> Result<Option<Label>, SimError> {
        env.step(&a)?;
        let s = env.state();
        let ev = self.labeler.update(&s);
        self.episode.actions.push(a);
        self.episode.states.push(s);
        self.episode.labels.push(self.labeler.current_set());
        Ok(ev)
    }

    /// Runs one behaviour to its end and records it as a segment.
    pub fn run(
        &mut self,
        env: &mut CalvinEnv,
        behaviour: Behaviour,
        style: Style,
        rng: &mut Rng,
    ) -> Result<Segment, SimError> {
        let start = self.episode.states.len() - 1;
        let start_state = env.state();
        let mut expert = Expert::new(behaviour, style, rng);
        let mut events = Vec::new();
        while let Some(a) = expert.act(env, rng) {
            if let Some(ev) = self.step(env, a)? {
                events.push(ev);
            }
        }
        let end = self.episode.states.len() - 1;
        let seg = Segment {
            behaviour,
            start,
            end,
            success: behaviour.succeeded(&start_state, &env.state(), &events),
        };
        self.episode.segments.push(seg.clone());
        Ok(seg)
    }
}

/// Picks the next behaviour among those feasible from `state`: with
/// probability 1/2 the least attempted so far (ties at random), otherwise
/// uniformly. `None` if none is feasible.
pub fn pick_behaviour(state: &[f64], tally: &Tally, rng: &mut Rng) -> Option<Behaviour> {
    let feasible: Vec<Behaviour> = Behaviour::ALL
        .into_iter()
        .filter(|b| b.feasible(state))
        .collect();
    if feasible.is_empty() {
        return None;
    }
    if rng.coin() {
        let least = feasible
            .iter()
            .map(|&b| tally.attempts[b as usize])
            .min()
            .unwrap_or(0);
        let pool: Vec<Behaviour> = feasible
            .into_iter()
            .filter(|&b| tally.attempts[b as usize] == least)
            .collect();
        Some(pool[rng.below(pool.len())])
    } else {
        Some(feasible[rng.below(feasible.len())])
    }
}

/// A play episode: a random reset, then `behaviours` random feasible
/// behaviours chained. Adds every behaviour to `tally`.
pub fn play_episode(
    env: &mut CalvinEnv,
    rng: &mut Rng,
    behaviours: usize,
    style: Style,
    tally: &mut Tally,
) -> Result<Episode, SimError> {
    random_reachable_init(env, rng)?;
    let mut rec = Recorder::new(env);
    for _ in 0..behaviours {
        let Some(b) = pick_behaviour(&env.state(), tally, rng) else {
            break;
        };
        let seg = rec.run(env, b, style, rng)?;
        tally.add(&seg);
    }
    Ok(rec.episode)
}

/// Draws random initial states until one resets the env (a handful of
/// tries); the env is left reset to the returned state.
pub fn random_reachable_init(env: &mut CalvinEnv, rng: &mut Rng) -> Result<InitState, SimError> {
    let mut last = None;
    for _ in 0..10 {
        let init = InitState::random(rng);
        match env.reset(&init) {
            Ok(()) => return Ok(init),
            Err(e) => last = Some(e),
        }
    }
    Err(last.unwrap_or_else(|| super::scene::sim_err("no reachable initial state")))
}
