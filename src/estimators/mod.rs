//! Advantage estimators: the TD residual, k-step estimators and GAE(γ, λ).

pub mod gae;
pub mod kstep;

pub use gae::{Estimates, StepEnd, discounted_returns, gae, td_residuals};
