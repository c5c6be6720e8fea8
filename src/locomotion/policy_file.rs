//! The versioned walker policy file: the agent plus how it was made (body, task, trainer
//! settings, training record and its evaluation), read back with every check a loaded file
//! needs.

use super::config::course_train_config;
use super::course::{Course, CourseConfig};
use crate::envs::Env;
use crate::getup::GetUpConfig;
use crate::quadruped::QuadrupedConfig;
use crate::rl::agent::{Agent, TrainConfig, Trainer};
use crate::walker::WalkerConfig;
use crate::walker::walk_test::Evaluation;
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
///
/// In JSON the environment's settings sit under the course's key: `env` for the walking biped
/// (as in files written before the quadruped, which have no `body` field and are the biped's),
/// `quadruped` for the quadruped and `get_up` for the biped getting up, each read straight into
/// its settings.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(try_from = "RawPolicyFile")]
pub struct PolicyFile {
    /// Always [`POLICY_FILE_KIND`].
    pub kind: String,
    /// [`POLICY_FILE_FORMAT`] when written by this code.
    pub format: u32,
    /// The body, "biped", "quadruped" or "humanoid".
    pub body: String,
    /// The environment the policy was trained in (the biped's settings name its task).
    pub env: CourseConfig,
    /// The trainer's settings.
    pub train: TrainConfig,
    /// How it was trained.
    pub training: TrainingRecord,
    /// The policy, value function and observation statistics.
    pub agent: Agent,
}

/// A policy file as read: the settings under the key of its body.
#[derive(Deserialize)]
struct RawPolicyFile {
    kind: String,
    format: u32,
    #[serde(default = "biped")]
    body: String,
    env: Option<WalkerConfig>,
    quadruped: Option<QuadrupedConfig>,
    get_up: Option<GetUpConfig>,
    train: TrainConfig,
    training: TrainingRecord,
    agent: Agent,
}

/// A policy file as written (borrowing it).
#[derive(Serialize)]
struct FileRef<'a> {
    kind: &'a str,
    format: u32,
    body: &'a str,
    #[serde(skip_serializing_if = "Option::is_none")]
    env: Option<&'a WalkerConfig>,
    #[serde(skip_serializing_if = "Option::is_none")]
    quadruped: Option<&'a QuadrupedConfig>,
    #[serde(skip_serializing_if = "Option::is_none")]
    get_up: Option<&'a GetUpConfig>,
    train: &'a TrainConfig,
    training: &'a TrainingRecord,
    agent: &'a Agent,
}

fn biped() -> String {
    "biped".into()
}

impl TryFrom<RawPolicyFile> for PolicyFile {
    type Error = String;
    fn try_from(r: RawPolicyFile) -> Result<PolicyFile, String> {
        let env = match (r.body.as_str(), r.env, r.quadruped, r.get_up) {
            ("biped", Some(c), None, None) => CourseConfig::Biped(c),
            ("humanoid", None, None, Some(c)) => CourseConfig::GetUp(c),
            ("quadruped", None, Some(c), None) => CourseConfig::Quadruped(c),
            ("biped", ..) => {
                return Err(
                    "a biped policy file holds its settings under \"env\" and no other body's"
                        .into(),
                );
            }
            ("humanoid", ..) => {
                return Err(
                    "a humanoid policy file holds its settings under \"get_up\" and no other \
                     body's"
                        .into(),
                );
            }
            ("quadruped", ..) => {
                return Err(
                    "a quadruped policy file holds its settings under \"quadruped\" and no \
                     other body's"
                        .into(),
                );
            }
            (other, ..) => {
                return Err(format!(
                    "unknown body {other:?}: the walker knows the \"biped\", the \"quadruped\" \
                     and the \"humanoid\""
                ));
            }
        };
        Ok(PolicyFile {
            env,
            kind: r.kind,
            format: r.format,
            body: r.body,
            train: r.train,
            training: r.training,
            agent: r.agent,
        })
    }
}

impl Serialize for PolicyFile {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let (env, quadruped, get_up) = match &self.env {
            CourseConfig::Biped(c) => (Some(c), None, None),
            CourseConfig::Quadruped(c) => (None, Some(c), None),
            CourseConfig::GetUp(c) => (None, None, Some(c)),
        };
        FileRef {
            kind: &self.kind,
            format: self.format,
            body: &self.body,
            env,
            quadruped,
            get_up,
            train: &self.train,
            training: &self.training,
            agent: &self.agent,
        }
        .serialize(s)
    }
}

impl PolicyFile {
    /// A file of the current format holding `agent`, trained in `env` with `train` as
    /// `training` records.
    pub fn new(
        env: impl Into<CourseConfig>,
        train: TrainConfig,
        training: TrainingRecord,
        agent: Agent,
    ) -> PolicyFile {
        let env = env.into();
        PolicyFile {
            kind: POLICY_FILE_KIND.into(),
            format: POLICY_FILE_FORMAT,
            body: env.course().body().into(),
            env,
            train,
            training,
            agent,
        }
    }

    /// A file holding freshly initialised networks (seed `seed`) for `course` (a biped
    /// [`crate::walker::Task`] or a [`Course`]) with its default settings: what training starts
    /// from, and a known file for tests.
    pub fn untrained(course: impl Into<Course>, seed: u64) -> PolicyFile {
        let course = course.into();
        let env = CourseConfig::for_course(course);
        let train = course_train_config(course);
        let trainer = Trainer::new(env.env(), train.clone(), seed);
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

    /// The course (body and task) the policy was trained on.
    pub fn course(&self) -> Course {
        self.env.course()
    }

    /// The biped's settings, if this is a biped's policy.
    pub fn walker(&self) -> Option<&crate::walker::WalkerConfig> {
        self.env.biped()
    }

    /// `Ok` if the policy was trained on `course` (a biped [`crate::walker::Task`] or a
    /// [`Course`]); otherwise why it cannot drive that course.
    pub fn check_task(&self, course: impl Into<Course>) -> Result<(), String> {
        let (mine, theirs) = (self.course(), course.into());
        if mine == theirs {
            return Ok(());
        }
        let what = |c: Course| match c {
            Course::Biped(_) => format!("the biped's {} task", c.name()),
            Course::Quadruped => "the quadruped".to_string(),
            Course::GetUp => "the biped's getting-up task".to_string(),
        };
        let tail = if mine.body() == theirs.body() {
            "so the policy would not know what its outputs do"
        } else {
            "a different body, with other inputs and joints"
        };
        Err(format!(
            "this policy was trained on {}, where its outputs are {}; {} reads actions as {}: {}",
            what(mine),
            mine.outputs(),
            what(theirs),
            theirs.outputs(),
            tail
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
        if f.body != f.env.course().body() {
            return Err(format!(
                "the file's body {:?} does not match its settings",
                f.body
            ));
        }
        let env = f.env.env();
        let p = &f.agent.policy;
        if p.obs_dim() != env.observation_dim() || p.act_dim() != env.action_dim() {
            return Err(format!(
                "policy is {}→{}, the {} needs {}→{}",
                p.obs_dim(),
                p.act_dim(),
                if f.body == "biped" {
                    "walker"
                } else {
                    "quadruped"
                },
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
