//! Cart-pole balancing with the parameters of Barto, Sutton & Anderson (1983), a continuous
//! force, and explicit Euler integration.
//!
//! State (x, ẋ, θ, θ̇): cart position (m) and velocity (m/s), pole angle from upright (rad) and
//! angular velocity (rad/s). The reward is 1 for every step survived, so an episode's return is
//! its length. The episode terminates when |x| > 2.4 m or |θ| > 12°, and is truncated (cut by the
//! time limit, not failed) after `max_steps` steps.

use super::{Env, Step};
use crate::rng::seeded;
use rand::RngExt;

/// Gravity, m/s².
pub const GRAVITY: f64 = 9.8;
/// Cart mass, kg.
pub const CART_MASS: f64 = 1.0;
/// Pole mass, kg.
pub const POLE_MASS: f64 = 0.1;
/// Half the pole's length (pivot to centre of mass), m.
pub const HALF_LENGTH: f64 = 0.5;
/// Force at action ±1, N (Barto et al.'s bang-bang force magnitude).
pub const FORCE_MAG: f64 = 10.0;
/// Time step, s.
pub const DT: f64 = 0.02;
/// |x| beyond which the cart has left the track, m.
pub const X_LIMIT: f64 = 2.4;
/// |θ| beyond which the pole has fallen: 12°, in radians.
pub const THETA_LIMIT: f64 = 12.0 * std::f64::consts::PI / 180.0;
/// The paper's episode length limit, steps.
pub const MAX_STEPS: usize = 1000;

/// The cart-pole environment.
#[derive(Clone, Debug, PartialEq)]
pub struct CartPole {
    /// (x, ẋ, θ, θ̇) in m, m/s, rad, rad/s.
    pub state: [f64; 4],
    /// Steps taken in the current episode.
    pub steps: usize,
    /// Time limit in steps; reaching it truncates the episode.
    pub max_steps: usize,
}

impl Default for CartPole {
    fn default() -> Self {
        CartPole::new(MAX_STEPS)
    }
}

/// The time derivatives (ẋ, ẍ, θ̇, θ̈) of the frictionless cart-pole under horizontal force
/// `force` (N): the equations of motion of Barto et al. (1983) without friction terms.
pub fn derivatives(s: [f64; 4], force: f64) -> [f64; 4] {
    let [_, x_dot, theta, theta_dot] = s;
    let (sin, cos) = (libm::sin(theta), libm::cos(theta));
    let total = CART_MASS + POLE_MASS;
    let temp = (force + POLE_MASS * HALF_LENGTH * theta_dot * theta_dot * sin) / total;
    let theta_acc =
        (GRAVITY * sin - cos * temp) / (HALF_LENGTH * (4.0 / 3.0 - POLE_MASS * cos * cos / total));
    let x_acc = temp - POLE_MASS * HALF_LENGTH * theta_acc * cos / total;
    [x_dot, x_acc, theta_dot, theta_acc]
}

impl CartPole {
    /// A cart-pole whose episodes are cut after `max_steps` steps.
    pub fn new(max_steps: usize) -> Self {
        CartPole {
            state: [0.0; 4],
            steps: 0,
            max_steps,
        }
    }

    /// Whether the state is outside the track or the angle limit.
    pub fn failed(&self) -> bool {
        self.state[0].abs() > X_LIMIT || self.state[2].abs() > THETA_LIMIT
    }

    /// The force (N) an action asks for: 10 N times the action clipped to [−1, 1].
    pub fn force(action: f64) -> f64 {
        let a = if action.is_nan() {
            0.0
        } else {
            action.clamp(-1.0, 1.0)
        };
        FORCE_MAG * a
    }
}

impl Env for CartPole {
    fn observation_dim(&self) -> usize {
        4
    }

    fn action_dim(&self) -> usize {
        1
    }

    /// Each state variable starts uniform in [−0.05, 0.05].
    fn reset(&mut self, seed: u64) -> Vec<f64> {
        let mut r = seeded(seed);
        for v in &mut self.state {
            *v = r.random_range(-0.05..0.05);
        }
        self.steps = 0;
        self.state.to_vec()
    }

    fn step(&mut self, action: &[f64]) -> Step {
        let d = derivatives(self.state, CartPole::force(action[0]));
        // Explicit Euler: every variable moves by dt times its derivative at the old state.
        for (v, dv) in self.state.iter_mut().zip(d) {
            *v += DT * dv;
        }
        self.steps += 1;
        let terminated = self.failed();
        Step {
            observation: self.state.to_vec(),
            reward: 1.0,
            terminated,
            truncated: !terminated && self.steps >= self.max_steps,
        }
    }
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)] // index loops read like the formulas they check
mod tests {
    use super::*;

    #[test]
    fn upright_and_still_with_no_force_stays_put() {
        let mut env = CartPole::new(10);
        env.state = [0.0; 4];
        let s = env.step(&[0.0]);
        assert_eq!(s.observation, vec![0.0; 4]);
        assert!(!s.terminated && !s.truncated && s.reward == 1.0);
    }

    #[test]
    fn one_euler_step_matches_a_hand_computation() {
        // From θ = 0.1 rad, θ̇ = 0.5 rad/s, x = 0.2 m, ẋ = −0.3 m/s, action 0.5 (5 N), by hand:
        let (theta, theta_dot): (f64, f64) = (0.1, 0.5);
        let (sin, cos) = (theta.sin(), theta.cos());
        let temp = (5.0 + 0.1 * 0.5 * theta_dot * theta_dot * sin) / 1.1;
        let theta_acc = (9.8 * sin - cos * temp) / (0.5 * (4.0 / 3.0 - 0.1 * cos * cos / 1.1));
        let x_acc = temp - 0.1 * 0.5 * theta_acc * cos / 1.1;
        let want = [
            0.2 + 0.02 * -0.3,
            -0.3 + 0.02 * x_acc,
            theta + 0.02 * theta_dot,
            theta_dot + 0.02 * theta_acc,
        ];
        // Concretely: temp ≈ 4.54659, θ̈ ≈ −5.70324 rad/s², ẍ ≈ 4.80453 m/s² (computed separately).
        assert!((temp - 4.546_589_016).abs() < 1e-8, "{temp}");
        assert!((theta_acc - -5.703_243_145).abs() < 1e-8, "{theta_acc}");
        assert!((x_acc - 4.804_532_229).abs() < 1e-8, "{x_acc}");
        let mut env = CartPole::new(1000);
        env.state = [0.2, -0.3, 0.1, 0.5];
        let s = env.step(&[0.5]);
        for i in 0..4 {
            assert!(
                (s.observation[i] - want[i]).abs() < 1e-12,
                "state[{i}]: {} vs {}",
                s.observation[i],
                want[i]
            );
        }
    }

    #[test]
    fn gravity_alone_tips_the_pole_the_way_it_leans() {
        let d = derivatives([0.0, 0.0, 0.05, 0.0], 0.0);
        assert!(d[3] > 0.0 && d[1] < 0.0, "{d:?}");
        // Small-angle limit: θ̈ ≈ g θ / (l (4/3 − m/M)).
        let approx = 9.8 * 0.05 / (0.5 * (4.0 / 3.0 - 0.1 / 1.1));
        assert!(
            (d[3] - approx).abs() / approx < 0.01,
            "{} vs {approx}",
            d[3]
        );
    }

    #[test]
    fn leaving_the_limits_terminates_and_the_time_limit_truncates() {
        let mut env = CartPole::new(1000);
        env.state = [2.399, 1.0, 0.0, 0.0];
        assert!(env.step(&[0.0]).terminated);
        env.state = [0.0, 0.0, THETA_LIMIT - 1e-4, 1.0];
        let s = env.step(&[0.0]);
        assert!(s.terminated && !s.truncated);
        let mut env = CartPole::new(3);
        env.reset(1);
        let ends: Vec<bool> = (0..3).map(|_| env.step(&[0.0]).truncated).collect();
        assert_eq!(ends, vec![false, false, true]);
    }

    #[test]
    fn reset_is_seeded_and_small() {
        let (mut a, mut b) = (CartPole::default(), CartPole::default());
        assert_eq!(a.reset(9), b.reset(9));
        assert_ne!(a.reset(9), b.reset(10));
        assert!(a.state.iter().all(|v| v.abs() <= 0.05));
        assert_eq!(CartPole::force(3.0), 10.0);
        assert_eq!(CartPole::force(f64::NAN), 0.0);
    }
}
