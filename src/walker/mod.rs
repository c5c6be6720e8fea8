//! The 2D ragdoll walker: the body on rapier2d, the walking task as an `Env`, and its drawing.

pub mod body;
pub mod contacts;
pub mod curves;
pub mod env;
pub mod gait;
pub mod player;
pub mod scene;
pub mod session;
pub mod study;
pub mod training;

pub use body::{Actuation, MotorGains, PartPose, Ragdoll};
pub use env::{ACT_DIM, OBS_DIM, Task, WalkerConfig, WalkerEnv};
pub use player::{Player, StepOutcome};
pub use scene::{Frame, draw_frame};
