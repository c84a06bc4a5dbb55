//! The safety robustness of a predicted trajectory along the automaton
//! (`docs/artifact.md`, "How the runtime uses it"): the low-level guidance
//! signal.
//!
//! From automaton state q₀, with the high-level label set σ_h held, the
//! automaton runs on the predicted states s₁ … s_H (`traj[k]` is the state after
//! k + 1 steps): q_{k+1} = δ(q_k, σ_h ∪ lo(s_{k+1})). At each step the robustness
//! of "lo(s_{k+1}) ∈ A(q_k, σ_h)" is the robustness of that constraint's
//! disjunction of cubes on s_{k+1} (max over cubes, min over literals, a literal
//! being ± an atom's margin); ρ is the minimum over steps. A step that breaks
//! its constraint is counted (negative robustness), and the run goes on as if
//! the low level had kept it, q_{k+1} = δ_hi(q_k, σ_h): otherwise the automaton
//! would fall into a dead state whose empty constraint (−∞) hides every later
//! violation and zeroes the gradient of the first. The gradient with
//! respect to each predicted state is reverse-mode, exact (subgradient) or
//! smooth (log-sum-exp), as in `stl::robustness`.

use super::Artifact;
use crate::stl::robustness::{Semantics, extreme};

/// Robustness of one constraint (index into `low_level.constraints`) on a
/// state, from the atoms' margins there (value and, when `want_grad`, the
/// gradient with respect to the state; otherwise the gradient is empty).
fn constraint_robustness(
    a: &Artifact,
    c: usize,
    margins: &[(f64, Vec<f64>)],
    dim: usize,
    sem: Semantics,
    want_grad: bool,
) -> (f64, Vec<f64>) {
    let cubes = &a.low_level.constraints[c];
    let gdim = if want_grad { dim } else { 0 };
    if cubes.is_empty() {
        return (f64::NEG_INFINITY, vec![0.0; gdim]);
    }
    let mut cube_vals = Vec::with_capacity(cubes.len());
    let mut cube_grads = Vec::with_capacity(if want_grad { cubes.len() } else { 0 });
    let mut lits: Vec<f64> = Vec::with_capacity(margins.len());
    let mut signs: Vec<(usize, f64)> = Vec::with_capacity(margins.len());
    for &[care, value] in cubes {
        lits.clear();
        signs.clear();
        for (j, (m, _)) in margins.iter().enumerate() {
            if care >> j & 1 == 0 {
                continue;
            }
            let sign = if value >> j & 1 == 1 { 1.0 } else { -1.0 };
            lits.push(sign * m);
            signs.push((j, sign));
        }
        if lits.is_empty() {
            cube_vals.push(f64::INFINITY);
            if want_grad {
                cube_grads.push(vec![0.0; dim]);
            }
            continue;
        }
        let (v, w) = extreme(&lits, true, sem);
        cube_vals.push(v);
        if want_grad {
            let mut g = vec![0.0; dim];
            for (wi, &(j, sign)) in w.iter().zip(&signs) {
                for (gi, x) in g.iter_mut().zip(&margins[j].1) {
                    *gi += wi * sign * x;
                }
            }
            cube_grads.push(g);
        }
    }
    let (v, w) = extreme(&cube_vals, false, sem);
    let mut g = vec![0.0; gdim];
    if want_grad {
        for (wi, cg) in w.iter().zip(&cube_grads) {
            for (gi, x) in g.iter_mut().zip(cg) {
                *gi += wi * x;
            }
        }
    }
    (v, g)
}

impl Artifact {
    /// Is the low-level valuation `lo` in constraint `c` (one of its cubes)?
    pub fn admits(&self, c: usize, lo: u64) -> bool {
        self.low_level.constraints[c]
            .iter()
            .any(|&[care, value]| lo & care == value & care)
    }

    /// ρ of the predicted trajectory from state `q0` with label set `h` held, and
    /// its gradient with respect to each predicted state (`grad[k]` for
    /// `traj[k]`). An empty trajectory has ρ = +∞.
    /// A state may be a `Vec` or a slice borrowed from a caller's buffer.
    pub fn safety_robustness<R: AsRef<[f64]>>(
        &self,
        q0: u32,
        h: usize,
        traj: &[R],
        sem: Semantics,
    ) -> (f64, Vec<Vec<f64>>) {
        self.safety_run(q0, h, traj, sem, true)
    }

    /// ρ alone, as [`Self::safety_robustness`] computes it (no gradient work).
    pub fn safety_value<R: AsRef<[f64]>>(
        &self,
        q0: u32,
        h: usize,
        traj: &[R],
        sem: Semantics,
    ) -> f64 {
        self.safety_run(q0, h, traj, sem, false).0
    }

    fn safety_run<R: AsRef<[f64]>>(
        &self,
        q0: u32,
        h: usize,
        traj: &[R],
        sem: Semantics,
        want_grad: bool,
    ) -> (f64, Vec<Vec<f64>>) {
        let mut q = q0;
        let mut vals = Vec::with_capacity(traj.len());
        let mut grads = Vec::with_capacity(traj.len());
        for s in traj {
            let s = s.as_ref();
            let c = self.low_level.allowed[q as usize][h] as usize;
            // Each atom's margin once per state: for the constraint's
            // robustness and for the valuation the automaton reads.
            let margins: Vec<(f64, Vec<f64>)> = self
                .atoms
                .iter()
                .map(|at| {
                    if want_grad {
                        at.margin.grad(s)
                    } else {
                        (at.margin.eval(s), Vec::new())
                    }
                })
                .collect();
            let (v, g) = constraint_robustness(self, c, &margins, s.len(), sem, want_grad);
            vals.push(v);
            grads.push(g);
            let lo =
                self.atoms
                    .iter()
                    .zip(&margins)
                    .enumerate()
                    .fold(0u64, |m, (j, (at, (x, _)))| {
                        let holds = if at.strict { *x > 0.0 } else { *x >= 0.0 };
                        if holds { m | 1 << j } else { m }
                    });
            q = if self.admits(c, lo) {
                self.step(q, h, lo)
            } else {
                self.automaton.delta_hi[q as usize][h]
            };
        }
        let (v, w) = extreme(&vals, true, sem);
        let grad = if want_grad {
            grads
                .into_iter()
                .zip(w)
                .map(|(g, wi)| g.into_iter().map(|x| x * wi).collect())
                .collect()
        } else {
            Vec::new()
        };
        (v, grad)
    }
}

/// The hinged guidance objective `min(ρ − ε, 0)`: zero for chunks already safe
/// by margin ε.
pub fn hinge(rho: f64, epsilon: f64) -> f64 {
    (rho - epsilon).min(0.0)
}
