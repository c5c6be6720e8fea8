//! The cached experiment behind the estimator widgets: one MDP, policy, critic and sample set.
//!
//! Sampling appends continuations and scores only the new ones; changing the critic or γ
//! re-scores the stored paths without drawing new ones; only a new seed, policy or start
//! state throws the paths away.

use super::critic::CriticError;
use super::estimates::{Estimator, EstimatorSet, EstimatorValues, Scratch, score_from};
use super::exact::{ExactBias, ExactValues, solve_values};
use super::gae_moments::{gae_bias_formula, gae_variance_formula};
use super::model::{ChainSpec, Mdp, RIGHT, chain};
use super::policy::Policy;
use super::sampler::{Start, Trajectories, sample_into};
use super::stats::Summary;

/// What an estimator's bias is measured against.
///
/// Every estimator here subtracts the critic's V̂(s_t). For the policy gradient that term is a
/// baseline and changes nothing in expectation (E_a[∇ log π(a|s_t)] = 0), so the paper calls an
/// estimator unbiased ("γ-just") when only its *other* terms are right on average. That is
/// [`Reference::Baselined`]: the target Q^π(s_t,a_t) − V̂(s_t). Against the plain advantage
/// ([`Reference::Advantage`]) every estimator is off by the same −err(s_t) as well.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reference {
    /// Q^π(s_t, a_t) − V̂(s_t): A^π with the critic's value of s_t as the baseline. Monte Carlo is
    /// unbiased against it for any critic; TD's bias is γ E[err(s_{t+1})].
    Baselined,
    /// A^π(s_t, a_t) itself. TD's bias is γ E[err(s_{t+1})] − err(s_t); Monte Carlo's −err(s_t).
    Advantage,
}

/// The settings of an experiment.
#[derive(Clone, Debug, PartialEq)]
pub struct BenchConfig {
    /// Discount γ ∈ [0, 1] (γ = 1 needs a policy that terminates).
    pub gamma: f64,
    /// The state s_t whose advantage is estimated.
    pub state: usize,
    /// The action a_t whose advantage is estimated.
    pub action: usize,
    /// The critic's error.
    pub critic: CriticError,
    /// Which estimators to compute.
    pub estimators: EstimatorSet,
    /// Longest continuation, in steps; longer ones are cut (and bootstrap from V̂).
    pub max_steps: usize,
    /// Seed of the continuations.
    pub seed: u64,
    /// What bias is measured against.
    pub reference: Reference,
}

impl Default for BenchConfig {
    /// γ = 0.99, A^π(4, right), a perfect critic, k ≤ 30, λ on a 21-point grid, paths of at
    /// most 2000 steps (the default chain ends long before: about 50 steps on average), bias
    /// measured against the baselined advantage.
    fn default() -> Self {
        BenchConfig {
            gamma: 0.99,
            state: 4,
            action: RIGHT,
            critic: CriticError::NONE,
            estimators: EstimatorSet {
                max_k: 30,
                lambdas: EstimatorSet::lambda_grid(21),
            },
            max_steps: 2000,
            seed: 1,
            reference: Reference::Baselined,
        }
    }
}

/// The experiment: exact values, the critic, the stored paths and every estimator's values.
#[derive(Clone, Debug)]
pub struct Bench {
    mdp: Mdp,
    policy: Policy,
    config: BenchConfig,
    exact: ExactValues,
    critic: Vec<f64>,
    bias: ExactBias,
    paths: Trajectories,
    values: EstimatorValues,
    scratch: Scratch,
}

/// The default policy on the chain: right with probability 0.6 in every state.
pub fn chain_policy(mdp: &Mdp) -> Policy {
    Policy::constant(mdp.n_states(), &[0.4, 0.6])
}

impl Bench {
    /// An experiment on `mdp` under `policy` with `config`, no samples yet.
    ///
    /// Panics if the values cannot be solved (γ = 1 with a policy that never ends).
    pub fn new(mdp: Mdp, policy: Policy, config: BenchConfig) -> Self {
        let exact = solve_values(&mdp, &policy, config.gamma).expect("the policy's values exist");
        let mut b = Bench {
            critic: Vec::new(),
            bias: ExactBias::new(
                &mdp,
                &policy,
                &exact,
                &exact.v,
                (config.state, config.action),
            ),
            values: EstimatorValues::new(&config.estimators),
            paths: Trajectories::new(),
            scratch: Scratch::default(),
            mdp,
            policy,
            config,
            exact,
        };
        b.refresh_critic();
        b
    }

    /// The default chain ([`ChainSpec::default`]) under [`chain_policy`] with `config`.
    pub fn chain(config: BenchConfig) -> Self {
        let mdp = chain(&ChainSpec::default());
        let policy = chain_policy(&mdp);
        Bench::new(mdp, policy, config)
    }

    /// Draws `count` more continuations and scores them (the others are left as they are).
    pub fn sample(&mut self, count: usize) {
        let from = self.paths.len();
        let c = &self.config;
        let start = Start::StateAction(c.state, c.action);
        sample_into(
            &mut self.paths,
            &self.mdp,
            &self.policy,
            start,
            c.max_steps,
            c.seed,
            (from as u64, count as u64),
        );
        self.score(from);
    }

    /// Forgets all continuations; the next [`Bench::sample`] starts the seed's sequence again.
    pub fn reset(&mut self) {
        self.paths.clear();
        self.values.clear();
    }

    /// A new seed: forgets the continuations drawn with the old one.
    pub fn set_seed(&mut self, seed: u64) {
        if seed != self.config.seed {
            self.config.seed = seed;
            self.reset();
        }
    }

    /// A new critic error: re-scores the stored paths (no new sampling).
    pub fn set_critic(&mut self, critic: CriticError) {
        if critic != self.config.critic {
            self.config.critic = critic;
            self.refresh_critic();
        }
    }

    /// A new discount: re-solves the exact values and re-scores the stored paths.
    pub fn set_gamma(&mut self, gamma: f64) {
        if gamma != self.config.gamma {
            self.config.gamma = gamma;
            self.exact =
                solve_values(&self.mdp, &self.policy, gamma).expect("the policy's values exist");
            self.refresh_critic();
        }
    }

    /// A new policy (e.g. a softmax of other logits): re-solves and drops the paths.
    pub fn set_policy(&mut self, policy: Policy) {
        self.policy = policy;
        self.exact = solve_values(&self.mdp, &self.policy, self.config.gamma)
            .expect("the policy's values exist");
        self.reset();
        self.refresh_critic();
    }

    /// New estimators to compute: re-scores the stored paths.
    pub fn set_estimators(&mut self, set: EstimatorSet) {
        if set != self.config.estimators {
            self.config.estimators = set;
            self.rescore();
        }
    }

    /// Rebuilds V̂ and the exact biases from the current values and error, then re-scores.
    fn refresh_critic(&mut self) {
        let c = &self.config;
        self.critic = c.critic.apply(&self.exact.v, self.mdp.terminal());
        self.bias = ExactBias::new(
            &self.mdp,
            &self.policy,
            &self.exact,
            &self.critic,
            (c.state, c.action),
        );
        self.rescore();
    }

    fn rescore(&mut self) {
        self.values = EstimatorValues::new(&self.config.estimators);
        self.score(0);
    }

    fn score(&mut self, from: usize) {
        let c = &self.config;
        score_from(
            &self.paths,
            from,
            &self.critic,
            c.gamma,
            &c.estimators,
            &mut self.scratch,
            &mut self.values,
        );
    }

    /// The settings.
    pub fn config(&self) -> &BenchConfig {
        &self.config
    }

    /// The MDP.
    pub fn mdp(&self) -> &Mdp {
        &self.mdp
    }

    /// The policy.
    pub fn policy(&self) -> &Policy {
        &self.policy
    }

    /// The exact V^π, Q^π for the current γ.
    pub fn exact(&self) -> &ExactValues {
        &self.exact
    }

    /// V̂ per state.
    pub fn critic(&self) -> &[f64] {
        &self.critic
    }

    /// The stored continuations.
    pub fn paths(&self) -> &Trajectories {
        &self.paths
    }

    /// Number of continuations drawn.
    pub fn samples(&self) -> usize {
        self.paths.len()
    }

    /// Every estimator's values on the stored continuations.
    pub fn values(&self) -> &EstimatorValues {
        &self.values
    }

    /// A^π(s_t, a_t), what every estimator aims at.
    pub fn true_advantage(&self) -> f64 {
        self.exact.advantage(self.config.state, self.config.action)
    }

    /// Sets what bias is measured against (nothing is re-sampled or re-scored).
    pub fn set_reference(&mut self, reference: Reference) {
        self.config.reference = reference;
    }

    /// err(s_t) = V̂(s_t) − V^π(s_t), the critic's error at the start state.
    pub fn start_error(&self) -> f64 {
        let s = self.config.state;
        self.critic[s] - self.exact.v[s]
    }

    /// The value the estimators are scored against, per [`Reference`].
    pub fn target(&self) -> f64 {
        match self.config.reference {
            Reference::Advantage => self.true_advantage(),
            Reference::Baselined => self.true_advantage() - self.start_error(),
        }
    }

    /// λ of GAE column `j`.
    pub fn lambda(&self, j: usize) -> f64 {
        self.config.estimators.lambdas[j]
    }

    /// The measured statistics of `which` against [`Bench::target`].
    pub fn summary(&self, which: Estimator) -> Summary {
        Summary::of(self.values.column(which), self.target())
    }

    /// GAE(γ, λ)'s bias at the bench's pair against Q^{π,γ}(s_t, a_t) − V̂(s_t), from the closed
    /// form Σ_k (1−λ)λ^{k−1} γ^k E[e(s_{t+k})] with the paths' step limit as the horizon
    /// ([`gae_bias_formula`]; the reference setting does not change it).
    pub fn gae_bias_formula(&self, lambda: f64) -> f64 {
        let c = &self.config;
        gae_bias_formula(
            &self.mdp,
            &self.policy,
            &self.exact,
            &self.critic,
            lambda,
            (c.state, c.action),
            c.max_steps,
        )
    }

    /// GAE(γ, λ)'s variance at the bench's pair if the critic were exact, from the closed form
    /// Σ_l (γλ)^{2l} E[Var δ_{t+l}] ([`gae_variance_formula`]), reward units squared.
    pub fn gae_variance_formula(&self, lambda: f64) -> f64 {
        let c = &self.config;
        gae_variance_formula(
            &self.mdp,
            &self.policy,
            &self.exact,
            lambda,
            (c.state, c.action),
            c.max_steps,
        )
    }

    /// The exact expected bias E[Â] − target of `which` with the current critic.
    ///
    /// (Up to the step-limit cut, which the default settings make negligible.)
    pub fn exact_bias(&self, which: Estimator) -> f64 {
        let against_advantage = match which {
            Estimator::Td => self.bias.td(),
            Estimator::MonteCarlo => self.bias.gae(1.0),
            Estimator::KStep(k) => self.bias.k_step(k),
            Estimator::Gae(j) => self.bias.gae(self.lambda(j)),
        };
        match self.config.reference {
            Reference::Advantage => against_advantage,
            Reference::Baselined => against_advantage + self.start_error(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::estimators::{StepEnd, gae};
    use crate::mdp::critic::ErrorKind;

    fn bench_with(critic: CriticError, n: usize) -> Bench {
        let mut b = Bench::chain(BenchConfig {
            critic,
            estimators: EstimatorSet {
                max_k: 8,
                lambdas: vec![0.0, 0.5, 0.9, 1.0],
            },
            ..BenchConfig::default()
        });
        b.sample(n);
        b
    }

    fn assert_within(measured: &Summary, expected_bias: f64, what: &str) {
        let z = (measured.bias - expected_bias) / measured.se_bias;
        assert!(
            z.abs() < 4.0,
            "{what}: measured bias {:.4} ± {:.4}, expected {expected_bias:.4} (z = {z:.2})",
            measured.bias,
            measured.se_bias
        );
    }

    #[test]
    fn monte_carlo_is_unbiased_for_any_critic() {
        for critic in [
            CriticError::NONE,
            CriticError::of_kind(ErrorKind::Noise, 3.0, 4),
            CriticError::of_kind(ErrorKind::Offset, -2.0, 0),
        ] {
            let b = bench_with(critic, 3000);
            assert_within(&b.summary(Estimator::MonteCarlo), 0.0, "MC");
            assert_within(&b.summary(Estimator::Gae(3)), 0.0, "GAE λ=1");
        }
    }

    #[test]
    fn td_k_step_and_gae_are_unbiased_with_the_true_values() {
        let b = bench_with(CriticError::NONE, 3000);
        assert_within(&b.summary(Estimator::Td), 0.0, "TD");
        for k in [1, 3, 8] {
            assert_within(&b.summary(Estimator::KStep(k)), 0.0, "k-step");
        }
        for j in 0..4 {
            assert_within(&b.summary(Estimator::Gae(j)), 0.0, "GAE");
        }
    }

    #[test]
    fn td_bias_with_a_wrong_critic_matches_the_exact_bias() {
        // The first noise field (by seed) that is clearly wrong both at s_t and one step on.
        let visibly_wrong = (0..100)
            .map(|seed| CriticError::of_kind(ErrorKind::Noise, 3.0, seed))
            .find(|c| {
                let mut b = bench_with(*c, 0);
                let baselined = b.exact_bias(Estimator::Td);
                b.set_reference(Reference::Advantage);
                baselined.abs() > 1.0 && b.exact_bias(Estimator::Td).abs() > 1.0
            })
            .expect("some seed gives a visibly wrong critic");
        let mut b = bench_with(visibly_wrong, 3000);
        // The closed form by hand: E[δ] − A = γ E[err(s')] − err(s) over the successors.
        let (s, a, g) = (4, RIGHT, b.config().gamma);
        let err_all: Vec<f64> = (0..b.mdp().n_states())
            .map(|k| b.critic()[k] - b.exact().value(k))
            .collect();
        let err = |k: usize| err_all[k];
        let ahead: f64 = (0..b.mdp().n_states())
            .map(|k| b.mdp().prob(s, a, k) * err(k))
            .sum();
        b.set_reference(Reference::Advantage);
        let exact = b.exact_bias(Estimator::Td);
        assert!((exact - (g * ahead - err(s))).abs() < 1e-12, "{exact}");
        assert!(
            exact.abs() > 1.0,
            "the test needs a visibly wrong critic: {exact}"
        );
        assert_within(&b.summary(Estimator::Td), exact, "TD vs A");
        assert_within(&b.summary(Estimator::MonteCarlo), -err(s), "MC vs A");
        b.set_reference(Reference::Baselined);
        let exact = b.exact_bias(Estimator::Td);
        assert!((exact - g * ahead).abs() < 1e-12, "{exact}");
        assert!(
            exact.abs() > 1.0,
            "the test needs a visibly wrong critic: {exact}"
        );
        assert_within(&b.summary(Estimator::Td), exact, "TD vs Q − V̂");
        for k in [2, 5] {
            let which = Estimator::KStep(k);
            assert_within(&b.summary(which), b.exact_bias(which), "k-step");
        }
        for j in 0..3 {
            let which = Estimator::Gae(j);
            assert_within(&b.summary(which), b.exact_bias(which), "GAE");
        }
    }

    #[test]
    fn sampled_estimates_agree_with_gae_called_directly() {
        let b = bench_with(CriticError::of_kind(ErrorKind::Noise, 1.0, 2), 20);
        let g = b.config().gamma;
        for i in 0..b.samples() {
            let p = b.paths().path(i);
            let v: Vec<f64> = p.states.iter().map(|s| b.critic()[*s as usize]).collect();
            let mut ends = vec![StepEnd::Continues; v.len()];
            *ends.last_mut().unwrap() = StepEnd::Terminated;
            assert!(p.terminated);
            for (j, lambda) in [0.0, 0.5, 0.9, 1.0].iter().enumerate() {
                let direct = gae(p.rewards, &v, &ends, 0.0, g, *lambda).advantages[0];
                let scored = b.values().gae[j][i];
                assert!(
                    (scored - direct).abs() <= 1e-12 * (1.0 + direct.abs()),
                    "path {i} λ={lambda}: {scored} vs {direct}"
                );
                let along = crate::mdp::estimates::gae_along_path(&p, b.critic(), g, *lambda);
                assert_eq!(along[0], direct);
            }
            assert_eq!(b.values().td[i], b.values().gae[0][i], "λ = 0 is δ_t");
            assert!((b.values().mc[i] - b.values().gae[3][i]).abs() < 1e-9);
            assert_eq!(b.values().k_step[0][i], b.values().td[i]);
        }
    }

    #[test]
    fn changing_the_critic_rescored_without_resampling() {
        let mut b = bench_with(CriticError::NONE, 50);
        let before = b.values().td.clone();
        let paths = b.paths().clone();
        b.set_critic(CriticError::of_kind(ErrorKind::Offset, 1.0, 0));
        assert_eq!(b.paths(), &paths);
        assert_ne!(b.values().td, before);
        b.set_critic(CriticError::NONE);
        assert_eq!(b.values().td, before);
        b.set_gamma(0.9);
        assert_eq!(b.samples(), 50);
        b.set_seed(2);
        assert_eq!(b.samples(), 0);
    }
}
