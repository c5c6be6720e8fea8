//! Why γ and λ differ, measured on the policy gradient itself: the expected GAE(γ, λ)
//! gradient estimate under a critic with a given error, against the undiscounted ∇J.
//!
//! The chain is episodic, so the undiscounted objective J = E[Σ_t r_t] is well defined and is
//! the reference: every bias here is ‖E[ĝ] − ∇J‖ / ‖∇J‖ with ĝ = Σ_t Â_t ∇ log π(a_t|s_t)
//! summed over whole episodes, as the paper's estimator is. The critic is always "the value of
//! the γ in use, plus an error": V̂ = V^{π,γ} + error.

use super::exact::{PgProblem, expected_gradient, preference_theta};
use super::response::expected_gae;
use crate::mdp::{CriticError, Policy, solve_values};

/// The exact experiment: a fixed softmax policy on the chain and its undiscounted gradient.
#[derive(Clone, Debug)]
pub struct DiscountBias {
    problem: PgProblem,
    policy: Policy,
    visits: Vec<f64>,
    gradient: Vec<f64>,
    norm: f64,
}

impl DiscountBias {
    /// The chain started uniformly, under the policy that prefers "right" by logit `beta`.
    pub fn new(beta: f64) -> Self {
        let problem = PgProblem::chain();
        let theta = preference_theta(problem.mdp.n_states(), beta);
        let policy = problem.policy(&theta);
        let visits = problem
            .visitation(&policy, 1.0)
            .expect("episodes end under a policy that prefers right");
        let gradient = problem
            .exact_gradient(&theta, 1.0)
            .expect("episodes end under a policy that prefers right");
        let norm = norm(&gradient);
        DiscountBias {
            problem,
            policy,
            visits,
            gradient,
            norm,
        }
    }

    /// The problem (MDP and start distribution).
    pub fn problem(&self) -> &PgProblem {
        &self.problem
    }

    /// The policy π.
    pub fn policy(&self) -> &Policy {
        &self.policy
    }

    /// ∇J of the undiscounted objective.
    pub fn true_gradient(&self) -> &[f64] {
        &self.gradient
    }

    /// The critic V̂ = V^{π,γ} + `error`, per state (0 on the terminal state).
    pub fn critic(&self, gamma: f64, error: &CriticError) -> Vec<f64> {
        let v = solve_values(&self.problem.mdp, &self.policy, gamma)
            .expect("values exist for γ ≤ 1 on the episodic chain")
            .v;
        error.apply(&v, self.problem.mdp.terminal())
    }

    /// E[ĝ] for GAE(γ, λ) advantages with the critic V̂ = V^{π,γ} + `error`.
    pub fn expected_estimate(&self, gamma: f64, lambda: f64, error: &CriticError) -> Vec<f64> {
        let v_hat = self.critic(gamma, error);
        let psi = expected_gae(&self.problem.mdp, &self.policy, &v_hat, gamma, lambda)
            .expect("I − γλP is invertible on the episodic chain");
        expected_gradient(&self.policy, &self.visits, &psi)
    }

    /// ‖E[ĝ] − ∇J‖ / ‖∇J‖ for GAE(γ, λ) with the critic V̂ = V^{π,γ} + `error`.
    pub fn relative_bias(&self, gamma: f64, lambda: f64, error: &CriticError) -> f64 {
        let g = self.expected_estimate(gamma, lambda, error);
        let gap: Vec<f64> = g.iter().zip(&self.gradient).map(|(a, b)| a - b).collect();
        norm(&gap) / self.norm
    }
}

fn norm(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum::<f64>().sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mdp::ErrorKind;

    fn noise(size: f64) -> CriticError {
        CriticError::of_kind(ErrorKind::Noise, size, 1)
    }

    #[test]
    fn no_discount_and_a_perfect_critic_give_the_true_gradient() {
        let d = DiscountBias::new(0.4);
        for lambda in [0.0, 0.5, 1.0] {
            let b = d.relative_bias(1.0, lambda, &CriticError::NONE);
            assert!(b < 1e-9, "λ={lambda}: {b}");
        }
        // λ = 1 ignores the critic: the baseline drops out of the expectation.
        assert!(d.relative_bias(1.0, 1.0, &noise(2.0)) < 1e-9);
    }

    #[test]
    fn a_good_critic_makes_lambda_cheap_and_gamma_expensive() {
        let d = DiscountBias::new(0.4);
        let good = noise(0.3);
        let from_lambda = d.relative_bias(1.0, 0.9, &good);
        let from_gamma = d.relative_bias(0.9, 1.0, &good);
        println!("bias from λ = 0.9: {from_lambda:.4}; from γ = 0.9: {from_gamma:.4}");
        assert!(from_gamma > 5.0 * from_lambda);
        // The λ bias grows with the critic's error; the γ bias does not depend on it at λ = 1.
        assert!(d.relative_bias(1.0, 0.9, &noise(2.0)) > 3.0 * from_lambda);
        let g2 = d.relative_bias(0.9, 1.0, &noise(2.0));
        assert!((g2 - from_gamma).abs() < 1e-9);
    }

    #[test]
    fn expected_estimate_matches_a_monte_carlo_average() {
        // The sampled Σ_t Â_t ∇log π over whole episodes, averaged, approaches the exact mean.
        use crate::estimators::{StepEnd, gae};
        use crate::mdp::{Start, Trajectories, sample_into};
        let d = DiscountBias::new(0.4);
        let (gamma, lambda, err) = (0.9, 0.7, noise(1.0));
        let v_hat = d.critic(gamma, &err);
        let exact = d.expected_estimate(gamma, lambda, &err);
        let mdp = &d.problem().mdp;
        let na = mdp.n_actions();
        let n = 4000u64;
        let mut sum = vec![0.0; exact.len()];
        let mut sq = vec![0.0; exact.len()];
        let start = d.problem().start.clone();
        for i in 0..n {
            // Start states in turn: μ0 is uniform over the ten non-terminal states.
            let s0 = (i as usize) % 10;
            assert!(start[s0] > 0.0);
            let mut t = Trajectories::new();
            sample_into(&mut t, mdp, d.policy(), Start::State(s0), 5000, 8, (i, 1));
            let p = t.path(0);
            let values: Vec<f64> = p.states.iter().map(|s| v_hat[*s as usize]).collect();
            let mut ends = vec![StepEnd::Continues; values.len()];
            *ends.last_mut().unwrap() = StepEnd::Terminated;
            let adv = gae(p.rewards, &values, &ends, 0.0, gamma, lambda).advantages;
            let mut g = vec![0.0; exact.len()];
            for (k, a_hat) in adv.iter().enumerate() {
                let (s, a) = (p.states[k] as usize, p.actions[k] as usize);
                for b in 0..na {
                    g[s * na + b] += a_hat * d.policy().softmax_grad_log_prob(s, a, b);
                }
            }
            for j in 0..g.len() {
                sum[j] += g[j];
                sq[j] += g[j] * g[j];
            }
        }
        let nf = n as f64;
        for j in 0..exact.len() {
            let mean = sum[j] / nf;
            let se = ((sq[j] / nf - mean * mean) / nf).sqrt();
            assert!(
                (mean - exact[j]).abs() < 4.0 * se + 1e-12,
                "component {j}: sampled {mean:.4} ± {se:.4}, exact {:.4}",
                exact[j]
            );
        }
    }
}
