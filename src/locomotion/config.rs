//! The trainer settings the walker is trained with, per task (the page's defaults and the
//! CLI's unless a flag changes them).

use crate::rl::agent::TrainConfig;
use crate::rl::rollout::BatchSize;
use crate::walker::env::mirror_map;
use crate::walker::{Task, WalkerConfig};

/// Segments per batch on every walker task: 8 of 625 steps in the default 5,000-step batch,
/// each a little longer than one 20 s episode at 30 actions/s (600 steps), so a walking policy
/// still finishes an episode in every segment. Up to 8 workers can share a batch.
pub const WALKER_SEGMENTS: usize = 8;

/// The trainer settings the walker is trained with by default (the torque task's).
pub fn default_train_config() -> TrainConfig {
    train_config_for(Task::Torque)
}

/// The trainer settings of a course: the biped's task's, or the quadruped's
/// ([`crate::quadruped::train::train_config`]).
pub fn course_train_config(course: super::course::Course) -> TrainConfig {
    match course {
        super::course::Course::Biped(t) => train_config_for(t),
        super::course::Course::Quadruped => crate::quadruped::train::train_config(),
        super::course::Course::GetUp => crate::getup::train::train_config(),
    }
}

/// The trainer settings the walker is trained with on `task`.
pub fn train_config_for(task: Task) -> TrainConfig {
    match task {
        Task::PdTarget => pd_train_config(),
        Task::Torque => {
            let mut c = TrainConfig {
                gamma: 0.99,
                lambda: 0.96,
                ..pd_train_config()
            };
            c.trpo.max_kl = 0.02;
            c.symmetric_policy = Some(mirror_map(&WalkerConfig::for_task(Task::Torque)));
            c
        }
    }
}

fn pd_train_config() -> TrainConfig {
    let mut c = TrainConfig {
        policy_hidden: vec![32, 32],
        value_hidden: vec![32, 32],
        init_log_std: -0.5,
        batch: BatchSize::Steps(5_000),
        gamma: 0.99,
        lambda: 0.95,
        normalize_observations: true,
        // Collected in parallel workers, the same bits for any number of them.
        segments: WALKER_SEGMENTS,
        ..TrainConfig::default()
    };
    c.trpo.max_kl = 0.03;
    c.trpo.fvp_fraction = 0.2;
    // The policy's mean respects the body's left-right symmetry by construction, so neither
    // leg can learn a role of its own (book chapter 8).
    c.symmetric_policy = Some(mirror_map(&WalkerConfig::for_task(Task::PdTarget)));
    c
}
