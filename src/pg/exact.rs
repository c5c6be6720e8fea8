//! The exact objective J(θ) = Σ_s μ0(s) V^π(s) of a softmax policy, its discounted state
//! visitation, and its gradient by the policy gradient theorem (checked by finite differences).

use crate::mdp::exact::policy_transitions;
use crate::mdp::linalg::{SolveError, solve};
use crate::mdp::{ChainSpec, LEFT, Mdp, Policy, RIGHT, chain, solve_values};

/// A policy-optimisation problem: an episodic MDP and the distribution of its start state.
#[derive(Clone, Debug, PartialEq)]
pub struct PgProblem {
    /// The MDP (absorbing terminal states, value 0).
    pub mdp: Mdp,
    /// μ0(s), the start-state distribution (zero on terminal states).
    pub start: Vec<f64>,
}

impl PgProblem {
    /// The bench's default chain, started uniformly in one of its non-terminal states.
    pub fn chain() -> Self {
        PgProblem::uniform_start(chain(&ChainSpec::default()))
    }

    /// `mdp` started uniformly in one of its non-terminal states.
    pub fn uniform_start(mdp: Mdp) -> Self {
        let alive = (0..mdp.n_states()).filter(|s| !mdp.is_terminal(*s)).count();
        let start = (0..mdp.n_states())
            .map(|s| {
                if mdp.is_terminal(s) {
                    0.0
                } else {
                    1.0 / alive as f64
                }
            })
            .collect();
        PgProblem { mdp, start }
    }

    /// Number of policy parameters θ(s, a): S·A.
    pub fn n_params(&self) -> usize {
        self.mdp.n_states() * self.mdp.n_actions()
    }

    /// The softmax policy of logits `theta` (at `[s·A + a]`).
    pub fn policy(&self, theta: &[f64]) -> Policy {
        Policy::softmax(self.mdp.n_states(), self.mdp.n_actions(), theta)
    }

    /// J(θ) = Σ_s μ0(s) V^π(s) for discount γ, in reward units.
    pub fn objective(&self, theta: &[f64], gamma: f64) -> Result<f64, SolveError> {
        let v = solve_values(&self.mdp, &self.policy(theta), gamma)?.v;
        Ok(self.start.iter().zip(&v).map(|(m, v)| m * v).sum())
    }

    /// The discounted visitation d(s) = Σ_t γ^t Pr(s_t = s) from μ0 under `policy` (expected
    /// visits when γ = 1); zero on terminal states.
    pub fn visitation(&self, policy: &Policy, gamma: f64) -> Result<Vec<f64>, SolveError> {
        let n = self.mdp.n_states();
        let p = alive_transitions(&self.mdp, policy);
        // d = μ0 + γ P̃ᵀ d, i.e. (I − γ P̃ᵀ) d = μ0.
        let mut a = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                a[i * n + j] = f64::from(u8::from(i == j)) - gamma * p[j * n + i];
            }
        }
        solve(a, self.start.clone())
    }

    /// ∇_θ J by the policy gradient theorem:
    /// ∂J/∂θ(s,b) = d(s) Σ_a π(a|s) ∂log π(a|s)/∂θ(s,b) Q^π(s,a).
    pub fn exact_gradient(&self, theta: &[f64], gamma: f64) -> Result<Vec<f64>, SolveError> {
        let policy = self.policy(theta);
        let q = solve_values(&self.mdp, &policy, gamma)?.q;
        let d = self.visitation(&policy, gamma)?;
        Ok(expected_gradient(&policy, &d, &q))
    }

    /// ∇_θ J by central differences of [`PgProblem::objective`] with step `h` (logit units).
    pub fn finite_difference_gradient(
        &self,
        theta: &[f64],
        gamma: f64,
        h: f64,
    ) -> Result<Vec<f64>, SolveError> {
        (0..theta.len())
            .map(|i| {
                let mut up = theta.to_vec();
                up[i] += h;
                let mut down = theta.to_vec();
                down[i] -= h;
                Ok((self.objective(&up, gamma)? - self.objective(&down, gamma)?) / (2.0 * h))
            })
            .collect()
    }
}

/// Σ_s d(s) Σ_a π(a|s) ∇_θ log π(a|s) ψ(s,a) for a softmax `policy`: the expected gradient
/// estimate Σ_t Ψ_t ∇ log π(a_t|s_t) when E[Ψ_t | s_t, a_t] = ψ(s_t, a_t) and d counts the
/// visits the sum runs over. `psi` is at `[s·A + a]`; the result too.
pub fn expected_gradient(policy: &Policy, visits: &[f64], psi: &[f64]) -> Vec<f64> {
    let (n, na) = (policy.n_states(), policy.n_actions());
    let mut g = vec![0.0; n * na];
    for s in (0..n).filter(|s| visits[*s] != 0.0) {
        for b in 0..na {
            let inner: f64 = (0..na)
                .map(|a| {
                    policy.prob(s, a) * policy.softmax_grad_log_prob(s, a, b) * psi[s * na + a]
                })
                .sum();
            g[s * na + b] = visits[s] * inner;
        }
    }
    g
}

/// p(s'|s) under `policy` with every transition into or out of a terminal state removed:
/// the part of the chain that still collects reward.
pub fn alive_transitions(mdp: &Mdp, policy: &Policy) -> Vec<f64> {
    let n = mdp.n_states();
    let mut p = policy_transitions(mdp, policy);
    for s in 0..n {
        for t in 0..n {
            if mdp.is_terminal(s) || mdp.is_terminal(t) {
                p[s * n + t] = 0.0;
            }
        }
    }
    p
}

/// Logits for a two-action chain that prefer [`RIGHT`] by `beta` in every state:
/// π(right|s) = 1/(1 + e^{−β}).
pub fn preference_theta(n_states: usize, beta: f64) -> Vec<f64> {
    let mut theta = vec![0.0; n_states * 2];
    for s in 0..n_states {
        theta[s * 2 + RIGHT] = beta / 2.0;
        theta[s * 2 + LEFT] = -beta / 2.0;
    }
    theta
}

#[cfg(test)]
mod tests {
    use super::*;

    fn norm(x: &[f64]) -> f64 {
        x.iter().map(|v| v * v).sum::<f64>().sqrt()
    }

    /// θ with a different preference in every state, so no two gradient entries coincide.
    fn uneven_theta(p: &PgProblem) -> Vec<f64> {
        (0..p.n_params())
            .map(|i| 0.3 * libm::sin(1.7 * i as f64) + if i % 2 == RIGHT { 0.4 } else { 0.0 })
            .collect()
    }

    #[test]
    fn exact_gradient_matches_finite_differences_of_j() {
        let p = PgProblem::chain();
        let theta = uneven_theta(&p);
        for gamma in [1.0, 0.95, 0.5] {
            let g = p.exact_gradient(&theta, gamma).unwrap();
            let fd = p.finite_difference_gradient(&theta, gamma, 1e-5).unwrap();
            let gap = g
                .iter()
                .zip(&fd)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            println!(
                "γ={gamma}: ‖∇J‖={:.4}, max |PGT − FD| = {gap:.2e}",
                norm(&g)
            );
            assert!(gap < 1e-6 * (1.0 + norm(&g)), "γ={gamma}: gap {gap}");
            assert!(norm(&g) > 1e-3, "the gradient is not trivially zero");
        }
    }

    #[test]
    fn visitation_counts_expected_visits() {
        // Undiscounted visits sum to the expected episode length; compare with E[T] from
        // the linear system T(s) = 1 + Σ p̃(s'|s) T(s').
        let p = PgProblem::chain();
        let pi = p.policy(&preference_theta(p.mdp.n_states(), 0.5));
        let d = p.visitation(&pi, 1.0).unwrap();
        let n = p.mdp.n_states();
        let pt = alive_transitions(&p.mdp, &pi);
        let mut a = vec![0.0; n * n];
        let mut b = vec![0.0; n];
        for s in 0..n {
            b[s] = if p.mdp.is_terminal(s) { 0.0 } else { 1.0 };
            for t in 0..n {
                a[s * n + t] = f64::from(u8::from(s == t)) - pt[s * n + t];
            }
        }
        let steps = solve(a, b).unwrap();
        let mean_len: f64 = p.start.iter().zip(&steps).map(|(m, t)| m * t).sum();
        let total: f64 = d.iter().sum();
        assert!((total - mean_len).abs() < 1e-9, "{total} vs {mean_len}");
        assert_eq!(d[n - 1], 0.0, "the goal is never visited");
    }

    #[test]
    fn the_mean_advantage_direction_is_the_gradient() {
        // Σ_a π ∇log π Q equals the same sum with A = Q − V (the baseline drops out).
        let p = PgProblem::chain();
        let theta = uneven_theta(&p);
        let pi = p.policy(&theta);
        let ex = solve_values(&p.mdp, &pi, 1.0).unwrap();
        let d = p.visitation(&pi, 1.0).unwrap();
        let na = p.mdp.n_actions();
        let adv: Vec<f64> = (0..p.n_params())
            .map(|i| ex.advantage(i / na, i % na))
            .collect();
        let with_a = expected_gradient(&pi, &d, &adv);
        let with_q = expected_gradient(&pi, &d, &ex.q);
        for (a, q) in with_a.iter().zip(&with_q) {
            assert!((a - q).abs() < 1e-10, "{a} vs {q}");
        }
    }
}
