//! Training and judging the quadruped: the trainer settings (the biped torque task's), the
//! evaluation episodes and the run test ("it walks": ≥ 10 m in 20 s, no fall).
//!
//! Measured natively (`walker quadruped --seed N`, release build, one thread, on a 2-core
//! machine shared with another training run): seeds 1–5 walk after 70, 50, 50, 55 and 50
//! iterations of 5,000 steps, 16.9, 12.0, 11.4, 13.7 and 12.8 s of CPU, every one of the
//! five evaluation episodes beyond 10 m (seed 1: 34–36 m, seed 3: 14–17 m). Seed 1's gait at
//! that point steps all four legs under a level torso, its centre 0.49 m up at the lowest
//! (0.56 m on average, against 0.6 m standing).

use super::env::{QuadrupedConfig, QuadrupedEnv};
use crate::envs::Env;
use crate::locomotion::evaluation::play_out;
use crate::rl::agent::{Agent, TrainConfig};
use crate::walker::walk_test::{EpisodeResult, Evaluation, TARGET_M};

/// The trainer settings for the quadruped: the biped torque task's
/// ([`crate::locomotion::train_config_for`]) without its mirror-symmetric policy, whose map is
/// the biped's (the same networks, batch, γ, λ, TRPO and value-fit settings).
pub fn train_config() -> TrainConfig {
    TrainConfig {
        symmetric_policy: None,
        mirror: None,
        ..crate::locomotion::train_config_for(crate::walker::Task::Torque)
    }
}

/// Runs one episode of the deterministic policy (the mean action) from `seed`. The gait
/// measures are the biped's two-footed ones and stay empty.
pub fn run_episode(agent: &Agent, config: &QuadrupedConfig, seed: u64) -> EpisodeResult {
    let mut env = QuadrupedEnv::new(config.clone());
    let obs = env.reset(seed);
    let x0 = env.distance();
    let (total_reward, fell) = play_out(agent, &mut env, obs, |_| {});
    EpisodeResult {
        gait: Default::default(),
        seed,
        distance: env.distance() - x0,
        fell,
        time: env.time(),
        total_reward,
        head_low: None,
    }
}

/// The quadruped's walk test: a mean distance of at least [`TARGET_M`] over the evaluation
/// episodes (each 20 s) and no fall. The biped's gait bounds are for two feet and do not apply.
pub fn walked(ev: &Evaluation) -> bool {
    ev.falls == 0 && ev.mean_distance >= TARGET_M && !ev.episodes.is_empty()
}
