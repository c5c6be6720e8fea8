//! One seeded batch on the chain of chapters 2–6 for the trust-region ball: a Gaussian "push"
//! policy (the chain moves right when the push is positive), GAE advantages from a linear
//! critic, and the discounted returns the critic is fitted to.

use crate::estimators::gae::{StepEnd, discounted_returns, gae};
use crate::mdp::{ChainSpec, LEFT, Mdp, Policy, RIGHT, chain, sampler::path_seed, solve_values};
use crate::normal::box_muller;
use crate::rng::seeded;
use rand::RngExt;

/// Discount γ of the batch (the chain chapters' value).
pub const GAMMA: f64 = 0.99;
/// GAE's λ for the policy's advantages.
pub const LAMBDA: f64 = 0.95;
/// Episodes per batch.
pub const EPISODES: usize = 12;
/// Longest episode, in steps; longer ones are cut and bootstrap from the critic.
pub const MAX_STEPS: usize = 25;

/// The chain the ball's batches come from (the default of chapters 2–6).
pub fn the_chain() -> Mdp {
    chain(&ChainSpec::default())
}

/// The critic's one non-constant feature of state s: s / (number of states), in [0, 0.9].
pub fn feature(s: usize) -> f64 {
    s as f64 / ChainSpec::default().length as f64
}

/// V_φ(s) = φ₁·feature(s) + φ₂, in reward units.
pub fn linear_value(phi: [f64; 2], s: usize) -> f64 {
    phi[0] * feature(s) + phi[1]
}

/// P(push > 0) = Φ(μ/σ) for a push ~ N(μ, σ²): the probability of stepping right.
pub fn prob_right(theta: [f64; 2]) -> f64 {
    let z = theta[0] / libm::exp(theta[1]);
    0.5 * libm::erfc(-z / std::f64::consts::SQRT_2)
}

/// The samples of one batch, one entry per step.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ChainBatch {
    /// Which batch of the seed's stream this is (1, 2, …).
    pub index: u64,
    /// The policy that collected it, θ = (μ, ln σ) of the push.
    pub theta: [f64; 2],
    /// State s_t.
    pub states: Vec<usize>,
    /// The push a_t ~ N(μ, σ²) (continuous; its sign picks the chain's action).
    pub pushes: Vec<f64>,
    /// Reward r_t, noise included, in reward units.
    pub rewards: Vec<f64>,
    /// How step t ended, with the critic's bootstrap at a cut.
    pub ends: Vec<StepEnd>,
    /// GAE(γ, λ) advantages from the critic φ, standardised (mean 0, standard deviation 1).
    pub advantages: Vec<f64>,
    /// Discounted returns (λ = 1 targets, bootstrapped at cuts), in reward units.
    pub returns: Vec<f64>,
}

impl ChainBatch {
    /// Number of steps.
    pub fn len(&self) -> usize {
        self.rewards.len()
    }

    /// Whether the batch is empty.
    pub fn is_empty(&self) -> bool {
        self.rewards.is_empty()
    }

    /// The critic's feature of every state, row-major `n × 1` (the value net's observations).
    pub fn features(&self) -> Vec<f64> {
        self.states.iter().map(|&s| feature(s)).collect()
    }
}

/// Batch number `index` of the stream `seed`, collected with the push policy θ = (μ, ln σ);
/// advantages and returns use the critic φ.
pub fn collect(mdp: &Mdp, theta: [f64; 2], phi: [f64; 2], seed: u64, index: u64) -> ChainBatch {
    let mut rng = seeded(path_seed(seed, index));
    let sd = libm::exp(theta[1]);
    let mut b = ChainBatch {
        index,
        theta,
        ..Default::default()
    };
    let goal = mdp.n_states() - 1;
    for _ in 0..EPISODES {
        let mut s = rng.random_range(0..goal);
        for t in 0..MAX_STEPS {
            let push = theta[0] + sd * box_muller(&mut rng);
            let action = if push > 0.0 { RIGHT } else { LEFT };
            let (next, reward) = mdp.step(s, action, &mut rng);
            b.states.push(s);
            b.pushes.push(push);
            b.rewards.push(reward);
            b.ends.push(if mdp.is_terminal(next) {
                StepEnd::Terminated
            } else if t + 1 == MAX_STEPS {
                StepEnd::Truncated {
                    next_value: linear_value(phi, next),
                }
            } else {
                StepEnd::Continues
            });
            if mdp.is_terminal(next) {
                break;
            }
            s = next;
        }
    }
    let values: Vec<f64> = b.states.iter().map(|&s| linear_value(phi, s)).collect();
    let est = gae(&b.rewards, &values, &b.ends, 0.0, GAMMA, LAMBDA);
    b.advantages = standardised(&est.advantages);
    b.returns = discounted_returns(&b.rewards, &b.ends, 0.0, GAMMA);
    b
}

fn standardised(xs: &[f64]) -> Vec<f64> {
    let n = xs.len().max(1) as f64;
    let mean = xs.iter().sum::<f64>() / n;
    let sd = (xs.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / n).sqrt();
    xs.iter().map(|x| (x - mean) / sd.max(1e-8)).collect()
}

/// The exact V^π of the push policy θ on every non-terminal state (π steps right with
/// probability Φ(μ/σ) everywhere), in reward units.
pub fn exact_values(mdp: &Mdp, theta: [f64; 2]) -> Vec<f64> {
    let p = prob_right(theta);
    let pi = Policy::constant(mdp.n_states(), &[1.0 - p, p]);
    let goal = mdp.n_states() - 1;
    match solve_values(mdp, &pi, GAMMA) {
        Ok(v) => (0..goal).map(|s| v.value(s)).collect(),
        Err(_) => vec![f64::NAN; goal],
    }
}

/// Mean over the chain's states of (V_φ(s) − V^π(s))²: the critic's error on every state, not
/// only those the batch visited, in reward².
pub fn error_to_truth(phi: [f64; 2], truth: &[f64]) -> f64 {
    truth
        .iter()
        .enumerate()
        .map(|(s, v)| (linear_value(phi, s) - v).powi(2))
        .sum::<f64>()
        / truth.len().max(1) as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn batches_are_seeded_and_end_where_the_chain_ends() {
        let m = the_chain();
        let a = collect(&m, [0.3, 0.0], [0.0, 0.0], 7, 1);
        assert_eq!(a, collect(&m, [0.3, 0.0], [0.0, 0.0], 7, 1));
        assert_ne!(a.rewards, collect(&m, [0.3, 0.0], [0.0, 0.0], 7, 2).rewards);
        let episodes = a.ends.iter().filter(|e| **e != StepEnd::Continues).count();
        assert_eq!(episodes, EPISODES);
        let mean: f64 = a.advantages.iter().sum::<f64>() / a.len() as f64;
        assert!(mean.abs() < 1e-12);
    }

    #[test]
    fn pushing_right_is_better_on_the_chain() {
        let m = the_chain();
        assert!((prob_right([0.0, 0.3]) - 0.5).abs() < 1e-15);
        let slow = exact_values(&m, [-0.5, 0.0]);
        let fast = exact_values(&m, [0.5, 0.0]);
        assert!(slow.iter().zip(&fast).all(|(a, b)| a < b));
        assert!(
            fast.windows(2).all(|w| w[0] < w[1]),
            "V rises towards the goal"
        );
    }
}
