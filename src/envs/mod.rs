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
