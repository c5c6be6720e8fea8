//! The walker page's wasm exports: a trainer for the learning Web Worker, a collector for the
//! workers that share its batches, and a player plus chart drawing for the main thread.

use super::canvas::draw_on;
use crate::charts::Theme;
use crate::charts::walker::curves::{draw_curves, draw_race_curves};
use crate::charts::walker::{Frame, View, draw_frame};
use crate::locomotion::evaluation::evaluate_file;
use crate::locomotion::replay::Replay;
use crate::locomotion::session::{
    AfterEvaluation, CollectOrder, IterationStats, Session, Settings, page_facts, page_schema,
};
use crate::locomotion::{Course, CourseConfig, CourseEnv, Player, PolicyFile, course_train_config};
use crate::rl::fit_order::FitOrder;
use crate::rl::segments;
use wasm_bindgen::prelude::*;
use web_sys::HtmlCanvasElement;

fn task(name: &str) -> Result<Course, JsError> {
    Course::parse(name).map_err(|e| JsError::new(&e))
}

fn settings(task: Course, seed: u32, gamma: f64, lambda: f64, max_kl: f64, batch: u32) -> Settings {
    Settings {
        seed: u64::from(seed),
        task,
        gamma,
        lambda,
        max_kl,
        batch: batch as usize,
    }
}

/// What the page's form and words are built from, as JSON (see
/// [`crate::locomotion::session::page_schema`]).
#[wasm_bindgen]
pub fn walker_settings_schema() -> String {
    page_schema().to_string()
}

/// The facts the page's prose quotes, as JSON (see
/// [`crate::locomotion::session::page_facts`]).
#[wasm_bindgen]
pub fn walker_facts() -> String {
    page_facts().to_string()
}

/// Runs in the Web Worker: one training iteration per call.
#[wasm_bindgen]
pub struct WalkerTrainer {
    session: Session,
    /// What the last clamp changed.
    notes: Vec<String>,
    /// The learner's own order of the iteration under way, kept here rather than sent out and
    /// read back.
    own: Option<CollectOrder>,
}

#[wasm_bindgen]
impl WalkerTrainer {
    /// A fresh run on `task` ("torque", "pd-target", "quadruped" or "get-up") with new weights from `seed`;
    /// out-of-range settings are clamped ([`WalkerTrainer::report`] says which).
    #[wasm_bindgen(constructor)]
    pub fn new(
        task_name: &str,
        seed: u32,
        gamma: f64,
        lambda: f64,
        max_kl: f64,
        batch: u32,
    ) -> Result<WalkerTrainer, JsError> {
        let t = task(task_name)?;
        let (session, notes) = Session::start(settings(t, seed, gamma, lambda, max_kl, batch));
        Ok(WalkerTrainer {
            session,
            notes,
            own: None,
        })
    }

    /// The settings in use after the last clamp and the notes on what it changed, as JSON
    /// `{settings: Settings, notes: text}`.
    pub fn report(&self) -> String {
        serde_json::json!({ "settings": self.session.settings(), "notes": self.notes.join(" ") })
            .to_string()
    }

    /// Changes γ, λ, δ_KL and batch size keeping the weights; returns [`WalkerTrainer::report`].
    pub fn set_settings(&mut self, gamma: f64, lambda: f64, max_kl: f64, batch: u32) -> String {
        let s = settings(
            self.session.settings().task,
            0,
            gamma,
            lambda,
            max_kl,
            batch,
        );
        self.notes = self.session.set_settings(s);
        self.report()
    }

    /// One iteration; its statistics as JSON.
    pub fn iterate(&mut self) -> String {
        serde_json::to_string(&self.session.iterate()).unwrap_or_default()
    }

    /// Whether batches are collected as segments that workers share (else
    /// [`WalkerTrainer::iterate`] runs the whole iteration).
    pub fn segmented(&self) -> bool {
        self.session.segmented()
    }

    /// Starts an iteration that `workers` workers collect (clamped to 1..segments per batch):
    /// the collectors' orders as JSON, for [`WalkerCollector::collect`]; the learner keeps its
    /// own for [`WalkerTrainer::collect_own`].
    pub fn plan(&mut self, workers: u32) -> Vec<String> {
        let mut orders = self.session.plan(workers as usize).into_iter();
        self.own = orders.next();
        orders
            .map(|o| serde_json::to_string(&o).unwrap_or_default())
            .collect()
    }

    /// Collects the learner's own share of the planned batch.
    pub fn collect_own(&mut self) -> Result<(), JsError> {
        let order = self
            .own
            .take()
            .ok_or_else(|| JsError::new("no iteration was planned"))?;
        self.session.collect(&order);
        Ok(())
    }

    /// Adds the segments a collector posted ([`WalkerCollector::collect`]'s numbers).
    pub fn add_segments(&mut self, data: &[f64]) -> Result<(), JsError> {
        self.session
            .add(segments::decode(data).map_err(|e| JsError::new(&e))?);
        Ok(())
    }

    /// Finishes the planned iteration once every segment is in, in three steps so that a
    /// collector can fit V while this worker takes the policy step: joins the batch, and with
    /// `order_fit` returns the value fit's order as numbers for [`WalkerCollector::fit`]
    /// (nothing when there is no fit to order); then [`WalkerTrainer::step_policy`] and
    /// [`WalkerTrainer::end_finish`].
    pub fn begin_finish(&mut self, order_fit: bool) -> Result<Option<Vec<f64>>, JsError> {
        self.session
            .begin_finish(order_fit)
            .map_err(|e| JsError::new(&e))
    }

    /// The policy step of the iteration [`WalkerTrainer::begin_finish`] started.
    pub fn step_policy(&mut self) -> Result<(), JsError> {
        self.session.step_policy().map_err(|e| JsError::new(&e))
    }

    /// Ends the iteration with the fitted value function a collector returned
    /// ([`WalkerCollector::fit`]'s numbers), or, without one, fits V here; its statistics as
    /// JSON.
    ///
    /// With `evaluate` false the evaluation after the step is left to the caller (its fields
    /// are null): a learner with collectors posts [`WalkerTrainer::policy_json`] to one of them
    /// for [`walker_evaluate_iteration`] during the next iteration, and fills them in from it.
    pub fn end_finish(
        &mut self,
        fitted: Option<Vec<f64>>,
        evaluate: bool,
    ) -> Result<String, JsError> {
        let fitted = fitted
            .map(|data| self.session.read_fit(&data))
            .transpose()
            .map_err(|e| JsError::new(&e))?;
        let stats = if evaluate {
            self.session.end_finish(fitted)
        } else {
            self.session.end_finish_unevaluated(fitted)
        }
        .map_err(|e| JsError::new(&e))?;
        Ok(serde_json::to_string(&stats).unwrap_or_default())
    }

    /// The next batch will contain a non-finite observation (shows the discard path).
    pub fn inject_fault(&mut self) {
        self.session.inject_fault();
    }

    /// The current policy as a walker policy file (JSON).
    pub fn policy_json(&self) -> String {
        self.session
            .policy_file("trained in the browser (Web Worker, wasm)")
            .to_json()
    }
}

/// The evaluation after an iteration (the curve's episode and, if it passes, the walk test) of
/// a policy file ([`WalkerTrainer::policy_json`]), as JSON `{eval_distance, eval_fell, walked}`
/// whose fields are the iteration statistics' of the same names; a malformed file is refused
/// with the reason. A collector runs it for the learner, or the learner itself.
#[wasm_bindgen]
pub fn walker_evaluate_iteration(policy: &str) -> Result<String, JsError> {
    let after = AfterEvaluation::of_file(&parse_file(policy)?);
    Ok(serde_json::to_string(&after).unwrap_or_default())
}

/// Runs in a collecting Web Worker: collects the segments a learner's order names.
#[wasm_bindgen]
pub struct WalkerCollector {
    env: Option<(Course, CourseEnv)>,
}

#[wasm_bindgen]
impl WalkerCollector {
    /// A collector with no body yet (the first order says which task's).
    #[wasm_bindgen(constructor)]
    pub fn new() -> WalkerCollector {
        WalkerCollector { env: None }
    }

    /// Collects an order ([`WalkerTrainer::plan`]'s JSON) and returns its segments as numbers
    /// for [`WalkerTrainer::add_segments`]; a malformed order is refused with the reason.
    pub fn collect(&mut self, order: &str) -> Result<Vec<f64>, JsError> {
        let order: CollectOrder =
            serde_json::from_str(order).map_err(|e| JsError::new(&e.to_string()))?;
        if self.env.as_ref().is_none_or(|(t, _)| *t != order.task) {
            self.env = Some((order.task, CourseConfig::for_course(order.task).env()));
        }
        let (_, env) = self.env.as_mut().expect("set just above");
        Ok(segments::encode(&order.collect(env)))
    }

    /// Runs a value fit's order ([`WalkerTrainer::begin_finish`]'s numbers) and returns the
    /// fitted value function as numbers for [`WalkerTrainer::end_finish`]; a malformed order is
    /// refused with the reason.
    pub fn fit(&mut self, order: &[f64]) -> Result<Vec<f64>, JsError> {
        let order = FitOrder::decode(order).map_err(|e| JsError::new(&e))?;
        Ok(order.run().encode())
    }
}

impl Default for WalkerCollector {
    fn default() -> Self {
        WalkerCollector::new()
    }
}

/// Runs on the main thread: replays a policy and draws it ([`Replay`] plus drawing).
#[wasm_bindgen]
pub struct WalkerPlayer {
    replay: Replay,
}

fn parse_file(json: &str) -> Result<PolicyFile, JsError> {
    PolicyFile::from_json(json).map_err(|e| JsError::new(&e))
}

#[wasm_bindgen]
impl WalkerPlayer {
    /// A player for `task` with no policy (all actions zero: the ragdoll falls).
    #[wasm_bindgen(constructor)]
    pub fn new(task_name: &str) -> Result<WalkerPlayer, JsError> {
        Ok(WalkerPlayer {
            replay: Replay::new(CourseConfig::for_course(task(task_name)?)),
        })
    }

    /// Loads a policy file; on error (corrupt, or trained on the other task) keeps the current
    /// policy and returns the reason. Returns how the loaded policy was trained.
    pub fn load(&mut self, json: &str) -> Result<String, JsError> {
        self.replay
            .load(parse_file(json)?)
            .map_err(|e| JsError::new(&e))
    }

    /// Replaces only the agent (a snapshot from the worker), keeping the episode running.
    pub fn update(&mut self, json: &str) -> Result<(), JsError> {
        let f = parse_file(json)?;
        self.replay.update(f).map_err(|e| JsError::new(&e))
    }

    /// Sets the faint ghost walking beside the walker to an older policy (or removes it when
    /// `json` is empty); the ghost's episode restarts with the walker's.
    pub fn set_ghost(&mut self, json: &str) -> Result<(), JsError> {
        let file = if json.is_empty() {
            None
        } else {
            Some(parse_file(json)?)
        };
        self.replay.set_ghost(file).map_err(|e| JsError::new(&e))
    }

    /// Starts a new episode.
    pub fn restart(&mut self) {
        self.replay.restart();
    }

    /// Advances one control step; a fall or the time limit starts a new episode. Returns 0
    /// while the episode runs, 1 after a fall, 2 at the time limit.
    pub fn step(&mut self) -> u8 {
        self.replay.step() as u8
    }

    /// Pushes the walker's torso for a drag from (`x0`, `y0`) to (`x1`, `y1`), metres with x
    /// from the camera and y up (see [`WalkerPlayer::view`]); returns the impulse `[x, y]`, N·s.
    pub fn push_drag(&mut self, x0: f64, y0: f64, x1: f64, y1: f64) -> Vec<f64> {
        self.replay
            .player_mut()
            .push_drag([x0, y0], [x1, y1])
            .to_vec()
    }

    /// Simulated seconds per call of [`WalkerPlayer::step`].
    pub fn control_dt(&self) -> f64 {
        self.player().env().control_dt()
    }

    /// The task's name.
    pub fn task(&self) -> String {
        self.player().env().course().name().into()
    }

    /// Torso distance from the start of the current episode, m.
    pub fn distance(&self) -> f64 {
        self.player().env().distance()
    }

    /// Time in the current episode, s.
    pub fn time(&self) -> f64 {
        self.player().env().time()
    }

    /// Episodes finished.
    pub fn episodes(&self) -> u32 {
        self.player().episodes()
    }

    /// Episodes that ended in a fall.
    pub fn falls(&self) -> u32 {
        self.player().falls()
    }

    /// The gait measures of the current episode as JSON ([`crate::walker::gait::GaitStats`]);
    /// `null` for a body other than the biped, whose two-footed measures do not apply.
    pub fn gait(&self) -> String {
        if self.player().biped().is_none() {
            return "null".into();
        }
        serde_json::to_string(&self.player().gait()).unwrap_or_default()
    }

    /// On the getting-up course, `[head height m, standing line m, seconds the head has been
    /// above the line without a break, seconds it must stay there at the end]`; empty on the
    /// others.
    pub fn head_up(&self) -> Vec<f64> {
        self.player()
            .head_up()
            .map_or(Vec::new(), |s| vec![s.head_m, s.line_m, s.up_s, s.hold_s])
    }

    /// The world → pixel mapping of a `width × height` frame drawn now, from the current
    /// camera, for turning a click into a push: `[camera x on screen, ground y on screen,
    /// pixels per metre]` in canvas pixels.
    pub fn view(&self, width: f64, height: f64) -> Vec<f64> {
        let f = Frame::of_player(self.player());
        let v = View::new(width, height, self.player().camera(), f.view_height);
        vec![v.centre_px, v.ground_px, v.scale]
    }

    fn player(&self) -> &Player {
        self.replay.player()
    }

    /// Draws the current frame on `canvas` (its backing size is set by the page).
    pub fn draw(&self, canvas: HtmlCanvasElement, dpr: f64) -> Result<(), JsError> {
        let ghost = self.replay.ghost().map(|g| Frame::of_course(g.env()));
        let frame = Frame::of_player(self.player());
        draw_on(&canvas, |area| {
            draw_frame(area, &frame, ghost.as_ref(), &Theme::new(dpr))
        })?;
        Ok(())
    }
}

/// Draws the training curves on task `task_name` from a JSON array of iteration statistics:
/// three panels side by side, or (`race`) a racer's two panels stacked.
#[wasm_bindgen]
pub fn walker_draw_curves(
    canvas: HtmlCanvasElement,
    history: &str,
    dpr: f64,
    race: bool,
    task_name: &str,
) -> Result<(), JsError> {
    let course = task(task_name)?;
    let h: Vec<IterationStats> =
        serde_json::from_str(history).map_err(|e| JsError::new(&e.to_string()))?;
    let theme = Theme::new(dpr);
    draw_on(&canvas, |area| {
        if race {
            draw_race_curves(area, &h, course, &theme)
        } else {
            draw_curves(area, &h, course, &theme)
        }
    })?;
    Ok(())
}

/// [`crate::walker::env::trajectory_fingerprint`] joined by spaces (native/wasm comparison).
#[wasm_bindgen]
pub fn walker_fingerprint(seed: u32, steps: u32) -> String {
    crate::walker::env::trajectory_fingerprint(u64::from(seed), steps as usize).join(" ")
}

/// [`crate::quadruped::env::trajectory_fingerprint`] joined by spaces (native/wasm comparison).
#[wasm_bindgen]
pub fn quadruped_fingerprint(seed: u32, steps: u32) -> String {
    crate::quadruped::env::trajectory_fingerprint(u64::from(seed), steps as usize).join(" ")
}

/// Evaluates a policy file on `episodes` (1 to 20) fixed 20 s episodes (the walk test's protocol):
/// JSON of [`crate::walker::walk_test::Evaluation`], or the reason the file was refused.
#[wasm_bindgen]
pub fn walker_evaluate(policy: &str, episodes: u32) -> Result<String, JsError> {
    let f = parse_file(policy)?;
    let ev = evaluate_file(&f, episodes as usize);
    serde_json::to_string(&ev).map_err(|e| JsError::new(&e.to_string()))
}

/// Throughput probe for the benchmark page: `steps` control steps of the environment alone
/// (random actions) and of the environment driven by a fresh default policy, as JSON
/// `{env_steps_per_s, policy_steps_per_s, physics_steps_per_s}` (wall clock, `performance.now`).
#[wasm_bindgen]
pub fn walker_throughput(task_name: &str, steps: u32) -> Result<String, JsError> {
    let t = task(task_name)?;
    let now = || {
        js_sys::Reflect::get(&js_sys::global(), &"performance".into())
            .ok()
            .and_then(|p| js_sys::Reflect::get(&p, &"now".into()).ok().map(|f| (p, f)))
            .and_then(|(p, f)| js_sys::Function::from(f).call0(&p).ok())
            .and_then(|v| v.as_f64())
            .unwrap_or(0.0)
            / 1000.0
    };
    let p = crate::locomotion::throughput::throughput(
        CourseConfig::for_course(t),
        &course_train_config(t),
        steps.clamp(100, 1_000_000) as usize,
        now,
    );
    Ok(serde_json::to_string(&p).unwrap_or_default())
}
