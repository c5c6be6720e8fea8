//! The k-step advantage estimator Â^(k) = Σ_{l<k} γ^l δ_{t+l}.

/// Â_t^(k) from the TD residuals `deltas[0..]` = δ_t, δ_{t+1}, …, for discount γ.
///
/// If fewer than k residuals remain (the episode ends first), all of them are summed: past a
/// termination every further residual is zero.
pub fn k_step(deltas: &[f64], gamma: f64, k: usize) -> f64 {
    let mut sum = 0.0;
    let mut w = 1.0;
    for d in deltas.iter().take(k) {
        sum += w * d;
        w *= gamma;
    }
    sum
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn k_step_telescopes_into_rewards_and_one_bootstrap() {
        // Â^(2) = −V(s_0) + r_0 + γ r_1 + γ² V(s_2).
        let (g, r, v) = (0.9, [1.0, 2.0, 3.0], [0.5, -0.5, 2.0, 1.0]);
        let deltas: Vec<f64> = (0..3).map(|t| r[t] + g * v[t + 1] - v[t]).collect();
        let expect = -v[0] + r[0] + g * r[1] + g * g * v[2];
        assert!((k_step(&deltas, g, 2) - expect).abs() < 1e-14);
        assert_eq!(k_step(&deltas, g, 1), deltas[0]);
        assert_eq!(k_step(&deltas, g, 10), k_step(&deltas, g, 3));
    }
}
