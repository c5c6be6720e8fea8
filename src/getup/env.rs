//! The getting-up task as an [`Env`]: the torque-driven humanoid of [`super::body`] (the
//! walker's torso and legs with two arms) starts lying on the ground and is paid the paper's reward, −(h_head − h_target)² − c‖u‖², every
//! control step; nothing ends an episode early, since it starts fallen.
//!
//! # Start
//! On its back or on its front, chosen by the episode's seed with even odds: the torso turned
//! ±90° (its top, where the head is, on the ground), every joint and the tilt jittered by
//! ±`init_noise` rad, at rest, dropped from 5 mm above the ground.
//!
//! # Head
//! The torso lumps trunk and head together ([`super::body`]), so the head is the top centre of
//! the torso box: 1.74 m above the ground when the body stands straight, about
//! 0.15 m when it lies on its back.
//!
//! # Observation (31 numbers)
//! torso height (m), sin and cos of the torso angle (it starts at ±π/2 and may roll through π,
//! where the angle itself jumps), torso velocity x, y (m/s), torso angular velocity (rad/s,
//! ×0.1), head height (m), ten joint angles (rad), ten joint speeds (rad/s, ×0.1), two foot
//! contacts and two hand contacts (0 or 1). Actions are ten torques as fractions of the
//! joints' peaks; the physics is the biped torque task's (one 30 Hz step with 12 solver
//! iterations per action) but for one thing: a joint's torque in the direction it already turns falls with its speed, to
//! none at `max_joint_speed`, as a muscle's does.
//!
//! # Success
//! The episode stood up when the head stayed at or above [`STAND_FRACTION`] of the standing
//! height ([`STANDING_HEAD_M`]) for the last [`HOLD_S`] seconds of it ([`GetUpConfig::stood`]).

use super::body::{FEET, HANDS, JOINT_COUNT, humanoid};
use crate::envs::{Env, Step, clamp_action};
use crate::walker::articulated::Articulated;
use crate::walker::body::PartPose;
use rand::RngExt;
use serde::{Deserialize, Serialize};

/// Length of the observation vector.
pub const OBS_DIM: usize = 31;
/// Length of the action vector (one torque per joint).
pub const ACT_DIM: usize = JOINT_COUNT;
/// The head's height when the body stands straight, m (leg 0.94 m + torso 0.80 m).
pub const STANDING_HEAD_M: f64 = 1.74;
/// The share of [`STANDING_HEAD_M`] the head must stay above for the episode to count as stood.
pub const STAND_FRACTION: f64 = 0.9;
/// How long the head must stay up at the end of an episode, s.
pub const HOLD_S: f64 = 2.0;

/// How the head stands against the standing line, as the page's player shows it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Standing {
    /// The head's height, m.
    pub head_m: f64,
    /// The standing line: [`STAND_FRACTION`] of [`STANDING_HEAD_M`], m.
    pub line_m: f64,
    /// How long the head has been at or above the line without a break, s (NaN when not
    /// tracked, as for a bare environment).
    pub up_s: f64,
    /// How long it must stay there at the end of an episode to count, s ([`HOLD_S`]).
    pub hold_s: f64,
}

/// Everything that defines the getting-up task; stored with a trained policy.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GetUpConfig {
    /// Physics steps per second, Hz (one per action).
    pub physics_hz: f64,
    /// Episode length, s (every episode runs to it).
    pub time_limit: f64,
    /// The head height the reward asks for, m.
    pub target_height: f64,
    /// Weight of the squared action norm in the reward.
    pub ctrl_cost: f64,
    /// Half-width of the uniform random perturbation of the starting joint angles and tilt,
    /// rad.
    pub init_noise: f64,
    /// Constraint-solver iterations per physics step.
    pub solver_iterations: usize,
    /// Passive damping in every joint, N·m·s/rad.
    pub joint_damping: f64,
    /// Multiplies every joint's peak torque: 1.5 by default (hips and knees 337 N·m, a strong
    /// adult's), since with the walker's own strength seed 1 only crouched (head 0.96 m) after
    /// 1,500 iterations, and with 1.5 it stood up at iteration 1,525.
    pub torque_scale: f64,
    /// How far the hips flex, rad (the walker's stop at 1.6 rad, 92°, lets nobody bring the
    /// knees to the chest, and no one gets up from the floor without hands that way).
    pub hip_flexion: f64,
    /// How far the knees bend, rad (the walker's: 2.3).
    pub knee_flexion: f64,
    /// Joint speed at which a joint can no longer push in the direction it turns, rad/s (the
    /// torque it can give falls linearly from its peak at rest; 0 for no limit).
    pub max_joint_speed: f64,
}

impl Default for GetUpConfig {
    fn default() -> Self {
        GetUpConfig {
            physics_hz: 30.0,
            time_limit: 6.0,
            target_height: STANDING_HEAD_M,
            ctrl_cost: 0.01,
            init_noise: 0.15,
            solver_iterations: 12,
            joint_damping: 5.0,
            torque_scale: 1.5,
            max_joint_speed: 15.0,
            hip_flexion: 2.4,
            knee_flexion: 2.6,
        }
    }
}

impl GetUpConfig {
    /// Duration of one control step, s.
    pub fn control_dt(&self) -> f64 {
        1.0 / self.physics_hz
    }

    /// Control steps in an episode.
    pub fn max_steps(&self) -> usize {
        (self.time_limit / self.control_dt()).round() as usize
    }

    /// Control steps at the end of an episode the head must stay up for.
    pub fn hold_steps(&self) -> usize {
        ((HOLD_S / self.control_dt()).round() as usize).min(self.max_steps())
    }

    /// The head height that counts as standing, m.
    pub fn stand_height(&self) -> f64 {
        STAND_FRACTION * STANDING_HEAD_M
    }

    /// Whether an episode whose head heights after each control step were `heads` (m) stood
    /// up: a full episode whose last [`GetUpConfig::hold_steps`] heights are all at or above
    /// [`GetUpConfig::stand_height`].
    pub fn stood(&self, heads: &[f64]) -> bool {
        heads.len() >= self.max_steps()
            && heads[heads.len() - self.hold_steps()..]
                .iter()
                .all(|&h| h >= self.stand_height())
    }
}

/// The joint that mirrors joint `j`: the same joint of the other leg or arm.
fn mirror_joint(j: usize) -> usize {
    match j {
        0..6 => (j + 3) % 6,
        _ => 6 + (j - 6 + 2) % 4,
    }
}

/// The left-right mirror map of the getting-up task's states and actions: the legs' and the
/// arms' joint angles, speeds, contacts and torques swapped, the torso's entries unchanged.
pub fn mirror_map() -> crate::rl::mirror::Mirror {
    let mut obs: Vec<(usize, f64)> = (0..7).map(|i| (i, 1.0)).collect();
    for first in [7, 7 + ACT_DIM] {
        obs.extend((0..ACT_DIM).map(|j| (first + mirror_joint(j), 1.0)));
    }
    let contacts = 7 + 2 * ACT_DIM;
    obs.extend([1, 0, 3, 2].map(|k| (contacts + k, 1.0)));
    crate::rl::mirror::Mirror {
        obs,
        act: (0..ACT_DIM).map(|j| (mirror_joint(j), 1.0)).collect(),
    }
}

/// The getting-up environment.
pub struct GetUpEnv {
    config: GetUpConfig,
    body: Articulated,
    steps: usize,
    nonfinite: usize,
    fault_pending: bool,
    supine: bool,
}

/// The share of its peak torque a joint turning at `speed` (rad/s) can give in the direction
/// of `push`: all of it against the motion (braking) or at rest, falling linearly to none at
/// `w_max` rad/s with the motion, as a muscle's force falls with its shortening speed.
/// Without it a constant-torque joint whips the light legs fast enough to throw the lying body
/// metres into the air.
fn strength(push: f64, speed: f64, w_max: f64) -> f64 {
    if w_max <= 0.0 || push * speed <= 0.0 {
        1.0
    } else {
        (1.0 - speed.abs() / w_max).max(0.0)
    }
}

/// The head's height for a torso centre at height `y` (m) turned by `angle` (rad).
fn head_height(y: f64, angle: f64) -> f64 {
    y + 0.5 * crate::walker::body::PARTS[0].height * libm::cos(angle)
}

impl GetUpEnv {
    /// An environment with `config`, reset from seed 0.
    pub fn new(config: GetUpConfig) -> Self {
        let body = humanoid(0.0, &[], config.hip_flexion, config.knee_flexion, 0.0);
        let mut env = GetUpEnv {
            config,
            body,
            steps: 0,
            nonfinite: 0,
            fault_pending: false,
            supine: true,
        };
        env.reset(0);
        env
    }

    /// The task's settings.
    pub fn config(&self) -> &GetUpConfig {
        &self.config
    }

    /// The body, for reading its state.
    pub fn body(&self) -> &Articulated {
        &self.body
    }

    /// Whether this episode started on the body's back (else on its front).
    pub fn started_supine(&self) -> bool {
        self.supine
    }

    /// The pose and size of every part, for drawing.
    pub fn part_poses(&self) -> Vec<PartPose> {
        self.body.poses()
    }

    /// The torso's x position, m.
    pub fn distance(&self) -> f64 {
        self.body.torso_state()[0]
    }

    /// The head's height above the ground, m.
    pub fn head_height(&self) -> f64 {
        let [_, y, angle, ..] = self.body.torso_state();
        head_height(y, angle)
    }

    /// Simulated time since the reset, s.
    pub fn time(&self) -> f64 {
        self.steps as f64 * self.config.control_dt()
    }

    /// How many steps so far produced non-finite numbers.
    pub fn nonfinite_events(&self) -> usize {
        self.nonfinite
    }

    /// Fault injection: makes the physics state non-finite at the next step.
    pub fn inject_fault(&mut self) {
        self.fault_pending = true;
    }

    /// Pushes the torso with an impulse, N·s.
    pub fn push(&mut self, impulse: [f64; 2]) {
        if impulse.iter().all(|v| v.is_finite()) {
            self.body.push(impulse);
        }
    }

    /// The current observation (see the module docs for the layout).
    pub fn observe(&self) -> Vec<f64> {
        let [_, y, angle, vx, vy, w] = self.body.torso_state();
        let mut obs = Vec::with_capacity(OBS_DIM);
        obs.extend([y, libm::sin(angle), libm::cos(angle), vx, vy, 0.1 * w]);
        obs.push(head_height(y, angle));
        obs.extend(self.body.joint_angles());
        obs.extend(self.body.joint_speeds().into_iter().map(|s| 0.1 * s));
        let touch = |i: usize| if self.body.on_ground(i) { 1.0 } else { 0.0 };
        obs.extend(FEET.iter().chain(&HANDS).map(|&i| touch(i)));
        obs
    }

    /// Whether each foot (left, right) touches the ground.
    pub fn foot_contacts(&self) -> [bool; 2] {
        FEET.map(|f| self.body.on_ground(f))
    }
}

impl Env for GetUpEnv {
    fn observation_dim(&self) -> usize {
        OBS_DIM
    }

    fn action_dim(&self) -> usize {
        ACT_DIM
    }

    fn reset(&mut self, seed: u64) -> Vec<f64> {
        let mut rng = crate::rng::seeded(seed);
        let n = self.config.init_noise;
        let mut jitter = |scale: f64| crate::envs::jitter(&mut rng, scale);
        let angles: [f64; ACT_DIM] = std::array::from_fn(|_| jitter(n));
        let tilt = jitter(n);
        self.supine = rng.random_bool(0.5);
        // Turned a quarter turn counter-clockwise the body faces up (on its back), clockwise
        // it faces down (on its front); it faces +x either way before the turn.
        let quarter = std::f64::consts::FRAC_PI_2;
        let tilt = tilt + if self.supine { quarter } else { -quarter };
        let c = &self.config;
        self.body = humanoid(
            tilt,
            &angles,
            c.hip_flexion,
            c.knee_flexion,
            c.joint_damping,
        );
        self.body.set_dt(self.config.control_dt());
        self.body
            .set_solver_iterations(self.config.solver_iterations);
        self.steps = 0;
        self.observe()
    }

    fn step(&mut self, action: &[f64]) -> Step {
        let u: [f64; ACT_DIM] = std::array::from_fn(|j| clamp_action(action.get(j).copied()));
        let scale = self.config.torque_scale;
        let speeds = self.body.joint_speeds();
        let w_max = self.config.max_joint_speed;
        let torques: Vec<f64> = (self.body.joints().iter().zip(&speeds).zip(&u))
            .map(|((spec, &w), &a)| a * spec.max_torque * scale * strength(a, w, w_max))
            .collect();
        self.body.set_torques(&torques);
        if std::mem::take(&mut self.fault_pending) {
            self.body.poison();
        }
        let healthy = self.body.step();
        self.steps += 1;
        let observation = self.observe();
        let finite = healthy && self.body.is_finite() && observation.iter().all(|v| v.is_finite());
        if !finite {
            self.nonfinite += 1;
            return Step::nonfinite(observation);
        }
        let effort: f64 = u.iter().map(|a| a * a).sum();
        let miss = self.head_height() - self.config.target_height;
        Step {
            observation,
            reward: -miss * miss - self.config.ctrl_cost * effort,
            terminated: false,
            truncated: self.steps >= self.config.max_steps(),
        }
    }
}
