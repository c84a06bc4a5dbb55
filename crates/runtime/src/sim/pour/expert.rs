//! The scripted expert of ur5e-pour: grab, pour left, pour right, pour both
//! and place back as closed-loop phase scripts with human-like variation
//! (speeds, carrying heights, paths, pour angles, hold times, and sometimes
//! tilting early, before the box is near the bowl), and play episodes that
//! chain them the way the paper's demonstrations do: pick the box up, pour
//! into one bowl or both, put it back.
//!
//! The expert drives the controller's reference pose through
//! [`control::relative_action`] (privileged: it reads the reference and the
//! box's yaw, which the state vector does not hold) and checks progress on
//! the measured state.
//!
//! Invariants:
//! - Every action is inside [-1, 1]^7 (noise included).
//! - A behaviour ends after at most [`MAX_BEHAVIOUR_STEPS`] control steps.
//! - Success is judged from the state sequence and the [`Labeler`]'s events
//!   ([`Behaviour::succeeded`]).

use super::dataset::{Episode, Segment, Tally};
use super::env::{InitState, PourEnv, Rng};
use super::labels::{
    BOWLS, BOX_HALF, BOX_HOME, BOX_POS, BOX_TILT, GRIPPER_WIDTH, Label, Labeler, TABLE_Z, TCP_POS,
};
pub use super::tasks::Behaviour;
use crate::sim::calvin::control::{self, Mat3};
use crate::sim::calvin::env::DOWN;
use crate::sim::calvin::scene::{SimError, sim_err};

/// The longest a behaviour may run (control steps; 20 s).
pub const MAX_BEHAVIOUR_STEPS: usize = 600;

/// One step of a script.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Phase {
    /// Open the gripper.
    Open,
    /// Travel above the box's grasp point.
    AboveBox,
    /// Go down to the grasp point.
    Descend,
    /// Close the gripper and wait.
    Close,
    /// Rise to the carrying height.
    Lift,
    /// Carry the box beside bowl `k` (0 left, 1 right), upright.
    Carry(usize),
    /// Tilt the box toward bowl `k`.
    Tilt(usize),
    /// Hold the pour.
    Hold(usize),
    /// Turn the box upright again.
    Untilt,
    /// Carry the box above its rest pose.
    CarryHome,
    /// Lower it onto the table.
    Lower,
    /// Let go.
    Release,
    /// Rise clear of the box.
    Retreat,
}

/// Knobs of the expert's play style.
#[derive(Clone, Copy, Debug)]
pub struct Style {
    /// Noise on the position actions in transit (standard deviation).
    pub noise: f64,
    /// The probability that a pour starts tilting before the box is near
    /// the bowl (the demonstrations `angle.spec` must steer away from).
    pub early_tilt: f64,
    /// DART (Laskey et al., "DART: Noise Injection for Robust Imitation
    /// Learning", CoRL 2017): the standard deviation of Gaussian noise added
    /// to the position part of the *executed* action at every step, while the
    /// expert's own action is what is recorded; the demonstrations then visit
    /// states off the expert's path and show how it gets back (0: off).
    pub dart: f64,
}

impl Default for Style {
    fn default() -> Style {
        Style {
            noise: 0.1,
            early_tilt: 0.35,
            dart: 0.0,
        }
    }
}

/// A running behaviour with this attempt's random draws.
pub struct Expert {
    behaviour: Behaviour,
    script: Vec<Phase>,
    phase: usize,
    phase_steps: usize,
    steps: usize,
    style: Style,
    speed: f64,
    z_travel: f64,
    z_carry: f64,
    grasp_depth: f64,
    /// The pour point's offset from the nominal one (m) and the pour angle.
    pour_offset: [f64; 2],
    pour_deg: f64,
    hold_steps: usize,
    /// The lateral offset of the via point of each carry (m).
    via_dy: f64,
    via_passed: bool,
    /// Tilt early, from this far from the pour point (m), or not at all.
    early_from: Option<f64>,
    /// The tool's yaw at the grasp (rad), kept while the box is held.
    yaw: f64,
}

/// The pour point of the TCP for bowl `k`: above the bowl, a little toward
/// the box's side, so that the spout of the tilted box is over the bowl.
pub fn pour_point(k: usize, z: f64) -> [f64; 3] {
    let side = if k == 0 { 1.0 } else { -1.0 };
    [BOWLS[k][0] + side * 0.025, BOWLS[k][1], z]
}

/// The TCP's nominal carrying height (m).
pub const Z_CARRY: f64 = 0.90;

fn yaw_rot(yaw: f64) -> Mat3 {
    control::mat_mul(&control::rot_exp(&[0.0, 0.0, yaw]), &DOWN)
}

/// The tool orientation that tilts the box by `deg` toward bowl `k`
/// (about the table's y axis), from the grasp orientation.
fn tilted(k: usize, deg: f64, yaw: f64) -> Mat3 {
    let sign = if k == 0 { -1.0 } else { 1.0 };
    control::mat_mul(
        &control::rot_exp(&[0.0, sign * deg.to_radians(), 0.0]),
        &yaw_rot(yaw),
    )
}

impl Expert {
    pub fn new(behaviour: Behaviour, style: Style, rng: &mut Rng) -> Expert {
        use Phase::*;
        let script = match behaviour {
            Behaviour::Grab => vec![Open, AboveBox, Descend, Close, Lift],
            Behaviour::PourLeft => vec![Carry(0), Tilt(0), Hold(0), Untilt],
            Behaviour::PourRight => vec![Carry(1), Tilt(1), Hold(1), Untilt],
            Behaviour::PourBoth => {
                let (a, b) = if rng.coin() { (0, 1) } else { (1, 0) };
                vec![
                    Carry(a),
                    Tilt(a),
                    Hold(a),
                    Untilt,
                    Carry(b),
                    Tilt(b),
                    Hold(b),
                    Untilt,
                ]
            }
            Behaviour::PlaceBack => vec![CarryHome, Lower, Release, Retreat],
        };
        Expert {
            behaviour,
            script,
            phase: 0,
            phase_steps: 0,
            steps: 0,
            style,
            speed: rng.range(0.45, 0.8),
            z_travel: rng.range(0.90, 0.95),
            z_carry: Z_CARRY + rng.range(-0.02, 0.04),
            grasp_depth: rng.range(0.04, 0.05),
            pour_offset: [rng.range(-0.015, 0.015), rng.range(-0.03, 0.03)],
            pour_deg: rng.range(80.0, 105.0),
            hold_steps: 12 + rng.below(20),
            via_dy: rng.range(-0.15, 0.15),
            via_passed: false,
            early_from: (rng.unit() < style.early_tilt).then(|| rng.range(0.10, 0.22)),
            yaw: 0.0,
        }
    }

    pub fn behaviour(&self) -> Behaviour {
        self.behaviour
    }

    /// The next action, or `None` when the script has finished (or after
    /// [`MAX_BEHAVIOUR_STEPS`]).
    pub fn act(&mut self, env: &PourEnv, rng: &mut Rng) -> Option<[f64; 7]> {
        if self.steps >= MAX_BEHAVIOUR_STEPS {
            return None;
        }
        loop {
            let phase = *self.script.get(self.phase)?;
            match self.plan(phase, env) {
                None => {
                    self.phase += 1;
                    self.phase_steps = 0;
                    self.via_passed = false;
                }
                Some(g) => {
                    self.steps += 1;
                    self.phase_steps += 1;
                    let noise = if g.noisy { self.style.noise } else { 0.0 };
                    return Some(control::relative_action(
                        &env.reference(),
                        g.pos,
                        g.rot,
                        g.closed,
                        g.speed,
                        noise,
                        rng,
                    ));
                }
            }
        }
    }

    /// Toward `to` through the attempt's via point (offset sideways from
    /// the middle of the path), once it is passed straight to `to`.
    fn via(&mut self, tcp: &[f64; 3], to: [f64; 3]) -> [f64; 3] {
        let d = (to[0] - tcp[0]).hypot(to[1] - tcp[1]);
        if self.via_passed || d < 0.12 {
            return to;
        }
        let v = [
            (tcp[0] + to[0]) / 2.0,
            (tcp[1] + to[1]) / 2.0 + self.via_dy,
            to[2],
        ];
        if control::norm(&control::sub(&v, tcp)) < 0.05 {
            self.via_passed = true;
            return to;
        }
        v
    }

    fn plan(&mut self, phase: Phase, env: &PourEnv) -> Option<Goal> {
        let s = env.state();
        let tcp = [s[TCP_POS], s[TCP_POS + 1], s[TCP_POS + 2]];
        let bx = [s[BOX_POS], s[BOX_POS + 1], s[BOX_POS + 2]];
        let reached = |p: [f64; 3], tol: f64| control::norm(&control::sub(&p, &tcp)) < tol;
        let n = self.phase_steps;
        let fast = self.speed;
        let held = yaw_rot(self.yaw);
        match phase {
            Phase::Open => {
                if (n >= 8 && s[GRIPPER_WIDTH] > 0.075) || n > 40 {
                    return None;
                }
                Some(Goal::new(env.reference().pos, held, false, fast))
            }
            Phase::AboveBox => {
                self.yaw = env.box_yaw();
                let target = [bx[0], bx[1], self.z_travel];
                if reached(target, 0.015) || n > 240 {
                    return None;
                }
                Some(Goal::new(target, yaw_rot(self.yaw), false, fast).noisy())
            }
            Phase::Descend => {
                let target = [bx[0], bx[1], bx[2] + BOX_HALF[2] - self.grasp_depth];
                if reached(target, 0.005) || n > 150 {
                    return None;
                }
                let speed = if tcp[2] - target[2] > 0.05 {
                    fast
                } else {
                    0.25
                };
                Some(Goal::new(target, yaw_rot(self.yaw), false, speed))
            }
            Phase::Close => {
                if n >= 15 {
                    return None;
                }
                Some(Goal::new(env.reference().pos, held, true, fast))
            }
            Phase::Lift => {
                let target = [tcp[0], tcp[1], self.z_carry];
                if tcp[2] > self.z_carry - 0.02 || n > 120 {
                    return None;
                }
                Some(Goal::new(target, held, true, 0.5 * fast))
            }
            Phase::Carry(k) => {
                let p = pour_point(k, self.z_carry);
                let p = [p[0] + self.pour_offset[0], p[1] + self.pour_offset[1], p[2]];
                if reached(p, 0.015) || n > 300 {
                    return None;
                }
                let d = control::norm(&control::sub(&p, &tcp));
                let rot = match self.early_from {
                    Some(from) if d < from => {
                        tilted(k, 0.6 * self.pour_deg * (1.0 - d / from), self.yaw)
                    }
                    _ => held,
                };
                let to = self.via(&tcp, p);
                Some(Goal::new(to, rot, true, fast).noisy())
            }
            Phase::Tilt(k) => {
                if s[BOX_TILT] > self.pour_deg - 15.0 || n > 90 {
                    return None;
                }
                Some(Goal::new(
                    env.reference().pos,
                    tilted(k, self.pour_deg, self.yaw),
                    true,
                    fast,
                ))
            }
            Phase::Hold(k) => {
                if n >= self.hold_steps {
                    return None;
                }
                Some(Goal::new(
                    env.reference().pos,
                    tilted(k, self.pour_deg, self.yaw),
                    true,
                    fast,
                ))
            }
            Phase::Untilt => {
                if (s[BOX_TILT] < 10.0
                    && control::norm(&control::rot_error(&held, &env.tcp().rot)) < 0.08)
                    || n > 120
                {
                    return None;
                }
                Some(Goal::new(env.reference().pos, held, true, fast))
            }
            Phase::CarryHome => {
                let target = [BOX_HOME[0], BOX_HOME[1], self.z_carry];
                let off = [tcp[0] - bx[0], tcp[1] - bx[1]];
                let target = [target[0] + off[0], target[1] + off[1], target[2]];
                if reached(target, 0.012) || n > 300 {
                    return None;
                }
                let to = self.via(&tcp, target);
                Some(Goal::new(to, held, true, fast).noisy())
            }
            Phase::Lower => {
                let gap = bx[2] - BOX_HALF[2] - TABLE_Z;
                if gap < 0.004 || n > 150 {
                    return None;
                }
                let target = [tcp[0], tcp[1], tcp[2] - gap];
                let speed = if gap > 0.04 { 0.5 * fast } else { 0.15 };
                Some(Goal::new(target, held, true, speed))
            }
            Phase::Release => {
                if (n >= 8 && s[GRIPPER_WIDTH] > 0.075) || n > 40 {
                    return None;
                }
                Some(Goal::new(env.reference().pos, held, false, fast))
            }
            Phase::Retreat => {
                let target = [tcp[0], tcp[1], self.z_travel];
                if tcp[2] > self.z_travel - 0.02 || n > 120 {
                    return None;
                }
                Some(Goal::new(target, held, false, fast))
            }
        }
    }
}

/// Where the expert drives the reference this step.
struct Goal {
    pos: [f64; 3],
    rot: Mat3,
    closed: bool,
    speed: f64,
    noisy: bool,
}

impl Goal {
    fn new(pos: [f64; 3], rot: Mat3, closed: bool, speed: f64) -> Goal {
        Goal {
            pos,
            rot,
            closed,
            speed,
            noisy: false,
        }
    }

    fn noisy(self) -> Goal {
        Goal {
            noisy: true,
            ..self
        }
    }
}

/// Records an episode while behaviours run; keeps the labeler in step.
pub struct Recorder {
    pub episode: Episode,
    labeler: Labeler,
}

impl Recorder {
    pub fn new(env: &PourEnv) -> Recorder {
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
    pub fn step(&mut self, env: &mut PourEnv, a: [f64; 7]) -> Result<Option<Label>, SimError> {
        self.step_executing(env, a, a)
    }

    /// Steps the env with `executed` but records `recorded` (DART: the
    /// expert's action, not the perturbed one that ran).
    pub fn step_executing(
        &mut self,
        env: &mut PourEnv,
        executed: [f64; 7],
        recorded: [f64; 7],
    ) -> Result<Option<Label>, SimError> {
        env.step(&executed)?;
        let s = env.state();
        let ev = self.labeler.update(&s);
        self.episode.actions.push(recorded);
        self.episode.states.push(s);
        self.episode.labels.push(self.labeler.current_set());
        Ok(ev)
    }

    /// Runs one behaviour to its end and records it as a segment.
    pub fn run(
        &mut self,
        env: &mut PourEnv,
        behaviour: Behaviour,
        style: Style,
        rng: &mut Rng,
    ) -> Result<Segment, SimError> {
        let start = self.episode.states.len() - 1;
        let start_state = env.state();
        let mut expert = Expert::new(behaviour, style, rng);
        let mut events = Vec::new();
        while let Some(a) = expert.act(env, rng) {
            let mut executed = a;
            if style.dart > 0.0 {
                for x in &mut executed[..3] {
                    *x = (*x + style.dart * rng.normal()).clamp(-1.0, 1.0);
                }
            }
            if let Some(ev) = self.step_executing(env, executed, a)? {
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

/// The next behaviour of a demonstration after `last` (none yet: grab):
/// after grab, a pour (left, right or both, uniformly); after a pour,
/// another pour with probability `again`, else place back; after place
/// back, grab again. `None` when it is not feasible from `state`.
pub fn next_behaviour(
    last: Option<Behaviour>,
    state: &[f64],
    again: f64,
    rng: &mut Rng,
) -> Option<Behaviour> {
    const POURS: [Behaviour; 3] = [
        Behaviour::PourLeft,
        Behaviour::PourRight,
        Behaviour::PourBoth,
    ];
    let b = match last {
        None | Some(Behaviour::PlaceBack) => Behaviour::Grab,
        Some(Behaviour::Grab) => POURS[rng.below(3)],
        Some(_) if rng.unit() < again => POURS[rng.below(3)],
        Some(_) => Behaviour::PlaceBack,
    };
    b.feasible(state).then_some(b)
}

/// A play episode: a random reset, then up to `behaviours` behaviours
/// chained by [`next_behaviour`] (a demonstration, grab → pour(s) → place
/// back, is 3–4 of them); stops early when the next one is not feasible (a
/// failed grab). Adds every behaviour to `tally`.
pub fn play_episode(
    env: &mut PourEnv,
    rng: &mut Rng,
    behaviours: usize,
    style: Style,
    tally: &mut Tally,
) -> Result<Episode, SimError> {
    random_reachable_init(env, rng)?;
    let mut rec = Recorder::new(env);
    let mut last = None;
    for _ in 0..behaviours {
        let Some(b) = next_behaviour(last, &env.state(), 0.25, rng) else {
            break;
        };
        let seg = rec.run(env, b, style, rng)?;
        tally.add(&seg);
        last = Some(b);
    }
    Ok(rec.episode)
}

/// Draws random initial states until one resets the env (a handful of
/// tries); the env is left reset to the returned state.
pub fn random_reachable_init(env: &mut PourEnv, rng: &mut Rng) -> Result<InitState, SimError> {
    let mut last = None;
    for _ in 0..10 {
        let init = InitState::random(rng);
        match env.reset(&init) {
            Ok(()) => return Ok(init),
            Err(e) => last = Some(e),
        }
    }
    Err(last.unwrap_or_else(|| sim_err("no reachable initial state")))
}
