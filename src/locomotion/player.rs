//! Playback of a policy as the page shows it: one control step per call, episodes and falls
//! counted, a new episode started after a fall or the time limit, for any course (the biped
//! also records its gait and footprints). Pure Rust, so the loop the page runs is tested
//! natively; the wasm type only wraps it.

use super::course::{CourseConfig, CourseEnv};
use super::policy_file::PolicyFile;
use crate::envs::Env;
use crate::rl::agent::Agent;
use crate::walker::WalkerEnv;
use crate::walker::body::FEET;
use crate::walker::gait::GaitStats;
use std::collections::VecDeque;

/// What one call to [`Player::step`] did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StepOutcome {
    /// The episode goes on.
    Running,
    /// The walker fell; a new episode has started.
    Fell,
    /// The time limit was reached without a fall; a new episode has started.
    TimeUp,
}

/// Where a foot touched down: the mark a footprint leaves on the ground.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Footprint {
    /// Which foot: 0 left, 1 right (the order of [`crate::walker::body::FEET`] and of the
    /// body's foot contacts).
    pub foot: usize,
    /// The foot's centre along the ground at touchdown, m.
    pub x: f64,
    /// Simulated time of the touchdown, s.
    pub time: f64,
}

/// The shortest time off the ground, s, after which a foot's contact is a new step: a foot
/// that bounces or scuffs (lifted for a control step or two) has not stepped again.
pub const MIN_SWING_S: f64 = 0.1;

/// Footprints kept, oldest dropped first: at the walker's ~2 touchdowns per metre this is
/// several times the 4.8 m a 2:1 frame shows, and drawing them stays cheap.
pub const FOOTPRINTS_KEPT: usize = 24;

/// A course's environment driven by a policy (or by zero actions before one is loaded).
pub struct Player {
    env: CourseEnv,
    agent: Option<Agent>,
    obs: Vec<f64>,
    episodes: u32,
    falls: u32,
    how: String,
    gait: GaitStats,
    camera: f64,
    contacts: [bool; 2],
    /// Time each foot has been off the ground, s (0 while down).
    airborne: [f64; 2],
    footprints: VecDeque<Footprint>,
    /// On the getting-up course, how long the head has been at or above the standing line
    /// without a break, s.
    head_up_s: f64,
}

/// How far the camera closes the gap to the torso per control step: smooth, never far behind.
const CAMERA_FOLLOW: f64 = 0.12;

/// Impulse per metre dragged, N·s/m: a firm shove for a drag across the body.
pub const PUSH_PER_M: f64 = 120.0;
/// Largest impulse along each axis, N·s: a shove, not a launch.
pub const PUSH_MAX: f64 = 90.0;
/// A drag shorter than this, m, is a click.
pub const CLICK_M: f64 = 0.05;
/// The drag a click stands for, m: it pushes away from the side it landed on.
pub const CLICK_DRAG_M: f64 = 0.4;

/// The impulse (N·s) of a drag on the walker from `press` to `release`, both in metres with x
/// measured from the camera (the frame's centre, which follows the torso) and y up:
/// proportional to the drag, capped per axis; a click pushes horizontally away from the side
/// it landed on, as a poke would.
pub fn drag_impulse(press: [f64; 2], release: [f64; 2]) -> [f64; 2] {
    let (mut dx, mut dy) = (release[0] - press[0], release[1] - press[1]);
    if dx.hypot(dy) < CLICK_M || !(dx.is_finite() && dy.is_finite()) {
        dx = if press[0] < 0.0 {
            CLICK_DRAG_M
        } else {
            -CLICK_DRAG_M
        };
        dy = 0.0;
    }
    let cap = |v: f64| (PUSH_PER_M * v).clamp(-PUSH_MAX, PUSH_MAX);
    [cap(dx), cap(dy)]
}

impl Player {
    /// A player for the task `config` (a biped's [`crate::walker::WalkerConfig`] or any
    /// [`CourseConfig`]) with no policy (every action zero: the body falls).
    pub fn new(config: impl Into<CourseConfig>) -> Self {
        let mut env = config.into().env();
        let obs = env.reset(0);
        let contacts = biped_contacts(&env);
        Player {
            env,
            agent: None,
            obs,
            episodes: 0,
            falls: 0,
            how: "no policy yet".into(),
            gait: GaitStats::default(),
            camera: 0.0,
            contacts,
            airborne: [0.0; 2],
            footprints: VecDeque::with_capacity(FOOTPRINTS_KEPT),
            head_up_s: 0.0,
        }
    }

    /// Loads a checked policy file of the player's task (its other settings, such as the
    /// reward weights, come from the file); a new episode starts, and the returned text says
    /// how the policy was trained. A policy for the other task is refused.
    pub fn load(&mut self, file: PolicyFile) -> Result<String, String> {
        file.check_task(self.env.course())?;
        self.env = file.env.env();
        let ev = file
            .training
            .evaluation
            .as_ref()
            .map_or(String::new(), |e| match &file.env {
                CourseConfig::GetUp(c) => format!(
                    "; evaluation: stood up in {} of {} episodes",
                    e.episodes
                        .iter()
                        .filter(|x| crate::getup::train::episode_stood(c, x))
                        .count(),
                    e.episodes.len()
                ),
                _ => format!(
                    "; evaluation: {:.1} m mean over {} episodes, {} falls",
                    e.mean_distance,
                    e.episodes.len(),
                    e.falls
                ),
            });
        self.how = format!(
            "{} ({} iterations, {} steps{ev})",
            file.training.how, file.training.iterations, file.training.total_steps
        );
        self.agent = Some(file.agent);
        self.restart();
        Ok(self.how.clone())
    }

    /// Replaces only the agent (a snapshot from training), keeping the episode running.
    /// Refused, keeping the current agent, if the file is for a different task.
    pub fn update(&mut self, file: PolicyFile) -> Result<(), String> {
        file.check_task(self.env.course())?;
        self.agent = Some(file.agent);
        Ok(())
    }

    /// Starts a new episode (its start state drawn from the episode count).
    pub fn restart(&mut self) {
        self.obs = self.env.reset(u64::from(self.episodes));
        self.gait = GaitStats::default();
        self.camera = self.env.distance();
        // A foot already down at the start has not stepped: only touchdowns leave prints.
        self.contacts = biped_contacts(&self.env);
        self.airborne = [0.0; 2];
        self.footprints.clear();
        self.head_up_s = 0.0;
    }

    /// On the getting-up course, the head's height (m), the standing line (m) and how long the
    /// head has been at or above it without a break this episode (s); `None` on the others.
    pub fn head_up(&self) -> Option<crate::getup::env::Standing> {
        let CourseEnv::GetUp(env) = &self.env else {
            return None;
        };
        Some(crate::getup::env::Standing {
            head_m: env.head_height(),
            line_m: env.config().stand_height(),
            up_s: self.head_up_s,
            hold_s: crate::getup::env::HOLD_S,
        })
    }

    /// The current episode's last touchdowns (at most [`FOOTPRINTS_KEPT`]), oldest first: one
    /// each time a foot comes down after at least [`MIN_SWING_S`] off the ground, none while a
    /// foot stays down or bounces.
    pub fn footprints(&self) -> impl ExactSizeIterator<Item = &Footprint> + '_ {
        self.footprints.iter()
    }

    /// The gait measures of the current episode so far.
    pub fn gait(&self) -> &GaitStats {
        &self.gait
    }

    /// Where the camera looks, m: it eases after the torso rather than jumping with it.
    pub fn camera(&self) -> f64 {
        self.camera
    }

    /// Advances one control step; a fall or the time limit counts the episode and starts the
    /// next one.
    pub fn step(&mut self) -> StepOutcome {
        let a = self
            .agent
            .as_ref()
            .map_or_else(|| vec![0.0; self.env.action_dim()], |g| g.act(&self.obs));
        let s = self.env.step(&a);
        let [x, ..] = self.env.torso_pose();
        if let CourseEnv::Biped(env) = &self.env {
            let (contacts, feet_x, tilt) = (
                env.body().foot_contacts(),
                env.body().feet_x(),
                env.body().torso_state()[2],
            );
            let (poses, time) = (env.part_poses(), env.time());
            self.track_feet(x, tilt, contacts, feet_x, &poses, time);
        }
        if let CourseEnv::GetUp(env) = &self.env {
            let up = env.head_height() >= env.config().stand_height();
            self.head_up_s = if up {
                self.head_up_s + env.config().control_dt()
            } else {
                0.0
            };
        }
        if x.is_finite() {
            self.camera += CAMERA_FOLLOW * (x - self.camera);
        }
        if s.terminated || s.truncated {
            self.episodes += 1;
            if s.terminated {
                self.falls += 1;
            }
            self.restart();
            if s.terminated {
                StepOutcome::Fell
            } else {
                StepOutcome::TimeUp
            }
        } else {
            self.obs = s.observation;
            StepOutcome::Running
        }
    }

    /// The biped's gait measures and footprints after a step: `x` and `tilt` the torso's, its
    /// feet's `contacts` and centres `feet_x`, the parts' `poses`, `time` the episode's.
    fn track_feet(
        &mut self,
        x: f64,
        tilt: f64,
        contacts: [bool; 2],
        feet_x: [f64; 2],
        poses: &[crate::walker::body::PartPose],
        time: f64,
    ) {
        let dt = self.env.control_dt();
        self.gait.record(dt, x, tilt, contacts, feet_x);
        let stepped: [bool; 2] = std::array::from_fn(|k| {
            contacts[k] && !self.contacts[k] && self.airborne[k] >= MIN_SWING_S
        });
        for (k, _) in stepped.iter().enumerate().filter(|s| *s.1) {
            if self.footprints.len() == FOOTPRINTS_KEPT {
                self.footprints.pop_front();
            }
            self.footprints.push_back(Footprint {
                foot: k,
                x: poses[FEET[k]].x,
                time,
            });
        }
        for (off, &down) in self.airborne.iter_mut().zip(&contacts) {
            *off = if down { 0.0 } else { *off + dt };
        }
        self.contacts = contacts;
    }

    /// Pushes the torso with the impulse of a drag from `press` to `release` (see
    /// [`drag_impulse`]); returns that impulse, N·s.
    pub fn push_drag(&mut self, press: [f64; 2], release: [f64; 2]) -> [f64; 2] {
        let impulse = drag_impulse(press, release);
        self.env.push(impulse);
        impulse
    }

    /// The environment being played, for drawing and reading its state.
    pub fn env(&self) -> &CourseEnv {
        &self.env
    }

    /// The biped being played, if the course is the biped's.
    pub fn biped(&self) -> Option<&WalkerEnv> {
        self.env.biped()
    }

    /// Mutable access to the environment (pushing the walker).
    pub fn env_mut(&mut self) -> &mut CourseEnv {
        &mut self.env
    }

    /// Whether a policy is loaded.
    pub fn has_policy(&self) -> bool {
        self.agent.is_some()
    }

    /// Episodes finished.
    pub fn episodes(&self) -> u32 {
        self.episodes
    }

    /// Episodes that ended in a fall.
    pub fn falls(&self) -> u32 {
        self.falls
    }

    /// How the current policy was trained, in words.
    pub fn how(&self) -> &str {
        &self.how
    }
}

/// The biped's foot contacts (none down for another body: it leaves no footprints).
fn biped_contacts(env: &CourseEnv) -> [bool; 2] {
    env.biped().map_or([false; 2], |e| e.body().foot_contacts())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_drag_pushes_along_itself_and_is_capped() {
        assert_eq!(drag_impulse([0.0, 0.5], [0.5, 0.5]), [60.0, 0.0]);
        assert_eq!(drag_impulse([0.0, 0.0], [-2.0, 0.25]), [-90.0, 30.0]);
    }

    #[test]
    fn a_click_pokes_away_from_where_it_landed() {
        assert_eq!(drag_impulse([-0.2, 1.0], [-0.2, 1.01]), [48.0, 0.0]);
        assert_eq!(drag_impulse([0.3, 1.0], [0.3, 1.0]), [-48.0, 0.0]);
    }
}
