//! The experiment bench: a small MDP whose true values are known exactly, a critic with a
//! settable error, and samplers that score every advantage estimator on the same continuations.
//!
//! The pieces, bottom up: [`model`] (the MDP and the default chain), [`policy`] (π as a table,
//! or a softmax of logits), [`linalg`] (Gaussian elimination), [`exact`] (V^π, Q^π, A^π and
//! exact expected biases), [`gae_moments`] (the exact mean and variance of GAE and the closed
//! forms they equal), [`critic`] (V̂ = V^π + error), [`sampler`] (seeded continuations),
//! [`estimates`] (TD, k-step, Monte Carlo and GAE on those continuations, through
//! [`crate::estimators`]), [`stats`] (bias, variance, MSE and their standard errors), and
//! [`experiment_cache`] (all of it cached behind one object, [`Bench`], for the widgets).
//!
//! Typical use (a widget's model):
//!
//! ```text
//! let mut b = Bench::chain(BenchConfig::default());    // chain, π(right) = 0.6, A^π(4, right)
//! b.sample(100);                                       // 100 seeded continuations, scored
//! let td = b.summary(Estimator::Td);                   // bias, variance, MSE, their SEs
//! b.set_critic(CriticError::of_kind(ErrorKind::Noise, 1.0, seed));  // re-scores, no resampling
//! b.exact_bias(Estimator::Gae(j));                     // closed-form expected bias
//! ```
//!
//! Lower level, for other experiments (e.g. policy gradients with a softmax policy):
//! [`chain`] / [`Mdp::new`], [`Policy::softmax`] and [`Policy::softmax_grad_log_prob`],
//! [`solve_values`] (exact V, Q, A for any γ), [`exact::policy_transitions`],
//! [`sample_into`] with [`Start::State`] (the first action drawn from π; actions are stored),
//! [`estimates::score_path`] and [`Summary::of`].
//!
//! Bias is measured against [`Bench::target`]: by default ([`Reference::Baselined`]) the
//! advantage with the critic's own V̂(s_t) as baseline, Q^π(s_t,a_t) − V̂(s_t), since that term
//! cancels in the policy gradient; [`Reference::Advantage`] measures against A^π itself.
//!
//! Conventions: states and actions are `usize` indices; tables are row-major (`[s·A + a]`,
//! `[(s·A + a)·S + s']`); terminal states are absorbing with V = Q = 0 and V̂ = 0; rewards
//! are in arbitrary "reward units"; every random draw takes a seed.

pub mod critic;
pub mod estimates;
pub mod exact;
pub mod experiment_cache;
pub mod gae_moments;
pub mod linalg;
pub mod model;
pub mod policy;
pub mod sampler;
pub mod stats;

pub use critic::{CriticError, CriticKnob, ErrorKind};
pub use estimates::{Estimator, EstimatorSet, EstimatorValues, path_inputs, path_inputs_into};
pub use exact::{ExactBias, ExactValues, solve_values};
pub use experiment_cache::{Bench, BenchConfig, Reference, chain_policy};
pub use model::{ChainSpec, LEFT, Mdp, RIGHT, chain};
pub use policy::Policy;
pub use sampler::{Path, Start, Trajectories, sample_into};
pub use stats::Summary;
