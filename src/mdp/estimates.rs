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
/// `k_step`, Monte Carlo from `discounted_returns`, GAE from `k_step` with discount γλ (see
/// [`gae_at_start`]; equal to `gae`'s first advantage, as the tests check).
pub fn score_path(
    path: &Path<'_>,
    critic: &[f64],
    gamma: f64,
    set: &EstimatorSet,
    scratch: &mut Scratch,
    out: &mut EstimatorValues,
) {
    let last_value = fill_inputs(path, critic, scratch);
    let (r, v, e) = (path.rewards, &scratch.values[..], &scratch.ends[..]);
    let deltas = td_residuals(r, v, e, last_value, gamma);
    out.td.push(deltas[0]);
    out.mc
        .push(discounted_returns(r, e, last_value, gamma)[0] - v[0]);
    for (k, col) in out.k_step.iter_mut().enumerate() {
        col.push(k_step(&deltas, gamma, k + 1));
    }
    for (lambda, col) in set.lambdas.iter().zip(out.gae.iter_mut()) {
        col.push(gae_at_start(&deltas, gamma, *lambda));
    }
}

/// GAE(γ, λ) of a path's first step from its residuals: Σ_l (γλ)^l δ_l, which is the k-step
/// sum with discount γλ over the whole path.
///
/// [`crate::estimators::gae`] computes the same number (with every later step's advantage too,
/// in a backward sweep); the tests check the two agree on every sampled path. Scoring only the
/// first step keeps a λ sweep over hundreds of paths within a frame.
pub fn gae_at_start(deltas: &[f64], gamma: f64, lambda: f64) -> f64 {
    k_step(deltas, gamma * lambda, deltas.len())
}

/// The full GAE sweep of a path through [`crate::estimators::gae`]: Â for every step.
pub fn gae_along_path(path: &Path<'_>, critic: &[f64], gamma: f64, lambda: f64) -> Vec<f64> {
    let mut scratch = Scratch::default();
    let last_value = fill_inputs(path, critic, &mut scratch);
    gae(
        path.rewards,
        &scratch.values,
        &scratch.ends,
        last_value,
        gamma,
        lambda,
    )
    .advantages
}

/// Fills V̂(s_t) per step and the end flags of `path` into `scratch`; returns V̂ of the last
/// state (the bootstrap if the path was cut).
fn fill_inputs(path: &Path<'_>, critic: &[f64], scratch: &mut Scratch) -> f64 {
    path_inputs_into(path, critic, &mut scratch.values, &mut scratch.ends)
}

/// The estimators' inputs for `path` under the critic V̂ (`critic[s]`, one value per state):
/// V̂(s_t) for every step and each step's [`StepEnd`] (the last one `Terminated`, or
/// `Truncated` bootstrapping from V̂ of the state reached). Overwrites `values` and `ends`
/// (keeping their memory) and returns V̂ of the state reached after the last step.
pub fn path_inputs_into(
    path: &Path<'_>,
    critic: &[f64],
    values: &mut Vec<f64>,
    ends: &mut Vec<StepEnd>,
) -> f64 {
    values.clear();
    values.extend(path.states.iter().map(|s| critic[*s as usize]));
    ends.clear();
    ends.resize(path.rewards.len(), StepEnd::Continues);
    let last_value = critic[path.last_state];
    if let Some(end) = ends.last_mut() {
        *end = if path.terminated {
            StepEnd::Terminated
        } else {
            StepEnd::Truncated {
                next_value: last_value,
            }
        };
    }
    last_value
}

/// [`path_inputs_into`] into new vectors: (V̂(s_t) per step, each step's end).
pub fn path_inputs(path: &Path<'_>, critic: &[f64]) -> (Vec<f64>, Vec<StepEnd>) {
    let (mut values, mut ends) = (Vec::new(), Vec::new());
    path_inputs_into(path, critic, &mut values, &mut ends);
    (values, ends)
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
