//! Seeded continuations of an episode from a chosen (s_t, a_t), stored flat for reuse.
//!
//! Trajectories do not depend on γ or on the critic, so a widget samples once and re-scores the
//! same paths whenever those change.

use super::model::Mdp;
use super::policy::Policy;
use crate::rng;

/// Many sampled continuations, each a run of (state, action, reward) steps, stored flat.
///
/// Step j of continuation i is at index `offsets[i] + j`; its first step is the chosen
/// (s_t, a_t). A continuation ends in a terminal state or is cut after the step limit.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trajectories {
    states: Vec<u32>,
    actions: Vec<u32>,
    rewards: Vec<f64>,
    offsets: Vec<usize>,
    last_states: Vec<u32>,
    terminated: Vec<bool>,
}

/// One continuation, borrowed from [`Trajectories`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Path<'a> {
    /// s_t, s_{t+1}, … (one per step).
    pub states: &'a [u32],
    /// a_t, a_{t+1}, … (one per step).
    pub actions: &'a [u32],
    /// r_t, r_{t+1}, … (one per step), noise included, in reward units.
    pub rewards: &'a [f64],
    /// The state reached after the last step.
    pub last_state: usize,
    /// Whether that state is terminal (otherwise the step limit cut the path).
    pub terminated: bool,
}

impl Trajectories {
    /// No continuations yet.
    pub fn new() -> Self {
        Trajectories {
            offsets: vec![0],
            ..Default::default()
        }
    }

    /// Number of continuations.
    pub fn len(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Steps over all continuations.
    pub fn total_steps(&self) -> usize {
        self.rewards.len()
    }

    /// Forgets every continuation (keeps the memory for reuse).
    pub fn clear(&mut self) {
        self.states.clear();
        self.actions.clear();
        self.rewards.clear();
        self.offsets.clear();
        self.offsets.push(0);
        self.last_states.clear();
        self.terminated.clear();
    }

    /// Continuation `i`.
    pub fn path(&self, i: usize) -> Path<'_> {
        let (a, b) = (self.offsets[i], self.offsets[i + 1]);
        Path {
            states: &self.states[a..b],
            actions: &self.actions[a..b],
            rewards: &self.rewards[a..b],
            last_state: self.last_states[i] as usize,
            terminated: self.terminated[i],
        }
    }

    /// Appends one continuation, sampled with its own generator `rng`.
    fn push_sampled(
        &mut self,
        mdp: &Mdp,
        policy: &Policy,
        start: Start,
        max_steps: usize,
        rng: &mut rng::Rng,
    ) {
        let (mut s, mut a) = match start {
            Start::StateAction(s, a) => (s, a),
            Start::State(s) => (s, policy.sample(s, rng)),
        };
        let mut steps = 0;
        while steps < max_steps.max(1) && !mdp.is_terminal(s) {
            if steps > 0 {
                a = policy.sample(s, rng);
            }
            let (next, reward) = mdp.step(s, a, rng);
            self.states.push(s as u32);
            self.actions.push(a as u32);
            self.rewards.push(reward);
            s = next;
            steps += 1;
        }
        self.offsets.push(self.rewards.len());
        self.last_states.push(s as u32);
        self.terminated.push(mdp.is_terminal(s));
    }
}

/// Where each continuation begins.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Start {
    /// In state s with the first action fixed to a (for A^π(s, a) experiments).
    StateAction(usize, usize),
    /// In state s with the first action drawn from π (for policy-gradient experiments).
    State(usize),
}

/// The seed of continuation number `index` of a run seeded `seed` (SplitMix64 mixing).
///
/// Every continuation has its own generator, so drawing 100 at once or one at a time 100
/// times gives the same paths.
pub fn path_seed(seed: u64, index: u64) -> u64 {
    let mut z = seed ^ index.wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Appends continuations number `from … from+count−1` of the run seeded `seed` to `out`.
///
/// Each is at most `max_steps` steps long; the start state must not be terminal.
pub fn sample_into(
    out: &mut Trajectories,
    mdp: &Mdp,
    policy: &Policy,
    start: Start,
    max_steps: usize,
    seed: u64,
    (from, count): (u64, u64),
) {
    for index in from..from + count {
        let mut r = rng::seeded(path_seed(seed, index));
        out.push_sampled(mdp, policy, start, max_steps, &mut r);
    }
}

#[cfg(test)]
mod tests {
    use super::super::model::{ChainSpec, RIGHT, chain};
    use super::*;

    #[test]
    fn batches_and_single_draws_give_the_same_paths() {
        let m = chain(&ChainSpec::default());
        let pi = Policy::constant(m.n_states(), &[0.4, 0.6]);
        let start = Start::StateAction(4, RIGHT);
        let mut all = Trajectories::new();
        sample_into(&mut all, &m, &pi, start, 1000, 5, (0, 10));
        let mut one_by_one = Trajectories::new();
        for i in 0..10 {
            sample_into(&mut one_by_one, &m, &pi, start, 1000, 5, (i, 1));
        }
        assert_eq!(all, one_by_one);
        let p = all.path(3);
        assert_eq!((p.states[0], p.actions[0]), (4, RIGHT as u32));
        assert!(p.terminated && p.last_state == 10);
        // Paths are walks on the chain: each state is next to the one before.
        for w in p.states.windows(2) {
            assert!((w[0] as i64 - w[1] as i64).abs() <= 1);
        }
    }

    #[test]
    fn the_step_limit_cuts_paths() {
        let m = chain(&ChainSpec::default());
        let pi = Policy::constant(m.n_states(), &[1.0, 0.0]); // never heads for the goal
        let mut t = Trajectories::new();
        sample_into(&mut t, &m, &pi, Start::State(2), 25, 1, (0, 3));
        for i in 0..3 {
            let p = t.path(i);
            assert_eq!(p.rewards.len(), 25);
            assert!(!p.terminated);
        }
        t.clear();
        assert!(t.is_empty() && t.total_steps() == 0);
    }
}
