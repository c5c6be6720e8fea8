//! The trainer CLI of the courses beside the walking biped (`walker quadruped`, `walker get-up`):
//! train with the same trainer (GAE + TRPO + eq. 30) until the course's test passes (the
//! quadruped's walk test, getting up's success test), or measure throughput with `--bench`.
//! Each course's own flags live in its file; what they share lives here.

use super::{Clock, cpu_seconds};
use clap::Args;
use gae_explained::envs::Env;
use gae_explained::locomotion::CourseConfig;
use gae_explained::locomotion::throughput::throughput;
use gae_explained::locomotion::train_log::TrainRow;
use gae_explained::rl::agent::{Agent, TrainConfig, Trainer};
use gae_explained::rl::rollout::BatchSize;
use gae_explained::walker::walk_test::{EVAL_EPISODES, Evaluation};
use std::path::PathBuf;

#[derive(Args)]
pub(crate) struct CourseArgs {
    /// Trainer seed.
    #[arg(long, default_value_t = 1)]
    pub(crate) seed: u64,
    /// Stop after this many CPU seconds.
    #[arg(long, default_value_t = 180.0)]
    pub(crate) cpu_secs: f64,
    /// Stop after this many iterations.
    #[arg(long, default_value_t = usize::MAX)]
    pub(crate) iters: usize,
    /// Run the course's test (the walk test, or getting up's) every K iterations (0: never).
    #[arg(long, default_value_t = 5)]
    pub(crate) eval_every: usize,
    /// Keep training after the course's test passes.
    #[arg(long)]
    pub(crate) no_stop: bool,
    /// Threads that collect each batch's segments (the same bits for any count).
    #[arg(long, default_value_t = 1)]
    pub(crate) threads: usize,
    /// Write the trained agent (networks and observation statistics) here as JSON.
    #[arg(long)]
    pub(crate) out: Option<PathBuf>,
    /// Write the trained agent as a walker policy file (body, settings, training record and
    /// the course test's evaluation: what the walker page loads) here.
    #[arg(long)]
    pub(crate) policy: Option<PathBuf>,
    /// Write one CSV row per iteration here (the biped's `walker train --csv` schema).
    #[arg(long)]
    pub(crate) csv: Option<PathBuf>,
    /// Load this agent (written by `--out`) instead of training, for `--frames`.
    #[arg(long)]
    pub(crate) agent: Option<PathBuf>,
    /// Write PNG frames of evaluation episode 1 (the agent's mean actions, every 0.2 s, as the
    /// page draws them) to PREFIX-NNNN.png after training or loading.
    #[arg(long, value_name = "PREFIX")]
    pub(crate) frames: Option<String>,
    /// Measure throughput over this many control steps instead of training.
    #[arg(long)]
    pub(crate) bench: Option<usize>,
    /// GAE λ.
    #[arg(long)]
    pub(crate) lambda: Option<f64>,
    /// Steps per batch.
    #[arg(long)]
    pub(crate) batch: Option<usize>,
    /// TRPO's KL bound δ, nats.
    #[arg(long)]
    pub(crate) max_kl: Option<f64>,
    /// Factor by which each of TRPO's line-search backtracks shrinks the step.
    #[arg(long)]
    pub(crate) backtrack_ratio: Option<f64>,
    /// Hidden widths of the policy and value networks, e.g. `64,64`.
    #[arg(long, value_delimiter = ',')]
    pub(crate) hidden: Option<Vec<usize>>,
    /// Initial ln σ of the policy.
    #[arg(long, allow_hyphen_values = true)]
    pub(crate) init_log_std: Option<f64>,
}

pub(crate) fn set<T: Copy>(slot: &mut T, v: Option<T>) {
    if let Some(v) = v {
        *slot = v;
    }
}

impl CourseArgs {
    /// `base` with the shared trainer flags (`--lambda`, `--batch`) applied.
    pub(crate) fn train_config(&self, base: TrainConfig) -> TrainConfig {
        let mut c = base;
        set(&mut c.lambda, self.lambda);
        set(&mut c.trpo.max_kl, self.max_kl);
        set(&mut c.trpo.backtrack_ratio, self.backtrack_ratio);
        set(&mut c.init_log_std, self.init_log_std);
        if let Some(h) = &self.hidden {
            c.policy_hidden = h.clone();
            c.value_hidden = h.clone();
        }
        if let Some(n) = self.batch {
            c.batch = BatchSize::Steps(n);
        }
        c
    }
}

/// Prints each evaluation episode and whether the course's test passed.
pub(crate) fn report(env: &CourseConfig, ev: &Evaluation) {
    for e in &ev.episodes {
        match e.head_low {
            Some(h) => println!(
                "  episode seed {}: head at least {h:4.2} m over the last {} s",
                e.seed,
                gae_explained::getup::env::HOLD_S
            ),
            None => println!(
                "  episode seed {}: distance {:6.2} m, {}, {:.1} s",
                e.seed,
                e.distance,
                if e.fell { "fell" } else { "no fall" },
                e.time
            ),
        }
    }
    let passed = env.walked(ev);
    match env {
        CourseConfig::GetUp(_) => println!(
            "{}",
            if passed {
                "stands up"
            } else {
                "does not stand up"
            }
        ),
        _ => println!(
            "mean distance {:.2} m, falls {}/{}: {}",
            ev.mean_distance,
            ev.falls,
            ev.episodes.len(),
            if passed { "walks" } else { "does not walk" }
        ),
    }
}

/// The course's throughput, [`throughput`] timed in CPU seconds of this process.
fn bench(env_cfg: &CourseConfig, tc: TrainConfig, steps: usize) {
    let t = throughput(env_cfg.clone(), &tc, steps, cpu_seconds);
    println!(
        "{} (per CPU second): env alone {:.0} control steps/s; with the policy and value function {:.0} decisions/s",
        env_cfg.course().name(),
        t.env_steps_per_s,
        t.policy_steps_per_s
    );
}

/// Draws `env` as the walker page does (its scene, the camera on the torso) on a 600 × 300 px
/// PNG.
#[cfg(not(target_arch = "wasm32"))]
fn frame(env: &gae_explained::locomotion::CourseEnv, path: &str) -> Result<(), String> {
    use gae_explained::charts::Theme;
    use gae_explained::charts::walker::{Frame, draw_frame};
    gae_explained::render::png_with(std::path::Path::new(path), 600, 300, |area| {
        draw_frame(area, &Frame::of_course(env), None, &Theme::default())
    })
    .map_err(|e| format!("{path}: {}", e.0))
}

/// Renders evaluation episode 1 of `agent` as frames `PREFIX-NNNN.png`.
fn frames(agent: &Agent, config: &CourseConfig, prefix: &str) -> Result<(), String> {
    let mut env = config.env();
    let mut obs = env.reset(gae_explained::walker::walk_test::eval_seeds(1)[0]);
    // Four seconds of a walk show its gait; getting up is shown to its end.
    let last = match config {
        CourseConfig::GetUp(c) => c.max_steps(),
        _ => 120,
    };
    for t in 0..=last {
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

/// Trains (or benches, or evaluates a saved agent on) the course `env_cfg` with trainer
/// settings `cfg`, as `a` asks.
pub(crate) fn run(a: &CourseArgs, env_cfg: CourseConfig, cfg: TrainConfig) -> Result<(), String> {
    let name = env_cfg.course().name();
    if let Some(steps) = a.bench {
        bench(&env_cfg, cfg, steps.max(1));
        return Ok(());
    }
    if let Some(path) = &a.agent {
        let text = std::fs::read_to_string(path).map_err(|e| format!("--agent {path:?}: {e}"))?;
        let agent = Agent::from_json(&text).map_err(|e| format!("--agent {path:?}: {e}"))?;
        report(&env_cfg, &env_cfg.evaluate(&agent, EVAL_EPISODES));
        return match &a.frames {
            Some(prefix) => frames(&agent, &env_cfg, prefix),
            None => Ok(()),
        };
    }
    let mut trainer = Trainer::new(env_cfg.env(), cfg.clone(), a.seed);
    trainer.set_collectors((1..a.threads.max(1)).map(|_| env_cfg.env()).collect());
    // The update's large forward passes use the threads too (the same bits for any count).
    gae_explained::rl::mlp::set_row_threads(a.threads);
    let mut log = a.csv.as_ref().map(super::CsvLog::create).transpose()?;
    let clock = Clock::start();
    let mut walked_at = None;
    let mut total_steps = 0;
    while trainer.iteration() < a.iters && clock.cpu() < a.cpu_secs {
        let r = trainer.iterate();
        total_steps += r.steps;
        let eval = (a.eval_every > 0 && r.iteration % a.eval_every == 0)
            .then(|| env_cfg.evaluate_threads(trainer.agent(), EVAL_EPISODES, a.threads));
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
        if eval.as_ref().is_some_and(|e| env_cfg.walked(e)) {
            println!("target met at iteration {}", r.iteration);
            walked_at.get_or_insert(r.iteration);
            if !a.no_stop {
                break;
            }
        }
    }
    let (wall, cpu) = (clock.wall(), clock.cpu());
    let final_eval = env_cfg.evaluate_threads(trainer.agent(), EVAL_EPISODES, a.threads);
    report(&env_cfg, &final_eval);
    println!(
        "{name} seed {}: {} iterations, passed at {}, {wall:.1} s wall, {cpu:.1} s CPU",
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
            "native `walker {name}` (release build, {}), seed {}: {wall:.0} s wall-clock, {cpu:.0} s CPU{}",
            super::threads_words(a.threads),
            a.seed,
            walked_at.map_or(String::new(), |i| format!(
                ", first passed its test at iteration {i}"
            )),
        );
        let record = (a.seed, total_steps, wall, how, final_eval);
        super::save_policy(path, "--policy", env_cfg.clone(), cfg, &trainer, record)?;
    }
    if let Some(prefix) = &a.frames {
        frames(trainer.agent(), &env_cfg, prefix)?;
    }
    Ok(())
}
