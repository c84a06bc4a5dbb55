//! Controller for calvin-ur5e: CALVIN's 7-D relative actions to joint targets
//! of the UR5e's position servos, through damped-least-squares IK on the TCP
//! site, plus the small rotation and matrix helpers it needs.
//!
//! Action convention (docs/calvin.md): `a = [dx, dy, dz, rx, ry, rz, g]`, each
//! in [-1, 1] (clipped). The position part moves the controller's reference
//! TCP position by `0.02 * a[0..3]` metres in the desk frame; the orientation
//! part rotates the reference orientation by the rotation vector (axis-angle)
//! `0.05 * a[3..6]` radians, expressed in the desk frame and applied on the
//! left (`R ← exp([0.05·r]×) R`); `g >= 0` opens the gripper, `g < 0` closes it.
//!
//! Invariants:
//! - The reference pose never leaves the workspace box [`WORKSPACE`] and stays
//!   within [`MAX_LEAD`] metres / [`MAX_LEAD_ROT`] radians of the measured TCP
//!   (so a blocked arm does not wind up).
//! - Joint targets always lie inside [`ARM_LIMITS`] and the model's ranges.
//! - Matrices are 3×3 row-major `[f64; 9]`, as MuJoCo stores `site_xmat`.

use std::sync::Arc;

use mujoco_rs::prelude::*;

use super::scene::{Robot, Scene};

/// Metres per unit of the position action.
pub const POS_SCALE: f64 = 0.02;
/// Radians per unit of the orientation action.
pub const ROT_SCALE: f64 = 0.05;
/// How far the reference position may lead the measured TCP (m).
pub const MAX_LEAD: f64 = 0.08;
/// How far the reference orientation may lead the measured TCP (rad).
pub const MAX_LEAD_ROT: f64 = 0.3;
/// The TCP workspace box in the desk frame: [min, max] per axis (m).
pub const WORKSPACE: [[f64; 2]; 3] = [[-0.55, 0.55], [-0.35, 0.55], [0.45, 1.10]];

/// The controller's joint limits (rad), inside the model's: they keep the arm
/// in one IK branch (shoulder left of the base, elbow up, wrist above the
/// tool), so that the arm never flips between configurations mid-task.
pub const ARM_LIMITS: [[f64; 2]; 6] = [
    [-4.7, 0.4],
    [-2.8, -0.5],
    [0.3, 3.0],
    [-3.9, -0.3],
    [-2.7, -0.45],
    [-6.2, 6.2],
];

/// 3×3 row-major rotation matrix.
pub type Mat3 = [f64; 9];

pub const IDENTITY: Mat3 = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];

pub fn mat_mul(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut c = [0.0; 9];
    for i in 0..3 {
        for j in 0..3 {
            c[3 * i + j] = (0..3).map(|k| a[3 * i + k] * b[3 * k + j]).sum();
        }
    }
    c
}

pub fn transpose(a: &Mat3) -> Mat3 {
    [a[0], a[3], a[6], a[1], a[4], a[7], a[2], a[5], a[8]]
}

pub fn norm(v: &[f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

pub fn sub(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

pub fn add(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

pub fn scale(a: &[f64; 3], s: f64) -> [f64; 3] {
    [a[0] * s, a[1] * s, a[2] * s]
}

/// exp: rotation vector → rotation matrix (Rodrigues).
pub fn rot_exp(r: &[f64; 3]) -> Mat3 {
    let th = norm(r);
    if th < 1e-12 {
        return IDENTITY;
    }
    let k = scale(r, 1.0 / th);
    let (s, c) = th.sin_cos();
    let v = 1.0 - c;
    [
        c + k[0] * k[0] * v,
        k[0] * k[1] * v - k[2] * s,
        k[0] * k[2] * v + k[1] * s,
        k[1] * k[0] * v + k[2] * s,
        c + k[1] * k[1] * v,
        k[1] * k[2] * v - k[0] * s,
        k[2] * k[0] * v - k[1] * s,
        k[2] * k[1] * v + k[0] * s,
        c + k[2] * k[2] * v,
    ]
}

/// log: rotation matrix → rotation vector (angle in [0, π]).
pub fn rot_log(m: &Mat3) -> [f64; 3] {
    let cos = ((m[0] + m[4] + m[8] - 1.0) / 2.0).clamp(-1.0, 1.0);
    let th = cos.acos();
    let w = [m[7] - m[5], m[2] - m[6], m[3] - m[1]];
    if th < 1e-9 {
        return scale(&w, 0.5);
    }
    if std::f64::consts::PI - th < 1e-6 {
        // Near π: the axis from the diagonal of (R + I) / 2.
        let d = [m[0], m[4], m[8]];
        let i = (0..3).max_by(|&a, &b| d[a].total_cmp(&d[b])).unwrap_or(0);
        let mut k = [0.0; 3];
        k[i] = ((d[i] + 1.0) / 2.0).max(0.0).sqrt();
        for j in 0..3 {
            if j != i && k[i] > 1e-12 {
                k[j] = (m[3 * i + j] + m[3 * j + i]) / (4.0 * k[i]);
            }
        }
        let n = norm(&k).max(1e-12);
        return scale(&k, th / n);
    }
    scale(&w, th / (2.0 * th.sin()))
}

/// The rotation vector taking `from` to `to` in the world frame
/// (`to = exp(r) · from`).
pub fn rot_error(to: &Mat3, from: &Mat3) -> [f64; 3] {
    rot_log(&mat_mul(to, &transpose(from)))
}

/// Solves `A x = b` for a small dense symmetric positive definite `A` (n×n,
/// row-major) by Cholesky; `None` if `A` is not positive definite.
fn solve_spd(a: &mut [f64], b: &mut [f64], n: usize) -> Option<()> {
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            d -= a[j * n + k] * a[j * n + k];
        }
        if d <= 0.0 || !d.is_finite() {
            return None;
        }
        let d = d.sqrt();
        a[j * n + j] = d;
        for i in j + 1..n {
            let mut s = a[i * n + j];
            for k in 0..j {
                s -= a[i * n + k] * a[j * n + k];
            }
            a[i * n + j] = s / d;
        }
    }
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= a[i * n + k] * b[k];
        }
        b[i] = s / a[i * n + i];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= a[k * n + i] * b[k];
        }
        b[i] = s / a[i * n + i];
    }
    Some(())
}

/// A TCP pose: position (desk frame, m) and orientation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    pub pos: [f64; 3],
    pub rot: Mat3,
}

/// Result of an IK solve.
#[derive(Clone, Copy, Debug)]
pub struct IkResult {
    pub q: [f64; 6],
    pub pos_err: f64,
    pub rot_err: f64,
    pub iterations: usize,
}

/// Damped-least-squares IK on the TCP site, on its own scratch `MjData` so
/// that solving never disturbs the simulation.
pub struct Ik {
    robot: Robot,
    scratch: MjData<Arc<MjModel>>,
    /// Damping λ² of the least-squares step.
    pub damping: f64,
    /// Largest joint change per iteration (rad).
    pub max_step: f64,
    /// Joint limits used: [`ARM_LIMITS`] intersected with the model's ranges.
    limits: [(f64, f64); 6],
}

/// Weight of a radian of orientation error against a metre of position error.
const ROT_WEIGHT: f64 = 0.3;

impl Ik {
    pub fn new(scene: &Scene) -> Ik {
        Ik::for_robot(&scene.model, scene.ids.robot())
    }

    /// The solver for `robot` in any scene's `model` (calvin-ur5e's,
    /// ur5e-pour's).
    pub fn for_robot(model: &Arc<MjModel>, robot: Robot) -> Ik {
        let mut limits = [(0.0, 0.0); 6];
        for (k, l) in limits.iter_mut().enumerate() {
            let [lo, hi] = robot.arm_range[k];
            *l = (lo.max(ARM_LIMITS[k][0]), hi.min(ARM_LIMITS[k][1]));
        }
        Ik {
            limits,
            robot,
            scratch: MjData::new(model.clone()),
            damping: 1e-4,
            max_step: 0.2,
        }
    }

    /// The TCP pose for arm joints `q` (forward kinematics).
    pub fn fk(&mut self, q: &[f64; 6]) -> Pose {
        let ids = &self.robot;
        for (k, &qk) in q.iter().enumerate() {
            self.scratch.qpos_mut()[ids.arm_qpos[k]] = qk;
        }
        self.scratch.kinematics();
        Pose {
            pos: self.scratch.site_xpos()[ids.tcp_site],
            rot: self.scratch.site_xmat()[ids.tcp_site],
        }
    }

    /// The joint limits the solver keeps to (lower, upper).
    pub fn limits(&self) -> [(f64, f64); 6] {
        self.limits
    }

    /// Iterates DLS steps from `q0` towards `target` (at most `iters`), keeps
    /// the joints inside [`Ik::limits`] and returns the best configuration
    /// found.
    pub fn solve(&mut self, target: &Pose, q0: &[f64; 6], iters: usize) -> IkResult {
        let mut q = *q0;
        for (k, qk) in q.iter_mut().enumerate() {
            *qk = qk.clamp(self.limits[k].0, self.limits[k].1);
        }
        let mut best = IkResult {
            q,
            pos_err: f64::INFINITY,
            rot_err: f64::INFINITY,
            iterations: 0,
        };
        let nv = self.scratch.model().ffi().nv as usize;
        for it in 0..=iters {
            let pose = self.fk(&q);
            let ep = sub(&target.pos, &pose.pos);
            let er = rot_error(&target.rot, &pose.rot);
            let (pe, re) = (norm(&ep), norm(&er));
            if pe + ROT_WEIGHT * re < best.pos_err + ROT_WEIGHT * best.rot_err {
                best = IkResult {
                    q,
                    pos_err: pe,
                    rot_err: re,
                    iterations: it,
                };
            }
            if it == iters || (pe < 1e-5 && re < 1e-4) {
                break;
            }
            self.scratch.com_pos();
            let ids = &self.robot;
            let (jp, jr) = self.scratch.jac_site(true, true, ids.tcp_site);
            // J: 6×6 over the arm's dofs; rows 0..3 position, 3..6 weighted rotation.
            let mut j = [0.0; 36];
            for c in 0..6 {
                let dof = ids.arm_dof[c];
                for r in 0..3 {
                    j[r * 6 + c] = jp[r * nv + dof];
                    j[(r + 3) * 6 + c] = ROT_WEIGHT * jr[r * nv + dof];
                }
            }
            let e = [
                ep[0],
                ep[1],
                ep[2],
                ROT_WEIGHT * er[0],
                ROT_WEIGHT * er[1],
                ROT_WEIGHT * er[2],
            ];
            // Δq = Jᵀ (J Jᵀ + λ² I)⁻¹ e
            let mut a = [0.0; 36];
            for r in 0..6 {
                for c in 0..6 {
                    a[r * 6 + c] = (0..6).map(|k| j[r * 6 + k] * j[c * 6 + k]).sum::<f64>();
                }
                a[r * 6 + r] += self.damping;
            }
            let mut y = e;
            if solve_spd(&mut a, &mut y, 6).is_none() {
                break;
            }
            let mut dq = [0.0; 6];
            for (c, d) in dq.iter_mut().enumerate() {
                *d = (0..6).map(|r| j[r * 6 + c] * y[r]).sum();
            }
            let big = dq.iter().fold(0.0f64, |m, d| m.max(d.abs()));
            let s = if big > self.max_step {
                self.max_step / big
            } else {
                1.0
            };
            for k in 0..6 {
                let (lo, hi) = self.limits[k];
                q[k] = (q[k] + s * dq[k]).clamp(lo, hi);
            }
        }
        best
    }
}

/// Clamps a position into [`WORKSPACE`].
pub fn clamp_workspace(p: &[f64; 3]) -> [f64; 3] {
    let mut out = *p;
    for k in 0..3 {
        out[k] = out[k].clamp(WORKSPACE[k][0], WORKSPACE[k][1]);
    }
    out
}

/// Moves the reference pose by one action and keeps it near the measured pose
/// and inside the workspace.
pub fn advance_reference(reference: &Pose, measured: &Pose, action: &[f64; 7]) -> Pose {
    let dp = [
        POS_SCALE * action[0],
        POS_SCALE * action[1],
        POS_SCALE * action[2],
    ];
    let mut pos = add(&reference.pos, &dp);
    let lead = sub(&pos, &measured.pos);
    let l = norm(&lead);
    if l > MAX_LEAD {
        pos = add(&measured.pos, &scale(&lead, MAX_LEAD / l));
    }
    let pos = clamp_workspace(&pos);
    let dr = [
        ROT_SCALE * action[3],
        ROT_SCALE * action[4],
        ROT_SCALE * action[5],
    ];
    let mut rot = mat_mul(&rot_exp(&dr), &reference.rot);
    let lead = rot_error(&rot, &measured.rot);
    let l = norm(&lead);
    if l > MAX_LEAD_ROT {
        rot = mat_mul(&rot_exp(&scale(&lead, MAX_LEAD_ROT / l)), &measured.rot);
    }
    Pose { pos, rot }
}

/// The action that moves the controller's `reference` toward `target`
/// (position) and `rot` at most `speed` (a fraction of the largest position
/// action) per step, turning at most one unit of rotation action; `noise`
/// is the standard deviation of Gaussian noise added to the position part.
/// The scripted experts of every scene drive the arm through this.
pub fn relative_action(
    reference: &Pose,
    target: [f64; 3],
    rot: Mat3,
    closed: bool,
    speed: f64,
    noise: f64,
    rng: &mut hint2_contract::rng::Rng,
) -> [f64; 7] {
    let e = sub(&target, &reference.pos);
    let mut dp = scale(&e, 1.0 / POS_SCALE);
    let n = norm(&dp);
    if n > speed {
        dp = scale(&dp, speed / n);
    }
    if noise > 0.0 {
        for d in &mut dp {
            *d += noise * rng.normal();
        }
    }
    let er = rot_error(&rot, &reference.rot);
    let mut dr = scale(&er, 1.0 / ROT_SCALE);
    let n = norm(&dr);
    if n > 1.0 {
        dr = scale(&dr, 1.0 / n);
    }
    let c = |x: f64| x.clamp(-1.0, 1.0);
    [
        c(dp[0]),
        c(dp[1]),
        c(dp[2]),
        c(dr[0]),
        c(dr[1]),
        c(dr[2]),
        if closed { -1.0 } else { 1.0 },
    ]
}

/// Clips an action into [-1, 1]; `Err` names the first non-finite entry.
pub fn clip_action(a: &[f64]) -> Result<[f64; 7], String> {
    if a.len() != 7 {
        return Err(format!("an action has 7 entries, found {}", a.len()));
    }
    let mut out = [0.0; 7];
    for (k, &x) in a.iter().enumerate() {
        if !x.is_finite() {
            return Err(format!("action[{k}] is not a finite number ({x})"));
        }
        out[k] = x.clamp(-1.0, 1.0);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exp_and_log_are_inverse() {
        for r in [
            [0.1, -0.2, 0.3],
            [0.0, 0.0, 1e-10],
            [3.0, 0.1, -0.2],
            [0.0, std::f64::consts::PI - 1e-9, 0.0],
        ] {
            let back = rot_log(&rot_exp(&r));
            let m1 = rot_exp(&r);
            let m2 = rot_exp(&back);
            for k in 0..9 {
                assert!((m1[k] - m2[k]).abs() < 1e-6, "{r:?} -> {back:?}");
            }
        }
    }

    #[test]
    fn cholesky_solves() {
        let mut a = [4.0, 1.0, 1.0, 3.0];
        let mut b = [1.0, 2.0];
        solve_spd(&mut a, &mut b, 2).unwrap();
        assert!((4.0 * b[0] + b[1] - 1.0).abs() < 1e-12);
        assert!((b[0] + 3.0 * b[1] - 2.0).abs() < 1e-12);
    }
}
