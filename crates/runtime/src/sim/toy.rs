//! Toy Squares (the paper's §5.1, after DynaGuide's toy domain): a 2-D point
//! agent in [−1, 1]² among four coloured squares, with two unsafe discs for
//! the rich spec, and scripted single-target demonstrations.
//!
//! State: the position (x, y) (`pos`, state indices 0 and 1 of
//! `specs/toy-squares/env.json`). Action: a velocity in [−1, 1]², moving the
//! agent by [`STEP`] × action per step (clipped to the map). Labels, in the
//! env's order: at_green, at_red, at_yellow, at_blue, each true while the
//! agent is inside that square (squares do not overlap, so at most one holds).
//!
//! Demonstrations reach one random target square from a random start (a
//! third start inside another square, so that leaving a square is in the
//! data), along a quadratic Bézier curve with a random bend and a random
//! speed, with small action noise: the resulting unconditioned policy is
//! multimodal (which square, which way round). Training uses play data:
//! demonstrations chained end to start ([`play`]).

use hint2_contract::rng::Rng;

pub const ID: &str = "toy-squares";
pub const LABELS: [&str; 4] = ["at_green", "at_red", "at_yellow", "at_blue"];
/// Square centres, in label order.
pub const CENTRES: [[f64; 2]; 4] = [[-0.6, 0.6], [0.6, 0.6], [-0.6, -0.6], [0.6, -0.6]];
/// Half the side of a square.
pub const HALF: f64 = 0.15;
/// Distance moved per step by a unit action.
pub const STEP: f64 = 0.05;
/// The unsafe discs (centre, radius) of the rich spec (`specs/toy-squares/rich.spec`).
pub const DISCS: [([f64; 2], f64); 2] = [([0.0, 0.55], 0.15), ([0.0, -0.55], 0.15)];
/// Colours for plots (RGB), in label order.
pub const COLOURS: [[u8; 3]; 4] = [[46, 160, 67], [214, 39, 40], [230, 190, 20], [31, 119, 220]];

/// The square the point is in, if any.
pub fn square_at(p: [f64; 2]) -> Option<usize> {
    CENTRES
        .iter()
        .position(|c| (p[0] - c[0]).abs() <= HALF && (p[1] - c[1]).abs() <= HALF)
}

/// The label set (bit i = label i) at a position.
pub fn labels_at(p: [f64; 2]) -> u64 {
    square_at(p).map_or(0, |i| 1 << i)
}

/// Depth outside the unsafe discs (negative inside one).
pub fn disc_margin(p: [f64; 2]) -> f64 {
    DISCS
        .iter()
        .map(|(c, r)| ((p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2)).sqrt() - r)
        .fold(f64::INFINITY, f64::min)
}

/// The environment.
#[derive(Clone, Debug)]
pub struct ToySquares {
    pub pos: [f64; 2],
}

impl ToySquares {
    /// A random start outside the squares and the unsafe discs.
    pub fn reset(rng: &mut Rng) -> ToySquares {
        loop {
            let p = [rng.range(-0.95, 0.95), rng.range(-0.95, 0.95)];
            if square_at(p).is_none() && disc_margin(p) > 0.05 {
                return ToySquares { pos: p };
            }
        }
    }

    pub fn at(pos: [f64; 2]) -> ToySquares {
        ToySquares { pos }
    }

    pub fn step(&mut self, a: [f64; 2]) {
        for i in 0..2 {
            let v = a[i].clamp(-1.0, 1.0);
            self.pos[i] = (self.pos[i] + STEP * v).clamp(-1.0, 1.0);
        }
    }

    pub fn labels(&self) -> u64 {
        labels_at(self.pos)
    }

    pub fn state(&self) -> Vec<f64> {
        self.pos.to_vec()
    }
}

/// One scripted demonstration: states s₀ … s_T and actions a₀ … a_{T−1}.
#[derive(Clone, Debug)]
pub struct Demo {
    pub states: Vec<[f64; 2]>,
    pub actions: Vec<[f64; 2]>,
    pub target: usize,
}

/// A demonstration from a random start (a third of them inside a square) to
/// a random other square.
pub fn demo(rng: &mut Rng) -> Demo {
    let start = demo_start(rng);
    demo_from(rng, start)
}

/// A demonstration's start: a third inside a random square, the rest
/// anywhere else in the map [−1, 1]² (walls and corners included, so that
/// the policy knows its way back from wherever a chunk may leave it).
pub fn demo_start(rng: &mut Rng) -> [f64; 2] {
    let start_in = if rng.unit() < 1.0 / 3.0 {
        Some(rng.below(4))
    } else {
        None
    };
    match start_in {
        Some(i) => [
            CENTRES[i][0] + rng.range(-HALF, HALF) * 0.9,
            CENTRES[i][1] + rng.range(-HALF, HALF) * 0.9,
        ],
        None => loop {
            let p = [rng.range(-1.0, 1.0), rng.range(-1.0, 1.0)];
            if square_at(p).is_none() {
                break p;
            }
        },
    }
}

/// Play data: `n` demonstrations chained, each starting where the previous
/// one ended (inside its target), so that leaving a square and heading to
/// another is in the data, as in play datasets (CALVIN's).
pub fn play(rng: &mut Rng, n: usize) -> Vec<Demo> {
    let mut out: Vec<Demo> = Vec::with_capacity(n);
    for _ in 0..n {
        let d = match out.last() {
            Some(prev) => demo_from(rng, *prev.states.last().expect("a state")),
            None => demo(rng),
        };
        out.push(d);
    }
    out
}

/// Play with perturbations, for the world models' data: `n` demonstrations
/// chained as in [`play`], each preceded with probability ½ by a wander of
/// 4–24 steps in a random direction, so that chunks that miss or leave a
/// square, or run into a wall, are in the data with what followed them.
/// Returns one joined episode.
pub fn play_perturbed(rng: &mut Rng, n: usize) -> Demo {
    let mut states = vec![demo_start(rng)];
    let mut actions = Vec::new();
    let mut target = 0;
    for _ in 0..n {
        let here = *states.last().expect("a state");
        let mut env = ToySquares::at(here);
        if rng.coin() {
            let angle = rng.range(0.0, std::f64::consts::TAU);
            let speed = rng.range(0.5, 1.0);
            for _ in 0..4 + rng.below(21) {
                let a = [
                    (speed * angle.cos() + 0.1 * rng.normal()).clamp(-1.0, 1.0),
                    (speed * angle.sin() + 0.1 * rng.normal()).clamp(-1.0, 1.0),
                ];
                env.step(a);
                actions.push(a);
                states.push(env.pos);
            }
        }
        let d = demo_from(rng, env.pos);
        states.extend_from_slice(&d.states[1..]);
        actions.extend_from_slice(&d.actions);
        target = d.target;
    }
    Demo {
        states,
        actions,
        target,
    }
}

/// A demonstration from `start` to a random square other than the one it is in.
pub fn demo_from(rng: &mut Rng, start: [f64; 2]) -> Demo {
    let start_in = square_at(start);
    let target = loop {
        let t = rng.below(4);
        if Some(t) != start_in {
            break t;
        }
    };
    let goal = [
        CENTRES[target][0] + rng.range(-0.08, 0.08),
        CENTRES[target][1] + rng.range(-0.08, 0.08),
    ];
    // A quadratic Bézier with a random bend perpendicular to the chord; the
    // control point stays inside the map, so the curve does (convex hull).
    let d = [goal[0] - start[0], goal[1] - start[1]];
    let bend = rng.range(-0.15, 0.15);
    let ctrl = [
        ((start[0] + goal[0]) / 2.0 - bend * d[1]).clamp(-0.95, 0.95),
        ((start[1] + goal[1]) / 2.0 + bend * d[0]).clamp(-0.95, 0.95),
    ];
    let curve = |u: f64| -> [f64; 2] {
        let v = 1.0 - u;
        [
            v * v * start[0] + 2.0 * u * v * ctrl[0] + u * u * goal[0],
            v * v * start[1] + 2.0 * u * v * ctrl[1] + u * u * goal[1],
        ]
    };
    let speed = rng.range(0.6, 1.0) * STEP;
    let mut env = ToySquares::at(start);
    let mut states = vec![start];
    let mut actions = Vec::new();
    let mut u = 0.0;
    let dist = |a: [f64; 2], b: [f64; 2]| ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
    for _ in 0..200 {
        // Advance along the curve by about one step's length.
        let mut next = u;
        while next < 1.0 && dist(curve(next), env.pos) < speed {
            next = (next + 0.002).min(1.0);
        }
        u = next;
        let aim = curve(u);
        let mut a = [(aim[0] - env.pos[0]) / STEP, (aim[1] - env.pos[1]) / STEP];
        let norm = (a[0] * a[0] + a[1] * a[1]).sqrt();
        let cap = speed / STEP;
        if norm > cap {
            a = [a[0] * cap / norm, a[1] * cap / norm];
        }
        let a = [
            (a[0] + 0.05 * rng.normal()).clamp(-1.0, 1.0),
            (a[1] + 0.05 * rng.normal()).clamp(-1.0, 1.0),
        ];
        env.step(a);
        actions.push(a);
        states.push(env.pos);
        if square_at(env.pos) == Some(target) && dist(env.pos, goal) < 0.06 {
            break;
        }
    }
    Demo {
        states,
        actions,
        target,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn demonstrations_end_in_their_target() {
        let mut rng = Rng::new(1);
        let mut targets = [0usize; 4];
        for _ in 0..500 {
            let d = demo(&mut rng);
            assert_eq!(d.states.len(), d.actions.len() + 1);
            let last = *d.states.last().unwrap();
            assert_eq!(square_at(last), Some(d.target), "ends in the target");
            assert!(d.actions.len() < 120, "{} steps", d.actions.len());
            // Replaying the actions reproduces the states.
            let mut env = ToySquares::at(d.states[0]);
            for (a, s) in d.actions.iter().zip(&d.states[1..]) {
                env.step(*a);
                assert_eq!(env.pos, *s);
            }
            targets[d.target] += 1;
        }
        assert!(targets.iter().all(|&n| n > 80), "{targets:?}");
        let p = play(&mut rng, 5);
        for w in p.windows(2) {
            assert_eq!(
                w[0].states.last(),
                w[1].states.first(),
                "chained end to start"
            );
            assert_ne!(square_at(w[1].states[0]), Some(w[1].target));
        }
    }

    #[test]
    fn labels_follow_the_squares() {
        assert_eq!(labels_at([0.6, -0.6]), 0b1000);
        assert_eq!(labels_at([-0.6, 0.6]), 0b0001);
        assert_eq!(labels_at([0.0, 0.0]), 0);
        assert!(disc_margin([0.0, 0.55]) < 0.0 && disc_margin([0.6, 0.6]) > 0.0);
    }
}
