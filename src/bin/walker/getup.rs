//! `walker get-up`: train the biped to get up from lying on the ground with the same trainer
//! (GAE + TRPO + eq. 30) until it stands up (the head above 90 % of standing height for the
//! last 2 s of every evaluation episode), or measure its throughput with `--bench`.

use super::course::{self, CourseArgs, set};
use clap::Args;
use gae_explained::getup::GetUpConfig;
use gae_explained::getup::train::train_config;

#[derive(Args)]
pub(crate) struct GetUpArgs {
    #[command(flatten)]
    common: CourseArgs,
    /// Weight of ‖u‖² in the reward.
    #[arg(long)]
    ctrl: Option<f64>,
    /// Half-width of the starting pose noise, rad.
    #[arg(long)]
    noise: Option<f64>,
    /// Multiplies every joint's peak torque.
    #[arg(long)]
    torque: Option<f64>,
    /// Episode length, s.
    #[arg(long)]
    time_limit: Option<f64>,
    /// How far the hips flex, rad.
    #[arg(long)]
    hip_flexion: Option<f64>,
    /// Joint speed at which a joint can no longer push the way it turns, rad/s (0: no limit).
    #[arg(long)]
    max_joint_speed: Option<f64>,
    /// A mirror-symmetric policy (`true` or `false`).
    #[arg(long)]
    symmetric: Option<bool>,
}

impl GetUpArgs {
    fn env_config(&self) -> GetUpConfig {
        let mut e = GetUpConfig::default();
        set(&mut e.ctrl_cost, self.ctrl);
        set(&mut e.init_noise, self.noise);
        set(&mut e.torque_scale, self.torque);
        set(&mut e.time_limit, self.time_limit);
        set(&mut e.hip_flexion, self.hip_flexion);
        set(&mut e.max_joint_speed, self.max_joint_speed);
        e
    }
}

pub(crate) fn run(a: &GetUpArgs) -> Result<(), String> {
    let mut tc = a.common.train_config(train_config());
    match a.symmetric {
        Some(true) => tc.symmetric_policy = Some(gae_explained::getup::env::mirror_map()),
        Some(false) => tc.symmetric_policy = None,
        None => {}
    }
    course::run(&a.common, a.env_config().into(), tc)
}
