//! A stochastic policy π(a|s) as a table of probabilities, optionally from softmax logits θ.

use crate::rng::Rng;
use rand::RngExt;

/// A table π(a|s): one distribution over actions per state.
///
/// Any table can be plugged in ([`Policy::from_table`]); [`Policy::softmax`] builds one from
/// logits θ(s,a), the usual parameterisation for policy-gradient experiments.
#[derive(Clone, Debug, PartialEq)]
pub struct Policy {
    n_states: usize,
    n_actions: usize,
    /// π(a|s) at `[s·A + a]`.
    probs: Vec<f64>,
}

impl Policy {
    /// A policy from π(a|s) at `[s·A + a]`. Panics unless each row is a distribution.
    pub fn from_table(n_states: usize, n_actions: usize, probs: Vec<f64>) -> Self {
        assert_eq!(probs.len(), n_states * n_actions, "π is S·A");
        for row in probs.chunks(n_actions) {
            let total: f64 = row.iter().sum();
            assert!(row.iter().all(|p| *p >= 0.0), "probabilities are ≥ 0");
            assert!((total - 1.0).abs() < 1e-9, "a row of π sums to {total}");
        }
        Policy {
            n_states,
            n_actions,
            probs,
        }
    }

    /// The same distribution `row` (A entries) in every one of `n_states` states.
    pub fn constant(n_states: usize, row: &[f64]) -> Self {
        let probs = (0..n_states).flat_map(|_| row.iter().copied()).collect();
        Policy::from_table(n_states, row.len(), probs)
    }

    /// The softmax policy π(a|s) = exp θ(s,a) / Σ_b exp θ(s,b), logits θ at `[s·A + a]`.
    pub fn softmax(n_states: usize, n_actions: usize, theta: &[f64]) -> Self {
        assert_eq!(theta.len(), n_states * n_actions, "θ is S·A");
        let mut probs = vec![0.0; theta.len()];
        for (out, logits) in probs.chunks_mut(n_actions).zip(theta.chunks(n_actions)) {
            // Shift by the row maximum so exp never overflows.
            let top = logits.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            for (o, l) in out.iter_mut().zip(logits) {
                *o = libm::exp(l - top);
            }
            let total: f64 = out.iter().sum();
            out.iter_mut().for_each(|o| *o /= total);
        }
        Policy::from_table(n_states, n_actions, probs)
    }

    /// ∂ log π(a|s) / ∂θ(s,b) for the softmax parameterisation: 1[a = b] − π(b|s).
    ///
    /// (Derivatives with respect to θ of other states are zero.)
    pub fn softmax_grad_log_prob(&self, s: usize, a: usize, b: usize) -> f64 {
        f64::from(u8::from(a == b)) - self.prob(s, b)
    }

    /// Number of states the table covers.
    pub fn n_states(&self) -> usize {
        self.n_states
    }

    /// Number of actions per state.
    pub fn n_actions(&self) -> usize {
        self.n_actions
    }

    /// π(a|s).
    pub fn prob(&self, s: usize, a: usize) -> f64 {
        self.probs[s * self.n_actions + a]
    }

    /// The whole table, π(a|s) at `[s·A + a]`.
    pub fn table(&self) -> &[f64] {
        &self.probs
    }

    /// Draws an action in state `s`.
    pub fn sample(&self, s: usize, rng: &mut Rng) -> usize {
        let u: f64 = rng.random();
        let row = &self.probs[s * self.n_actions..(s + 1) * self.n_actions];
        let mut cum = 0.0;
        for (a, p) in row.iter().enumerate() {
            cum += p;
            if u < cum {
                return a;
            }
        }
        // Rounding can leave the cumulative sum a hair below 1: take the last likely action.
        row.iter().rposition(|p| *p > 0.0).unwrap_or(0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn softmax_rows_match_the_closed_form() {
        let p = Policy::softmax(2, 2, &[0.0, 1.0, 3.0, -2.0]);
        let e = libm::exp(1.0);
        assert!((p.prob(0, 1) - e / (1.0 + e)).abs() < 1e-15);
        assert!((p.prob(1, 0) - 1.0 / (1.0 + libm::exp(-5.0))).abs() < 1e-15);
    }

    #[test]
    fn softmax_gradient_matches_finite_differences() {
        let theta = [0.3, -0.2, 1.1, 0.4, 0.0, -0.7];
        let p = Policy::softmax(2, 3, &theta);
        let h = 1e-6;
        for (s, a, b) in [(0, 0, 0), (0, 0, 2), (1, 2, 1), (1, 1, 1)] {
            let mut up = theta;
            up[s * 3 + b] += h;
            let mut down = theta;
            down[s * 3 + b] -= h;
            let fd = (libm::log(Policy::softmax(2, 3, &up).prob(s, a))
                - libm::log(Policy::softmax(2, 3, &down).prob(s, a)))
                / (2.0 * h);
            let g = p.softmax_grad_log_prob(s, a, b);
            assert!((fd - g).abs() < 1e-8, "({s},{a},{b}): {fd} vs {g}");
        }
    }

    #[test]
    fn sampled_actions_follow_the_table() {
        let p = Policy::constant(1, &[0.25, 0.75]);
        let mut rng = crate::rng::seeded(9);
        let n = 10_000;
        let right = (0..n).filter(|_| p.sample(0, &mut rng) == 1).count() as f64 / n as f64;
        let se = (0.25 * 0.75 / n as f64).sqrt();
        assert!((right - 0.75).abs() < 4.0 * se, "{right}");
    }
}
