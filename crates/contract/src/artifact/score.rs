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
    pub fn alphas<R: AsRef<[f64]>>(&self, q0: u32, ells: &[R]) -> Vec<Vec<f64>> {
        let n = self.num_states();
        let mut alpha = vec![0.0; n];
        alpha[q0 as usize] = 1.0;
        let mut out = Vec::with_capacity(ells.len());
        for ell in ells {
            let p = self.sigma_probabilities(ell.as_ref());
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

    /// J = Σ_k vᵀ α_k. `ells[k][i]` is ℓ_k(label i); a row may be a `Vec`
    /// or a slice borrowed from a caller's buffer.
    pub fn score<R: AsRef<[f64]>>(&self, q0: u32, ells: &[R]) -> f64 {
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

    /// J and its gradient with respect to every ℓ_k(i) (reverse mode through
    /// the normalization of P_k, the transition matrices and the potentials).
    /// With b_N = v and b_k = v + M_{k+1}ᵀ b_{k+1}: ∂J/∂P_k(σ_h) =
    /// Σ_q α_{k−1}(q) · b_k(δ_hi(q, h)), then through P = u/Σu and the
    /// product u_h = Π_i (ℓ_i or 1 − ℓ_i).
    pub fn score_grad<R: AsRef<[f64]>>(&self, q0: u32, ells: &[R]) -> (f64, Vec<Vec<f64>>) {
        let l = self.labels.len();
        let mut flat = vec![0.0; ells.len() * l];
        let j = self.score_grad_into(q0, ells, &mut flat);
        let grads = if l == 0 {
            vec![Vec::new(); ells.len()]
        } else {
            flat.chunks(l).map(<[f64]>::to_vec).collect()
        };
        (j, grads)
    }

    /// [`Self::score_grad`] writing the gradient into `grad` (row-major
    /// `[N][L]`, overwritten; its length must be `ells.len()` · |AP_hi|):
    /// no allocation per candidate for callers that own the output buffer
    /// (the Python package writes straight into a numpy array).
    ///
    /// # Panics
    /// If `grad` has another length.
    pub fn score_grad_into<R: AsRef<[f64]>>(&self, q0: u32, ells: &[R], grad: &mut [f64]) -> f64 {
        let n = self.num_states();
        let l = self.labels.len();
        let big_n = ells.len();
        // Forward, keeping α_{k−1}, u_k and P_k.
        let mut alpha = vec![0.0; n];
        alpha[q0 as usize] = 1.0;
        let mut alphas_prev = Vec::with_capacity(big_n);
        let mut us = Vec::with_capacity(big_n);
        let mut ps = Vec::with_capacity(big_n);
        let mut j = 0.0;
        for ell in ells {
            let ell = ell.as_ref();
            let e: Vec<f64> = (0..l)
                .map(|i| ell.get(i).copied().unwrap_or(0.0).clamp(0.0, 1.0))
                .collect();
            let u: Vec<f64> = self
                .sigma_m
                .iter()
                .map(|set| {
                    (0..l).fold(1.0, |acc, i| {
                        acc * if set.contains(&(i as u32)) {
                            e[i]
                        } else {
                            1.0 - e[i]
                        }
                    })
                })
                .collect();
            let p = self.sigma_probabilities(&e);
            let mut next = vec![0.0; n];
            for (q, &aq) in alpha.iter().enumerate() {
                if aq != 0.0 {
                    for (h, &ph) in p.iter().enumerate() {
                        next[self.automaton.delta_hi[q][h] as usize] += aq * ph;
                    }
                }
            }
            alphas_prev.push(std::mem::replace(&mut alpha, next));
            j += alpha
                .iter()
                .zip(&self.potentials)
                .map(|(x, v)| x * v)
                .sum::<f64>();
            us.push((e, u));
            ps.push(p);
        }
        // Backward.
        assert_eq!(
            grad.len(),
            big_n * l,
            "score_grad_into: gradient buffer size"
        );
        grad.fill(0.0);
        let mut b = self.potentials.clone();
        for k in (0..big_n).rev() {
            let a_prev = &alphas_prev[k];
            let p = &ps[k];
            let (e, u) = &us[k];
            // ∂J/∂P_k(h)
            let gp: Vec<f64> = (0..self.sigma_m.len())
                .map(|h| {
                    (0..n)
                        .map(|q| a_prev[q] * b[self.automaton.delta_hi[q][h] as usize])
                        .sum()
                })
                .collect();
            let z: f64 = u.iter().sum();
            if z > 0.0 {
                let mean: f64 = gp.iter().zip(p).map(|(g, p)| g * p).sum();
                for (h, set) in self.sigma_m.iter().enumerate() {
                    let gu = (gp[h] - mean) / z;
                    for i in 0..l {
                        // ∂u_h/∂ℓ_i = ± Π_{j≠i} factor_j
                        let rest = (0..l).filter(|&jj| jj != i).fold(1.0, |acc, jj| {
                            acc * if set.contains(&(jj as u32)) {
                                e[jj]
                            } else {
                                1.0 - e[jj]
                            }
                        });
                        let sign = if set.contains(&(i as u32)) { 1.0 } else { -1.0 };
                        grad[k * l + i] += gu * sign * rest;
                    }
                }
            }
            // b_{k−1} = v + M_kᵀ b_k
            let mut nb = self.potentials.clone();
            for q in 0..n {
                nb[q] += (0..self.sigma_m.len())
                    .map(|h| p[h] * b[self.automaton.delta_hi[q][h] as usize])
                    .sum::<f64>();
            }
            b = nb;
        }
        j
    }
}
