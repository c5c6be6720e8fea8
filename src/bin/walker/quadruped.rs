//! `walker quadruped`: train the 2D quadruped with the same trainer (GAE + TRPO + eq. 30) until
//! it walks (≥ 10 m in 20 s with no fall, mean of the fixed evaluation episodes), or measure
//! its throughput with `--bench`.

use super::{Clock, cpu_seconds};
use clap::Args;
use gae_explained::envs::Env;
use gae_explained::locomotion::train_log::TrainRow;
use gae_explained::locomotion::{PolicyFile, TrainingRecord};
use gae_explained::quadruped::train::{evaluate, train_config, walked};
use gae_explained::quadruped::{QuadrupedConfig, QuadrupedEnv};
use gae_explained::rl::agent::{Agent, TrainConfig, Trainer};
use gae_explained::rl::rollout::{self, BatchSize};
use gae_explained::walker::walk_test::{EVAL_EPISODES, Evaluation};
use std::path::PathBuf;

#[derive(Args)]
pub(crate) struct QuadrupedArgs {
    /// Trainer seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Stop after this many CPU seconds.
    #[arg(long, default_value_t = 180.0)]
    cpu_secs: f64,
    /// Stop after this many iterations.
    #[arg(long, default_value_t = usize::MAX)]
    iters: usize,
    /// Run the walk test every K iterations (0: never).
    #[arg(long, default_value_t = 5)]
    eval_every: usize,
    /// Keep training after the walk test passes.
    #[arg(long)]
    no_stop: bool,
    /// Threads that collect each batch's segments (the same bits for any count).
    #[arg(long, default_value_t = 1)]
    threads: usize,
    /// Write the trained agent (networks and observation statistics) here as JSON.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Write the trained agent as a walker policy file (body, settings, training record and
    /// the walk test's evaluation: what the walker page loads) here.
    #[arg(long)]
    policy: Option<PathBuf>,
    /// Write one CSV row per iteration here (the biped's `walker train --csv` schema).
    #[arg(long)]
    csv: Option<PathBuf>,
    /// Load this agent (written by `--out`) instead of training, for `--frames`.
    #[arg(long)]
    agent: Option<PathBuf>,
    /// Write PNG frames of evaluation episode 1 (the agent's mean actions, every 0.2 s for
    /// 4 s) to PREFIX-NNNN.png after training or loading: boxes only, the page's drawing is
    /// still to come.
    #[arg(long, value_name = "PREFIX")]
    frames: Option<String>,
    /// Measure throughput over this many control steps instead of training.
    #[arg(long)]
    bench: Option<usize>,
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
    /// GAE λ.
    #[arg(long)]
    lambda: Option<f64>,
    /// Steps per batch.
    #[arg(long)]
    batch: Option<usize>,
}

fn set<T: Copy>(slot: &mut T, v: Option<T>) {
    if let Some(v) = v {
        *slot = v;
    }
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

    fn train_config(&self) -> TrainConfig {
        let mut c = train_config();
        set(&mut c.lambda, self.lambda);
        if let Some(n) = self.batch {
            c.batch = BatchSize::Steps(n);
        }
        c
    }
}

fn report(ev: &Evaluation) {
    for e in &ev.episodes {
        println!(
            "  episode seed {}: distance {:6.2} m, {}, {:.1} s",
            e.seed,
            e.distance,
            if e.fell { "fell" } else { "no fall" },
            e.time
        );
    }
    println!(
        "mean distance {:.2} m, falls {}/{}: {}",
        ev.mean_distance,
        ev.falls,
        ev.episodes.len(),
        if walked(ev) { "walks" } else { "does not walk" }
    );
}

fn bench(a: &QuadrupedArgs, steps: usize) {
    let (cfg, tc) = (a.env_config(), a.train_config());
    let mut env = QuadrupedEnv::new(cfg.clone());
    let mut rng = gae_explained::rng::seeded(1);
    env.reset(0);
    let t0 = cpu_seconds();
    for i in 0..steps {
        use rand::RngExt;
        let act: Vec<f64> = (0..env.action_dim())
            .map(|_| rng.random_range(-1.0..1.0))
            .collect();
        let s = env.step(&act);
        if s.terminated || s.truncated {
            env.reset(i as u64);
        }
    }
    let env_s = (cpu_seconds() - t0).max(1e-9);
    let trainer = Trainer::new(QuadrupedEnv::new(cfg.clone()), tc, 1);
    let agent = trainer.agent();
    let t0 = cpu_seconds();
    let batch = rollout::collect(
        &mut env,
        &agent.policy,
        agent.value.as_ref(),
        agent.obs_norm.as_ref(),
        BatchSize::Steps(steps),
        &mut rng,
    );
    let policy_s = (cpu_seconds() - t0).max(1e-9);
    println!(
        "quadruped (per CPU second): env alone {:.0} control steps/s; with the policy and value function {:.0} decisions/s",
        steps as f64 / env_s,
        batch.n as f64 / policy_s
    );
}

/// Draws every part of `env`'s body as a box on a 600 × 300 px PNG, the camera on the torso.
#[cfg(not(target_arch = "wasm32"))]
fn frame(env: &QuadrupedEnv, path: &str) -> Result<(), String> {
    use plotters::prelude::*;
    let (scale, cx) = (200.0, env.distance());
    let px = |(x, y): (f64, f64)| (300 + ((x - cx) * scale) as i32, 260 - (y * scale) as i32);
    gae_explained::render::png_with(std::path::Path::new(path), 600, 300, |area| {
        area.fill(&WHITE)?;
        area.draw(&Rectangle::new(
            [(0, 260), (600, 300)],
            RGBColor(220, 220, 220).filled(),
        ))?;
        for m in (cx - 2.0).ceil() as i32..=(cx + 2.0).floor() as i32 {
            let (x, y) = px((m as f64, 0.0));
            area.draw(&PathElement::new(vec![(x, y), (x, y + 8)], BLACK))?;
        }
        for (i, p) in env.part_poses().iter().enumerate() {
            // Left legs (parts 1, 2 and 5, 6) darker, right legs lighter, torso grey.
            let colour = match i {
                0 => RGBColor(90, 90, 90),
                1 | 2 | 5 | 6 => RGBColor(31, 119, 180),
                _ => RGBColor(140, 190, 230),
            };
            let pts: Vec<(i32, i32)> = p.corners().iter().map(|&c| px(c)).collect();
            area.draw(&Polygon::new(pts, colour.mix(0.85).filled()))?;
        }
        area.draw(&Text::new(
            format!("t = {:.1} s, x = {:.2} m", env.time(), env.distance()),
            (10, 10),
            ("sans-serif", 15),
        ))?;
        Ok(())
    })
    .map_err(|e| format!("{path}: {}", e.0))
}

/// Renders evaluation episode 1 of `agent` as frames `PREFIX-NNNN.png`.
fn frames(agent: &Agent, config: &QuadrupedConfig, prefix: &str) -> Result<(), String> {
    let mut env = QuadrupedEnv::new(config.clone());
    let mut obs = env.reset(gae_explained::walker::walk_test::eval_seeds(1)[0]);
    for t in 0..=120 {
        if t % 6 == 0 {
            let path = format!("{prefix}-{t:04}.png");
            #[cfg(not(target_arch = "wasm32"))]
            frame(&env, &path)?;
            #[cfg(target_arch = "wasm32")]
            let _ = path;
        }
        let s = env.step(&agent.act(&obs));
        if s.terminated || s.truncated {
            break;
        }
        obs = s.observation;
    }
    println!("wrote frames {prefix}-*.png");
    Ok(())
}

pub(crate) fn run(a: &QuadrupedArgs) -> Result<(), String> {
    if let Some(steps) = a.bench {
        bench(a, steps.max(1));
        return Ok(());
    }
    if let Some(path) = &a.agent {
        let text = std::fs::read_to_string(path).map_err(|e| format!("--agent {path:?}: {e}"))?;
        let agent = Agent::from_json(&text).map_err(|e| format!("--agent {path:?}: {e}"))?;
        let env_cfg = a.env_config();
        report(&evaluate(&agent, &env_cfg, EVAL_EPISODES));
        return match &a.frames {
            Some(prefix) => frames(&agent, &env_cfg, prefix),
            None => Ok(()),
        };
    }
    let (env_cfg, cfg) = (a.env_config(), a.train_config());
    let mut trainer = Trainer::new(QuadrupedEnv::new(env_cfg.clone()), cfg, a.seed);
    trainer.set_collectors(
        (1..a.threads.max(1))
            .map(|_| QuadrupedEnv::new(env_cfg.clone()))
            .collect(),
    );
    let mut log = a.csv.as_ref().map(super::CsvLog::create).transpose()?;
    let clock = Clock::start();
    let mut walked_at = None;
    let mut total_steps = 0;
    while trainer.iteration() < a.iters && clock.cpu() < a.cpu_secs {
        let r = trainer.iterate();
        total_steps += r.steps;
        let eval = (a.eval_every > 0 && r.iteration % a.eval_every == 0)
            .then(|| evaluate(trainer.agent(), &env_cfg, EVAL_EPISODES));
        if let Some(log) = log.as_mut() {
            log.write(&TrainRow::new(&r, clock.wall(), clock.cpu(), eval.as_ref()))?;
        }
        let (dist, falls) = eval.as_ref().map_or((f64::NAN, String::from("-")), |e| {
            (e.mean_distance, e.falls.to_string())
        });
        println!(
            "it {:4} cpu {:6.1}s ret {:8.1} len {:6.1} kl {:.4} dist {dist:6.2} falls {falls}",
            r.iteration,
            clock.cpu(),
            r.mean_return,
            r.mean_length,
            r.trpo.kl,
        );
        if eval.as_ref().is_some_and(walked) {
            println!("target met at iteration {}", r.iteration);
            walked_at.get_or_insert(r.iteration);
            if !a.no_stop {
                break;
            }
        }
    }
    let (wall, cpu) = (clock.wall(), clock.cpu());
    let final_eval = evaluate(trainer.agent(), &env_cfg, EVAL_EPISODES);
    report(&final_eval);
    println!(
        "quadruped seed {}: {} iterations, walked at {}, {wall:.1} s wall, {cpu:.1} s CPU",
        a.seed,
        trainer.iteration(),
        walked_at.map_or("never".to_string(), |i| format!("iteration {i}")),
    );
    if let Some(path) = &a.out {
        std::fs::write(path, trainer.agent().to_json())
            .map_err(|e| format!("--out {path:?}: {e}"))?;
        println!("saved {}", path.display());
    }
    if let Some(path) = &a.policy {
        let how = format!(
            "native `walker quadruped` (release build, {}), seed {}: {wall:.0} s wall-clock, {cpu:.0} s CPU{}",
            match a.threads.max(1) {
                1 => "one thread".to_string(),
                n => format!("{n} threads collecting"),
            },
            a.seed,
            walked_at.map_or(String::new(), |i| format!(
                ", first walked at iteration {i}"
            )),
        );
        let training = TrainingRecord {
            seed: a.seed,
            iterations: trainer.iteration(),
            total_steps,
            wall_seconds: wall,
            how,
            evaluation: Some(final_eval),
        };
        let cfg = a.train_config();
        let file = PolicyFile::new(env_cfg.clone(), cfg, training, trainer.agent().clone());
        std::fs::write(path, file.to_json()).map_err(|e| format!("--policy {path:?}: {e}"))?;
        println!("saved {}", path.display());
    }
    if let Some(prefix) = &a.frames {
        frames(trainer.agent(), &env_cfg, prefix)?;
    }
    Ok(())
}
