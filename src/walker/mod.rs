//! The 2D ragdoll walker: the body on rapier2d, the walking tasks as an `Env`, the gait
//! measures, and the walk test every trainer and page judges a policy by.
//!
//! Training it lives in [`crate::locomotion`]; drawing it in [`crate::charts::walker`].

pub mod about;
pub mod articulated;
pub mod body;
pub mod contacts;
pub mod env;
pub mod gait;
pub mod walk_test;

pub use body::{Actuation, MotorGains, PartPose, Ragdoll};
pub use env::{ACT_DIM, OBS_DIM, Task, WalkerConfig, WalkerEnv};
