//! The environment interface shared by cart-pole, the walker and the trainers ([`Env`], [`Step`]),
//! and the environments that implement it.

pub mod cartpole;

/// What one call to [`Env::step`] returns.
#[derive(Clone, Debug, PartialEq)]
pub struct Step {
    /// The observation after the step.
    pub observation: Vec<f64>,
    /// The reward for the step, in the environment's reward units.
    pub reward: f64,
    /// The episode reached a terminal state: nothing follows, bootstrap from 0.
    pub terminated: bool,
    /// The episode was cut by a time limit: bootstrap from V(observation).
    pub truncated: bool,
}

impl Step {
    /// The step an environment reports when its physics went non-finite: terminated, with a
    /// NaN reward and the observation's first entry NaN (so a trainer that checks
    /// observations sees it).
    pub fn nonfinite(mut observation: Vec<f64>) -> Step {
        if let Some(first) = observation.first_mut() {
            *first = f64::NAN;
        }
        Step {
            observation,
            reward: f64::NAN,
            terminated: true,
            truncated: false,
        }
    }
}

/// An action value brought into [−1, 1]; missing or non-finite values count as 0.
pub fn clamp_action(a: Option<f64>) -> f64 {
    match a {
        Some(a) if a.is_finite() => a.clamp(-1.0, 1.0),
        _ => 0.0,
    }
}

/// A uniform draw from (−`scale`, `scale`), or 0 when `scale` is not positive: the starting
/// pose noise of the bodies' environments.
pub fn jitter(rng: &mut crate::rng::Rng, scale: f64) -> f64 {
    use rand::RngExt;
    if scale > 0.0 {
        rng.random_range(-scale..scale)
    } else {
        0.0
    }
}

/// An episodic environment with continuous actions, deterministic given its seed. `Send`, so
/// that a batch's segments can be collected on threads ([`crate::rl::segments`]).
pub trait Env: Send {
    /// Length of the observation vector.
    fn observation_dim(&self) -> usize;
    /// Length of the action vector.
    fn action_dim(&self) -> usize;
    /// Starts a new episode whose initial state is drawn from `seed`; returns the observation.
    fn reset(&mut self, seed: u64) -> Vec<f64>;
    /// Applies `action` for one time step.
    fn step(&mut self, action: &[f64]) -> Step;
}
