//! Why γ and λ differ, measured on the policy gradient itself: the expected GAE(γ, λ)
//! gradient estimate under a critic with a given error, against the undiscounted ∇J.
//!
//! The chain is episodic, so the undiscounted objective J = E[Σ_t r_t] is well defined and is
//! the reference: every bias here is ‖E[ĝ] − ∇J‖ / ‖∇J‖ with ĝ = Σ_t Â_t ∇ log π(a_t|s_t)
//! summed over whole episodes, as the paper's estimator is. The critic is always "the value of
//! the γ in use, plus an error": V̂ = V^{π,γ} + error.

use super::exact::{PgProblem, expected_gradient, preference_theta};
use super::psi::GradientStats;
use super::response::expected_gae;
use crate::estimators::gae;
use crate::mdp::{CriticError, Policy, Trajectories, path_inputs_into, solve_values};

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
        self.expected_estimate_with(&self.critic(gamma, error), gamma, lambda)
    }

    /// E[ĝ] for GAE(γ, λ) advantages with the critic `v_hat` (per state, 0 when terminal).
    pub fn expected_estimate_with(&self, v_hat: &[f64], gamma: f64, lambda: f64) -> Vec<f64> {
        let psi = expected_gae(&self.problem.mdp, &self.policy, v_hat, gamma, lambda)
            .expect("I − γλP is invertible on the episodic chain");
        expected_gradient(&self.policy, &self.visits, &psi)
    }

    /// ‖E[ĝ] − ∇J‖ / ‖∇J‖ for GAE(γ, λ) with the critic V̂ = V^{π,γ} + `error`.
    pub fn relative_bias(&self, gamma: f64, lambda: f64, error: &CriticError) -> f64 {
        self.relative_bias_with(&self.critic(gamma, error), gamma, lambda)
    }

    /// ‖E[ĝ] − ∇J‖ / ‖∇J‖ for GAE(γ, λ) with the critic `v_hat`.
    pub fn relative_bias_with(&self, v_hat: &[f64], gamma: f64, lambda: f64) -> f64 {
        let g = self.expected_estimate_with(v_hat, gamma, lambda);
        let gap: Vec<f64> = g.iter().zip(&self.gradient).map(|(a, b)| a - b).collect();
        norm(&gap) / self.norm
    }

    /// The relative bias of GAE(γ, λ) for every λ in `lambdas` at one γ and critic error
    /// (the critic is solved once for the whole curve).
    pub fn lambda_curve(&self, gamma: f64, lambdas: &[f64], error: &CriticError) -> Vec<f64> {
        let v_hat = self.critic(gamma, error);
        lambdas
            .iter()
            .map(|l| self.relative_bias_with(&v_hat, gamma, *l))
            .collect()
    }
}

impl DiscountBias {
    /// Appends episodes `from … from+count−1` of the run seeded `seed` (started from μ0).
    pub fn sample_episodes(&self, out: &mut Trajectories, seed: u64, (from, count): (u64, u64)) {
        self.problem
            .sample_episodes(out, &self.policy, seed, (from, count), MAX_STEPS);
    }

    /// The statistics of ĝ = Σ_t Â_t ∇log π(a_t|s_t) over the episodes in `paths`, with Â
    /// from the spine's [`gae`] using the critic `v_hat`, discount γ and λ.
    pub fn sampled_estimates(
        &self,
        paths: &Trajectories,
        v_hat: &[f64],
        gamma: f64,
        lambda: f64,
    ) -> GradientStats {
        let na = self.policy.n_actions();
        let mut stats = GradientStats::new(self.gradient.len());
        let mut g = vec![0.0; self.gradient.len()];
        let mut values = Vec::new();
        let mut ends = Vec::new();
        for i in 0..paths.len() {
            let p = paths.path(i);
            if p.rewards.is_empty() {
                continue;
            }
            path_inputs_into(&p, v_hat, &mut values, &mut ends);
            let adv = gae(p.rewards, &values, &ends, 0.0, gamma, lambda).advantages;
            g.iter_mut().for_each(|x| *x = 0.0);
            for (t, a_hat) in adv.iter().enumerate() {
                let (s, a) = (p.states[t] as usize, p.actions[t] as usize);
                for b in 0..na {
                    g[s * na + b] += a_hat * self.policy.softmax_grad_log_prob(s, a, b);
                }
            }
            stats.push(&g);
        }
        stats
    }

    /// Measured relative bias ‖ḡ − ∇J‖ / ‖∇J‖ of `stats`, and the size sampling noise alone
    /// gives it (both relative to ‖∇J‖).
    pub fn measured_bias(&self, stats: &GradientStats) -> (f64, f64) {
        (
            stats.bias(&self.gradient) / self.norm,
            stats.noise_floor() / self.norm,
        )
    }
}

/// Longest sampled episode, in steps (the chain's episodes average about fifty).
const MAX_STEPS: usize = 5000;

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
    fn a_curve_equals_its_points() {
        let d = DiscountBias::new(0.4);
        let err = noise(0.7);
        let lambdas = [0.0, 0.3, 0.9, 1.0];
        let curve = d.lambda_curve(0.97, &lambdas, &err);
        for (l, c) in lambdas.iter().zip(&curve) {
            assert_eq!(*c, d.relative_bias(0.97, *l, &err));
        }
    }

    #[test]
    fn expected_estimate_matches_a_monte_carlo_average() {
        // The sampled Σ_t Â_t ∇log π over whole episodes, averaged, approaches the exact mean.
        let d = DiscountBias::new(0.4);
        let (gamma, lambda, err) = (0.9, 0.7, noise(1.0));
        let v_hat = d.critic(gamma, &err);
        let exact = d.expected_estimate(gamma, lambda, &err);
        let mut paths = Trajectories::new();
        d.sample_episodes(&mut paths, 8, (0, 3000));
        let stats = d.sampled_estimates(&paths, &v_hat, gamma, lambda);
        let z = stats.worst_z(&exact);
        println!("worst component off the exact mean by {z:.2} standard errors");
        assert!(z < 4.0, "{z}");
        // Against ∇J itself the bias is many standard errors: γ = 0.9 costs.
        assert!(stats.worst_z(d.true_gradient()) > 6.0);
        let (bias, floor) = d.measured_bias(&stats);
        let exact_bias = d.relative_bias(gamma, lambda, &err);
        assert!(
            (bias - exact_bias).abs() < 4.0 * floor,
            "{bias} vs {exact_bias} ± {floor}"
        );
    }
}
