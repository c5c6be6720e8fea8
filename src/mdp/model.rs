//! A finite MDP with stochastic transitions and Gaussian reward noise, and the bench's chain.

use crate::normal::box_muller;
use crate::rng::Rng;
use rand::RngExt;

/// A finite Markov decision process with absorbing terminal states.
///
/// Transitions p(s'|s,a) and mean rewards r̄(s,a,s') are dense tables; a sampled reward is
/// r̄(s,a,s') + σ·z with z ~ N(0, 1). Terminal states are absorbing, pay nothing and have value 0:
/// an episode that enters one ends there.
#[derive(Clone, Debug, PartialEq)]
pub struct Mdp {
    n_states: usize,
    n_actions: usize,
    terminal: Vec<bool>,
    /// p(s'|s,a) at `[(s·A + a)·S + s']`.
    p: Vec<f64>,
    /// r̄(s,a,s') at the same index, in reward units.
    r: Vec<f64>,
    /// σ, the standard deviation of the reward noise, in reward units.
    reward_sd: f64,
    /// For sampling: per (s,a), the successors with p > 0 and their cumulative probabilities.
    outcomes: Vec<Vec<(usize, f64)>>,
}

impl Mdp {
    /// An MDP from its tables (`p` and `r` indexed `[(s·A + a)·S + s']`).
    ///
    /// Panics if a row of `p` is not a distribution (this is a programming error, not input).
    pub fn new(
        n_states: usize,
        n_actions: usize,
        terminal: Vec<bool>,
        p: Vec<f64>,
        r: Vec<f64>,
        reward_sd: f64,
    ) -> Self {
        let (s, a) = (n_states, n_actions);
        assert_eq!(terminal.len(), s, "one terminal flag per state");
        assert_eq!(p.len(), s * a * s, "p is S·A·S");
        assert_eq!(r.len(), s * a * s, "r is S·A·S");
        let outcomes = (0..s * a)
            .map(|row| {
                let probs = &p[row * s..(row + 1) * s];
                assert!(probs.iter().all(|x| *x >= 0.0), "probabilities are ≥ 0");
                let total: f64 = probs.iter().sum();
                assert!((total - 1.0).abs() < 1e-9, "row {row} of p sums to {total}");
                let mut cum = 0.0;
                probs
                    .iter()
                    .enumerate()
                    .filter(|(_, x)| **x > 0.0)
                    .map(|(next, x)| {
                        cum += x;
                        (next, cum)
                    })
                    .collect()
            })
            .collect();
        Mdp {
            n_states,
            n_actions,
            terminal,
            p,
            r,
            reward_sd: reward_sd.max(0.0),
            outcomes,
        }
    }

    /// Number of states, terminal ones included.
    pub fn n_states(&self) -> usize {
        self.n_states
    }

    /// Number of actions (the same in every state).
    pub fn n_actions(&self) -> usize {
        self.n_actions
    }

    /// Whether `s` is terminal (absorbing, value 0).
    pub fn is_terminal(&self, s: usize) -> bool {
        self.terminal[s]
    }

    /// The terminal flags of all states.
    pub fn terminal(&self) -> &[bool] {
        &self.terminal
    }

    fn idx(&self, s: usize, a: usize, next: usize) -> usize {
        (s * self.n_actions + a) * self.n_states + next
    }

    /// p(s'|s,a).
    pub fn prob(&self, s: usize, a: usize, next: usize) -> f64 {
        self.p[self.idx(s, a, next)]
    }

    /// The mean reward r̄(s,a,s') of a transition, in reward units.
    pub fn mean_reward(&self, s: usize, a: usize, next: usize) -> f64 {
        self.r[self.idx(s, a, next)]
    }

    /// The expected reward R(s,a) = Σ_s' p(s'|s,a) r̄(s,a,s').
    pub fn expected_reward(&self, s: usize, a: usize) -> f64 {
        (0..self.n_states)
            .map(|n| self.prob(s, a, n) * self.mean_reward(s, a, n))
            .sum()
    }

    /// σ, the standard deviation of the Gaussian reward noise, in reward units.
    pub fn reward_sd(&self) -> f64 {
        self.reward_sd
    }

    /// Sets the reward noise σ ≥ 0 (negative values are taken as 0).
    pub fn set_reward_sd(&mut self, sd: f64) {
        self.reward_sd = sd.max(0.0);
    }

    /// Samples one transition from non-terminal `s` under `a`: (s', noisy reward).
    pub fn step(&self, s: usize, a: usize, rng: &mut Rng) -> (usize, f64) {
        let outcomes = &self.outcomes[s * self.n_actions + a];
        let u: f64 = rng.random();
        let next = outcomes
            .iter()
            .find(|(_, cum)| u < *cum)
            .or(outcomes.last())
            .expect("every row of p has at least one successor")
            .0;
        let noise: f64 = if self.reward_sd > 0.0 {
            box_muller(rng)
        } else {
            0.0
        };
        (next, self.mean_reward(s, a, next) + self.reward_sd * noise)
    }
}

/// The hand-designed chain the experiments run on (see [`chain`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChainSpec {
    /// Number of non-terminal states 0 … length−1; state `length` is the goal.
    pub length: usize,
    /// Probability that an action moves the agent the way it points.
    pub forward: f64,
    /// Probability that the agent stays put; it slips the other way with 1 − forward − stay.
    pub stay: f64,
    /// Mean reward of every step (a time cost when negative), in reward units.
    pub step_reward: f64,
    /// Extra mean reward for entering the goal, in reward units.
    pub goal_reward: f64,
    /// σ of the Gaussian noise added to every reward, in reward units.
    pub reward_sd: f64,
}

impl Default for ChainSpec {
    /// Ten states, moves succeed 70 % of the time (20 % stay, 10 % slip back), a step costs
    /// 0.1, the goal pays 10, rewards carry noise of σ = 1.
    fn default() -> Self {
        ChainSpec {
            length: 10,
            forward: 0.7,
            stay: 0.2,
            step_reward: -0.1,
            goal_reward: 10.0,
            reward_sd: 1.0,
        }
    }
}

/// Action 0 of the chain: step towards state 0.
pub const LEFT: usize = 0;
/// Action 1 of the chain: step towards the goal.
pub const RIGHT: usize = 1;

/// A corridor of `length` states with the goal (terminal) beyond its right end.
///
/// Action [`RIGHT`] moves s → s+1 with probability `forward`, leaves s unchanged with `stay`
/// and slips to s−1 otherwise; [`LEFT`] is its mirror image. State 0 is a wall: a move below it
/// stays at 0. Moving right from state length−1 enters the goal, which ends the episode and
/// pays `goal_reward` on top of the step reward.
pub fn chain(spec: &ChainSpec) -> Mdp {
    let n = spec.length.max(1);
    let s_count = n + 1;
    let goal = n;
    let back = (1.0 - spec.forward - spec.stay).max(0.0);
    let mut p = vec![0.0; s_count * 2 * s_count];
    let mut r = vec![0.0; s_count * 2 * s_count];
    let mut terminal = vec![false; s_count];
    terminal[goal] = true;
    for s in 0..s_count {
        for a in [LEFT, RIGHT] {
            let row = (s * 2 + a) * s_count;
            if s == goal {
                p[row + goal] = 1.0; // absorbing; never stepped from
                continue;
            }
            let dir: isize = if a == RIGHT { 1 } else { -1 };
            for (shift, prob) in [(dir, spec.forward), (0, spec.stay), (-dir, back)] {
                let next = (s as isize + shift).max(0) as usize;
                p[row + next] += prob;
            }
            for next in 0..s_count {
                r[row + next] =
                    spec.step_reward + if next == goal { spec.goal_reward } else { 0.0 };
            }
        }
    }
    Mdp::new(s_count, 2, terminal, p, r, spec.reward_sd)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chain_rows_are_distributions_and_the_goal_is_reachable() {
        let m = chain(&ChainSpec::default());
        assert_eq!(m.n_states(), 11);
        assert!(m.is_terminal(10) && !m.is_terminal(9));
        assert!((m.prob(9, RIGHT, 10) - 0.7).abs() < 1e-15);
        // At the wall, the slip and the forward move of LEFT both land on 0.
        assert!((m.prob(0, LEFT, 0) - 0.9).abs() < 1e-15);
        assert!((m.expected_reward(9, RIGHT) - (-0.1 + 0.7 * 10.0)).abs() < 1e-12);
    }

    #[test]
    fn sampled_transitions_follow_p() {
        let mut m = chain(&ChainSpec::default());
        m.set_reward_sd(0.0);
        let mut rng = crate::rng::seeded(1);
        let n = 20_000;
        let mut counts = [0usize; 3];
        for _ in 0..n {
            let (next, reward) = m.step(4, RIGHT, &mut rng);
            counts[next + 1 - 4] += 1;
            assert_eq!(reward, -0.1);
        }
        for (c, p) in counts.iter().zip([0.1, 0.2, 0.7]) {
            let f = *c as f64 / n as f64;
            let se = (p * (1.0 - p) / n as f64).sqrt();
            assert!((f - p).abs() < 4.0 * se, "frequency {f} vs {p}");
        }
    }
}
