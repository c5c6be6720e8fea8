//! Getting up, the paper's fourth task: the walker's body with arms starts lying on its back
//! or on its front and is rewarded for raising its head to standing height.

pub mod about;
pub mod body;
pub mod env;
pub mod train;

pub use env::{GetUpConfig, GetUpEnv};
