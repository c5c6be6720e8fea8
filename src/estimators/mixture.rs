//! GAE's two equal views as weights: a (γλ)^l-weighted sum of TD residuals, and a
//! λ-weighted average of k-step estimators (Schulman et al. 2016, eqs. 14–16).
//!
//! On a stretch with n residuals left, the paper's average (1−λ) Σ_k λ^{k−1} Â^(k) is finite:
//! the estimators for k ≥ n all equal Â^(n), so Â^(n) takes the whole tail weight λ^{n−1} and
//! the n weights still sum to one.

use super::kstep::k_step;

/// The weights (γλ)^l on δ_{t+l} for l = 0 … n−1 (0^0 = 1: δ_t always counts fully).
///
/// They are ∂Â_t/∂δ_{t+l} of [`super::gae`] within one episode; computed by repeated
/// products so every caller gets the same bits.
pub fn residual_weights(gamma: f64, lambda: f64, n: usize) -> Vec<f64> {
    let decay = gamma * lambda;
    std::iter::successors(Some(1.0), |w| Some(w * decay))
        .take(n)
        .collect()
}

/// The weights on Â^(1) … Â^(n): (1−λ)λ^{k−1} for k < n and the tail λ^{n−1} for k = n.
pub fn k_step_weights(lambda: f64, n: usize) -> Vec<f64> {
    let mut out = Vec::with_capacity(n);
    let mut lk = 1.0; // λ^{k−1}, by repeated products so every caller gets the same bits
    for k in 1..=n {
        out.push(if k < n { (1.0 - lambda) * lk } else { lk });
        lk *= lambda;
    }
    out
}

/// Â_t as the weighted average Σ_k w_k Â^(k) of the k-step estimators
/// Â^(k) = Σ_{l<k} γ^l δ_{t+l}, with the weights of [`k_step_weights`] over the residuals
/// `deltas` = δ_t … δ_{t+n−1} left in the episode.
pub fn average_of_k_step(deltas: &[f64], gamma: f64, lambda: f64) -> f64 {
    k_step_weights(lambda, deltas.len())
        .iter()
        .enumerate()
        .map(|(i, w)| w * k_step(deltas, gamma, i + 1))
        .sum()
}

/// Σ_{l≥0} (γλ)^l = 1/(1−γλ): the effective horizon of GAE in steps, `None` when γλ ≥ 1
/// (the sum diverges).
pub fn effective_horizon(gamma: f64, lambda: f64) -> Option<f64> {
    let d = gamma * lambda;
    (d < 1.0).then(|| 1.0 / (1.0 - d))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weights_sum_to_one_with_the_tail() {
        for &(l, n) in &[(0.0, 1), (0.0, 5), (0.5, 7), (0.95, 30), (1.0, 4)] {
            let w = k_step_weights(l, n);
            let s: f64 = w.iter().sum();
            assert!((s - 1.0).abs() < 1e-12, "λ={l} n={n}: sum {s}");
            assert_eq!(w.len(), n);
        }
        // λ = 1: all the weight sits on the longest estimator (Monte Carlo plus bootstrap).
        assert_eq!(k_step_weights(1.0, 4), [0.0, 0.0, 0.0, 1.0]);
        // λ = 0: all of it on Â^(1) = δ_t.
        assert_eq!(k_step_weights(0.0, 3), [1.0, 0.0, 0.0]);
    }

    #[test]
    fn residual_weights_are_the_powers_of_gamma_lambda() {
        for (l, w) in residual_weights(0.99, 0.95, 50).iter().enumerate() {
            let exact = (0.99f64 * 0.95).powi(l as i32);
            assert!((w - exact).abs() < 1e-12, "l={l}: {w} vs {exact}");
        }
        assert_eq!(residual_weights(0.9, 0.0, 3), [1.0, 0.0, 0.0]);
        assert_eq!(effective_horizon(1.0, 1.0), None);
        assert_eq!(effective_horizon(0.5, 1.0), Some(2.0));
    }

    #[test]
    fn the_average_of_k_step_estimators_is_the_residual_sum() {
        let deltas = [0.3, -1.2, 2.0, 0.7, -0.4];
        for (g, l) in [(0.99, 0.95), (0.9, 0.0), (0.5, 1.0), (1.0, 0.3)] {
            let sum: f64 = residual_weights(g, l, deltas.len())
                .iter()
                .zip(&deltas)
                .map(|(w, d)| w * d)
                .sum();
            let avg = average_of_k_step(&deltas, g, l);
            assert!((avg - sum).abs() < 1e-12, "γ={g} λ={l}: {avg} vs {sum}");
        }
    }
}
