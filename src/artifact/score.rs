//! The high-level score of Proposition 1: from per-label probabilities ℓ_k
//! predicted for the next N distinct label segments, the distribution α_k of
//! automaton states after k segments and the expected cumulative potential
//! J = Σ_k vᵀ α_k.
//!
//! P_k(σ) = Π_{a ∈ σ} ℓ_k(a) · Π_{a ∉ σ} (1 − ℓ_k(a)) over σ ∈ Σ_M, normalized
//! over Σ_M (labels drawn independently and conditioned on feasibility);
//! M_k(q, q') = Σ_{σ : δ_hi(q, σ) = q'} P_k(σ); α_k = M_k α_{k−1}, α_0 = e_q.
//! Exact when the spec is stutter-invariant relative to the env (Definition 1).
//!
//! Cost: O(N · |Σ_M| · (|AP_hi| + |Q|)).

use super::Artifact;

impl Artifact {
    /// P(σ_h) for every h, from independent label probabilities `ell`
    /// (`ell[i]` for label i), normalized over Σ_M. If every feasible set has
    /// probability 0, the distribution is uniform.
    pub fn sigma_probabilities(&self, ell: &[f64]) -> Vec<f64> {
        let mut p: Vec<f64> = self
            .sigma_m
            .iter()
            .map(|set| {
                (0..self.labels.len()).fold(1.0, |acc, i| {
                    let l = ell.get(i).copied().unwrap_or(0.0).clamp(0.0, 1.0);
                    if set.contains(&(i as u32)) {
                        acc * l
                    } else {
                        acc * (1.0 - l)
                    }
                })
            })
            .collect();
        let z: f64 = p.iter().sum();
        if z > 0.0 {
            p.iter_mut().for_each(|x| *x /= z);
        } else {
            let u = 1.0 / p.len() as f64;
            p.iter_mut().for_each(|x| *x = u);
        }
        p
    }

    /// α_1 … α_N from state `q0` and the segment predictions `ells[k]`.
    pub fn alphas(&self, q0: u32, ells: &[Vec<f64>]) -> Vec<Vec<f64>> {
        let n = self.num_states();
        let mut alpha = vec![0.0; n];
        alpha[q0 as usize] = 1.0;
        let mut out = Vec::with_capacity(ells.len());
        for ell in ells {
            let p = self.sigma_probabilities(ell);
            let mut next = vec![0.0; n];
            for (q, &aq) in alpha.iter().enumerate() {
                if aq == 0.0 {
                    continue;
                }
                for (h, &ph) in p.iter().enumerate() {
                    next[self.automaton.delta_hi[q][h] as usize] += aq * ph;
                }
            }
            alpha = next;
            out.push(alpha.clone());
        }
        out
    }

    /// J = Σ_k vᵀ α_k.
    pub fn score(&self, q0: u32, ells: &[Vec<f64>]) -> f64 {
        self.alphas(q0, ells)
            .iter()
            .map(|a| {
                a.iter()
                    .zip(&self.potentials)
                    .map(|(x, v)| x * v)
                    .sum::<f64>()
            })
            .sum()
    }
}
