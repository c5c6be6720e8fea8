//! What the page trains: a body and the task it learns (a [`Course`]), its environment settings
//! ([`CourseConfig`], stored in a policy file) and its environment ([`CourseEnv`], one `Env`
//! for the trainer, the collectors and the player), each dispatching to the biped of
//! [`crate::walker`], the quadruped of [`crate::quadruped`] or the biped getting up
//! ([`crate::getup`]). The walk test follows the course: the biped's includes its two-footed
//! gait bounds, the quadruped's is distance and no fall, and getting up has its own (the head
//! held up at the end of every evaluation episode).

use super::evaluation;
use crate::envs::{Env, Step};
use crate::getup::{GetUpConfig, GetUpEnv};
use crate::quadruped::{QuadrupedConfig, QuadrupedEnv, train as quad};
use crate::rl::agent::Agent;
use crate::walker::body::PartPose;
use crate::walker::walk_test::{self, Evaluation};
use crate::walker::{Task, WalkerConfig, WalkerEnv};
use serde::{Deserialize, Serialize};

/// A body and its task, as the page's selector and the policy file name them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub enum Course {
    /// The biped on one of its tasks (torque or PD targets).
    Biped(Task),
    /// The quadruped, torque-driven.
    Quadruped,
    /// The torque-driven biped getting up from the ground.
    GetUp,
}

/// Every course, in the page's order (the torque biped first: the default).
pub const COURSES: [Course; 4] = [
    Course::Biped(Task::Torque),
    Course::Biped(Task::PdTarget),
    Course::Quadruped,
    Course::GetUp,
];

impl Course {
    /// The name the page and the CLI use: "torque", "pd-target", "quadruped" or "get-up".
    pub fn name(self) -> &'static str {
        match self {
            Course::Biped(t) => t.name(),
            Course::Quadruped => "quadruped",
            Course::GetUp => "get-up",
        }
    }

    /// The course named `name` (the biped's task names, "quadruped" or "get-up").
    pub fn parse(name: &str) -> Result<Course, String> {
        match name {
            "quadruped" => return Ok(Course::Quadruped),
            "get-up" => return Ok(Course::GetUp),
            _ => {}
        }
        Task::parse(name).map(Course::Biped).map_err(|_| {
            format!(
                "unknown task {name:?}: use \"torque\", \"pd-target\", \"quadruped\" or \"get-up\""
            )
        })
    }

    /// The body's name: "biped", "quadruped" or "humanoid" (the biped with arms that gets up).
    pub fn body(self) -> &'static str {
        match self {
            Course::Biped(_) => "biped",
            Course::Quadruped => "quadruped",
            Course::GetUp => "humanoid",
        }
    }

    /// What the course asks of the policy and how it is rewarded, for the page's selector.
    pub fn about(self) -> String {
        match self {
            Course::Biped(t) => crate::walker::about::describe(t),
            Course::Quadruped => crate::quadruped::about::describe(),
            Course::GetUp => crate::getup::about::describe(),
        }
    }

    /// What the policy's outputs mean on this course, in words (for a refusal's reason).
    pub fn outputs(self) -> &'static str {
        match self {
            Course::Biped(Task::Torque) => "the biped's 6 joint torques",
            Course::Biped(Task::PdTarget) => "the biped's 6 target angles for PD servos",
            Course::Quadruped => "the quadruped's 8 joint torques",
            Course::GetUp => "the humanoid's 10 joint torques, its legs' and its arms'",
        }
    }
}

/// How the page, the training curves and the λ study speak of a course: its body and goal,
/// passing its test, and its evaluation measure. One table, so no caller special-cases a
/// course by name.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct CourseWords {
    /// The body in the page's heading ("ragdoll").
    pub body: &'static str,
    /// The body in the page's first sentence.
    pub body_words: &'static str,
    /// What it learns to do, after "learns to" ("walk").
    pub goal: &'static str,
    /// What a run that passed did ("walked").
    pub passed: &'static str,
    /// The same as a verb ("walk").
    pub verb: &'static str,
    /// A policy that passes, in the present ("walks").
    pub passes: &'static str,
    /// Before it has passed ("not walking yet").
    pub not_yet: &'static str,
    /// The mark on the curves at the first pass ("walks").
    pub mark: &'static str,
    /// The test's name ("walk test").
    pub test: &'static str,
    /// What the evaluation measures, in metres ("evaluation distance").
    pub measure: &'static str,
    /// Words before an evaluation episode's measure on the page ("" for a distance).
    pub episode_measure: &'static str,
    /// Decimals the measure is shown with.
    pub digits: usize,
}

impl Course {
    /// The course's words ([`CourseWords`]).
    pub fn words(self) -> CourseWords {
        let walker = CourseWords {
            body: "ragdoll",
            body_words: "ragdoll of a grown person's size and weight",
            goal: "walk",
            passed: "walked",
            verb: "walk",
            passes: "walks",
            not_yet: "not walking yet",
            mark: "walks",
            test: "walk test",
            measure: "evaluation distance",
            episode_measure: "",
            digits: 1,
        };
        match self {
            Course::Biped(_) => walker,
            Course::Quadruped => CourseWords {
                body: "quadruped",
                body_words: "quadruped the size of a large dog",
                ..walker
            },
            Course::GetUp => CourseWords {
                body: "humanoid",
                body_words: "humanoid of a grown person's size and weight that starts lying on the ground",
                goal: "get up",
                passed: "stood up",
                verb: "stand up",
                passes: "stands up",
                not_yet: "not standing up yet",
                mark: "stands",
                test: "getting-up test",
                measure: "head height, lowest of the last 2 s",
                episode_measure: "head's lowest over its last 2 s ",
                digits: 2,
            },
        }
    }
}

impl From<Task> for Course {
    fn from(t: Task) -> Course {
        Course::Biped(t)
    }
}

impl TryFrom<String> for Course {
    type Error = String;
    fn try_from(s: String) -> Result<Course, String> {
        Course::parse(&s)
    }
}

impl From<Course> for String {
    fn from(c: Course) -> String {
        c.name().into()
    }
}

/// The environment settings of a course: the biped's [`WalkerConfig`] (which names its task),
/// the quadruped's [`QuadrupedConfig`] or getting up's [`GetUpConfig`]. Serialised as the inner settings alone (a policy file
/// keeps them under its body's key, [`super::policy_file`]).
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum CourseConfig {
    /// The biped's settings.
    Biped(WalkerConfig),
    /// The quadruped's settings.
    Quadruped(QuadrupedConfig),
    /// Getting up's settings.
    GetUp(GetUpConfig),
}

impl From<WalkerConfig> for CourseConfig {
    fn from(c: WalkerConfig) -> Self {
        CourseConfig::Biped(c)
    }
}

impl From<&WalkerConfig> for CourseConfig {
    fn from(c: &WalkerConfig) -> Self {
        CourseConfig::Biped(c.clone())
    }
}

impl From<QuadrupedConfig> for CourseConfig {
    fn from(c: QuadrupedConfig) -> Self {
        CourseConfig::Quadruped(c)
    }
}

impl From<GetUpConfig> for CourseConfig {
    fn from(c: GetUpConfig) -> Self {
        CourseConfig::GetUp(c)
    }
}

impl CourseConfig {
    /// The default settings of `course`.
    pub fn for_course(course: Course) -> Self {
        match course {
            Course::Biped(t) => WalkerConfig::for_task(t).into(),
            Course::Quadruped => QuadrupedConfig::default().into(),
            Course::GetUp => GetUpConfig::default().into(),
        }
    }

    /// The course these settings are for.
    pub fn course(&self) -> Course {
        match self {
            CourseConfig::Biped(c) => Course::Biped(c.task),
            CourseConfig::Quadruped(_) => Course::Quadruped,
            CourseConfig::GetUp(_) => Course::GetUp,
        }
    }

    /// The biped's walking settings, if these are the biped's on a walking task.
    pub fn biped(&self) -> Option<&WalkerConfig> {
        match self {
            CourseConfig::Biped(c) => Some(c),
            _ => None,
        }
    }

    /// Duration of one control step, s.
    pub fn control_dt(&self) -> f64 {
        match self {
            CourseConfig::Biped(c) => c.control_dt(),
            CourseConfig::Quadruped(c) => c.control_dt(),
            CourseConfig::GetUp(c) => c.control_dt(),
        }
    }

    /// Physics steps per control step.
    pub fn action_repeat(&self) -> usize {
        match self {
            CourseConfig::Biped(c) => c.action_repeat,
            CourseConfig::Quadruped(c) => c.action_repeat,
            CourseConfig::GetUp(_) => 1,
        }
    }

    /// Episode time limit, s.
    pub fn time_limit(&self) -> f64 {
        match self {
            CourseConfig::Biped(c) => c.time_limit,
            CourseConfig::Quadruped(c) => c.time_limit,
            CourseConfig::GetUp(c) => c.time_limit,
        }
    }

    /// A fresh environment with these settings.
    pub fn env(&self) -> CourseEnv {
        match self {
            CourseConfig::Biped(c) => CourseEnv::Biped(WalkerEnv::new(c.clone())),
            CourseConfig::Quadruped(c) => CourseEnv::Quadruped(QuadrupedEnv::new(c.clone())),
            CourseConfig::GetUp(c) => CourseEnv::GetUp(GetUpEnv::new(c.clone())),
        }
    }

    /// The walk test's words for this course.
    pub fn walk_test_words(&self) -> String {
        match self {
            CourseConfig::Biped(c) => walk_test::describe(c.time_limit),
            CourseConfig::Quadruped(c) => format!(
                "{} × {} s ≥ {} m, no fall (the biped's gait bounds are for two feet and do not \
                 apply)",
                walk_test::EVAL_EPISODES,
                c.time_limit,
                walk_test::TARGET_M
            ),
            CourseConfig::GetUp(c) => crate::getup::train::describe_test(c),
        }
    }

    /// Runs one episode of the deterministic policy from `seed` (gait measures for the biped
    /// only).
    pub fn run_episode(&self, agent: &Agent, seed: u64) -> walk_test::EpisodeResult {
        match self {
            CourseConfig::Biped(c) => evaluation::run_episode(agent, c, seed),
            CourseConfig::Quadruped(c) => quad::run_episode(agent, c, seed),
            CourseConfig::GetUp(c) => crate::getup::train::run_episode(agent, c, seed),
        }
    }

    /// [`CourseConfig::evaluate`] with the episodes shared over up to `threads` threads
    /// natively ([`evaluation::evaluate_on`]): the same evaluation for any count.
    pub fn evaluate_threads(&self, agent: &Agent, episodes: usize, threads: usize) -> Evaluation {
        evaluation::evaluate_on(episodes, threads, |s| self.run_episode(agent, s))
    }

    /// Evaluates `agent` on `episodes` fixed episodes (the walk test's protocol).
    pub fn evaluate(&self, agent: &Agent, episodes: usize) -> Evaluation {
        self.evaluate_threads(agent, episodes, 1)
    }

    /// Whether `ev` passes this course's walk test.
    pub fn walked(&self, ev: &Evaluation) -> bool {
        match self {
            CourseConfig::Biped(_) => walk_test::walked(ev),
            CourseConfig::Quadruped(_) => quad::walked(ev),
            CourseConfig::GetUp(c) => crate::getup::train::stood(c, ev),
        }
    }
}

/// A course's environment: the biped's, the quadruped's or getting up's, one `Env` for the
/// trainer.
// Every variant is a whole physics world of a few kilobytes, held once per collector; boxing
// the largest would add an indirection to every step and save nothing that matters.
#[allow(clippy::large_enum_variant)]
pub enum CourseEnv {
    /// The biped.
    Biped(WalkerEnv),
    /// The quadruped.
    Quadruped(QuadrupedEnv),
    /// The biped getting up.
    GetUp(GetUpEnv),
}

/// Calls the same method on whichever body `$env` holds.
macro_rules! each {
    ($env:expr, $e:ident => $body:expr) => {
        match $env {
            CourseEnv::Biped($e) => $body,
            CourseEnv::Quadruped($e) => $body,
            CourseEnv::GetUp($e) => $body,
        }
    };
}

impl CourseEnv {
    /// The course's settings.
    pub fn config(&self) -> CourseConfig {
        match self {
            CourseEnv::Biped(e) => e.config().clone().into(),
            CourseEnv::Quadruped(e) => e.config().clone().into(),
            CourseEnv::GetUp(e) => e.config().clone().into(),
        }
    }

    /// The course.
    pub fn course(&self) -> Course {
        match self {
            CourseEnv::Biped(e) => Course::Biped(e.config().task),
            CourseEnv::Quadruped(_) => Course::Quadruped,
            CourseEnv::GetUp(_) => Course::GetUp,
        }
    }

    /// The walking biped, if this is the biped on a walking task.
    pub fn biped(&self) -> Option<&WalkerEnv> {
        match self {
            CourseEnv::Biped(e) => Some(e),
            _ => None,
        }
    }

    /// Duration of one control step, s.
    pub fn control_dt(&self) -> f64 {
        each!(self, e => e.config().control_dt())
    }

    /// The head's height above the ground, m, on the getting-up course (else `None`).
    pub fn head_height(&self) -> Option<f64> {
        match self {
            CourseEnv::GetUp(e) => Some(e.head_height()),
            _ => None,
        }
    }

    /// The torso's x position, m.
    pub fn distance(&self) -> f64 {
        each!(self, e => e.distance())
    }

    /// Simulated time since the reset, s.
    pub fn time(&self) -> f64 {
        each!(self, e => e.time())
    }

    /// The pose and size of every part, for drawing.
    pub fn part_poses(&self) -> Vec<PartPose> {
        each!(self, e => e.part_poses())
    }

    /// The torso's x, y (m) and pitch (rad).
    pub fn torso_pose(&self) -> [f64; 3] {
        let [x, y, a, ..] = match self {
            CourseEnv::Biped(e) => e.body().torso_state(),
            CourseEnv::Quadruped(e) => e.body().torso_state(),
            CourseEnv::GetUp(e) => e.body().torso_state(),
        };
        [x, y, a]
    }

    /// Every joint's angle, rad, in the body's joint order.
    pub fn joint_angles(&self) -> Vec<f64> {
        match self {
            CourseEnv::Biped(e) => e.body().joint_angles().to_vec(),
            CourseEnv::Quadruped(e) => e.body().joint_angles().to_vec(),
            CourseEnv::GetUp(e) => e.body().joint_angles(),
        }
    }

    /// Whether each foot touches the ground, in the body's foot order.
    pub fn foot_contacts(&self) -> Vec<bool> {
        match self {
            CourseEnv::Biped(e) => e.body().foot_contacts().to_vec(),
            CourseEnv::Quadruped(e) => e.body().foot_contacts().to_vec(),
            CourseEnv::GetUp(e) => e.foot_contacts().to_vec(),
        }
    }

    /// Pushes the torso: `impulse` (N·s) at its centre.
    pub fn push(&mut self, impulse: [f64; 2]) {
        each!(self, e => e.push(impulse))
    }

    /// Makes the next step non-finite (fault injection).
    pub fn inject_fault(&mut self) {
        each!(self, e => e.inject_fault())
    }
}

impl Env for CourseEnv {
    fn observation_dim(&self) -> usize {
        each!(self, e => e.observation_dim())
    }

    fn action_dim(&self) -> usize {
        each!(self, e => e.action_dim())
    }

    fn reset(&mut self, seed: u64) -> Vec<f64> {
        each!(self, e => e.reset(seed))
    }

    fn step(&mut self, action: &[f64]) -> Step {
        each!(self, e => e.step(action))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The walk test's episodes shared over threads give the evaluation run on one, for every
    /// course (an untrained policy: cheap episodes, each of its own length).
    #[test]
    fn an_evaluation_on_threads_is_the_evaluation_on_one() {
        for c in COURSES {
            let cfg = CourseConfig::for_course(c);
            let f = crate::locomotion::PolicyFile::untrained(c, 6);
            let one = cfg.evaluate(&f.agent, 5);
            assert_eq!(one.episodes.len(), 5);
            for threads in [2, 3, 8] {
                assert_eq!(cfg.evaluate_threads(&f.agent, 5, threads), one, "{c:?}");
            }
        }
    }

    #[test]
    fn every_course_is_named_and_read_back_by_its_name() {
        for c in COURSES {
            assert_eq!(Course::parse(c.name()), Ok(c));
            assert_eq!(CourseConfig::for_course(c).course(), c);
            assert_eq!(CourseConfig::for_course(c).env().course(), c);
            let json = serde_json::to_string(&c).unwrap();
            assert_eq!(serde_json::from_str::<Course>(&json).unwrap(), c, "{json}");
        }
        assert_eq!(Course::parse("pd"), Ok(Course::Biped(Task::PdTarget)));
        let err = Course::parse("horse").unwrap_err();
        assert!(err.contains("quadruped"), "{err}");
    }

    #[test]
    fn the_dispatching_env_steps_as_the_body_itself_does() {
        use crate::quadruped::env::ACT_DIM;
        let mut direct = QuadrupedEnv::new(QuadrupedConfig::default());
        let mut via = CourseConfig::for_course(Course::Quadruped).env();
        assert_eq!(via.reset(3), direct.reset(3));
        for t in 0..30 {
            let a = vec![if t % 2 == 0 { 0.5 } else { -0.5 }; ACT_DIM];
            assert_eq!(via.step(&a), direct.step(&a), "step {t}");
        }
        assert_eq!(via.part_poses().len(), 9);
        assert_eq!(via.foot_contacts().len(), 4);
    }
}
