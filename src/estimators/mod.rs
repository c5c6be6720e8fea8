//! Advantage estimators: the TD residual, k-step estimators and GAE(γ, λ), and GAE's
//! weights on residuals and on k-step estimators.

pub mod gae;
pub mod kstep;
pub mod mixture;

pub use gae::{Estimates, StepEnd, discounted_returns, gae, td_residuals};
pub use kstep::k_step;
pub use mixture::{average_of_k_step, effective_horizon, k_step_weights, residual_weights};
