//! Running the walk test: the deterministic policy (the mean action) on the fixed evaluation
//! episodes of [`crate::walker::walk_test`], in the real environment.

use crate::envs::Env;
use crate::rl::agent::Agent;
use crate::walker::gait::GaitStats;
use crate::walker::walk_test::{EpisodeResult, Evaluation, eval_seeds};
use crate::walker::{WalkerConfig, WalkerEnv};

/// Runs one episode of the deterministic policy (the mean action) in the real environment.
pub fn run_episode(agent: &Agent, config: &WalkerConfig, seed: u64) -> EpisodeResult {
    let mut env = WalkerEnv::new(config.clone());
    let mut obs = env.reset(seed);
    let x0 = env.distance();
    let dt = config.control_dt();
    let mut total = 0.0;
    let mut gait = GaitStats::default();
    loop {
        let s = env.step(&agent.act(&obs));
        total += s.reward;
        let body = env.body();
        gait.record(
            dt,
            env.distance() - x0,
            body.torso_state()[2],
            body.foot_contacts(),
            body.feet_x(),
        );
        if s.terminated || s.truncated {
            return EpisodeResult {
                gait,
                seed,
                distance: env.distance() - x0,
                fell: s.terminated,
                time: env.time(),
                total_reward: total,
            };
        }
        obs = s.observation;
    }
}

/// Evaluates `agent` on `episodes` fixed seeds (see [`eval_seeds`]).
pub fn evaluate(agent: &Agent, config: &WalkerConfig, episodes: usize) -> Evaluation {
    Evaluation::of(
        eval_seeds(episodes)
            .into_iter()
            .map(|s| run_episode(agent, config, s))
            .collect(),
    )
}
