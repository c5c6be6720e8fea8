//! Training the walker with [`crate::rl`]'s trainer: the courses (body and task, [`course`]),
//! its settings per task, the walk test's
//! evaluation, the versioned policy file, playback of a saved policy, the page's training
//! session, the CLI's per-iteration log, throughput, and the λ study.
//!
//! The body and the tasks are [`crate::walker`]; their drawing is [`crate::charts::walker`].

pub mod config;
pub mod course;
pub mod evaluation;
pub mod player;
pub mod policy_file;
pub mod replay;
pub mod session;
pub mod study;
pub mod throughput;
pub mod train_log;

pub use config::{course_train_config, default_train_config, train_config_for};
pub use course::{COURSES, Course, CourseConfig, CourseEnv};
pub use evaluation::{evaluate_on, run_episode};
pub use player::{Player, StepOutcome};
pub use policy_file::{POLICY_FILE_FORMAT, POLICY_FILE_KIND, PolicyFile, TrainingRecord};
