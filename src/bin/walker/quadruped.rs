//! `walker quadruped`: train the 2D quadruped with the same trainer (GAE + TRPO + eq. 30) until
//! it walks (≥ 10 m in 20 s with no fall, mean of the fixed evaluation episodes), or measure
//! its throughput with `--bench`.

use super::course::{self, CourseArgs, set};
use clap::Args;
use gae_explained::quadruped::QuadrupedConfig;
use gae_explained::quadruped::train::train_config;

#[derive(Args)]
pub(crate) struct QuadrupedArgs {
    #[command(flatten)]
    common: CourseArgs,
    /// Alive bonus per control step.
    #[arg(long)]
    alive: Option<f64>,
    /// Weight of ‖u‖² in the reward.
    #[arg(long)]
    ctrl: Option<f64>,
    /// Weight of ‖f‖² (contact forces in body weights) in the reward.
    #[arg(long)]
    impact: Option<f64>,
    /// Half-width of the starting pose noise, rad.
    #[arg(long)]
    noise: Option<f64>,
    /// Multiplies every joint's peak torque.
    #[arg(long)]
    torque: Option<f64>,
    /// Passive joint damping, N·m·s/rad.
    #[arg(long)]
    joint_damping: Option<f64>,
    /// Torso height below which the quadruped has fallen, m.
    #[arg(long)]
    fall_h: Option<f64>,
    /// Torso pitch beyond which the quadruped has fallen, rad.
    #[arg(long)]
    fall_tilt: Option<f64>,
}

impl QuadrupedArgs {
    fn env_config(&self) -> QuadrupedConfig {
        let mut e = QuadrupedConfig::default();
        set(&mut e.alive_bonus, self.alive);
        set(&mut e.ctrl_cost, self.ctrl);
        set(&mut e.impact_cost, self.impact);
        set(&mut e.init_noise, self.noise);
        set(&mut e.torque_scale, self.torque);
        set(&mut e.joint_damping, self.joint_damping);
        set(&mut e.fall_height, self.fall_h);
        set(&mut e.fall_tilt, self.fall_tilt);
        e
    }
}

pub(crate) fn run(a: &QuadrupedArgs) -> Result<(), String> {
    let tc = a.common.train_config(train_config());
    course::run(&a.common, a.env_config().into(), tc)
}
