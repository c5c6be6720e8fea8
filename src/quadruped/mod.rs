//! The 2D quadruped, the paper's second locomotion task: the body on rapier2d, the running
//! task as an `Env`, and its trainer settings and walk test.

pub mod about;
pub mod body;
pub mod env;
pub mod train;

pub use body::Quadruped;
pub use env::{ACT_DIM, OBS_DIM, QuadrupedConfig, QuadrupedEnv, RewardTerms};
