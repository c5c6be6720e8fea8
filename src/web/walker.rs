//! The walker page's wasm exports: a trainer for the Web Worker, and a player plus chart
//! drawing for the main thread.

use crate::charts::Theme;
use crate::env::Env;
use crate::rl::agent::Agent;
use crate::walker::curves::draw_curves;
use crate::walker::session::{IterationStats, Session, Settings};
use crate::walker::training::PolicyFile;
use crate::walker::{Frame, WalkerConfig, WalkerEnv, draw_frame};
use plotters::prelude::IntoDrawingArea;
use plotters_canvas::CanvasBackend;
use wasm_bindgen::prelude::*;
use web_sys::HtmlCanvasElement;

fn settings(seed: u32, gamma: f64, lambda: f64, max_kl: f64, batch: u32) -> Settings {
    Settings {
        seed: u64::from(seed),
        gamma,
        lambda,
        max_kl,
        batch: batch as usize,
    }
}

/// Runs in the Web Worker: one training iteration per call.
#[wasm_bindgen]
pub struct WalkerTrainer {
    session: Session,
}

#[wasm_bindgen]
impl WalkerTrainer {
    /// A fresh run (new weights from `seed`); out-of-range settings are clamped.
    #[wasm_bindgen(constructor)]
    pub fn new(seed: u32, gamma: f64, lambda: f64, max_kl: f64, batch: u32) -> WalkerTrainer {
        WalkerTrainer {
            session: Session::new(settings(seed, gamma, lambda, max_kl, batch)),
        }
    }

    /// The defaults as JSON `{seed, gamma, lambda, max_kl, batch}`.
    pub fn defaults() -> String {
        serde_json::to_string(&Settings::default()).unwrap_or_default()
    }

    /// The settings in use as JSON (after clamping).
    pub fn settings(&self) -> String {
        serde_json::to_string(&self.session.settings()).unwrap_or_default()
    }

    /// Changes γ, λ, δ_KL and batch size keeping the weights; returns notes on clamped values.
    pub fn set_settings(&mut self, gamma: f64, lambda: f64, max_kl: f64, batch: u32) -> String {
        let s = settings(0, gamma, lambda, max_kl, batch);
        self.session.set_settings(s).join(" ")
    }

    /// One iteration; its statistics as JSON.
    pub fn iterate(&mut self) -> String {
        serde_json::to_string(&self.session.iterate()).unwrap_or_default()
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

/// Runs on the main thread: replays the latest policy and draws it.
#[wasm_bindgen]
pub struct WalkerPlayer {
    env: WalkerEnv,
    agent: Option<Agent>,
    obs: Vec<f64>,
    episodes: u32,
    falls: u32,
    how: String,
}

#[wasm_bindgen]
impl WalkerPlayer {
    /// A player with no policy (all actions zero: the ragdoll crouches and falls).
    #[wasm_bindgen(constructor)]
    pub fn new() -> WalkerPlayer {
        let mut env = WalkerEnv::new(WalkerConfig::default());
        let obs = env.reset(0);
        WalkerPlayer {
            env,
            agent: None,
            obs,
            episodes: 0,
            falls: 0,
            how: "no policy yet".into(),
        }
    }

    /// Loads a policy file; on error keeps the current policy and returns the reason.
    /// Returns how the loaded policy was trained.
    pub fn load(&mut self, json: &str) -> Result<String, JsError> {
        let f = PolicyFile::from_json(json).map_err(|e| JsError::new(&e))?;
        self.env = WalkerEnv::new(f.env.clone());
        self.how = f.training.how.clone();
        let ev = f.training.evaluation.as_ref().map_or(String::new(), |e| {
            format!(
                "; evaluation: {:.1} m mean over {} episodes, {} falls",
                e.mean_distance,
                e.episodes.len(),
                e.falls
            )
        });
        self.how = format!(
            "{} ({} iterations, {} steps{ev})",
            f.training.how, f.training.iterations, f.training.total_steps
        );
        self.agent = Some(f.agent);
        self.restart();
        Ok(self.how.clone())
    }

    /// Replaces only the agent (a snapshot from the worker), keeping the episode running.
    pub fn update(&mut self, json: &str) -> Result<(), JsError> {
        let f = PolicyFile::from_json(json).map_err(|e| JsError::new(&e))?;
        self.agent = Some(f.agent);
        Ok(())
    }

    /// Starts a new episode.
    pub fn restart(&mut self) {
        self.obs = self.env.reset(u64::from(self.episodes));
    }

    /// Advances one control step (1/30 s); a fall or the time limit starts a new episode.
    pub fn step(&mut self) {
        let a = self
            .agent
            .as_ref()
            .map_or_else(|| vec![0.0; self.env.action_dim()], |g| g.act(&self.obs));
        let s = self.env.step(&a);
        if s.terminated || s.truncated {
            self.episodes += 1;
            if s.terminated {
                self.falls += 1;
            }
            self.restart();
        } else {
            self.obs = s.observation;
        }
    }

    /// Simulated seconds per call of [`WalkerPlayer::step`].
    pub fn control_dt(&self) -> f64 {
        self.env.config().control_dt()
    }

    /// Torso distance from the start of the current episode, m.
    pub fn distance(&self) -> f64 {
        self.env.distance()
    }

    /// Time in the current episode, s.
    pub fn time(&self) -> f64 {
        self.env.time()
    }

    /// Episodes finished, and how many ended in a fall.
    pub fn episodes(&self) -> u32 {
        self.episodes
    }

    /// Episodes that ended in a fall.
    pub fn falls(&self) -> u32 {
        self.falls
    }

    /// How the current policy was trained.
    pub fn how(&self) -> String {
        self.how.clone()
    }

    /// Draws the current frame on `canvas` (its backing size is set by the page).
    pub fn draw(&self, canvas: HtmlCanvasElement, dpr: f64) -> Result<(), JsError> {
        let backend = CanvasBackend::with_canvas_object(canvas)
            .ok_or_else(|| JsError::new("the canvas has no 2D context"))?;
        let area = backend.into_drawing_area();
        draw_frame(&area, &Frame::of(&self.env), &Theme::new(dpr))
            .map_err(|e| JsError::new(&e.0))?;
        area.present().map_err(|e| JsError::new(&e.to_string()))
    }
}

impl Default for WalkerPlayer {
    fn default() -> Self {
        WalkerPlayer::new()
    }
}

/// Draws the training curves from a JSON array of iteration statistics.
#[wasm_bindgen]
pub fn walker_draw_curves(
    canvas: HtmlCanvasElement,
    history: &str,
    dpr: f64,
) -> Result<(), JsError> {
    let h: Vec<IterationStats> =
        serde_json::from_str(history).map_err(|e| JsError::new(&e.to_string()))?;
    let backend = CanvasBackend::with_canvas_object(canvas)
        .ok_or_else(|| JsError::new("the canvas has no 2D context"))?;
    let area = backend.into_drawing_area();
    draw_curves(&area, &h, &Theme::new(dpr)).map_err(|e| JsError::new(&e.0))?;
    area.present().map_err(|e| JsError::new(&e.to_string()))
}

/// [`crate::walker::env::trajectory_fingerprint`] joined by spaces (native/wasm comparison).
#[wasm_bindgen]
pub fn walker_fingerprint(seed: u32, steps: u32) -> String {
    crate::walker::env::trajectory_fingerprint(u64::from(seed), steps as usize).join(" ")
}

/// Evaluates a policy file on `episodes` fixed 20 s episodes (the walking target's protocol):
/// JSON of [`crate::walker::training::Evaluation`], or the reason the file was refused.
#[wasm_bindgen]
pub fn walker_evaluate(policy: &str, episodes: u32) -> Result<String, JsError> {
    let f = PolicyFile::from_json(policy).map_err(|e| JsError::new(&e))?;
    let ev = crate::walker::training::evaluate(&f.agent, &f.env, episodes.clamp(1, 20) as usize);
    serde_json::to_string(&ev).map_err(|e| JsError::new(&e.to_string()))
}

/// Throughput probe for the benchmark page: `steps` control steps of the environment alone
/// (random actions) and of the environment driven by a fresh default policy, as JSON
/// `{env_steps_per_s, policy_steps_per_s, physics_steps_per_s}` (wall clock, `performance.now`).
#[wasm_bindgen]
pub fn walker_throughput(steps: u32) -> String {
    let now = || {
        js_sys::Reflect::get(&js_sys::global(), &"performance".into())
            .ok()
            .and_then(|p| js_sys::Reflect::get(&p, &"now".into()).ok().map(|f| (p, f)))
            .and_then(|(p, f)| js_sys::Function::from(f).call0(&p).ok())
            .and_then(|v| v.as_f64())
            .unwrap_or(0.0)
            / 1000.0
    };
    let p = crate::walker::training::throughput(
        &WalkerConfig::default(),
        &crate::walker::training::default_train_config(),
        steps.clamp(100, 1_000_000) as usize,
        now,
    );
    serde_json::to_string(&p).unwrap_or_default()
}
