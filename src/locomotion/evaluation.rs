//! Running the walk test: the deterministic policy (the mean action) on the fixed evaluation
//! episodes of [`crate::walker::walk_test`], in the real environment.

use super::policy_file::PolicyFile;
use crate::envs::Env;
use crate::rl::agent::Agent;
use crate::walker::gait::GaitStats;
use crate::walker::walk_test::{EpisodeResult, Evaluation, eval_seeds};
use crate::walker::{WalkerConfig, WalkerEnv};

/// Plays `agent`'s deterministic policy (the mean action) in `env` from observation `obs` (the
/// one its reset returned) to the episode's end, calling `watch` after every step: the one
/// episode loop every course's evaluation shares. Returns the undiscounted return and whether
/// the episode terminated (rather than reaching its time limit).
pub fn play_out<E: Env>(
    agent: &Agent,
    env: &mut E,
    mut obs: Vec<f64>,
    mut watch: impl FnMut(&E),
) -> (f64, bool) {
    let mut total = 0.0;
    loop {
        let s = env.step(&agent.act(&obs));
        total += s.reward;
        watch(env);
        if s.terminated || s.truncated {
            return (total, s.terminated);
        }
        obs = s.observation;
    }
}

/// Runs one episode of the deterministic policy (the mean action) in the real environment.
pub fn run_episode(agent: &Agent, config: &WalkerConfig, seed: u64) -> EpisodeResult {
    let mut env = WalkerEnv::new(config.clone());
    let obs = env.reset(seed);
    let x0 = env.distance();
    let dt = config.control_dt();
    let mut gait = GaitStats::default();
    let (total_reward, fell) = play_out(agent, &mut env, obs, |env| {
        let body = env.body();
        gait.record(
            dt,
            env.distance() - x0,
            body.torso_state()[2],
            body.foot_contacts(),
            body.feet_x(),
        );
    });
    EpisodeResult {
        gait,
        seed,
        distance: env.distance() - x0,
        fell,
        time: env.time(),
        total_reward,
        head_low: None,
    }
}

/// The evaluation on the fixed seeds of [`eval_seeds`]`(episodes)`, each episode played by
/// `run` from its seed. Natively the episodes are shared over up to `threads` threads, in
/// order: each builds its own environment from its seed, so the evaluation is the same for
/// any count. In wasm they run one after another.
pub fn evaluate_on<F>(episodes: usize, threads: usize, run: F) -> Evaluation
where
    F: Fn(u64) -> EpisodeResult + Sync,
{
    let seeds = eval_seeds(episodes);
    #[cfg(not(target_arch = "wasm32"))]
    if threads > 1 && seeds.len() > 1 {
        let per = seeds.len().div_ceil(threads);
        let run = &run;
        let results = std::thread::scope(|scope| {
            let parts: Vec<_> = seeds
                .chunks(per)
                .map(|mine| scope.spawn(move || mine.iter().map(|&s| run(s)).collect::<Vec<_>>()))
                .collect();
            parts
                .into_iter()
                .flat_map(|p| p.join().expect("an evaluation thread panicked"))
                .collect()
        });
        return Evaluation::of(results);
    }
    let _ = threads; // one thread in wasm
    Evaluation::of(seeds.into_iter().map(run).collect())
}

/// Most episodes a page may ask [`evaluate_file`] for: each is up to 20 simulated seconds.
pub const MAX_PAGE_EPISODES: usize = 20;

/// Evaluates a policy file's agent in the environment it was trained for
/// ([`super::CourseConfig::evaluate`]), on `episodes` fixed episodes brought into 1..=[`MAX_PAGE_EPISODES`].
pub fn evaluate_file(file: &PolicyFile, episodes: usize) -> Evaluation {
    file.env
        .evaluate(&file.agent, episodes.clamp(1, MAX_PAGE_EPISODES))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::walker::Task;

    #[test]
    fn a_file_is_evaluated_on_between_one_and_twenty_episodes() {
        // An untrained policy falls within a second or so: cheap episodes.
        let f = PolicyFile::untrained(Task::Torque, 4);
        let count = |n| evaluate_file(&f, n).episodes.len();
        assert_eq!((count(0), count(3), count(500)), (1, 3, MAX_PAGE_EPISODES));
        let c = f.walker().expect("a biped's file");
        let by_hand = evaluate_on(3, 1, |s| run_episode(&f.agent, c, s));
        assert_eq!(evaluate_file(&f, 3), by_hand);
        assert_eq!(
            evaluate_file(&f, 2)
                .episodes
                .iter()
                .map(|e| e.seed)
                .collect::<Vec<_>>(),
            eval_seeds(2)
        );
    }
}
