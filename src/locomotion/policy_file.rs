//! The versioned walker policy file: the agent plus how it was made (task, trainer settings,
//! training record and its evaluation), read back with every check a loaded file needs.

use super::config::train_config_for;
use crate::envs::Env;
use crate::rl::agent::{Agent, TrainConfig, Trainer};
use crate::walker::walk_test::Evaluation;
use crate::walker::{Task, WalkerConfig, WalkerEnv};
use serde::{Deserialize, Serialize};

/// Version of [`PolicyFile`].
pub const POLICY_FILE_FORMAT: u32 = 1;
/// The `kind` string every walker policy file carries.
pub const POLICY_FILE_KIND: &str = "gae-explained/walker-policy";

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
    /// A file of the current format holding `agent`, trained in `env` with `train` as
    /// `training` records.
    pub fn new(
        env: WalkerConfig,
        train: TrainConfig,
        training: TrainingRecord,
        agent: Agent,
    ) -> PolicyFile {
        PolicyFile {
            kind: POLICY_FILE_KIND.into(),
            format: POLICY_FILE_FORMAT,
            env,
            train,
            training,
            agent,
        }
    }

    /// A file holding freshly initialised networks (seed `seed`) for `task` with its default
    /// settings: what training starts from, and a known file for tests.
    pub fn untrained(task: Task, seed: u64) -> PolicyFile {
        let env = WalkerConfig::for_task(task);
        let train = train_config_for(task);
        let trainer = Trainer::new(WalkerEnv::new(env.clone()), train.clone(), seed);
        let agent = trainer.agent().clone();
        let training = TrainingRecord {
            seed,
            iterations: 0,
            total_steps: 0,
            wall_seconds: 0.0,
            how: "untrained".into(),
            evaluation: None,
        };
        PolicyFile::new(env, train, training, agent)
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
        if let Some(m) = &p.symmetry
            && !m.is_involution(p.obs_dim(), p.act_dim())
        {
            return Err(format!(
                "the policy's mirror map is not a left-right swap of its {} inputs and {} outputs",
                p.obs_dim(),
                p.act_dim()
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
