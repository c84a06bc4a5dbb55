//! The safety robustness of a predicted trajectory along the automaton
//! (DESIGN.md, "STL robustness"): the low-level guidance signal.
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

/// Robustness of one constraint (index into `low_level.constraints`) on a state,
/// and its gradient with respect to the state.
fn constraint_robustness(a: &Artifact, c: usize, s: &[f64], sem: Semantics) -> (f64, Vec<f64>) {
    let cubes = &a.low_level.constraints[c];
    let dim = s.len();
    if cubes.is_empty() {
        return (f64::NEG_INFINITY, vec![0.0; dim]);
    }
    let margins: Vec<(f64, Vec<f64>)> = a.atoms.iter().map(|at| at.margin.grad(s)).collect();
    let mut cube_vals = Vec::with_capacity(cubes.len());
    let mut cube_grads = Vec::with_capacity(cubes.len());
    for &[care, value] in cubes {
        let mut lits: Vec<f64> = Vec::new();
        let mut lit_grads: Vec<Vec<f64>> = Vec::new();
        for (j, (m, g)) in margins.iter().enumerate() {
            if care >> j & 1 == 0 {
                continue;
            }
            let sign = if value >> j & 1 == 1 { 1.0 } else { -1.0 };
            lits.push(sign * m);
            lit_grads.push(g.iter().map(|x| sign * x).collect());
        }
        if lits.is_empty() {
            cube_vals.push(f64::INFINITY);
            cube_grads.push(vec![0.0; dim]);
            continue;
        }
        let (v, w) = extreme(&lits, true, sem);
        let mut g = vec![0.0; dim];
        for (wi, lg) in w.iter().zip(&lit_grads) {
            for (gi, x) in g.iter_mut().zip(lg) {
                *gi += wi * x;
            }
        }
        cube_vals.push(v);
        cube_grads.push(g);
    }
    let (v, w) = extreme(&cube_vals, false, sem);
    let mut g = vec![0.0; dim];
    for (wi, cg) in w.iter().zip(&cube_grads) {
        for (gi, x) in g.iter_mut().zip(cg) {
            *gi += wi * x;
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
    pub fn safety_robustness(
        &self,
        q0: u32,
        h: usize,
        traj: &[Vec<f64>],
        sem: Semantics,
    ) -> (f64, Vec<Vec<f64>>) {
        let mut q = q0;
        let mut vals = Vec::with_capacity(traj.len());
        let mut grads = Vec::with_capacity(traj.len());
        for s in traj {
            let c = self.low_level.allowed[q as usize][h] as usize;
            let (v, g) = constraint_robustness(self, c, s, sem);
            vals.push(v);
            grads.push(g);
            let lo = self.low_bits(s);
            q = if self.admits(c, lo) {
                self.step(q, h, lo)
            } else {
                self.automaton.delta_hi[q as usize][h]
            };
        }
        let (v, w) = extreme(&vals, true, sem);
        let grad = grads
            .into_iter()
            .zip(w)
            .map(|(g, wi)| g.into_iter().map(|x| x * wi).collect())
            .collect();
        (v, grad)
    }
}

/// The hinged guidance objective `min(ρ − ε, 0)`: zero for chunks already safe
/// by margin ε.
pub fn hinge(rho: f64, epsilon: f64) -> f64 {
    (rho - epsilon).min(0.0)
}
