//! How fast the walker runs: the environment alone and a rollout as training collects it.

use super::course::CourseConfig;
use crate::envs::Env;
use crate::rl::agent::{TrainConfig, Trainer};
use crate::rl::rollout::BatchSize;
use serde::{Deserialize, Serialize};

/// Measured throughput of the walker, control steps per second (wall clock).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Throughput {
    /// Environment alone, random actions in [−1, 1].
    pub env_steps_per_s: f64,
    /// Physics steps per second in that run (`action_repeat` per control step).
    pub physics_steps_per_s: f64,
    /// A rollout as training collects it: the default (untrained) policy sampling actions
    /// and the value function predicting, episodes reset as they end.
    pub policy_steps_per_s: f64,
}

/// Runs `steps` control steps of each kind on the body of `config` (a biped's
/// [`crate::walker::WalkerConfig`] or any [`CourseConfig`]), the policy built as
/// `train` builds it, and times them with `now` (seconds): `Instant` natively,
/// `performance.now()` in a worker.
pub fn throughput(
    config: impl Into<CourseConfig>,
    train: &TrainConfig,
    steps: usize,
    now: impl Fn() -> f64,
) -> Throughput {
    use rand::RngExt;
    let config = config.into();
    let mut env = config.env();
    let mut rng = crate::rng::seeded(1);
    env.reset(0);
    let t0 = now();
    for i in 0..steps {
        let a: Vec<f64> = (0..env.action_dim())
            .map(|_| rng.random_range(-1.0..1.0))
            .collect();
        let s = env.step(&a);
        if s.terminated || s.truncated {
            env.reset(i as u64);
        }
    }
    let env_s = (now() - t0).max(1e-9);
    let trainer = Trainer::new(config.env(), train.clone(), 1);
    let agent = trainer.agent();
    let mut env = config.env();
    let t0 = now();
    let batch = crate::rl::rollout::collect(
        &mut env,
        &agent.policy,
        agent.value.as_ref(),
        agent.obs_norm.as_ref(),
        BatchSize::Steps(steps),
        &mut rng,
    );
    let policy_s = (now() - t0).max(1e-9);
    Throughput {
        env_steps_per_s: steps as f64 / env_s,
        physics_steps_per_s: (steps * config.action_repeat()) as f64 / env_s,
        policy_steps_per_s: batch.n as f64 / policy_s,
    }
}
