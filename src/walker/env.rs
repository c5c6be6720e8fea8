//! The walker tasks: the ragdoll as an [`Env`] with a walk-forward reward of the paper's form,
//! driven either by joint torques (the paper's action space, the default) or by PD target
//! angles (an easier variant).
//!
//! # Actuation
//! An action is six numbers in [−1, 1], one per joint.
//! - [`Task::Torque`]: each number times the joint's peak torque is the torque applied between
//!   the two parts it joins (equal and opposite), held for the control step. Nothing holds the
//!   body up but what the policy learns; the joints have only their limits and a small passive
//!   damping (`joint_damping`, like a real joint's friction).
//! - [`Task::PdTarget`]: each number is mapped linearly onto the joint's range of motion and
//!   becomes the target angle of a stiff PD motor (capped at the peak torque). The motors hold
//!   the body up from the first iteration and a random policy moves through sensible postures,
//!   so the task is much easier: it needs no learned balance or gravity compensation.
//!
//! The policy acts at 30 Hz: fewer decisions per simulated second means shorter
//! credit-assignment horizons for GAE and fewer network evaluations. The PD task runs the
//! physics at 60 Hz and holds each action for 2 steps; the torque task takes one 30 Hz physics
//! step per action with the same number of solver substeps per step (12), so the same 1/360 s
//! substeps, for about 60 % of the cost.
//!
//! # Observation (19 numbers, 21 with a gait clock)
//! torso height (m), torso angle (rad), torso velocity x, y (m/s), torso angular velocity
//! (rad/s, ×0.1), six joint angles (rad), six joint speeds (rad/s, ×0.1), two foot contacts
//! (0 or 1). Speeds are scaled so every entry is of order one for the network. With a gait
//! clock (`clock_period` > 0) two more: sin φ and cos φ of the clock's phase
//! φ = 2π·t/`clock_period` (t the time since the reset, s).
//!
//! # Mirror symmetry
//! The body is the same seen from its other side: swapping the left and right legs' joint
//! angles, speeds and contacts (and shifting the clock by half a period) maps a state to its
//! mirror image, and swapping the legs' actions maps an action to the mirror action.
//! [`mirror_map`] is that map, for the trainer's mirrored samples.
//!
//! # Reward and episode end
//! Per control step: `v_fwd − ctrl_cost·‖u‖² + alive_bonus − upright_cost·tilt²`, with `v_fwd`
//! the torso's forward displacement over the step divided by its duration (m/s), `u` the action
//! clamped to [−1, 1] (the torques as fractions of their peaks, or the target-angle codes), and
//! `tilt` the torso's angle from upright (rad); with a gait clock, plus
//! `clock_reward·sin φ·clamp((x_left − x_right)/CLOCK_SPREAD, −1, 1)`, a reward for the left
//! foot in front in one half of the clock's period and the right foot in the other
//! (x_left, x_right: the feet's centres, m); and `step_reward` for every step, paid at a
//! touchdown where the landing foot lands ahead of the other foot and the previous foot to land
//! ahead (this episode) was the other one: the legs have passed each other since the last step.
//! The same amount is taken away at every touchdown behind the other foot. A skip (one leg
//! always in front) earns it once per episode and loses it at every landing of its rear foot;
//! a walk earns it at every step ([`super::gait::StepCounter`]). With `fall_penalty`, that much
//! is taken from the reward of the step that falls (an option; no task uses it by default).
//!
//! The paper's reward is speed, control cost and alive bonus (the tilt cost is this project's,
//! and the paper's impact cost on contact forces is left out). Both tasks' defaults add the
//! clock ([`CLOCK_PERIOD`]) and the step reward ([`STEP_REWARD`]), start episodes from poses
//! jittered by ±[`INIT_NOISE`], and their trainers make the policy mirror-symmetric
//! (`locomotion::config`): with the paper's reward alone the planar body learns to skip (book
//! chapter 8 has the ablation).
//!
//! The episode terminates when the torso's centre
//! drops below `fall_height` or tilts beyond `fall_tilt`; it is truncated at `time_limit`
//! seconds (bootstrapped, not a failure).
//!
//! # Bad numbers
//! If a step produces a non-finite value, the step reports `terminated` with a non-finite
//! observation (so a trainer that checks observations sees it) and the event is counted in
//! [`WalkerEnv::nonfinite_events`].

use super::body::{Actuation, JOINTS, MotorGains, PartPose, Ragdoll};
use super::gait::StepCounter;
use crate::envs::{Env, Step, clamp_action};
use crate::rl::mirror::Mirror;
use serde::{Deserialize, Serialize};

/// Length of the observation vector without a gait clock (the clock adds 2).
pub const OBS_DIM: usize = 19;
/// The feet's x separation, m, at which the clock reward term saturates.
pub const CLOCK_SPREAD: f64 = 0.3;
/// Both tasks' step reward: paid per step in which the legs passed each other, and taken per
/// touchdown behind the other foot (the alive bonus is 1 per control step on the torque task,
/// 0.3 on the PD task). A departure from
/// the paper's reward; book chapter 8 says why and what it changes.
pub const STEP_REWARD: f64 = 15.0;
/// Length of the action vector (one per joint).
pub const ACT_DIM: usize = 6;

/// What an action means.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Task {
    /// Each action is a joint torque, a fraction of the joint's peak torque (the paper's).
    Torque,
    /// Each action is a PD motor's target angle within the joint's range (easier).
    PdTarget,
}

impl Task {
    /// Policy files written before tasks existed were all PD-target policies.
    fn legacy() -> Task {
        Task::PdTarget
    }

    /// The task's name as the page and the CLI spell it.
    pub fn name(self) -> &'static str {
        match self {
            Task::Torque => "torque",
            Task::PdTarget => "pd-target",
        }
    }

    /// The task named `name` ("torque" or "pd-target", also "pd").
    pub fn parse(name: &str) -> Result<Task, String> {
        match name {
            "torque" => Ok(Task::Torque),
            "pd" | "pd-target" => Ok(Task::PdTarget),
            other => Err(format!(
                "unknown task {other:?}: use \"torque\" or \"pd-target\""
            )),
        }
    }
}

/// Everything that defines the walker task; stored with a trained policy.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WalkerConfig {
    /// What an action means.
    #[serde(default = "Task::legacy")]
    pub task: Task,
    /// Physics steps per second, Hz.
    pub physics_hz: f64,
    /// Physics steps per action (control rate = physics_hz / action_repeat).
    pub action_repeat: usize,
    /// Episode time limit, s.
    pub time_limit: f64,
    /// Weight of the squared action norm in the reward.
    pub ctrl_cost: f64,
    /// Reward per control step for not having fallen.
    pub alive_bonus: f64,
    /// Torso centre height below which the walker has fallen, m (standing: about 1.34 m).
    pub fall_height: f64,
    /// Torso tilt beyond which the walker has fallen, rad.
    pub fall_tilt: f64,
    /// Half-width of the uniform random perturbation of the initial joint angles, rad.
    pub init_noise: f64,
    /// Constraint-solver iterations per physics step (more keeps the joint limits stiffer).
    pub solver_iterations: usize,
    /// Motor gains (the PD task's servos; `torque_scale` scales the torque task's peaks too).
    pub gains: MotorGains,
    /// Passive damping in every joint for the torque task, N·m·s/rad.
    #[serde(default)]
    pub joint_damping: f64,
    /// Weight of the squared torso tilt (rad²) in the reward.
    #[serde(default)]
    pub upright_cost: f64,
    /// Period of the gait clock, s; 0 for none (the observation then has no phase).
    #[serde(default)]
    pub clock_period: f64,
    /// Weight of the clock's reward term (see the module docs; 0 for none).
    #[serde(default)]
    pub clock_reward: f64,
    /// Reward for each step, paid at its touchdown: a foot landing ahead of the other when the
    /// other foot made the previous such landing (the legs passed each other; see the module
    /// docs). 0 for none.
    #[serde(default)]
    pub step_reward: f64,
    /// Taken from the reward of the step on which the walker falls (0 for none, the paper's).
    #[serde(default)]
    pub fall_penalty: f64,
}

/// Both tasks' gait clock period, s: one left step and one right step per period.
pub const CLOCK_PERIOD: f64 = 0.8;

/// Half-width of both tasks' initial joint-angle and tilt noise, rad.
pub const INIT_NOISE: f64 = 0.15;

impl Default for WalkerConfig {
    fn default() -> Self {
        WalkerConfig::for_task(Task::Torque)
    }
}

impl WalkerConfig {
    /// The default settings of `task`.
    pub fn for_task(task: Task) -> Self {
        match task {
            Task::PdTarget => WalkerConfig::pd_target(),
            // One physics step per action with 12 solver substeps: the same substep length
            // (1/360 s) as the PD task's two 60 Hz steps, at about 60 % of their cost, since
            // collision detection and the step's set-up run once per action instead of twice.
            Task::Torque => WalkerConfig {
                task,
                physics_hz: 30.0,
                action_repeat: 1,
                ctrl_cost: 0.01,
                alive_bonus: 1.0,
                joint_damping: 5.0,
                upright_cost: 0.5,
                ..WalkerConfig::pd_target()
            },
        }
    }

    fn pd_target() -> Self {
        WalkerConfig {
            task: Task::PdTarget,
            physics_hz: 60.0,
            action_repeat: 2,
            time_limit: 20.0,
            ctrl_cost: 0.01,
            alive_bonus: 0.3,
            fall_height: 0.9,
            fall_tilt: 1.0,
            // Episodes start from a wide spread of poses (±0.15 rad on every joint and the
            // torso's tilt; ±0.05 until 2026-12-22): with it all five torque seeds pass the
            // walk test within 400 iterations, against three of five, and the PD task's
            // walkers stop falling at speed (chapter 8).
            init_noise: INIT_NOISE,
            solver_iterations: 12,
            gains: MotorGains::default(),
            joint_damping: 0.0,
            upright_cost: 0.0,
            // A walk, not a skip (book chapter 8): a clock for the legs to take turns by, and a
            // reward for each step in which they pass each other.
            clock_period: CLOCK_PERIOD,
            clock_reward: 0.0,
            step_reward: STEP_REWARD,
            fall_penalty: 0.0,
        }
    }

    /// Duration of one control step, s.
    pub fn control_dt(&self) -> f64 {
        self.action_repeat as f64 / self.physics_hz
    }

    /// How the ragdoll's joints are driven in this task.
    pub fn actuation(&self) -> Actuation {
        match self.task {
            Task::PdTarget => Actuation::Servo(self.gains),
            Task::Torque => Actuation::Torque {
                damping: self.joint_damping,
            },
        }
    }

    /// Whether the observation carries a gait clock.
    pub fn has_clock(&self) -> bool {
        self.clock_period > 0.0
    }

    /// Length of the observation vector.
    pub fn obs_dim(&self) -> usize {
        OBS_DIM + if self.has_clock() { 2 } else { 0 }
    }

    /// The clock's phase at `time` s, rad (0 without a clock).
    pub fn clock_phase(&self, time: f64) -> f64 {
        if self.has_clock() {
            2.0 * std::f64::consts::PI * (time / self.clock_period).fract()
        } else {
            0.0
        }
    }

    /// Control steps in a full episode.
    pub fn max_steps(&self) -> usize {
        (self.time_limit / self.control_dt()).round() as usize
    }
}

/// The target angle, rad, that action value `a` ∈ [−1, 1] asks of joint `j`.
pub fn action_to_target(j: usize, a: f64) -> f64 {
    let [lo, hi] = JOINTS[j].limits;
    let a = clamp_action(Some(a));
    lo + (a + 1.0) / 2.0 * (hi - lo)
}

/// The walker environment.
pub struct WalkerEnv {
    config: WalkerConfig,
    body: Ragdoll,
    steps: usize,
    nonfinite: usize,
    /// A fault waiting for the next step: it must survive the reset a rollout starts with.
    fault_pending: bool,
    /// The steps taken this episode, for the step reward.
    steps_taken: StepCounter,
}

impl WalkerEnv {
    /// A walker with `config`, reset from seed 0.
    pub fn new(config: WalkerConfig) -> Self {
        let body = Ragdoll::new(0.0, &[0.0; 6], [0.0; 2], config.actuation());
        let mut env = WalkerEnv {
            config,
            body,
            steps: 0,
            nonfinite: 0,
            fault_pending: false,
            steps_taken: StepCounter::default(),
        };
        env.reset(0);
        env
    }

    /// The task's settings.
    pub fn config(&self) -> &WalkerConfig {
        &self.config
    }

    /// The ragdoll, for reading its state.
    pub fn body(&self) -> &Ragdoll {
        &self.body
    }

    /// The pose and size of every part, for drawing.
    pub fn part_poses(&self) -> Vec<PartPose> {
        self.body.poses()
    }

    /// The torso's x position, m: the distance walked from the start.
    pub fn distance(&self) -> f64 {
        self.body.torso_state()[0]
    }

    /// Simulated time since the reset, s.
    pub fn time(&self) -> f64 {
        self.steps as f64 * self.config.control_dt()
    }

    /// How many steps so far produced non-finite numbers.
    pub fn nonfinite_events(&self) -> usize {
        self.nonfinite
    }

    /// Fault injection for tests and the page: makes the physics state non-finite at the next
    /// step, even if a reset comes first.
    pub fn inject_fault(&mut self) {
        self.fault_pending = true;
    }

    /// Pushes the torso with an impulse, N·s (the page's click-and-drag).
    pub fn push(&mut self, impulse: [f64; 2]) {
        if impulse.iter().all(|v| v.is_finite()) {
            self.body.push(impulse);
        }
    }

    /// The current observation (see the module docs for the layout).
    pub fn observe(&self) -> Vec<f64> {
        let [_, y, angle, vx, vy, w] = self.body.torso_state();
        let mut obs = Vec::with_capacity(self.config.obs_dim());
        obs.extend([y, angle, vx, vy, 0.1 * w]);
        obs.extend(self.body.joint_angles());
        obs.extend(self.body.joint_speeds().map(|s| 0.1 * s));
        obs.extend(self.body.foot_contacts().map(|c| if c { 1.0 } else { 0.0 }));
        if self.config.has_clock() {
            let phase = self.config.clock_phase(self.time());
            obs.extend([libm::sin(phase), libm::cos(phase)]);
        }
        obs
    }

    /// Whether the torso is too low or too tilted to count as standing.
    pub fn has_fallen(&self) -> bool {
        let [_, y, angle, ..] = self.body.torso_state();
        y < self.config.fall_height || angle.abs() > self.config.fall_tilt
    }
}

impl Env for WalkerEnv {
    fn observation_dim(&self) -> usize {
        self.config.obs_dim()
    }

    fn action_dim(&self) -> usize {
        ACT_DIM
    }

    fn reset(&mut self, seed: u64) -> Vec<f64> {
        let mut rng = crate::rng::seeded(seed);
        let n = self.config.init_noise;
        let mut jitter = |scale: f64| crate::envs::jitter(&mut rng, scale);
        let angles: [f64; 6] = std::array::from_fn(|_| jitter(n));
        let tilt = jitter(n);
        let velocity = [jitter(2.0 * n), 0.0];
        self.body = Ragdoll::new(tilt, &angles, velocity, self.config.actuation());
        self.body.set_dt(1.0 / self.config.physics_hz);
        self.body
            .set_solver_iterations(self.config.solver_iterations);
        self.steps = 0;
        self.steps_taken = StepCounter::new(self.body.foot_contacts());
        self.observe()
    }

    fn step(&mut self, action: &[f64]) -> Step {
        let u: [f64; ACT_DIM] = std::array::from_fn(|j| clamp_action(action.get(j).copied()));
        match self.config.task {
            Task::PdTarget => self
                .body
                .set_targets(&std::array::from_fn::<f64, ACT_DIM, _>(|j| {
                    action_to_target(j, u[j])
                })),
            Task::Torque => {
                let scale = self.config.gains.torque_scale;
                self.body
                    .set_torques(&std::array::from_fn::<f64, ACT_DIM, _>(|j| {
                        u[j] * JOINTS[j].max_torque * scale
                    }))
            }
        }
        if std::mem::take(&mut self.fault_pending) {
            self.body.poison();
        }
        let x0 = self.distance();
        let mut healthy = true;
        for _ in 0..self.config.action_repeat.max(1) {
            healthy &= self.body.step();
        }
        self.steps += 1;
        let observation = self.observe();
        let finite = healthy && self.body.is_finite() && observation.iter().all(|v| v.is_finite());
        if !finite {
            self.nonfinite += 1;
            return Step::nonfinite(observation);
        }
        let v_fwd = (self.distance() - x0) / self.config.control_dt();
        let effort: f64 = u.iter().map(|a| a * a).sum();
        let tilt = self.body.torso_state()[2];
        let mut reward = v_fwd - self.config.ctrl_cost * effort + self.config.alive_bonus
            - self.config.upright_cost * tilt * tilt;
        if self.config.clock_reward != 0.0 && self.config.has_clock() {
            let [l, r] = self.body.feet_x();
            let lead = ((l - r) / CLOCK_SPREAD).clamp(-1.0, 1.0);
            let phase = self.config.clock_phase(self.time());
            reward += self.config.clock_reward * libm::sin(phase) * lead;
        }
        let steps = self
            .steps_taken
            .update(self.body.foot_contacts(), self.body.feet_x());
        if self.config.step_reward != 0.0 {
            reward += self.config.step_reward * steps as f64;
        }
        let terminated = self.has_fallen();
        if terminated {
            reward -= self.config.fall_penalty;
        }
        let truncated = !terminated && self.steps >= self.config.max_steps();
        Step {
            observation,
            reward,
            terminated,
            truncated,
        }
    }
}

/// The left-right mirror map of the walker's states and actions under `config` (see the
/// module docs): legs swapped, torso unchanged, the clock's (sin φ, cos φ) negated (φ + π).
pub fn mirror_map(config: &WalkerConfig) -> Mirror {
    let leg_swap = |first: usize| (0..6).map(move |i| first + (i + 3) % 6);
    let mut obs: Vec<(usize, f64)> = (0..5).map(|i| (i, 1.0)).collect();
    obs.extend(leg_swap(5).chain(leg_swap(11)).map(|i| (i, 1.0)));
    obs.extend([(18, 1.0), (17, 1.0)]);
    if config.has_clock() {
        obs.extend([(19, -1.0), (20, -1.0)]);
    }
    Mirror {
        obs,
        act: (0..ACT_DIM).map(|i| ((i + 3) % 6, 1.0)).collect(),
    }
}

/// The torso state (x, y, angle) after each of `steps` control steps from `seed`, with a fixed
/// deterministic action pattern, as hex bit patterns: compare native and wasm runs with it.
pub fn trajectory_fingerprint(seed: u64, steps: usize) -> Vec<String> {
    let mut env = WalkerEnv::new(WalkerConfig::default());
    env.reset(seed);
    (0..steps)
        .map(|t| {
            let a: Vec<f64> = (0..ACT_DIM)
                .map(|j| if (t / 8 + j) % 2 == 0 { 0.6 } else { -0.4 })
                .collect();
            if env.step(&a).terminated {
                env.reset(seed + t as u64);
            }
            let [x, y, angle, ..] = env.body.torso_state();
            format!(
                "{:016x}{:016x}{:016x}",
                x.to_bits(),
                y.to_bits(),
                angle.to_bits()
            )
        })
        .collect()
}
