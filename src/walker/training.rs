//! Training and evaluating the walker with the crate's trainer: the default settings, the
//! evaluation protocol, and the versioned policy file that carries how a policy was made.

use super::env::{Task, WalkerConfig, WalkerEnv};
use crate::env::Env;
use crate::rl::agent::{Agent, TrainConfig};
use crate::rl::rollout::BatchSize;
use serde::{Deserialize, Serialize};

/// Version of [`PolicyFile`].
pub const POLICY_FILE_FORMAT: u32 = 1;
/// The `kind` string every walker policy file carries.
pub const POLICY_FILE_KIND: &str = "gae-explained/walker-policy";

/// The trainer settings the walker is trained with by default (the torque task's).
pub fn default_train_config() -> TrainConfig {
    train_config_for(Task::Torque)
}

/// The trainer settings the walker is trained with on `task`.
pub fn train_config_for(task: Task) -> TrainConfig {
    match task {
        Task::PdTarget => pd_train_config(),
        Task::Torque => {
            let mut c = TrainConfig {
                gamma: 0.99,
                lambda: 0.96,
                ..pd_train_config()
            };
            c.trpo.max_kl = 0.02;
            c
        }
    }
}

fn pd_train_config() -> TrainConfig {
    let mut c = TrainConfig {
        policy_hidden: vec![32, 32],
        value_hidden: vec![32, 32],
        init_log_std: -0.5,
        batch: BatchSize::Steps(5_000),
        gamma: 0.99,
        lambda: 0.95,
        normalize_observations: true,
        ..TrainConfig::default()
    };
    c.trpo.max_kl = 0.03;
    c.trpo.fvp_fraction = 0.2;
    c
}

/// How one evaluation episode went.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct EpisodeResult {
    /// The episode's seed.
    pub seed: u64,
    /// Torso x at the end minus at the start, m.
    pub distance: f64,
    /// Whether the walker fell (the episode terminated before the time limit).
    pub fell: bool,
    /// Simulated time reached, s.
    pub time: f64,
    /// Undiscounted return.
    pub total_reward: f64,
}

/// The summary of an evaluation: every episode plus the means the target is stated in.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    /// Every episode, in seed order.
    pub episodes: Vec<EpisodeResult>,
    /// Mean distance, m.
    pub mean_distance: f64,
    /// Episodes that ended in a fall.
    pub falls: usize,
}

impl Evaluation {
    /// Whether this evaluation meets the walking target: mean distance ≥ `metres` and no falls.
    pub fn walks(&self, metres: f64) -> bool {
        self.falls == 0 && self.mean_distance >= metres
    }
}

/// Seeds of the evaluation episodes: fixed, and disjoint from the trainer's episode seeds in
/// practice (those are drawn from a 64-bit stream).
pub fn eval_seeds(episodes: usize) -> Vec<u64> {
    (0..episodes as u64).map(|i| 1_000_000 + i).collect()
}

/// Runs one episode of the deterministic policy (the mean action) in the real environment.
pub fn run_episode(agent: &Agent, config: &WalkerConfig, seed: u64) -> EpisodeResult {
    let mut env = WalkerEnv::new(config.clone());
    let mut obs = env.reset(seed);
    let x0 = env.distance();
    let mut total = 0.0;
    loop {
        let s = env.step(&agent.act(&obs));
        total += s.reward;
        if s.terminated || s.truncated {
            return EpisodeResult {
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
    let episodes: Vec<EpisodeResult> = eval_seeds(episodes)
        .into_iter()
        .map(|s| run_episode(agent, config, s))
        .collect();
    let n = episodes.len().max(1) as f64;
    Evaluation {
        mean_distance: episodes.iter().map(|e| e.distance).sum::<f64>() / n,
        falls: episodes.iter().filter(|e| e.fell).count(),
        episodes,
    }
}

/// How a saved policy was trained.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrainingRecord {
    /// The trainer's seed.
    pub seed: u64,
    /// Iterations run.
    pub iterations: usize,
    /// Environment steps (control steps) collected.
    pub total_steps: usize,
    /// Wall-clock training time, s (0 when unknown).
    pub wall_seconds: f64,
    /// Where it ran and how it was started, in words.
    pub how: String,
    /// The evaluation of the saved policy, if one was run.
    pub evaluation: Option<Evaluation>,
}

/// A saved walker policy: the agent plus everything needed to reproduce and judge it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PolicyFile {
    /// Always [`POLICY_FILE_KIND`].
    pub kind: String,
    /// [`POLICY_FILE_FORMAT`] when written by this code.
    pub format: u32,
    /// The environment the policy was trained in.
    pub env: WalkerConfig,
    /// The trainer's settings.
    pub train: TrainConfig,
    /// How it was trained.
    pub training: TrainingRecord,
    /// The policy, value function and observation statistics.
    pub agent: Agent,
}

impl PolicyFile {
    /// A file holding freshly initialised networks (seed `seed`) for `task` with its default
    /// settings: what training starts from, and a known file for tests.
    pub fn untrained(task: Task, seed: u64) -> PolicyFile {
        let env = WalkerConfig::for_task(task);
        let train = train_config_for(task);
        let trainer =
            crate::rl::agent::Trainer::new(WalkerEnv::new(env.clone()), train.clone(), seed);
        PolicyFile {
            kind: POLICY_FILE_KIND.into(),
            format: POLICY_FILE_FORMAT,
            env,
            train,
            training: TrainingRecord {
                seed,
                iterations: 0,
                total_steps: 0,
                wall_seconds: 0.0,
                how: "untrained".into(),
                evaluation: None,
            },
            agent: trainer.agent().clone(),
        }
    }

    /// The file as JSON text.
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("a policy file is plain data")
    }

    /// `Ok` if the policy was trained on `task`; otherwise why it cannot drive that task.
    pub fn check_task(&self, task: Task) -> Result<(), String> {
        if self.env.task == task {
            return Ok(());
        }
        let means = |t: Task| match t {
            Task::Torque => "joint torques",
            Task::PdTarget => "target angles for PD servos",
        };
        Err(format!(
            "this policy was trained on the {} task, where its outputs are {}; the {} task reads \
             actions as {}, so the policy would not know what its outputs do",
            self.env.task.name(),
            means(self.env.task),
            task.name(),
            means(task)
        ))
    }

    /// Reads and checks a policy file: kind, version, and that the networks fit the walker.
    pub fn from_json(text: &str) -> Result<PolicyFile, String> {
        let f: PolicyFile =
            serde_json::from_str(text).map_err(|e| format!("not a walker policy file: {e}"))?;
        if f.kind != POLICY_FILE_KIND {
            return Err(format!("file kind {:?} is not a walker policy", f.kind));
        }
        if f.format != POLICY_FILE_FORMAT {
            return Err(format!(
                "walker policy format {} is not the supported {POLICY_FILE_FORMAT}",
                f.format
            ));
        }
        let env = WalkerEnv::new(f.env.clone());
        let p = &f.agent.policy;
        if p.obs_dim() != env.observation_dim() || p.act_dim() != env.action_dim() {
            return Err(format!(
                "policy is {}→{}, the walker needs {}→{}",
                p.obs_dim(),
                p.act_dim(),
                env.observation_dim(),
                env.action_dim()
            ));
        }
        let sizes = &p.mean.sizes;
        let expected: usize = sizes.windows(2).map(|w| w[0] * w[1] + w[1]).sum();
        if p.mean.params.len() != expected || p.log_std.len() != p.act_dim() {
            return Err("policy parameters do not match its layer sizes".into());
        }
        if !p
            .mean
            .params
            .iter()
            .chain(&p.log_std)
            .all(|v| v.is_finite())
        {
            return Err("policy parameters contain NaN or infinity".into());
        }
        if let Some(n) = &f.agent.obs_norm
            && (n.mean.len() != p.obs_dim() || n.m2.len() != p.obs_dim())
        {
            return Err("observation statistics do not match the policy's inputs".into());
        }
        Ok(f)
    }
}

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

/// Runs `steps` control steps of each kind on the walker `config`, the policy built as
/// `train` builds it, and times them with `now` (seconds): `Instant` natively,
/// `performance.now()` in a worker.
pub fn throughput(
    config: &WalkerConfig,
    train: &TrainConfig,
    steps: usize,
    now: impl Fn() -> f64,
) -> Throughput {
    use rand::RngExt;
    let mut env = WalkerEnv::new(config.clone());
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
    let trainer = crate::rl::agent::Trainer::new(WalkerEnv::new(config.clone()), train.clone(), 1);
    let agent = trainer.agent();
    let mut env = WalkerEnv::new(config.clone());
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
        physics_steps_per_s: (steps * config.action_repeat) as f64 / env_s,
        policy_steps_per_s: batch.n as f64 / policy_s,
    }
}
