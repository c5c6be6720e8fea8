//! Exact quantities behind "why γ and λ differ": the response function χ(l) and the expected
//! GAE(γ, λ) advantage under an imperfect critic, both by linear algebra on the MDP.

use super::exact::alive_transitions;
use crate::mdp::exact::{policy_rewards, state_distributions};
use crate::mdp::linalg::{SolveError, solve};
use crate::mdp::{Mdp, Policy};

/// χ(l; s, a) = E[r_{t+l} | s_t = s, a_t = a] − E[r_{t+l} | s_t = s] for l = 0 … lags−1
/// (paper eq. 26–27), from powers of the policy's transition matrix. Reward units.
///
/// Σ_l γ^l χ(l) = A^{π,γ}(s, a): the advantage is the discounted sum of the response.
pub fn response(mdp: &Mdp, policy: &Policy, s: usize, a: usize, lags: usize) -> Vec<f64> {
    relative_to_policy(mdp, policy, s, a, |act| {
        expected_rewards(mdp, policy, s, act, lags)
    })
}

/// The shaped response χ̃(l; s, a) = E[δ_{t+l} | s_t = s, a_t = a] − E[δ_{t+l} | s_t = s] for
/// l = 0 … lags−1, where δ uses the critic `v_hat` (0 on terminal states) and discount γ: the
/// response of the rewards after shaping with potential V̂. Reward units.
///
/// With V̂ = V^{π,γ} every later residual has mean zero whatever a_t was, so χ̃(l) = 0 for
/// l ≥ 1 and χ̃(0) = A^{π,γ}(s, a): the shaping has moved all the credit to the first step.
pub fn shaped_response(
    mdp: &Mdp,
    policy: &Policy,
    v_hat: &[f64],
    gamma: f64,
    s: usize,
    a: usize,
    lags: usize,
) -> Vec<f64> {
    relative_to_policy(mdp, policy, s, a, |act| {
        expected_residuals(mdp, policy, v_hat, gamma, s, act, lags)
    })
}

/// `conditional(a)` minus its average over the policy's actions in `s`: the part of a per-lag
/// expectation that is due to choosing `a`.
fn relative_to_policy(
    mdp: &Mdp,
    policy: &Policy,
    s: usize,
    a: usize,
    conditional: impl Fn(usize) -> Vec<f64>,
) -> Vec<f64> {
    let given = conditional(a);
    let mut average = vec![0.0; given.len()];
    for b in 0..mdp.n_actions() {
        let p = policy.prob(s, b);
        if p > 0.0 {
            for (m, r) in average.iter_mut().zip(conditional(b)) {
                *m += p * r;
            }
        }
    }
    given.iter().zip(&average).map(|(g, m)| g - m).collect()
}

/// E[δ_{t+l} | s_t = s, a_t = a] for l = 0 … lags−1, δ with critic `v_hat` and discount γ
/// (zero once the episode has ended).
pub fn expected_residuals(
    mdp: &Mdp,
    policy: &Policy,
    v_hat: &[f64],
    gamma: f64,
    s: usize,
    a: usize,
    lags: usize,
) -> Vec<f64> {
    let u = residual_by_state(mdp, policy, v_hat, gamma);
    let first = first_residual(mdp, v_hat, gamma, s, a);
    expected_along(mdp, policy, s, a, lags, first, &u)
}

/// E[r_{t+l} | s_t = s, a_t = a] for l = 0 … lags−1 (zero once the episode has ended).
pub fn expected_rewards(mdp: &Mdp, policy: &Policy, s: usize, a: usize, lags: usize) -> Vec<f64> {
    let r_pi = policy_rewards(mdp, policy);
    expected_along(mdp, policy, s, a, lags, mdp.expected_reward(s, a), &r_pi)
}

/// `first` at l = 0, then E[x(s_{t+l}) | s_t = s, a_t = a] for l = 1 … lags−1, where `x` gives
/// a per-state expectation under the policy (zero on terminal states).
fn expected_along(
    mdp: &Mdp,
    policy: &Policy,
    s: usize,
    a: usize,
    lags: usize,
    first: f64,
    x: &[f64],
) -> Vec<f64> {
    if lags == 0 {
        return Vec::new();
    }
    let mut out = vec![first];
    out.extend(
        state_distributions(mdp, policy, s, a, lags - 1)
            .iter()
            .map(|d| d.iter().zip(x).map(|(p, x)| p * x).sum::<f64>()),
    );
    out
}

/// u(s') = E[δ | s'] under the policy, r_π(s') + γ Σ_t p_π(s'→t) V̂(t) − V̂(s') (0 on terminal
/// states): the expected residual of a state reached later.
fn residual_by_state(mdp: &Mdp, policy: &Policy, v_hat: &[f64], gamma: f64) -> Vec<f64> {
    let n = mdp.n_states();
    let p = alive_transitions(mdp, policy);
    let r_pi = policy_rewards(mdp, policy);
    (0..n)
        .map(|x| {
            if mdp.is_terminal(x) {
                return 0.0;
            }
            let ahead: f64 = (0..n).map(|t| p[x * n + t] * v_hat[t]).sum();
            r_pi[x] + gamma * ahead - v_hat[x]
        })
        .collect()
}

/// E[δ_t | s_t = s, a_t = a] = R(s, a) + γ Σ_t p(t|s,a) V̂(t) − V̂(s).
fn first_residual(mdp: &Mdp, v_hat: &[f64], gamma: f64, s: usize, a: usize) -> f64 {
    let next: f64 = (0..mdp.n_states())
        .map(|t| mdp.prob(s, a, t) * v_hat[t])
        .sum();
    mdp.expected_reward(s, a) + gamma * next - v_hat[s]
}

/// E[Â_t^{GAE(γ,λ)} | s_t = s, a_t = a] for every (s, a) (at `[s·A + a]`), over infinitely
/// long episodes, when the residuals use the critic `v_hat` (0 on terminal states).
///
/// With the expected residual u(s') = r_π(s') + γ (P_π V̂)(s') − V̂(s') of a state reached
/// later, Σ_{l≥1} (γλ)^l E[δ_{t+l}] = γλ Σ_s' p(s'|s,a) w(s') with w = (I − γλ P̃_π)^{−1} u,
/// so one linear solve gives every (s, a). With V̂ = V^{π,γ} the result is A^{π,γ} for any λ.
pub fn expected_gae(
    mdp: &Mdp,
    policy: &Policy,
    v_hat: &[f64],
    gamma: f64,
    lambda: f64,
) -> Result<Vec<f64>, SolveError> {
    let (n, na) = (mdp.n_states(), mdp.n_actions());
    let p = alive_transitions(mdp, policy);
    let u = residual_by_state(mdp, policy, v_hat, gamma);
    let gl = gamma * lambda;
    let mut m = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..n {
            m[i * n + j] = f64::from(u8::from(i == j)) - gl * p[i * n + j];
        }
    }
    let w = solve(m, u)?;
    let mut out = vec![0.0; n * na];
    for s in (0..n).filter(|s| !mdp.is_terminal(*s)) {
        for a in 0..na {
            let delta = first_residual(mdp, v_hat, gamma, s, a);
            let later: f64 = (0..n).map(|t| mdp.prob(s, a, t) * w[t]).sum();
            out[s * na + a] = delta + gl * later;
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::estimators::{StepEnd, gae};
    use crate::mdp::solve_values;
    use crate::mdp::{CriticError, ErrorKind, RIGHT, Start, Trajectories, sample_into};
    use crate::pg::PgProblem;
    use crate::pg::exact::preference_theta;

    fn setup() -> (Mdp, Policy) {
        let p = PgProblem::chain();
        let pi = p.policy(&preference_theta(p.mdp.n_states(), 0.5));
        (p.mdp, pi)
    }

    #[test]
    fn response_sums_to_the_advantage_and_starts_at_the_reward_part() {
        let (m, pi) = setup();
        for gamma in [1.0, 0.9] {
            let ex = solve_values(&m, &pi, gamma).unwrap();
            for (s, a) in [(4, RIGHT), (9, RIGHT), (0, 0)] {
                let chi = response(&m, &pi, s, a, 3000);
                let mut w = 1.0;
                let mut sum = 0.0;
                for c in &chi {
                    sum += w * c;
                    w *= gamma;
                }
                let adv = ex.advantage(s, a);
                assert!(
                    (sum - adv).abs() < 1e-8,
                    "γ={gamma} ({s},{a}): {sum} vs {adv}"
                );
                // χ(0) is the reward part of A^π: R(s,a) − Σ_b π(b|s) R(s,b).
                let mean_r: f64 = (0..2)
                    .map(|b| pi.prob(s, b) * m.expected_reward(s, b))
                    .sum();
                assert!((chi[0] - (m.expected_reward(s, a) - mean_r)).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn shaped_response_is_all_at_the_first_step_for_an_exact_critic() {
        let (m, pi) = setup();
        let gamma = 0.95;
        let ex = solve_values(&m, &pi, gamma).unwrap();
        for (s, a) in [(4, RIGHT), (9, RIGHT), (0, 0)] {
            let chi = shaped_response(&m, &pi, &ex.v, gamma, s, a, 200);
            assert!(
                (chi[0] - ex.advantage(s, a)).abs() < 1e-9,
                "({s},{a}): {}",
                chi[0]
            );
            assert!(
                chi[1..].iter().all(|c| c.abs() < 1e-9),
                "({s},{a}): {:?}",
                &chi[..5]
            );
        }
        // A wrong critic leaves some response at later lags, and the shaped sum still
        // telescopes: Σ_l γ^l χ̃(l) = Σ_l γ^l χ(l) = A^{π,γ} (the potential cancels).
        let v_hat = CriticError::of_kind(ErrorKind::Noise, 1.0, 3).apply(&ex.v, m.terminal());
        let chi = shaped_response(&m, &pi, &v_hat, gamma, 4, RIGHT, 3000);
        assert!(chi[1..].iter().any(|c| c.abs() > 1e-3));
        let mut w = 1.0;
        let sum: f64 = chi
            .iter()
            .map(|c| {
                let x = w * c;
                w *= gamma;
                x
            })
            .sum();
        assert!((sum - ex.advantage(4, RIGHT)).abs() < 1e-8, "{sum}");
    }

    #[test]
    fn response_matches_monte_carlo() {
        let (m, pi) = setup();
        let (s, a, lags, n) = (6, RIGHT, 12, 6000);
        let chi = response(&m, &pi, s, a, lags);
        let mean_rewards = |start, seed| {
            let mut t = Trajectories::new();
            sample_into(&mut t, &m, &pi, start, lags, seed, (0, n));
            let mut sum = vec![0.0; lags];
            let mut sq = vec![0.0; lags];
            for i in 0..n as usize {
                for (l, r) in t.path(i).rewards.iter().enumerate() {
                    sum[l] += r;
                    sq[l] += r * r;
                }
            }
            let nf = n as f64;
            let mean: Vec<f64> = sum.iter().map(|x| x / nf).collect();
            let var: Vec<f64> = sq.iter().zip(&mean).map(|(q, m)| q / nf - m * m).collect();
            (mean, var)
        };
        let (given, vg) = mean_rewards(Start::StateAction(s, a), 1);
        let (avg, va) = mean_rewards(Start::State(s), 2);
        for l in 0..lags {
            let est = given[l] - avg[l];
            let se = ((vg[l] + va[l]) / n as f64).sqrt();
            assert!(
                (est - chi[l]).abs() < 4.0 * se,
                "l={l}: MC {est:.4} ± {se:.4} vs exact {:.4}",
                chi[l]
            );
        }
    }

    #[test]
    fn expected_gae_is_the_advantage_for_a_perfect_critic() {
        let (m, pi) = setup();
        for gamma in [1.0, 0.95] {
            let ex = solve_values(&m, &pi, gamma).unwrap();
            for lambda in [0.0, 0.5, 0.96, 1.0] {
                let e = expected_gae(&m, &pi, &ex.v, gamma, lambda).unwrap();
                for s in 0..m.n_states() - 1 {
                    for a in 0..2 {
                        assert!((e[s * 2 + a] - ex.advantage(s, a)).abs() < 1e-9);
                    }
                }
            }
        }
    }

    #[test]
    fn expected_gae_matches_the_sampled_mean_of_the_spines_gae() {
        let (m, pi) = setup();
        let (gamma, lambda, s, a, n) = (0.95, 0.8, 5, RIGHT, 4000u64);
        let ex = solve_values(&m, &pi, gamma).unwrap();
        let v_hat = CriticError::of_kind(ErrorKind::Noise, 1.5, 7).apply(&ex.v, m.terminal());
        let exact = expected_gae(&m, &pi, &v_hat, gamma, lambda).unwrap()[s * 2 + a];
        let mut t = Trajectories::new();
        sample_into(&mut t, &m, &pi, Start::StateAction(s, a), 5000, 3, (0, n));
        let xs: Vec<f64> = (0..n as usize)
            .map(|i| {
                let p = t.path(i);
                let values: Vec<f64> = p.states.iter().map(|s| v_hat[*s as usize]).collect();
                let mut ends = vec![StepEnd::Continues; values.len()];
                *ends.last_mut().unwrap() = StepEnd::Terminated;
                assert!(p.terminated);
                gae(p.rewards, &values, &ends, 0.0, gamma, lambda).advantages[0]
            })
            .collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n as f64 - 1.0);
        let se = (var / n as f64).sqrt();
        println!(
            "E[GAE] exact {exact:.4}, sampled {mean:.4} ± {se:.4}, A^π = {:.4}",
            ex.advantage(s, a)
        );
        assert!((mean - exact).abs() < 4.0 * se);
        assert!(
            (exact - ex.advantage(s, a)).abs() > 4.0 * se,
            "the critic's bias is visible"
        );
    }
}
