//! Training and judging the getting-up task: the trainer settings, the evaluation episodes and
//! the success test ("it stood up": the head held above 90 % of standing height for the last
//! 2 s of every evaluation episode).

use super::env::{GetUpConfig, GetUpEnv, HOLD_S, STAND_FRACTION};
use crate::envs::Env;
use crate::locomotion::evaluation::play_out;
use crate::rl::agent::{Agent, TrainConfig};
use crate::walker::walk_test::{EVAL_EPISODES, EpisodeResult, Evaluation};

/// The trainer settings for getting up: the biped torque task's
/// ([`crate::locomotion::train_config_for`]) without its mirror-symmetric policy (whose map is
/// for the walking task's observation).
pub fn train_config() -> TrainConfig {
    crate::quadruped::train::train_config()
}

/// Runs one episode of the deterministic policy (the mean action) from `seed`, recording the
/// head's lowest height over the last [`HOLD_S`] seconds in `head_low` (and in `distance`,
/// which the λ study and the page show). Nothing makes the body fall on this course: `fell`
/// is false.
pub fn run_episode(agent: &Agent, config: &GetUpConfig, seed: u64) -> EpisodeResult {
    let mut env = GetUpEnv::new(config.clone());
    let obs = env.reset(seed);
    let mut heads = Vec::with_capacity(config.max_steps());
    let (total_reward, _) = play_out(agent, &mut env, obs, |e| heads.push(e.head_height()));
    let tail = &heads[heads.len().saturating_sub(config.hold_steps())..];
    let low = if heads.len() >= config.max_steps() {
        tail.iter().copied().fold(f64::INFINITY, f64::min)
    } else {
        // Cut short (a non-finite step): it did not stand.
        0.0
    };
    EpisodeResult {
        gait: Default::default(),
        seed,
        distance: low,
        fell: false,
        time: env.time(),
        total_reward,
        head_low: Some(low),
    }
}

/// Whether evaluation episode `e` held its head at or above the standing line for its last
/// [`HOLD_S`] seconds.
pub fn episode_stood(config: &GetUpConfig, e: &EpisodeResult) -> bool {
    e.head_low.is_some_and(|h| h >= config.stand_height())
}

/// The success test: every evaluation episode stood ([`episode_stood`]).
pub fn stood(config: &GetUpConfig, ev: &Evaluation) -> bool {
    !ev.episodes.is_empty() && ev.episodes.iter().all(|e| episode_stood(config, e))
}

/// The success test in words.
pub fn describe_test(config: &GetUpConfig) -> String {
    format!(
        "{EVAL_EPISODES} × {} s, each ending with the head above {:.0} % of standing height \
         ({:.2} m) for its last {HOLD_S} s",
        config.time_limit,
        100.0 * STAND_FRACTION,
        config.stand_height()
    )
}
