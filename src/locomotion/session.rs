//! A training session as the page runs it: the trainer plus settings that can change mid-run
//! (keeping the weights), discarding of batches with non-finite numbers, one evaluation
//! episode per iteration for the distance curve, and compact JSON messages.

use super::config::{course_train_config, train_config_for};
use super::course::{COURSES, Course, CourseConfig, CourseEnv};
use super::policy_file::{PolicyFile, TrainingRecord};
use super::study::RACE_LAMBDAS;
use crate::rl::agent::{Agent, IterationReport, TrainConfig, Trainer};
use crate::rl::fit_order::FittedValue;
use crate::rl::policy::GaussianPolicy;
use crate::rl::rollout::{BatchSize, Experience, RunningNorm};
use crate::rl::segments::{self, SegmentSpec};
use crate::walker::walk_test::{EVAL_EPISODES, EpisodeResult, Evaluation, WALK_TEST, eval_seeds};
use crate::walker::{Task, WalkerConfig};
use serde::{Deserialize, Serialize};

/// One number a reader can set, with its range: the page builds its form from these.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Range {
    /// The form field's id and the JSON key.
    pub key: &'static str,
    /// Lowest allowed value.
    pub min: f64,
    /// Highest allowed value.
    pub max: f64,
    /// The form's step.
    pub step: f64,
}

/// The ranges of γ, λ, δ_KL and the batch size, in that order.
pub const RANGES: [Range; 4] = [
    Range {
        key: "gamma",
        min: 0.9,
        max: 0.999,
        step: 0.001,
    },
    Range {
        key: "lambda",
        min: 0.0,
        max: 1.0,
        step: 0.01,
    },
    Range {
        key: "max_kl",
        min: 0.001,
        max: 0.1,
        step: 0.001,
    },
    Range {
        key: "batch",
        min: 1000.0,
        max: 50_000.0,
        step: 1000.0,
    },
];

/// The settings a reader can change, with their allowed ranges ([`RANGES`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    /// Trainer seed (weights, episode starts, action noise).
    pub seed: u64,
    /// The task trained on (and the body: the biped's tasks or the quadruped).
    #[serde(default = "default_task")]
    pub task: Course,
    /// Discount γ, in [0.9, 0.999].
    pub gamma: f64,
    /// GAE λ, in [0, 1].
    pub lambda: f64,
    /// δ_KL, nats, in [0.001, 0.1].
    pub max_kl: f64,
    /// Steps per batch, in [1000, 50000].
    pub batch: usize,
}

/// Every task on the page, in its order: the biped's two, the quadruped, then getting up
/// (the humanoid; slow to learn, so the page says how slow, from native runs: [`Course::about`]).
pub const TASKS: [Course; 4] = COURSES;

/// What the page's form and words are built from: `{ranges: [{key, min, max, step}],
/// default_task, tasks: {torque: Settings, "pd-target": Settings, quadruped: Settings,
/// "get-up": Settings},
/// about: {task: text},
/// walk_test: {task: text}, words: {task: CourseWords}, race_lambdas: [λ, λ]}`, so that the page holds none of these
/// numbers itself.
pub fn page_schema() -> serde_json::Value {
    let per_task = |f: &dyn Fn(Course) -> serde_json::Value| -> serde_json::Map<_, _> {
        TASKS
            .into_iter()
            .map(|t| (t.name().to_string(), f(t)))
            .collect()
    };
    let words = |t: Course| CourseConfig::for_course(t).walk_test_words();
    serde_json::json!({
        "ranges": RANGES,
        "default_task": Settings::default().task.name(),
        "tasks": per_task(&|t| serde_json::to_value(Settings::for_task(t)).unwrap_or_default()),
        "about": per_task(&|t| t.about().into()),
        "walk_test": per_task(&|t| words(t).into()),
        "words": per_task(&|t| serde_json::to_value(t.words()).unwrap_or_default()),
        "race_lambdas": RACE_LAMBDAS,
    })
}

/// The facts the page's prose quotes about the body, the tasks and the training set-up, so that
/// walker.html holds none of these numbers itself: `parts` (torso, thigh, shin, foot: `name`,
/// `width` and `height` in m, `mass` in kg), `mass` (kg), `peak_torques` (hip, knee, ankle,
/// N·m), `obs_dim`, per task its environment settings (`tasks.<name>`, with `control_hz`) and
/// hidden layer sizes (`hidden.<name>`), the walk test's bounds (`walk_test`: [`WALK_TEST`]'s
/// fields plus `episodes`), and the push a drag gives (`push`: `per_m` N·s per metre dragged,
/// `max` N·s per axis, `click_m` the shortest drag, `click_drag_m` the drag a click stands for),
/// and `segments`, the segments per batch (the most workers that can share one). The biped's
/// tasks only: the quadruped's and getting up's numbers are in their words ([`Course::about`]).
pub fn page_facts() -> serde_json::Value {
    use crate::locomotion::player::{CLICK_DRAG_M, CLICK_M, PUSH_MAX, PUSH_PER_M};
    use crate::walker::OBS_DIM;
    use crate::walker::body::{JOINTS, PARTS, total_mass};
    let mut tasks = serde_json::Map::new();
    let mut hidden = serde_json::Map::new();
    for t in [Task::Torque, Task::PdTarget] {
        let c = WalkerConfig::for_task(t);
        let mut v = serde_json::to_value(&c).unwrap_or_default();
        v["control_hz"] = (1.0 / c.control_dt()).round().into();
        tasks.insert(t.name().into(), v);
        hidden.insert(t.name().into(), train_config_for(t).policy_hidden.into());
    }
    let mut walk = serde_json::to_value(WALK_TEST).unwrap_or_default();
    walk["episodes"] = EVAL_EPISODES.into();
    serde_json::json!({
        "parts": PARTS[..4].iter().map(|p| serde_json::json!({
            "name": p.name, "width": p.width, "height": p.height, "mass": p.mass,
        })).collect::<Vec<_>>(),
        "mass": total_mass(),
        "peak_torques": JOINTS[..3].iter().map(|j| j.max_torque).collect::<Vec<_>>(),
        "obs_dim": OBS_DIM,
        "tasks": tasks,
        "hidden": hidden,
        "walk_test": walk,
        "segments": super::config::WALKER_SEGMENTS,
        "push": {
            "per_m": PUSH_PER_M, "max": PUSH_MAX, "click_m": CLICK_M, "click_drag_m": CLICK_DRAG_M,
        },
    })
}

fn default_task() -> Course {
    Course::Biped(Task::Torque)
}

impl Default for Settings {
    fn default() -> Self {
        Settings::for_task(default_task())
    }
}

impl Settings {
    /// The default settings for training on `task` (a biped [`Task`] or a [`Course`]; seed 1).
    pub fn for_task(task: impl Into<Course>) -> Self {
        let task = task.into();
        let c = course_train_config(task);
        let batch = match c.batch {
            BatchSize::Steps(n) => n,
            BatchSize::Trajectories(_) => 5_000,
        };
        Settings {
            seed: 1,
            task,
            gamma: c.gamma,
            lambda: c.lambda,
            max_kl: c.trpo.max_kl,
            batch,
        }
    }

    /// The settings with every value brought into its range (non-finite values take the
    /// task's default), and a note for each value that had to change.
    pub fn clamped(self) -> (Settings, Vec<String>) {
        let d = Settings::for_task(self.task);
        let mut notes = Vec::new();
        let mut fix = |i: usize, name: &str, v: f64, def: f64| -> f64 {
            let Range { min, max, .. } = RANGES[i];
            let c = if v.is_finite() {
                v.clamp(min, max)
            } else {
                def
            };
            if c != v {
                notes.push(format!("{name} {v} is outside [{min}, {max}]; using {c}"));
            }
            c
        };
        let s = Settings {
            seed: self.seed,
            task: self.task,
            gamma: fix(0, "γ", self.gamma, d.gamma),
            lambda: fix(1, "λ", self.lambda, d.lambda),
            max_kl: fix(2, "δ_KL", self.max_kl, d.max_kl),
            batch: fix(3, "batch", self.batch as f64, d.batch as f64) as usize,
        };
        (s, notes)
    }

    /// The trainer settings these amount to.
    pub fn train_config(&self) -> TrainConfig {
        let mut c = course_train_config(self.task);
        c.gamma = self.gamma;
        c.lambda = self.lambda;
        c.trpo.max_kl = self.max_kl;
        c.batch = BatchSize::Steps(self.batch);
        c
    }
}

/// One iteration's numbers, as the page plots and shows them. Missing fields read as their
/// defaults, so the page can keep only what the curves need for a long run's history.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct IterationStats {
    /// 1 for the first iteration of the session.
    pub iteration: usize,
    /// Steps collected so far in the session.
    pub total_steps: usize,
    /// Mean return of the batch's finished episodes.
    #[serde(deserialize_with = "nan_if_null")]
    pub mean_return: f64,
    /// Mean length of those episodes, s.
    #[serde(deserialize_with = "nan_if_null")]
    pub mean_length_s: f64,
    /// Distance of one deterministic evaluation episode after the update, m.
    #[serde(deserialize_with = "nan_if_null")]
    pub eval_distance: f64,
    /// Whether that episode fell.
    pub eval_fell: bool,
    /// Whether the policy walks by the target's protocol (checked with the full evaluation
    /// only when the one episode above covers the distance without falling).
    pub walked: bool,
    /// Whether the policy step was kept.
    pub accepted: bool,
    /// Why not, if it was not.
    pub rejection: Option<String>,
    /// Mean KL of the step, nats.
    #[serde(deserialize_with = "nan_if_null")]
    pub kl: f64,
    /// Line-search backtracks.
    pub backtracks: usize,
    /// CG residual norms of the policy step.
    #[serde(deserialize_with = "nans_if_null")]
    pub cg_residuals: Vec<f64>,
    /// Full-step scale β = √(2δ/sᵀFs).
    #[serde(deserialize_with = "nan_if_null")]
    pub beta: f64,
    /// Expected and actual surrogate improvement of the kept (or last tried) step.
    #[serde(deserialize_with = "nan_if_null")]
    pub expected_improvement: f64,
    /// Actual surrogate improvement.
    #[serde(deserialize_with = "nan_if_null")]
    pub actual_improvement: f64,
    /// Policy entropy, nats.
    #[serde(deserialize_with = "nan_if_null")]
    pub entropy: f64,
    /// Value explained variance before and after the fit.
    #[serde(deserialize_with = "pair_nan_if_null")]
    pub vf_explained_variance: [f64; 2],
    /// Eq. 30's constraint value after the value fit and its bound ε.
    #[serde(deserialize_with = "pair_nan_if_null")]
    pub vf_constraint: [f64; 2],
    /// Batches discarded so far because of non-finite numbers.
    pub discarded: usize,
}

/// JSON has no NaN: serde writes a non-finite number as `null`; read it back as NaN so that a
/// history holding a discarded iteration still parses.
fn nan_if_null<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

fn nans_if_null<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
    let v = Vec::<Option<f64>>::deserialize(d)?;
    Ok(v.into_iter().map(|x| x.unwrap_or(f64::NAN)).collect())
}

fn pair_nan_if_null<'de, D: serde::Deserializer<'de>>(d: D) -> Result<[f64; 2], D::Error> {
    let [a, b] = <[Option<f64>; 2]>::deserialize(d)?;
    Ok([a.unwrap_or(f64::NAN), b.unwrap_or(f64::NAN)])
}

/// What the evaluation after an iteration found: the curve's one deterministic episode and,
/// when that episode alone passes, the full walk test. The fields are [`IterationStats`]'s of
/// the same names, so the page can fill in an iteration that a collector evaluated.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct AfterEvaluation {
    /// Distance of the deterministic episode, m.
    #[serde(deserialize_with = "nan_if_null")]
    pub eval_distance: f64,
    /// Whether that episode fell.
    pub eval_fell: bool,
    /// Whether the policy passes the task's walk test.
    pub walked: bool,
}

impl AfterEvaluation {
    /// Evaluates `agent` in `env` as the page does after every iteration.
    pub fn of(env: &CourseConfig, agent: &Agent) -> Self {
        // The full walk test costs five episodes; the one episode run for the curve already
        // shows most policies fail it, so the test runs only when that episode alone passes.
        let eval = env.run_episode(agent, eval_seeds(1)[0]);
        let walked = env.walked(&Evaluation::of(vec![eval]))
            && env.walked(&AfterEvaluation::walk_test_after(env, agent, eval));
        AfterEvaluation {
            eval_distance: eval.distance,
            eval_fell: eval.fell,
            walked,
        }
    }

    /// The walk test ([`CourseConfig::evaluate`] on [`EVAL_EPISODES`] episodes) given its
    /// first episode, `first`: the curve's episode has the walk test's first seed, so only the
    /// other episodes are played (each builds its environment from its seed: the same result).
    pub fn walk_test_after(env: &CourseConfig, agent: &Agent, first: EpisodeResult) -> Evaluation {
        let rest = eval_seeds(EVAL_EPISODES).into_iter().skip(1);
        let episodes = std::iter::once(first).chain(rest.map(|s| env.run_episode(agent, s)));
        Evaluation::of(episodes.collect())
    }

    /// Evaluates a policy file's agent in the environment it names: what a collecting worker
    /// runs for the learner, from the file the learner posts with each iteration anyway.
    pub fn of_file(file: &PolicyFile) -> Self {
        AfterEvaluation::of(&file.env, &file.agent)
    }
}

impl IterationStats {
    /// These statistics with the evaluation's numbers filled in.
    pub fn evaluated(self, e: AfterEvaluation) -> Self {
        IterationStats {
            eval_distance: e.eval_distance,
            eval_fell: e.eval_fell,
            walked: e.walked,
            ..self
        }
    }
}

/// What a collecting worker is sent for one iteration: the policy as it stands, the
/// observation statistics, and its share of the batch's segments.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CollectOrder {
    /// The task whose body collects.
    pub task: Course,
    /// The policy that acts.
    pub policy: GaussianPolicy,
    /// The statistics its observations are normalised by.
    pub obs_norm: Option<RunningNorm>,
    /// The segments to collect.
    pub segments: Vec<SegmentSpec>,
}

impl CollectOrder {
    /// Collects the order's segments with `env` (which must be the order's task's body).
    pub fn collect(&self, env: &mut CourseEnv) -> Vec<(usize, Experience)> {
        segments::collect_all(
            &mut [env],
            &self.policy,
            self.obs_norm.as_ref(),
            &self.segments,
        )
    }
}

/// The trainer with the page's bookkeeping around it.
pub struct Session {
    trainer: Trainer<CourseEnv>,
    env: CourseConfig,
    settings: Settings,
    iteration: usize,
    total_steps: usize,
    discarded: usize,
    faults: usize,
    /// The agent as it was when the iteration under way was planned (restored if its batch
    /// turns out poisoned), and the segments collected so far.
    pending: Option<(Agent, Vec<(usize, Experience)>)>,
    /// The agent as it was when the iteration being finished in steps was planned
    /// ([`Session::begin_finish`]).
    learning: Option<Agent>,
}

fn nonfinite(r: &IterationReport) -> bool {
    let bad = |s: &Option<String>| s.as_deref().is_some_and(|m| m.contains("non-finite"));
    bad(&r.trpo.rejection) || r.value.as_ref().is_some_and(|v| bad(&v.rejection))
}

impl Session {
    /// A fresh session (new weights from `settings.seed`), its settings clamped.
    pub fn new(settings: Settings) -> Self {
        Session::start(settings).0
    }

    /// A fresh session as [`Session::new`] makes it, with a note for each value the clamp
    /// changed.
    pub fn start(settings: Settings) -> (Self, Vec<String>) {
        let (settings, notes) = settings.clamped();
        let env = CourseConfig::for_course(settings.task);
        let trainer = Trainer::new(env.env(), settings.train_config(), settings.seed);
        let session = Session {
            trainer,
            env,
            settings,
            iteration: 0,
            total_steps: 0,
            discarded: 0,
            faults: 0,
            pending: None,
            learning: None,
        };
        (session, notes)
    }

    /// The settings in use.
    pub fn settings(&self) -> Settings {
        self.settings
    }

    /// Iterations run in this session.
    pub fn iteration(&self) -> usize {
        self.iteration
    }

    /// Changes γ, λ, δ_KL and the batch size, keeping the weights; returns notes about
    /// clamped values. The seed and the task cannot change mid-run (they name the run); start
    /// a new one.
    pub fn set_settings(&mut self, settings: Settings) -> Vec<String> {
        let (mut s, notes) = Settings {
            task: self.settings.task,
            ..settings
        }
        .clamped();
        s.seed = self.settings.seed;
        if s != self.settings {
            self.settings = s;
            self.rebuild(self.trainer.agent().clone());
        }
        notes
    }

    fn rebuild(&mut self, agent: Agent) {
        // A fresh noise stream per rebuild, still a pure function of the seed and the count.
        let seed = self.settings.seed ^ (self.iteration as u64).wrapping_mul(0x2545_F491_4F6C_DD1D);
        self.trainer =
            Trainer::from_agent(self.env.env(), self.settings.train_config(), agent, seed);
    }

    /// Makes the next batch contain a non-finite observation (fault-injection for tests and
    /// for the page's "inject a NaN" button).
    pub fn inject_fault(&mut self) {
        self.faults += 1;
    }

    /// Whether batches are collected as segments that workers can share.
    pub fn segmented(&self) -> bool {
        self.trainer.segmented()
    }

    /// Starts an iteration whose batch `workers` workers collect: one order for each, the
    /// learner's own first ([`Session::collect`]), the rest for collectors
    /// ([`CollectOrder::collect`]). Empty when the batch is one stream ([`Session::iterate`]
    /// then runs the whole iteration). A fault waiting to be injected goes into segment 0,
    /// which the learner always collects.
    pub fn plan(&mut self, workers: usize) -> Vec<CollectOrder> {
        let Some(specs) = self.trainer.plan() else {
            return Vec::new();
        };
        if self.faults > 0 {
            self.faults -= 1;
            self.trainer.env_mut().inject_fault();
        }
        self.pending = Some((self.trainer.agent().clone(), Vec::new()));
        let agent = self.trainer.agent();
        let workers = workers.clamp(1, specs.len());
        (0..workers)
            .map(|w| CollectOrder {
                task: self.settings.task,
                policy: agent.policy.clone(),
                obs_norm: agent.obs_norm.clone(),
                segments: segments::share(&specs, w, workers),
            })
            .collect()
    }

    /// Collects `order` with the session's own body (the learner's share) and keeps the
    /// segments for [`Session::finish`].
    pub fn collect(&mut self, order: &CollectOrder) {
        let parts = self.trainer.collect(&order.segments);
        self.add(parts);
    }

    /// Keeps segments a collector sent.
    pub fn add(&mut self, parts: Vec<(usize, Experience)>) {
        if let Some((_, got)) = self.pending.as_mut() {
            got.extend(parts);
        }
    }

    /// Finishes the planned iteration once every segment is in; segments that do not make up
    /// the planned batch are refused, and the iteration can be planned again.
    pub fn finish(&mut self) -> Result<IterationStats, String> {
        self.begin_finish(false)?;
        self.step_policy()?;
        self.end_finish(None)
    }

    /// [`Session::finish`] in three steps, so a page's learner can hand the value fit to a
    /// collector and take its policy step meanwhile: this one joins the batch and, with
    /// `order_fit`, returns the fit as an order, in numbers ([`crate::rl::fit_order`]); then
    /// [`Session::step_policy`]; then [`Session::end_finish`] with the fitted value function
    /// (or `None` to fit here). The same bits as [`Session::finish`] either way.
    pub fn begin_finish(&mut self, order_fit: bool) -> Result<Option<Vec<f64>>, String> {
        let (before, parts) = self.pending.take().ok_or("no iteration was planned")?;
        let order = self.trainer.begin_learning(parts, order_fit)?;
        self.learning = Some(before);
        Ok(order)
    }

    /// The policy step of the iteration [`Session::begin_finish`] started.
    pub fn step_policy(&mut self) -> Result<(), String> {
        self.trainer.step_policy()
    }

    /// Reads a fitted value function another worker sent back ([`FittedValue::encode`]) for
    /// the iteration under way, whose V_old gives its shape.
    pub fn read_fit(&self, data: &[f64]) -> Result<FittedValue, String> {
        let v = self.trainer.agent().value.as_ref();
        FittedValue::decode(data, v.ok_or("this run has no value function to fit")?)
    }

    /// Ends the iteration [`Session::begin_finish`] started, with V fitted elsewhere or, given
    /// `None`, here.
    pub fn end_finish(&mut self, fitted: Option<FittedValue>) -> Result<IterationStats, String> {
        let stats = self.end_finish_unevaluated(fitted)?;
        Ok(stats.evaluated(AfterEvaluation::of(&self.env, self.trainer.agent())))
    }

    /// [`Session::end_finish`] without the evaluation after the step: its fields are left
    /// NaN and false for [`IterationStats::evaluated`] to fill in. A page's learner hands the
    /// evaluation of the new policy ([`AfterEvaluation::of_file`] of [`Session::policy_file`])
    /// to a collector during the next iteration, so it no longer waits for it.
    pub fn end_finish_unevaluated(
        &mut self,
        fitted: Option<FittedValue>,
    ) -> Result<IterationStats, String> {
        let r = self.trainer.end_learning(fitted)?;
        let before = self.learning.take().ok_or("no iteration was begun")?;
        Ok(self.account(before, r))
    }

    /// Runs one iteration. A batch with non-finite numbers is discarded: the agent (policy,
    /// value function, observation statistics) is restored and the event counted.
    pub fn iterate(&mut self) -> IterationStats {
        let orders = self.plan(1);
        if let Some(order) = orders.first() {
            self.collect(order);
            return self
                .finish()
                .expect("a batch collected from its own plan fits it");
        }
        let before = self.trainer.agent().clone();
        if self.faults > 0 {
            self.faults -= 1;
            self.trainer.env_mut().inject_fault();
        }
        let r = self.trainer.iterate();
        let stats = self.account(before, r);
        stats.evaluated(AfterEvaluation::of(&self.env, self.trainer.agent()))
    }

    /// The page's bookkeeping after an iteration: discards a poisoned batch and builds the
    /// statistics, less the evaluation ([`IterationStats::evaluated`] adds it).
    fn account(&mut self, before: Agent, r: IterationReport) -> IterationStats {
        self.iteration += 1;
        self.total_steps += r.steps;
        let poisoned = nonfinite(&r)
            || !self
                .trainer
                .agent()
                .policy
                .params()
                .iter()
                .all(|v| v.is_finite());
        if poisoned {
            self.discarded += 1;
            self.rebuild(before);
        }
        let dt = self.env.control_dt();
        let (ev, cons) = r
            .value
            .as_ref()
            .map_or(([f64::NAN; 2], [f64::NAN; 2]), |v| {
                (
                    [v.explained_variance_before, v.explained_variance_after],
                    [v.constraint, v.epsilon],
                )
            });
        IterationStats {
            iteration: self.iteration,
            total_steps: self.total_steps,
            mean_return: r.mean_return,
            mean_length_s: r.mean_length * dt,
            eval_distance: f64::NAN,
            eval_fell: false,
            walked: false,
            accepted: r.trpo.accepted && !poisoned,
            rejection: if poisoned {
                Some("batch discarded: non-finite numbers; parameters restored".into())
            } else {
                r.trpo.rejection.clone()
            },
            kl: r.trpo.kl,
            backtracks: r.trpo.backtracks,
            cg_residuals: r.trpo.cg_residuals.clone(),
            beta: r.trpo.beta,
            expected_improvement: r.trpo.expected_improvement,
            actual_improvement: r.trpo.actual_improvement,
            entropy: r.trpo.entropy,
            vf_explained_variance: ev,
            vf_constraint: cons,
            discarded: self.discarded,
        }
    }

    /// The current policy as a walker policy file (JSON), recording how it was trained.
    pub fn policy_file(&self, how: &str) -> PolicyFile {
        let training = TrainingRecord {
            seed: self.settings.seed,
            iterations: self.iteration,
            total_steps: self.total_steps,
            wall_seconds: 0.0,
            how: how.into(),
            evaluation: None,
        };
        PolicyFile::new(
            self.env.clone(),
            self.settings.train_config(),
            training,
            self.trainer.agent().clone(),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::walker::walk_test;

    /// The biped's tasks.
    const BIPED_TASKS: [Task; 2] = [Task::Torque, Task::PdTarget];
    use crate::locomotion::player::{CLICK_DRAG_M, CLICK_M, PUSH_MAX, PUSH_PER_M, drag_impulse};
    use serde_json::json;

    #[test]
    fn the_facts_give_the_body_as_built() {
        let f = page_facts();
        assert_eq!(
            f["parts"],
            json!([
                {"name": "torso", "width": 0.30, "height": 0.80, "mass": 46.0},
                {"name": "thigh", "width": 0.14, "height": 0.45, "mass": 7.0},
                {"name": "shin", "width": 0.10, "height": 0.43, "mass": 3.5},
                {"name": "foot", "width": 0.26, "height": 0.06, "mass": 1.5},
            ])
        );
        // Torso plus two legs of thigh, shin and foot.
        assert_eq!(f["mass"], json!(46.0 + 2.0 * (7.0 + 3.5 + 1.5)));
        assert_eq!(f["peak_torques"], json!([225.0, 225.0, 120.0]));
        assert_eq!(f["obs_dim"], json!(19));
    }

    #[test]
    fn the_facts_give_each_task_its_settings_and_network() {
        let f = page_facts();
        for t in BIPED_TASKS {
            let c = WalkerConfig::for_task(t);
            let task = &f["tasks"][t.name()];
            assert_eq!(task["task"], json!(t.name()));
            assert_eq!(task["physics_hz"], json!(c.physics_hz));
            assert_eq!(task["time_limit"], json!(20.0));
            assert_eq!(task["fall_height"], json!(0.9));
            assert_eq!(task["fall_tilt"], json!(1.0));
            // 30 Hz either way: one 30 Hz step, or two 60 Hz steps per action.
            assert_eq!(task["control_hz"], json!(30.0));
            assert_eq!(f["hidden"][t.name()], json!([32, 32]));
            assert_eq!(
                f["hidden"][t.name()],
                json!(train_config_for(t).policy_hidden)
            );
        }
        assert_eq!(f["tasks"]["torque"]["joint_damping"], json!(5.0));
        assert_eq!(f["tasks"]["pd-target"]["action_repeat"], json!(2));
        assert_eq!(f["tasks"]["torque"]["solver_iterations"], json!(12));
    }

    #[test]
    fn the_facts_give_the_walk_test_the_trainer_applies() {
        let w = &page_facts()["walk_test"];
        assert_eq!(w["min_distance"], json!(10.0));
        assert_eq!(w["min_distance"], json!(walk_test::TARGET_M));
        assert_eq!(w["episodes"], json!(5));
        assert_eq!(w["episodes"], json!(EVAL_EPISODES));
        assert_eq!(w["min_ahead"], json!(0.8));
        assert_eq!(w["min_lead_change"], json!(0.8));
        assert_eq!(w["front_share"], json!([0.35, 0.65]));
        // The same bounds the page's words state.
        let words = &page_schema()["walk_test"]["torque"];
        assert_eq!(
            page_schema()["walk_test"]["quadruped"],
            "5 × 20 s ≥ 10 m, no fall (the biped's gait bounds are for two feet and do not apply)"
        );
        assert_eq!(
            words,
            "5 × 20 s ≥ 10 m, no fall; landing foot ahead ≥ 80 % of touchdowns, leading foot \
             changing ≥ 80 %, each foot in front 35–65 % of the time"
        );
    }

    #[test]
    fn the_facts_give_the_push_the_player_applies() {
        let p = &page_facts()["push"];
        assert_eq!(p["per_m"], json!(120.0));
        assert_eq!(p["max"], json!(90.0));
        assert_eq!(p["click_m"], json!(0.05));
        assert_eq!(p["click_drag_m"], json!(0.4));
        assert_eq!(
            (p["per_m"].as_f64(), p["max"].as_f64()),
            (Some(PUSH_PER_M), Some(PUSH_MAX))
        );
        assert_eq!(
            (p["click_m"].as_f64(), p["click_drag_m"].as_f64()),
            (Some(CLICK_M), Some(CLICK_DRAG_M))
        );
        // And the player pushes by them: half a metre is 60 N·s, two metres hit the cap, and a
        // click on the left pushes right by the click's stand-in drag.
        assert_eq!(drag_impulse([0.0, 0.0], [0.5, 0.0]), [60.0, 0.0]);
        assert_eq!(drag_impulse([0.0, 0.0], [0.0, -2.0]), [0.0, -90.0]);
        assert_eq!(drag_impulse([-0.1, 1.0], [-0.1, 1.0]), [0.4 * 120.0, 0.0]);
    }

    #[test]
    fn the_task_words_quote_the_measured_iterations() {
        let s = page_schema();
        let about = |t: &str| s["about"][t].as_str().unwrap_or_default().to_string();
        assert!(
            about("torque").contains("after 270, 290, 300, 340 and 360"),
            "{}",
            about("torque")
        );
        assert!(
            about("torque").contains("225, 225, 120 N·m"),
            "{}",
            about("torque")
        );
        assert!(
            about("pd-target").contains("about 40"),
            "{}",
            about("pd-target")
        );
    }
}
