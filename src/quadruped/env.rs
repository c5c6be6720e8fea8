//! The quadruped's running task as an [`Env`]: joint torques in, the paper's quadruped reward
//! out (forward speed, minus control and impact costs, plus an alive bonus).
//!
//! # Actuation
//! An action is eight numbers in [−1, 1], one per joint in [`JOINTS`] order; each times the
//! joint's peak torque is the torque applied between the two parts it joins, held for the
//! control step. As in the biped's torque task, the policy acts at 30 Hz with one physics step
//! of 12 solver iterations per action, and the joints have only their limits and a small
//! passive damping.
//!
//! # Observation (25 numbers)
//! torso height (m), torso angle (rad), torso velocity x, y (m/s), torso angular velocity
//! (rad/s, ×0.1), eight joint angles (rad), eight joint speeds (rad/s, ×0.1), four foot
//! contacts (0 or 1; front left, front right, hind left, hind right).
//!
//! # Reward and episode end
//! Per control step: `v_fwd − ctrl_cost·‖u‖² − impact_cost·‖f‖² + alive_bonus`, with `v_fwd`
//! the torso's forward displacement over the step divided by its duration (m/s), `u` the action
//! clamped to [−1, 1] (torques as fractions of their peaks), and `f` the nine parts' normal
//! contact forces with the ground over the step in units of the body's weight (m·g = 333.5 N):
//! rapier reports each contact's impulse, so the cost is nine look-ups per step. The paper's
//! quadruped weights are 1e-6, 1e-3 and 0.05 per 0.01 s step, in units it does not state; ours
//! are 0.01, 0.01 and 0.5 per 1/30 s step with forces in body weights
//! ([`QuadrupedConfig::default`]): over a walking episode the two costs take about 2 % of
//! what speed and the alive bonus earn.
//!
//! The episode terminates (a fall) when the torso's centre drops below `fall_height` (0.45 m,
//! three quarters of its standing height of 0.6 m) or the torso pitches beyond `fall_tilt`
//! (1.0 rad, 57°: rearing or nose-diving far past any gait); it is truncated at `time_limit`
//! (20 s), bootstrapped, not a failure. With no torque the legs fold until the knees reach
//! their stops, and the body stands on them, level, at 0.50 m: not a fall, but a crouch from
//! which the legs have to push to move. (With a fall height of 0.3 m and the earlier, wider
//! joint ranges the body sagged to 0.40 m and the first policies scuttled along on folded
//! legs.)
//!
//! # Starts
//! Each episode starts from [`STANDING`] with every joint angle and the torso's pitch jittered
//! uniformly within ±`init_noise` rad and a forward speed within ±2·`init_noise` m/s, all drawn
//! from the episode's seed.
//!
//! # Bad numbers
//! If a step produces a non-finite value, it reports `terminated` with a non-finite
//! observation and a NaN reward, and is counted in [`QuadrupedEnv::nonfinite_events`].

use super::body::{JOINT_COUNT, JOINTS, Quadruped, STANDING, total_mass};
use crate::envs::{Env, Step, clamp_action};
use crate::walker::body::PartPose;
use serde::{Deserialize, Serialize};

/// Length of the observation vector.
pub const OBS_DIM: usize = 25;
/// Length of the action vector (one per joint).
pub const ACT_DIM: usize = JOINT_COUNT;
/// Gravity, m/s² (rapier's world, [`crate::walker::contacts::box_world`]).
const GRAVITY: f64 = 9.81;

/// Everything that defines the quadruped task; to be stored with a trained policy.
///
/// In JSON an object of its twelve numbers, by field name, written and read by one loop over
/// [`FIELDS`] rather than by serde's derived code, which inlines a number writer and reader
/// per field (measured: about 8 KB of the walker page's wasm). Unknown names are refused.
#[derive(Clone, Debug, PartialEq)]
pub struct QuadrupedConfig {
    /// Physics steps per second, Hz.
    pub physics_hz: f64,
    /// Physics steps per action (control rate = physics_hz / action_repeat).
    pub action_repeat: usize,
    /// Constraint-solver iterations per physics step.
    pub solver_iterations: usize,
    /// Episode time limit, s.
    pub time_limit: f64,
    /// Weight of ‖u‖² (actions as fractions of the peak torques) in the reward.
    pub ctrl_cost: f64,
    /// Weight of ‖f‖² (contact forces in body weights) in the reward.
    pub impact_cost: f64,
    /// Reward per control step for not having fallen.
    pub alive_bonus: f64,
    /// Torso centre height below which the quadruped has fallen, m (standing: 0.6 m).
    pub fall_height: f64,
    /// Torso pitch beyond which the quadruped has fallen, rad.
    pub fall_tilt: f64,
    /// Half-width of the uniform noise on the starting joint angles and pitch, rad.
    pub init_noise: f64,
    /// Passive damping in every joint, N·m·s/rad.
    pub joint_damping: f64,
    /// Multiplies every joint's peak torque (1 = the table in [`super::body`]).
    pub torque_scale: f64,
}

impl Default for QuadrupedConfig {
    fn default() -> Self {
        QuadrupedConfig {
            physics_hz: 30.0,
            action_repeat: 1,
            solver_iterations: 12,
            time_limit: 20.0,
            ctrl_cost: 0.01,
            impact_cost: 0.01,
            alive_bonus: 0.5,
            fall_height: 0.45,
            fall_tilt: 1.0,
            init_noise: 0.1,
            joint_damping: 2.0,
            torque_scale: 1.0,
        }
    }
}

/// The names of [`QuadrupedConfig`]'s fields, in order: its JSON keys.
pub const FIELDS: [&str; 12] = [
    "physics_hz",
    "action_repeat",
    "solver_iterations",
    "time_limit",
    "ctrl_cost",
    "impact_cost",
    "alive_bonus",
    "fall_height",
    "fall_tilt",
    "init_noise",
    "joint_damping",
    "torque_scale",
];
/// The indices in [`FIELDS`] of the two counts (written as whole numbers).
const COUNTS: [usize; 2] = [1, 2];

impl Serialize for QuadrupedConfig {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut m = s.serialize_map(Some(FIELDS.len()))?;
        for (i, (k, v)) in FIELDS.iter().zip(self.numbers()).enumerate() {
            if COUNTS.contains(&i) {
                m.serialize_entry(k, &(v as u64))?;
            } else {
                m.serialize_entry(k, &v)?;
            }
        }
        m.end()
    }
}

impl<'de> Deserialize<'de> for QuadrupedConfig {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::{Error, MapAccess, Visitor};
        struct Numbers;
        impl<'de> Visitor<'de> for Numbers {
            type Value = QuadrupedConfig;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("the quadruped's settings")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<QuadrupedConfig, A::Error> {
                let mut got = [None; FIELDS.len()];
                while let Some(k) = map.next_key::<String>()? {
                    let i = FIELDS
                        .iter()
                        .position(|f| *f == k)
                        .ok_or_else(|| A::Error::unknown_field(&k, &FIELDS))?;
                    got[i] = Some(map.next_value::<f64>()?);
                }
                let mut v = [0.0; FIELDS.len()];
                for (i, slot) in v.iter_mut().enumerate() {
                    *slot = got[i].ok_or_else(|| A::Error::missing_field(FIELDS[i]))?;
                }
                QuadrupedConfig::from_numbers(v).map_err(A::Error::custom)
            }
        }
        d.deserialize_map(Numbers)
    }
}

impl QuadrupedConfig {
    /// The settings as numbers, in [`FIELDS`] order.
    pub fn numbers(&self) -> [f64; 12] {
        [
            self.physics_hz,
            self.action_repeat as f64,
            self.solver_iterations as f64,
            self.time_limit,
            self.ctrl_cost,
            self.impact_cost,
            self.alive_bonus,
            self.fall_height,
            self.fall_tilt,
            self.init_noise,
            self.joint_damping,
            self.torque_scale,
        ]
    }

    /// The settings from numbers in [`FIELDS`] order; the two counts must be whole numbers.
    pub fn from_numbers(v: [f64; 12]) -> Result<Self, String> {
        let count = |i: usize| {
            let x = v[i];
            if x >= 0.0 && x.fract() == 0.0 && x <= f64::from(u32::MAX) {
                Ok(x as usize)
            } else {
                Err(format!("the quadruped's {} is {x}, not a count", FIELDS[i]))
            }
        };
        Ok(QuadrupedConfig {
            physics_hz: v[0],
            action_repeat: count(1)?,
            solver_iterations: count(2)?,
            time_limit: v[3],
            ctrl_cost: v[4],
            impact_cost: v[5],
            alive_bonus: v[6],
            fall_height: v[7],
            fall_tilt: v[8],
            init_noise: v[9],
            joint_damping: v[10],
            torque_scale: v[11],
        })
    }

    /// Duration of one control step, s.
    pub fn control_dt(&self) -> f64 {
        self.action_repeat.max(1) as f64 / self.physics_hz
    }

    /// Control steps in a full episode.
    pub fn max_steps(&self) -> usize {
        (self.time_limit / self.control_dt()).round() as usize
    }
}

/// One step's reward split into its terms (their sum is the reward).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RewardTerms {
    /// Forward speed of the torso over the step, m/s.
    pub forward: f64,
    /// −ctrl_cost·‖u‖².
    pub control: f64,
    /// −impact_cost·‖f‖², f in body weights.
    pub impact: f64,
    /// The alive bonus.
    pub alive: f64,
}

impl RewardTerms {
    /// The reward: the sum of the terms.
    pub fn total(&self) -> f64 {
        self.forward + self.control + self.impact + self.alive
    }
}

/// The quadruped environment.
pub struct QuadrupedEnv {
    config: QuadrupedConfig,
    body: Quadruped,
    steps: usize,
    nonfinite: usize,
    fault_pending: bool,
    last_terms: Option<RewardTerms>,
}

impl QuadrupedEnv {
    /// A quadruped with `config`, reset from seed 0.
    pub fn new(config: QuadrupedConfig) -> Self {
        let body = Quadruped::new(0.0, &STANDING, [0.0; 2], config.joint_damping);
        let mut env = QuadrupedEnv {
            config,
            body,
            steps: 0,
            nonfinite: 0,
            fault_pending: false,
            last_terms: None,
        };
        env.reset(0);
        env
    }

    /// The task's settings.
    pub fn config(&self) -> &QuadrupedConfig {
        &self.config
    }

    /// The body, for reading its state.
    pub fn body(&self) -> &Quadruped {
        &self.body
    }

    /// The pose and size of every part, for drawing.
    pub fn part_poses(&self) -> Vec<PartPose> {
        self.body.poses()
    }

    /// The torso's x position, m: the distance run from the start.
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

    /// The terms of the last step's reward (none before the first step of an episode, or after
    /// a non-finite step).
    pub fn last_reward_terms(&self) -> Option<RewardTerms> {
        self.last_terms
    }

    /// Pushes the torso with an impulse, N·s (the page's click-and-drag).
    pub fn push(&mut self, impulse: [f64; 2]) {
        if impulse.iter().all(|v| v.is_finite()) {
            self.body.push(impulse);
        }
    }

    /// Fault injection for tests: makes the physics state non-finite at the next step, even
    /// if a reset comes first.
    pub fn inject_fault(&mut self) {
        self.fault_pending = true;
    }

    /// The current observation (see the module docs for the layout).
    pub fn observe(&self) -> Vec<f64> {
        let [_, y, angle, vx, vy, w] = self.body.torso_state();
        let mut obs = Vec::with_capacity(OBS_DIM);
        obs.extend([y, angle, vx, vy, 0.1 * w]);
        obs.extend(self.body.joint_angles());
        obs.extend(self.body.joint_speeds().map(|s| 0.1 * s));
        obs.extend(self.body.foot_contacts().map(|c| if c { 1.0 } else { 0.0 }));
        obs
    }

    /// Whether the torso is too low or pitched too far to count as standing.
    pub fn has_fallen(&self) -> bool {
        let [_, y, angle, ..] = self.body.torso_state();
        y < self.config.fall_height || angle.abs() > self.config.fall_tilt
    }

    /// The squared norm of the parts' contact forces over the last step, in body weights².
    pub fn impact(&self) -> f64 {
        let weight = total_mass() * GRAVITY;
        self.body
            .contact_forces()
            .iter()
            .map(|f| (f / weight) * (f / weight))
            .sum()
    }
}

impl Env for QuadrupedEnv {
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
        let angles: [f64; JOINT_COUNT] = std::array::from_fn(|j| STANDING[j] + jitter(n));
        let tilt = jitter(n);
        let velocity = [jitter(2.0 * n), 0.0];
        self.body = Quadruped::new(tilt, &angles, velocity, self.config.joint_damping);
        self.body.set_dt(1.0 / self.config.physics_hz);
        self.body
            .set_solver_iterations(self.config.solver_iterations);
        self.steps = 0;
        self.last_terms = None;
        self.observe()
    }

    fn step(&mut self, action: &[f64]) -> Step {
        let u: [f64; ACT_DIM] = std::array::from_fn(|j| clamp_action(action.get(j).copied()));
        let scale = self.config.torque_scale;
        self.body
            .set_torques(&std::array::from_fn::<f64, ACT_DIM, _>(|j| {
                u[j] * JOINTS[j].max_torque * scale
            }));
        if std::mem::take(&mut self.fault_pending) {
            self.body.poison();
        }
        let x0 = self.distance();
        let mut healthy = true;
        let mut impact = 0.0;
        for _ in 0..self.config.action_repeat.max(1) {
            healthy &= self.body.step();
            impact += self.impact();
        }
        self.steps += 1;
        let observation = self.observe();
        let finite = healthy
            && self.body.is_finite()
            && impact.is_finite()
            && observation.iter().all(|v| v.is_finite());
        if !finite {
            self.nonfinite += 1;
            self.last_terms = None;
            return Step::nonfinite(observation);
        }
        let effort: f64 = u.iter().map(|a| a * a).sum();
        let terms = RewardTerms {
            forward: (self.distance() - x0) / self.config.control_dt(),
            control: -self.config.ctrl_cost * effort,
            impact: -self.config.impact_cost * impact,
            alive: self.config.alive_bonus,
        };
        self.last_terms = Some(terms);
        let terminated = self.has_fallen();
        let truncated = !terminated && self.steps >= self.config.max_steps();
        Step {
            observation,
            reward: terms.total(),
            terminated,
            truncated,
        }
    }
}

/// The torso state (x, y, pitch) after each of `steps` control steps from `seed` under a fixed
/// action pattern, as hex bit patterns (48 digits a step), restarting from the next seed after
/// a fall: for comparing native and wasm runs, like the biped's
/// [`crate::walker::env::trajectory_fingerprint`].
pub fn trajectory_fingerprint(seed: u64, steps: usize) -> Vec<String> {
    let mut env = QuadrupedEnv::new(QuadrupedConfig::default());
    env.reset(seed);
    (0..steps)
        .map(|t| {
            let a: Vec<f64> = (0..ACT_DIM)
                .map(|j| if (t / 6 + j) % 2 == 0 { 0.7 } else { -0.5 })
                .collect();
            if env.step(&a).terminated {
                env.reset(seed + 1 + t as u64);
            }
            let [x, y, pitch, ..] = env.body.torso_state();
            format!(
                "{:016x}{:016x}{:016x}",
                x.to_bits(),
                y.to_bits(),
                pitch.to_bits()
            )
        })
        .collect()
}
