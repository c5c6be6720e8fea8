//! Collecting a batch of experience with the current policy, and turning it into advantages
//! (GAE, or the "no value function" time-dependent baseline) and value targets.
//!
//! Episodes follow one another in the batch. A terminated episode bootstraps from 0; one cut by
//! the time limit bootstraps from V of its final observation ([`StepEnd::Truncated`]); a batch
//! cut mid-episode (in [`BatchSize::Steps`] mode) bootstraps from `last_value`.

use crate::envs::Env;
use crate::estimators::gae::{StepEnd, discounted_returns, gae};
use crate::rl::policy::GaussianPolicy;
use crate::rl::value::ValueFunction;
use crate::rng::Rng;
use rand::Rng as _;
use serde::{Deserialize, Serialize};

/// How much experience one batch holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum BatchSize {
    /// Exactly this many whole episodes (the paper's cart-pole: 20).
    Trajectories(usize),
    /// Exactly this many steps; the last episode may be cut and bootstrapped (the paper's
    /// locomotion runs: 50,000).
    Steps(usize),
}

/// Running mean and variance of observations (Chan et al.'s parallel update), used to
/// normalise the policy's and value function's inputs. Part of a saved agent.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunningNorm {
    /// Observations seen so far.
    pub count: f64,
    /// Mean of each observation component.
    pub mean: Vec<f64>,
    /// Sum of squared deviations from the mean, per component.
    pub m2: Vec<f64>,
    /// Normalised values are clipped to ±clip (in standard deviations).
    pub clip: f64,
}

impl RunningNorm {
    /// Statistics for `dim`-dimensional observations, starting at mean 0, std 1.
    pub fn new(dim: usize) -> Self {
        RunningNorm {
            count: 0.0,
            mean: vec![0.0; dim],
            m2: vec![0.0; dim],
            clip: 10.0,
        }
    }

    /// Standard deviation per component (1 before any data, floored at 1e-8).
    pub fn std(&self) -> Vec<f64> {
        self.m2
            .iter()
            .map(|m2| {
                if self.count < 2.0 {
                    1.0
                } else {
                    (m2 / self.count).sqrt().max(1e-8)
                }
            })
            .collect()
    }

    /// (obs − mean)/std, clipped.
    pub fn normalize(&self, obs: &[f64]) -> Vec<f64> {
        let std = self.std();
        let dim = self.mean.len();
        obs.iter()
            .enumerate()
            .map(|(i, o)| ((o - self.mean[i % dim]) / std[i % dim]).clamp(-self.clip, self.clip))
            .collect()
    }

    /// Makes the statistics symmetric under a signed permutation `map` (one `(source, sign)`
    /// per component, its own inverse): each component's mean and spread become the average of
    /// its own and its image's, so normalising a mirrored observation gives exactly the mirror
    /// of the normalised one. A component mapped to minus itself gets mean 0.
    pub fn symmetrize(&mut self, map: &[(usize, f64)]) {
        let (mean, m2) = (self.mean.clone(), self.m2.clone());
        for (i, &(src, sign)) in map.iter().enumerate() {
            if i < mean.len() && src < mean.len() {
                self.mean[i] = 0.5 * (mean[i] + sign * mean[src]);
                self.m2[i] = 0.5 * (m2[i] + m2[src]);
            }
        }
    }

    /// Folds `n` observations (row-major) into the statistics.
    pub fn update(&mut self, obs: &[f64], n: usize) {
        if n == 0 {
            return;
        }
        let dim = self.mean.len();
        let nb = n as f64;
        for j in 0..dim {
            let col = obs.iter().skip(j).step_by(dim);
            let mean_b = col.clone().sum::<f64>() / nb;
            let m2_b: f64 = col.map(|x| (x - mean_b) * (x - mean_b)).sum();
            let total = self.count + nb;
            let delta = mean_b - self.mean[j];
            self.mean[j] += delta * nb / total;
            self.m2[j] += m2_b + delta * delta * self.count * nb / total;
        }
        self.count += nb;
    }
}

/// One batch of experience, all per-step arrays in time order.
#[derive(Clone, Debug, PartialEq)]
pub struct Batch {
    /// Observation width.
    pub obs_dim: usize,
    /// Action width.
    pub act_dim: usize,
    /// Steps in the batch.
    pub n: usize,
    /// Observations as the policy saw them (normalised if the agent normalises), `n × obs_dim`.
    pub obs: Vec<f64>,
    /// Raw observations from the environment, `n × obs_dim` (to update the normaliser).
    pub raw_obs: Vec<f64>,
    /// Actions sampled, `n × act_dim` (before any clipping the environment does).
    pub actions: Vec<f64>,
    /// Rewards r_t.
    pub rewards: Vec<f64>,
    /// How each step relates to its episode's end (truncations carry V of the final obs).
    pub ends: Vec<StepEnd>,
    /// Index of each step within its episode (0 at a reset).
    pub timesteps: Vec<usize>,
    /// V of the observation after the last step, if that step `Continues` (else 0).
    pub last_value: f64,
    /// Undiscounted return of every episode that ended inside the batch.
    pub episode_returns: Vec<f64>,
    /// Length in steps of every episode that ended inside the batch.
    pub episode_lengths: Vec<usize>,
}

/// How a collected step ended, before the values of final observations are known.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum RawEnd {
    Continues,
    Terminated,
    Truncated(usize), // index into the list of final observations
}

/// Experience as a worker collects it, before any value function has seen it: the per-step
/// arrays of a [`Batch`], plus the observations its bootstraps need.
#[derive(Clone, Debug, PartialEq)]
pub struct Experience {
    /// Observation width.
    pub obs_dim: usize,
    /// Action width.
    pub act_dim: usize,
    /// Steps collected.
    pub n: usize,
    /// Observations as the policy saw them, `n × obs_dim`.
    pub obs: Vec<f64>,
    /// Raw observations from the environment, `n × obs_dim`.
    pub raw_obs: Vec<f64>,
    /// Actions sampled, `n × act_dim`.
    pub actions: Vec<f64>,
    /// Rewards r_t.
    pub rewards: Vec<f64>,
    /// How each step ended.
    pub(crate) ends: Vec<RawEnd>,
    /// Index of each step within its episode.
    pub timesteps: Vec<usize>,
    /// The seen final observations of truncated episodes, row-major (their bootstraps).
    pub finals: Vec<f64>,
    /// The seen observation after the last step, when the collection cut an episode short.
    pub cut: Option<Vec<f64>>,
    /// Undiscounted return of every episode that ended.
    pub episode_returns: Vec<f64>,
    /// Length in steps of every episode that ended.
    pub episode_lengths: Vec<usize>,
}

impl Experience {
    /// No steps yet, for observations `obs_dim` and actions `act_dim` wide.
    pub fn empty(obs_dim: usize, act_dim: usize) -> Self {
        Experience {
            obs_dim,
            act_dim,
            n: 0,
            obs: Vec::new(),
            raw_obs: Vec::new(),
            actions: Vec::new(),
            rewards: Vec::new(),
            ends: Vec::new(),
            timesteps: Vec::new(),
            finals: Vec::new(),
            cut: None,
            episode_returns: Vec::new(),
            episode_lengths: Vec::new(),
        }
    }

    /// The batch this experience makes: V (if any) of each final observation becomes its
    /// truncation's bootstrap, and V of the cut observation the batch's `last_value`; without
    /// V those bootstrap from 0.
    pub fn into_batch(self, value: Option<&ValueFunction>) -> Batch {
        let obs_dim = self.obs_dim;
        let count = self.finals.len() / obs_dim.max(1);
        let final_values = match value {
            Some(v) if count > 0 => v.predict(&self.finals, count),
            _ => vec![0.0; count],
        };
        let ends = self
            .ends
            .iter()
            .map(|e| match e {
                RawEnd::Continues => StepEnd::Continues,
                RawEnd::Terminated => StepEnd::Terminated,
                RawEnd::Truncated(i) => StepEnd::Truncated {
                    next_value: final_values[*i],
                },
            })
            .collect();
        let last_value = match (&self.cut, value) {
            (Some(o), Some(v)) => v.predict(o, 1)[0],
            _ => 0.0,
        };
        Batch {
            obs_dim,
            act_dim: self.act_dim,
            n: self.n,
            obs: self.obs,
            raw_obs: self.raw_obs,
            actions: self.actions,
            rewards: self.rewards,
            ends,
            timesteps: self.timesteps,
            last_value,
            episode_returns: self.episode_returns,
            episode_lengths: self.episode_lengths,
        }
    }
}

/// Runs `policy` in `env` until `size` is reached. Episode seeds come from `rng`, as does the
/// action noise. `value` (if any) supplies the bootstraps at truncations and at a batch cut;
/// without it those bootstrap from 0. `norm` (if any) normalises what the policy sees.
pub fn collect<E: Env>(
    env: &mut E,
    policy: &GaussianPolicy,
    value: Option<&ValueFunction>,
    norm: Option<&RunningNorm>,
    size: BatchSize,
    rng: &mut Rng,
) -> Batch {
    run(env, policy, norm, size, rng).into_batch(value)
}

/// The collection loop of [`collect`], stopping short of the value function: what a
/// collecting worker does ([`crate::rl::segments`]).
pub fn run<E: Env>(
    env: &mut E,
    policy: &GaussianPolicy,
    norm: Option<&RunningNorm>,
    size: BatchSize,
    rng: &mut Rng,
) -> Experience {
    let mut b = Experience::empty(env.observation_dim(), env.action_dim());
    run_into(env, policy, norm, size, rng, &mut b, usize::MAX);
    b
}

/// [`run`] a slice at a time: adds whole episodes (or the last one's share of a step-count
/// batch) to `b` until the batch of `size` is complete or at least `max_steps` steps were
/// added by this call; returns whether the batch is complete. Calls that continue the same
/// `b` with the same generator collect what one [`run`] collects, bit for bit.
pub fn run_into<E: Env>(
    env: &mut E,
    policy: &GaussianPolicy,
    norm: Option<&RunningNorm>,
    size: BatchSize,
    rng: &mut Rng,
    b: &mut Experience,
    max_steps: usize,
) -> bool {
    let obs_dim = b.obs_dim;
    let see = |o: &[f64]| norm.map_or_else(|| o.to_vec(), |nm| nm.normalize(o));
    let done = |b: &Experience| match size {
        BatchSize::Trajectories(k) => b.episode_lengths.len() >= k,
        BatchSize::Steps(n) => b.n >= n,
    };
    let first = b.n;
    while !done(b) {
        if b.n - first >= max_steps {
            return false;
        }
        let mut raw = env.reset(rng.next_u64());
        let (mut t, mut ret) = (0, 0.0);
        loop {
            let seen = see(&raw);
            let action = policy.sample(&seen, rng);
            let step = env.step(&action);
            b.obs.extend_from_slice(&seen);
            b.raw_obs.extend_from_slice(&raw);
            b.actions.extend_from_slice(&action);
            b.rewards.push(step.reward);
            b.timesteps.push(t);
            b.n += 1;
            t += 1;
            ret += step.reward;
            let end = if step.terminated {
                RawEnd::Terminated
            } else if step.truncated {
                b.finals.extend(see(&step.observation));
                RawEnd::Truncated(b.finals.len() / obs_dim - 1)
            } else {
                RawEnd::Continues
            };
            let episode_over = !matches!(end, RawEnd::Continues);
            b.ends.push(end);
            if episode_over {
                b.episode_returns.push(ret);
                b.episode_lengths.push(t);
                break;
            }
            raw = step.observation;
            if matches!(size, BatchSize::Steps(n) if b.n >= n) {
                b.cut = Some(see(&raw));
                break;
            }
        }
    }
    true
}

/// GAE(γ, λ) advantages of the batch, given V(s_t) for each step (crate::estimators::gae).
pub fn gae_advantages(batch: &Batch, values: &[f64], gamma: f64, lambda: f64) -> Vec<f64> {
    gae(
        &batch.rewards,
        values,
        &batch.ends,
        batch.last_value,
        gamma,
        lambda,
    )
    .advantages
}

/// The paper's value targets: discounted Monte-Carlo returns (λ = 1), bootstrapped at
/// truncations and at a batch cut.
pub fn value_targets(batch: &Batch, gamma: f64) -> Vec<f64> {
    discounted_returns(&batch.rewards, &batch.ends, batch.last_value, gamma)
}

/// The paper's "no value function" advantages: the discounted return-to-go minus b_t, the mean
/// return-to-go of all steps in the batch with the same time index t.
pub fn time_baseline_advantages(batch: &Batch, gamma: f64) -> Vec<f64> {
    let returns = value_targets(batch, gamma);
    let horizon = batch.timesteps.iter().max().map_or(0, |t| t + 1);
    let (mut sum, mut count) = (vec![0.0; horizon], vec![0usize; horizon]);
    for (r, &t) in returns.iter().zip(&batch.timesteps) {
        sum[t] += r;
        count[t] += 1;
    }
    returns
        .iter()
        .zip(&batch.timesteps)
        .map(|(r, &t)| r - sum[t] / count[t] as f64)
        .collect()
}

/// (x − mean)/(std + 1e-8): advantages with zero mean and unit spread.
pub fn standardize(xs: &[f64]) -> Vec<f64> {
    let n = xs.len().max(1) as f64;
    let mean = xs.iter().sum::<f64>() / n;
    let std = (xs.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / n).sqrt();
    xs.iter().map(|x| (x - mean) / (std + 1e-8)).collect()
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)] // index loops read like the formulas they check
mod tests {
    use super::*;
    use crate::envs::Step;
    use crate::rng::seeded;

    /// A 1-D walk: the observation is the step count; terminates at `die`, truncates at `cut`.
    struct Counter {
        t: usize,
        die: Option<usize>,
        cut: usize,
    }

    impl Env for Counter {
        fn observation_dim(&self) -> usize {
            1
        }
        fn action_dim(&self) -> usize {
            1
        }
        fn reset(&mut self, seed: u64) -> Vec<f64> {
            self.t = 0;
            self.die = if seed % 2 == 0 { Some(3) } else { None };
            vec![0.0]
        }
        fn step(&mut self, _a: &[f64]) -> Step {
            self.t += 1;
            let terminated = self.die == Some(self.t);
            Step {
                observation: vec![self.t as f64],
                reward: 1.0,
                terminated,
                truncated: !terminated && self.t >= self.cut,
            }
        }
    }

    fn tools() -> (GaussianPolicy, ValueFunction) {
        let mut r = seeded(0);
        let p = GaussianPolicy::new(1, &[], 1, 0.0, &mut r);
        let mut v = ValueFunction::new(1, &[], &mut r);
        v.net.params = vec![2.0, 1.0]; // V(s) = 2 s + 1
        (p, v)
    }

    #[test]
    fn symmetrized_statistics_make_normalising_commute_with_the_mirror() {
        use crate::rl::mirror::Mirror;
        let m = Mirror {
            obs: vec![(0, -1.0), (2, 1.0), (1, 1.0)],
            act: vec![],
        };
        let mut norm = RunningNorm::new(3);
        let obs = [
            0.5, 2.0, -1.0, 1.5, 0.25, 3.0, -0.7, 1.0, 1.0, 2.2, -3.0, 0.1,
        ];
        norm.update(&obs, 4);
        norm.symmetrize(&m.obs);
        assert_eq!(norm.mean[0], 0.0);
        assert_eq!(norm.mean[1], norm.mean[2]);
        assert_eq!(norm.m2[1], norm.m2[2]);
        for row in obs.chunks_exact(3) {
            let mirrored = m.observations(row);
            assert_eq!(
                norm.normalize(&mirrored),
                m.observations(&norm.normalize(row))
            );
        }
    }

    #[test]
    fn trajectories_mode_collects_whole_episodes_with_the_right_ends() {
        let (p, v) = tools();
        let mut env = Counter {
            t: 0,
            die: None,
            cut: 5,
        };
        let b = collect(
            &mut env,
            &p,
            Some(&v),
            None,
            BatchSize::Trajectories(6),
            &mut seeded(1),
        );
        assert_eq!(b.episode_lengths.len(), 6);
        assert_eq!(b.n, b.episode_lengths.iter().sum::<usize>());
        let mut start = 0;
        for &len in &b.episode_lengths {
            let last = b.ends[start + len - 1];
            match len {
                3 => assert_eq!(last, StepEnd::Terminated),
                5 => assert_eq!(last, StepEnd::Truncated { next_value: 11.0 }), // V(5) = 11
                _ => panic!("unexpected length {len}"),
            }
            assert!(
                b.ends[start..start + len - 1]
                    .iter()
                    .all(|e| *e == StepEnd::Continues)
            );
            assert_eq!(
                b.timesteps[start..start + len],
                (0..len).collect::<Vec<_>>()[..]
            );
            start += len;
        }
        assert_eq!(b.last_value, 0.0);
    }

    #[test]
    fn steps_mode_cuts_the_last_episode_and_bootstraps_it() {
        let (p, v) = tools();
        let mut env = Counter {
            t: 0,
            die: None,
            cut: 1000,
        };
        let b = collect(
            &mut env,
            &p,
            Some(&v),
            None,
            BatchSize::Steps(7),
            &mut seeded(2),
        );
        assert_eq!(b.n, 7);
        assert_eq!(*b.ends.last().unwrap(), StepEnd::Continues);
        let cut_at = *b.timesteps.last().unwrap() as f64 + 1.0;
        assert_eq!(b.last_value, 2.0 * cut_at + 1.0);
        // The returns bootstrap from last_value at the cut: r = 1 per step.
        let t = value_targets(&b, 0.5);
        assert_eq!(t[6], 1.0 + 0.5 * b.last_value);
    }

    #[test]
    fn the_time_baseline_subtracts_the_mean_return_at_each_timestep() {
        let (p, _) = tools();
        let mut env = Counter {
            t: 0,
            die: None,
            cut: 4,
        };
        let b = collect(
            &mut env,
            &p,
            None,
            None,
            BatchSize::Trajectories(4),
            &mut seeded(3),
        );
        let adv = time_baseline_advantages(&b, 0.9);
        let ret = value_targets(&b, 0.9);
        for t in 0..4 {
            let idx: Vec<usize> = (0..b.n).filter(|&i| b.timesteps[i] == t).collect();
            let mean = idx.iter().map(|&i| ret[i]).sum::<f64>() / idx.len() as f64;
            for &i in &idx {
                assert!((adv[i] - (ret[i] - mean)).abs() < 1e-12);
            }
        }
        // Without a value function a truncation bootstraps from 0.
        assert!(
            b.ends
                .iter()
                .all(|e| !matches!(e, StepEnd::Truncated { next_value } if *next_value != 0.0))
        );
    }

    #[test]
    fn running_norm_matches_the_batch_statistics() {
        let mut nm = RunningNorm::new(2);
        let data: Vec<f64> = (0..20)
            .map(|i| (i as f64) * if i % 2 == 0 { 1.0 } else { -3.0 })
            .collect();
        nm.update(&data[..8], 4);
        nm.update(&data[8..], 6);
        for j in 0..2 {
            let col: Vec<f64> = data.iter().skip(j).step_by(2).copied().collect();
            let m = col.iter().sum::<f64>() / 10.0;
            let var = col.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / 10.0;
            assert!((nm.mean[j] - m).abs() < 1e-12 && (nm.std()[j] - var.sqrt()).abs() < 1e-12);
        }
        let z = nm.normalize(&data[..2]);
        assert!((z[0] - (data[0] - nm.mean[0]) / nm.std()[0]).abs() < 1e-12);
    }

    #[test]
    fn standardized_values_have_zero_mean_and_unit_std() {
        let z = standardize(&[1.0, 2.0, 3.0, 10.0]);
        let m = z.iter().sum::<f64>() / 4.0;
        let s = (z.iter().map(|x| x * x).sum::<f64>() / 4.0).sqrt();
        assert!(m.abs() < 1e-12 && (s - 1.0).abs() < 1e-6);
    }
}
