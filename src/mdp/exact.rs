//! Exact V^π, Q^π and A^π by solving the Bellman equations, and exact expected biases.

use super::linalg::{SolveError, solve};
use super::model::Mdp;
use super::policy::Policy;

/// The exact values of a policy on an MDP for one discount γ.
#[derive(Clone, Debug, PartialEq)]
pub struct ExactValues {
    /// The discount γ ∈ [0, 1] they were solved for.
    pub gamma: f64,
    /// V^π(s) per state (0 at terminal states), in reward units.
    pub v: Vec<f64>,
    /// Q^π(s,a) at `[s·A + a]` (0 at terminal states), in reward units.
    pub q: Vec<f64>,
    n_actions: usize,
}

impl ExactValues {
    /// V^π(s).
    pub fn value(&self, s: usize) -> f64 {
        self.v[s]
    }

    /// Q^π(s,a).
    pub fn q_value(&self, s: usize, a: usize) -> f64 {
        self.q[s * self.n_actions + a]
    }

    /// A^π(s,a) = Q^π(s,a) − V^π(s).
    pub fn advantage(&self, s: usize, a: usize) -> f64 {
        self.q_value(s, a) - self.v[s]
    }
}

/// The state-to-state transition matrix P_π(s, s') = Σ_a π(a|s) p(s'|s,a), row-major S×S.
pub fn policy_transitions(mdp: &Mdp, policy: &Policy) -> Vec<f64> {
    let n = mdp.n_states();
    let mut m = vec![0.0; n * n];
    for s in 0..n {
        for a in 0..mdp.n_actions() {
            let pa = policy.prob(s, a);
            for next in 0..n {
                m[s * n + next] += pa * mdp.prob(s, a, next);
            }
        }
    }
    m
}

/// The expected one-step reward R_π(s) = Σ_a π(a|s) R(s,a) (0 at terminal states).
pub fn policy_rewards(mdp: &Mdp, policy: &Policy) -> Vec<f64> {
    (0..mdp.n_states())
        .map(|s| {
            if mdp.is_terminal(s) {
                return 0.0;
            }
            (0..mdp.n_actions())
                .map(|a| policy.prob(s, a) * mdp.expected_reward(s, a))
                .sum()
        })
        .collect()
}

/// Q(s,a) = R(s,a) + γ Σ_s' p(s'|s,a) V(s') for every pair (0 at terminal states).
pub fn q_from_v(mdp: &Mdp, v: &[f64], gamma: f64) -> Vec<f64> {
    let (n, na) = (mdp.n_states(), mdp.n_actions());
    let mut q = vec![0.0; n * na];
    for s in (0..n).filter(|s| !mdp.is_terminal(*s)) {
        for a in 0..na {
            let future: f64 = (0..n).map(|next| mdp.prob(s, a, next) * v[next]).sum();
            q[s * na + a] = mdp.expected_reward(s, a) + gamma * future;
        }
    }
    q
}

/// Solves (I − γ P_π) V = R_π with V = 0 on terminal states, then Q from V.
///
/// Fails only if the system is singular, e.g. γ = 1 with a policy that can loop forever.
pub fn solve_values(mdp: &Mdp, policy: &Policy, gamma: f64) -> Result<ExactValues, SolveError> {
    let n = mdp.n_states();
    let p = policy_transitions(mdp, policy);
    let rewards = policy_rewards(mdp, policy);
    let mut a = vec![0.0; n * n];
    for s in 0..n {
        if mdp.is_terminal(s) {
            a[s * n + s] = 1.0; // the equation V(s) = 0
            continue;
        }
        for next in 0..n {
            let pulled = if mdp.is_terminal(next) {
                0.0
            } else {
                p[s * n + next]
            };
            a[s * n + next] = f64::from(u8::from(s == next)) - gamma * pulled;
        }
    }
    let v = solve(a, rewards)?;
    let q = q_from_v(mdp, &v, gamma);
    Ok(ExactValues {
        gamma,
        v,
        q,
        n_actions: mdp.n_actions(),
    })
}

/// The largest |V(s) − R_π(s) − γ Σ_s' P_π(s,s') V(s')| over non-terminal states.
pub fn bellman_residual(mdp: &Mdp, policy: &Policy, v: &[f64], gamma: f64) -> f64 {
    let n = mdp.n_states();
    let p = policy_transitions(mdp, policy);
    let r = policy_rewards(mdp, policy);
    (0..n)
        .filter(|s| !mdp.is_terminal(*s))
        .map(|s| {
            let future: f64 = (0..n).map(|k| p[s * n + k] * v[k]).sum();
            (v[s] - r[s] - gamma * future).abs()
        })
        .fold(0.0, f64::max)
}

/// Iterative policy evaluation V ← R_π + γ P_π V from V = 0, for at most `sweeps` sweeps or
/// until no value moves by more than `tol`. A reference to check the linear solve against.
pub fn value_iteration(
    mdp: &Mdp,
    policy: &Policy,
    gamma: f64,
    tol: f64,
    sweeps: usize,
) -> Vec<f64> {
    let n = mdp.n_states();
    let p = policy_transitions(mdp, policy);
    let r = policy_rewards(mdp, policy);
    let mut v = vec![0.0; n];
    for _ in 0..sweeps {
        let next: Vec<f64> = (0..n)
            .map(|s| {
                if mdp.is_terminal(s) {
                    0.0
                } else {
                    r[s] + gamma * (0..n).map(|k| p[s * n + k] * v[k]).sum::<f64>()
                }
            })
            .collect();
        let moved = next
            .iter()
            .zip(&v)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        v = next;
        if moved < tol {
            break;
        }
    }
    v
}

/// The distributions of s_{t+1}, …, s_{t+steps} after taking `a` in `s` and then following π.
///
/// Entry j−1 is the distribution of s_{t+j}; mass that reaches a terminal state stays there.
pub fn state_distributions(
    mdp: &Mdp,
    policy: &Policy,
    s: usize,
    a: usize,
    steps: usize,
) -> Vec<Vec<f64>> {
    let n = mdp.n_states();
    let p = policy_transitions(mdp, policy);
    let mut d: Vec<f64> = (0..n).map(|k| mdp.prob(s, a, k)).collect();
    let mut out = Vec::with_capacity(steps);
    for _ in 0..steps {
        let next: Vec<f64> = (0..n)
            .map(|k| {
                (0..n)
                    .map(|j| {
                        let stay = if mdp.is_terminal(j) {
                            f64::from(u8::from(j == k))
                        } else {
                            p[j * n + k]
                        };
                        d[j] * stay
                    })
                    .sum()
            })
            .collect();
        out.push(std::mem::replace(&mut d, next));
    }
    out
}

/// Exact expected biases E[Â] − A^π(s,a) of the bootstrapping estimators with critic V̂.
///
/// With err(s) = V̂(s) − V^π(s) (0 at terminal states, which never bootstrap), the k-step
/// estimator's bias is γ^k E[err(s_{t+k})] − err(s_t): everything between the two ends is real
/// reward, whose expectation the true values already account for. GAE mixes these with weights
/// (1−λ)λ^{k−1}; the infinite sum has a closed form through one linear solve (see
/// [`ExactBias::gae`]).
#[derive(Clone, Debug, PartialEq)]
pub struct ExactBias {
    /// err(s) per state (0 at terminal states).
    err: Vec<f64>,
    /// err(s_t).
    start_error: f64,
    /// The distribution of s_{t+1} after (s_t, a_t).
    first: Vec<f64>,
    /// P_π among live states (entries into or out of terminal states zeroed), S×S row-major.
    live: Vec<f64>,
    gamma: f64,
}

impl ExactBias {
    /// The biases of estimates of A^π(s, a) made with critic V̂ (`critic`, per state).
    pub fn new(
        mdp: &Mdp,
        policy: &Policy,
        exact: &ExactValues,
        critic: &[f64],
        (s, a): (usize, usize),
    ) -> Self {
        let n = mdp.n_states();
        let err: Vec<f64> = (0..n)
            .map(|k| {
                if mdp.is_terminal(k) {
                    0.0
                } else {
                    critic[k] - exact.v[k]
                }
            })
            .collect();
        let mut live = policy_transitions(mdp, policy);
        for j in 0..n {
            for k in 0..n {
                if mdp.is_terminal(j) || mdp.is_terminal(k) {
                    live[j * n + k] = 0.0;
                }
            }
        }
        ExactBias {
            start_error: err[s],
            err,
            first: (0..n).map(|k| mdp.prob(s, a, k)).collect(),
            live,
            gamma: exact.gamma,
        }
    }

    /// err(s_t), the critic's error at the start state (every estimator subtracts V̂(s_t)).
    pub fn start_error(&self) -> f64 {
        self.start_error
    }

    /// E[err(s_{t+k})] for k ≥ 1 (terminal states contribute 0).
    pub fn expected_error(&self, k: usize) -> f64 {
        let n = self.err.len();
        let mut d = self.first.clone();
        for _ in 1..k {
            let mut next = vec![0.0; n];
            for (j, dj) in d.iter().enumerate().filter(|(_, dj)| **dj != 0.0) {
                for (x, p) in next.iter_mut().zip(&self.live[j * n..(j + 1) * n]) {
                    *x += dj * p;
                }
            }
            d = next;
        }
        d.iter().zip(&self.err).map(|(p, e)| p * e).sum()
    }

    /// The bias of the k-step estimator Â^(k), k ≥ 1: γ^k E[err(s_{t+k})] − err(s_t).
    pub fn k_step(&self, k: usize) -> f64 {
        libm::pow(self.gamma, k as f64) * self.expected_error(k) - self.start_error
    }

    /// The bias of the 1-step TD residual: γ E[err(s_{t+1})] − err(s_t).
    pub fn td(&self) -> f64 {
        self.k_step(1)
    }

    /// The bias of GAE(γ, λ) = Σ_k (1−λ)λ^{k−1} bias(Â^(k)).
    ///
    /// The sum is (1−λ)γ d₁ᵀ Σ_j (γλ P)^j err − err(s_t) = (1−λ)γ d₁ᵀ x − err(s_t) with
    /// (I − γλ P) x = err, P the live part of P_π. λ = 1 gives the Monte Carlo estimator, whose
    /// only error is the baseline's: −err(s_t).
    pub fn gae(&self, lambda: f64) -> f64 {
        if lambda >= 1.0 {
            return -self.start_error;
        }
        let n = self.err.len();
        let decay = self.gamma * lambda;
        let a: Vec<f64> = (0..n * n)
            .map(|i| f64::from(u8::from(i / n == i % n)) - decay * self.live[i])
            .collect();
        // γλ < 1 or P strictly substochastic on live states: the system is regular.
        let x = solve(a, self.err.clone())
            .expect("I − γλP is regular for γλ < 1 or a terminating policy");
        let ahead: f64 = self.first.iter().zip(&x).map(|(p, x)| p * x).sum();
        (1.0 - lambda) * self.gamma * ahead - self.start_error
    }
}

#[cfg(test)]
mod tests {
    use super::super::model::{ChainSpec, LEFT, RIGHT, chain};
    use super::*;

    fn default_policy(mdp: &Mdp) -> Policy {
        Policy::constant(mdp.n_states(), &[0.4, 0.6])
    }

    /// The closed-form GAE bias against the series Σ_k (1 − λ)λ^(k−1) · bias(Â^(k)), cut at `terms`.
    fn assert_gae_is_the_k_step_mix(b: &ExactBias, lambda: f64, terms: usize) {
        let mix: f64 = (1..terms)
            .map(|k| (1.0 - lambda) * lambda.powi(k as i32 - 1) * b.k_step(k))
            .sum();
        assert!(
            (b.gae(lambda) - mix).abs() < 1e-9,
            "{} vs {mix}",
            b.gae(lambda)
        );
    }

    #[test]
    fn linear_solve_satisfies_bellman_and_matches_value_iteration() {
        let m = chain(&ChainSpec::default());
        let pi = default_policy(&m);
        for gamma in [0.0, 0.5, 0.9, 0.99, 1.0] {
            let ex = solve_values(&m, &pi, gamma).expect("the chain terminates");
            let res = bellman_residual(&m, &pi, &ex.v, gamma);
            assert!(res < 1e-10, "γ={gamma}: residual {res}");
            let vi = value_iteration(&m, &pi, gamma, 1e-13, 200_000);
            for (s, (a, b)) in vi.iter().zip(&ex.v).enumerate() {
                assert!((a - b).abs() < 1e-8, "γ={gamma} s={s}: {a} vs {b}");
            }
            // V = Σ_a π(a|s) Q(s,a): the advantages average to zero under π.
            for s in 0..m.n_states() {
                let mean_a: f64 = (0..2).map(|a| pi.prob(s, a) * ex.advantage(s, a)).sum();
                assert!(mean_a.abs() < 1e-10, "s={s}: E_π[A] = {mean_a}");
            }
        }
    }

    #[test]
    fn two_state_closed_form() {
        // One live state that stays with probability q (reward 1) or ends (reward 1):
        // V = 1 / (1 − γ q).
        let q = 0.75;
        let p = vec![q, 1.0 - q, 0.0, 1.0];
        let r = vec![1.0, 1.0, 0.0, 0.0];
        let m = Mdp::new(2, 1, vec![false, true], p, r, 0.0);
        let pi = Policy::constant(2, &[1.0]);
        for gamma in [0.5, 0.9, 1.0] {
            let ex = solve_values(&m, &pi, gamma).unwrap();
            let exact = 1.0 / (1.0 - gamma * q);
            assert!((ex.v[0] - exact).abs() < 1e-12, "{} vs {exact}", ex.v[0]);
            assert_eq!(ex.v[1], 0.0);
        }
    }

    #[test]
    fn heading_for_the_goal_has_positive_advantage() {
        let m = chain(&ChainSpec::default());
        let ex = solve_values(&m, &default_policy(&m), 0.99).unwrap();
        assert!(ex.advantage(4, RIGHT) > 0.0 && ex.advantage(4, LEFT) < 0.0);
    }

    #[test]
    fn exact_bias_vanishes_for_a_perfect_critic_and_matches_a_constant_offset() {
        let m = chain(&ChainSpec::default());
        let pi = default_policy(&m);
        let ex = solve_values(&m, &pi, 0.9).unwrap();
        let perfect = ExactBias::new(&m, &pi, &ex, &ex.v, (4, RIGHT));
        assert!(perfect.td().abs() < 1e-14 && perfect.gae(0.5).abs() < 1e-14);
        // A constant offset c on live states: bias(Â^(k)) = c(γ^k P(alive at t+k) − 1).
        let c = 2.0;
        let shifted: Vec<f64> =
            ex.v.iter()
                .enumerate()
                .map(|(s, v)| if m.is_terminal(s) { 0.0 } else { v + c })
                .collect();
        let b = ExactBias::new(&m, &pi, &ex, &shifted, (4, RIGHT));
        let alive = state_distributions(&m, &pi, 4, RIGHT, 3);
        for k in 1..=3 {
            let p_alive = 1.0 - alive[k - 1][10];
            let expect = c * (0.9f64.powi(k as i32) * p_alive - 1.0);
            assert!(
                (b.k_step(k) - expect).abs() < 1e-12,
                "k={k}: {} vs {expect}",
                b.k_step(k)
            );
        }
        // GAE's bias is the λ-weighted mix of the k-step biases.
        assert_gae_is_the_k_step_mix(&b, 0.7, 400);
        assert_eq!(b.gae(1.0), -c);
    }

    #[test]
    fn closed_form_gae_bias_matches_the_series_without_discount() {
        // γ = 1: only termination keeps Σ λ^{k−1} E[err(s_{t+k})] finite.
        let m = chain(&ChainSpec::default());
        let pi = default_policy(&m);
        let ex = solve_values(&m, &pi, 1.0).unwrap();
        let critic = crate::mdp::CriticError::of_kind(crate::mdp::ErrorKind::Noise, 1.0, 5)
            .apply(&ex.v, m.terminal());
        let b = ExactBias::new(&m, &pi, &ex, &critic, (3, LEFT));
        assert_gae_is_the_k_step_mix(&b, 0.8, 300);
        assert_eq!(b.gae(0.0), b.td());
    }
}
