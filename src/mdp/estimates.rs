//! Every advantage estimator's value on the same sampled continuations, via crate::estimators.

use super::sampler::{Path, Trajectories};
use crate::estimators::kstep::k_step;
use crate::estimators::{StepEnd, discounted_returns, gae, td_residuals};

/// Which estimators to compute: k-step for k = 1 … `max_k`, and GAE for each λ in `lambdas`.
///
/// The 1-step TD residual and the Monte Carlo estimator are always computed.
#[derive(Clone, Debug, PartialEq)]
pub struct EstimatorSet {
    /// Largest k of the k-step estimators Â^(k) (k = 1 … max_k).
    pub max_k: usize,
    /// The λ values of the GAE(γ, λ) estimators, each in [0, 1].
    pub lambdas: Vec<f64>,
}

impl EstimatorSet {
    /// `points` evenly spaced λ from 0 to 1 inclusive (at least 2).
    pub fn lambda_grid(points: usize) -> Vec<f64> {
        let n = points.max(2);
        (0..n).map(|i| i as f64 / (n - 1) as f64).collect()
    }
}

/// One estimator of A^π(s_t, a_t).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Estimator {
    /// The TD residual δ_t = r_t + γ V̂(s_{t+1}) − V̂(s_t).
    Td,
    /// Σ_l γ^l r_{t+l} − V̂(s_t) to the episode's end (bootstrapping only if cut).
    MonteCarlo,
    /// Â^(k) = Σ_{l<k} γ^l δ_{t+l}, k ≥ 1.
    KStep(usize),
    /// GAE(γ, λ) with λ the `j`-th entry of [`EstimatorSet::lambdas`].
    Gae(usize),
}

/// The estimates of every estimator, one entry per continuation, all on the same paths.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct EstimatorValues {
    /// δ_t per continuation.
    pub td: Vec<f64>,
    /// The Monte Carlo advantage per continuation.
    pub mc: Vec<f64>,
    /// `k_step[k−1][i]` = Â^(k) of continuation i.
    pub k_step: Vec<Vec<f64>>,
    /// `gae[j][i]` = GAE(γ, λ_j) of continuation i.
    pub gae: Vec<Vec<f64>>,
}

impl EstimatorValues {
    /// Empty columns for `set`.
    pub fn new(set: &EstimatorSet) -> Self {
        EstimatorValues {
            td: Vec::new(),
            mc: Vec::new(),
            k_step: vec![Vec::new(); set.max_k],
            gae: vec![Vec::new(); set.lambdas.len()],
        }
    }

    /// Number of continuations scored.
    pub fn len(&self) -> usize {
        self.td.len()
    }

    /// Whether none are.
    pub fn is_empty(&self) -> bool {
        self.td.is_empty()
    }

    /// The estimates of `which`, one per continuation. Panics for a k or λ index not computed.
    pub fn column(&self, which: Estimator) -> &[f64] {
        match which {
            Estimator::Td => &self.td,
            Estimator::MonteCarlo => &self.mc,
            Estimator::KStep(k) => &self.k_step[k - 1],
            Estimator::Gae(j) => &self.gae[j],
        }
    }

    /// Drops every estimate (keeps the memory).
    pub fn clear(&mut self) {
        self.td.clear();
        self.mc.clear();
        self.k_step.iter_mut().for_each(Vec::clear);
        self.gae.iter_mut().for_each(Vec::clear);
    }
}

/// Reusable buffers for scoring paths, so the hot loop does not allocate its inputs.
#[derive(Clone, Debug, Default)]
pub struct Scratch {
    values: Vec<f64>,
    ends: Vec<StepEnd>,
}

/// Scores one continuation with critic V̂ (`critic[s]`) and discount γ, appending to `out`.
///
/// Every number comes from [`crate::estimators`]: the residuals from `td_residuals`, Â^(k) from
/// `k_step`, Monte Carlo from `discounted_returns`, GAE from `gae`.
pub fn score_path(
    path: &Path<'_>,
    critic: &[f64],
    gamma: f64,
    set: &EstimatorSet,
    scratch: &mut Scratch,
    out: &mut EstimatorValues,
) {
    let n = path.rewards.len();
    scratch.values.clear();
    scratch
        .values
        .extend(path.states.iter().map(|s| critic[*s as usize]));
    scratch.ends.clear();
    scratch.ends.resize(n, StepEnd::Continues);
    let last_value = critic[path.last_state];
    if let Some(end) = scratch.ends.last_mut() {
        *end = if path.terminated {
            StepEnd::Terminated
        } else {
            StepEnd::Truncated {
                next_value: last_value,
            }
        };
    }
    let (r, v, e) = (path.rewards, &scratch.values[..], &scratch.ends[..]);
    let deltas = td_residuals(r, v, e, last_value, gamma);
    out.td.push(deltas[0]);
    out.mc
        .push(discounted_returns(r, e, last_value, gamma)[0] - v[0]);
    for (k, col) in out.k_step.iter_mut().enumerate() {
        col.push(k_step(&deltas, gamma, k + 1));
    }
    for (lambda, col) in set.lambdas.iter().zip(out.gae.iter_mut()) {
        col.push(gae(r, v, e, last_value, gamma, *lambda).advantages[0]);
    }
}

/// Scores continuations `from..` of `paths` (those not scored yet), appending to `out`.
pub fn score_from(
    paths: &Trajectories,
    from: usize,
    critic: &[f64],
    gamma: f64,
    set: &EstimatorSet,
    scratch: &mut Scratch,
    out: &mut EstimatorValues,
) {
    for i in from..paths.len() {
        score_path(&paths.path(i), critic, gamma, set, scratch, out);
    }
}
