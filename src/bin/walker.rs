//! The walker, headless: train it with the crate's trainer (same code and seeds as the page),
//! evaluate a saved policy, or measure where the time goes.
//!
//! ```text
//! walker train [--seed N] [--cpu-secs S] [--secs S] [--iters N] [--batch STEPS] [--hidden 64,64]
//!              [--kl D] [--gamma G] [--lambda L] [--log-std S] [--eval-every K]
//!              [--out policy.json] [--csv stats.csv]
//! walker eval POLICY.json [--episodes 5]
//! walker bench [--steps N]
//! walker render [POLICY.json] [--out PREFIX] [--every K] [--steps N]
//! ```

#[cfg(not(target_arch = "wasm32"))]
use gae_explained::charts::Theme;
use gae_explained::env::Env;
use gae_explained::rl::agent::{TrainConfig, Trainer};
use gae_explained::rl::rollout::{self, BatchSize};
use gae_explained::rl::{trpo, value};
#[cfg(not(target_arch = "wasm32"))]
use gae_explained::walker::draw_frame;
use gae_explained::walker::training::{
    self, POLICY_FILE_FORMAT, POLICY_FILE_KIND, PolicyFile, TrainingRecord,
};
use gae_explained::walker::{ACT_DIM, Frame, WalkerConfig, WalkerEnv};
use std::io::Write;
use std::time::Instant;

/// Command-line flags as `--name value` pairs plus positional arguments.
struct Args {
    flags: Vec<(String, String)>,
    positional: Vec<String>,
}

impl Args {
    fn parse(raw: &[String]) -> Args {
        let (mut flags, mut positional) = (Vec::new(), Vec::new());
        let mut it = raw.iter();
        while let Some(a) = it.next() {
            if let Some(name) = a.strip_prefix("--") {
                let v = it.next().cloned().unwrap_or_default();
                flags.push((name.to_string(), v));
            } else {
                positional.push(a.clone());
            }
        }
        Args { flags, positional }
    }

    fn get<T: std::str::FromStr>(&self, name: &str, default: T) -> T {
        match self.flags.iter().rev().find(|(n, _)| n == name) {
            Some((_, v)) => v.parse().unwrap_or_else(|_| {
                eprintln!("--{name}: cannot read {v:?}");
                std::process::exit(2)
            }),
            None => default,
        }
    }

    fn text(&self, name: &str) -> Option<String> {
        self.flags
            .iter()
            .rev()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.clone())
    }
}

fn hidden(text: &str) -> Vec<usize> {
    text.split(',')
        .filter(|s| !s.is_empty())
        .map(|s| s.trim().parse().expect("--hidden takes widths like 64,64"))
        .collect()
}

fn train_config(args: &Args) -> TrainConfig {
    let mut c = training::default_train_config();
    if let Some(h) = args.text("hidden") {
        c.policy_hidden = hidden(&h);
        c.value_hidden = hidden(&h);
    }
    if let Some(h) = args.text("vf-hidden") {
        c.value_hidden = hidden(&h);
    }
    c.trpo.cg_iterations = args.get("cg", c.trpo.cg_iterations);
    c.value.cg_iterations = args.get("vf-cg", c.value.cg_iterations);
    c.trpo.cg_damping = args.get("cg-damping", c.trpo.cg_damping);
    if let BatchSize::Steps(n) = c.batch {
        c.batch = BatchSize::Steps(args.get("batch", n));
    }
    c.trpo.max_kl = args.get("kl", c.trpo.max_kl);
    c.gamma = args.get("gamma", c.gamma);
    c.lambda = args.get("lambda", c.lambda);
    c.init_log_std = args.get("log-std", c.init_log_std);
    c.trpo.fvp_fraction = args.get("fvp", c.trpo.fvp_fraction);
    c.value.epsilon = args.get("vf-eps", c.value.epsilon);
    c
}

fn env_config(args: &Args) -> WalkerConfig {
    let mut e = WalkerConfig::default();
    e.alive_bonus = args.get("alive", e.alive_bonus);
    e.ctrl_cost = args.get("ctrl", e.ctrl_cost);
    e.physics_hz = args.get("hz", e.physics_hz);
    e.action_repeat = args.get("repeat", e.action_repeat);
    e.solver_iterations = args.get("solver", e.solver_iterations);
    e.fall_height = args.get("fall-h", e.fall_height);
    e.fall_tilt = args.get("fall-tilt", e.fall_tilt);
    e.init_noise = args.get("noise", e.init_noise);
    e.gains.stiffness = args.get("stiff", e.gains.stiffness);
    e.gains.damping = args.get("damp", e.gains.damping);
    e.gains.torque_scale = args.get("torque", e.gains.torque_scale);
    e
}

fn train(args: &Args) {
    let seed: u64 = args.get("seed", 1);
    let secs: f64 = args.get("secs", f64::INFINITY);
    let cpu_secs: f64 = args.get("cpu-secs", 120.0);
    let max_iters: usize = args.get("iters", usize::MAX);
    let eval_every: usize = args.get("eval-every", 5);
    let target: f64 = args.get("target", 10.0);
    let (env_cfg, cfg) = (env_config(args), train_config(args));
    let out = args.text("out");
    let mut csv = args
        .text("csv")
        .map(|p| std::fs::File::create(p).expect("can write the CSV file"));
    if let Some(f) = csv.as_mut() {
        writeln!(f, "iteration,wall_s,cpu_s,total_steps,mean_return,mean_length,episodes,kl,backtracks,accepted,entropy,vf_ev,eval_distance,eval_falls").unwrap();
    }
    let mut trainer = Trainer::new(WalkerEnv::new(env_cfg.clone()), cfg.clone(), seed);
    let start = Instant::now();
    let cpu0 = cpu_seconds();
    let mut evaluation = None;
    let mut total_steps = 0;
    while trainer.iteration() < max_iters
        && start.elapsed().as_secs_f64() < secs
        && cpu_seconds() - cpu0 < cpu_secs
    {
        let r = trainer.iterate();
        total_steps = r.total_steps;
        let mut eval_cols = (f64::NAN, -1i64);
        if eval_every > 0 && r.iteration % eval_every == 0 {
            let ev = training::evaluate(trainer.agent(), &env_cfg, 5);
            eval_cols = (ev.mean_distance, ev.falls as i64);
            let done = ev.walks(target);
            evaluation = Some(ev);
            if done {
                println!("target met at iteration {}", r.iteration);
            }
        }
        let t = start.elapsed().as_secs_f64();
        let cpu = cpu_seconds() - cpu0;
        let ev = r
            .value
            .as_ref()
            .map_or(f64::NAN, |v| v.explained_variance_before);
        println!(
            "it {:4} t {:6.1}s cpu {cpu:6.1}s steps {:8} ret {:8.1} len {:6.1} kl {:.4} bt {} ent {:6.2} ev {:5.2} dist {:6.2} falls {}",
            r.iteration,
            t,
            r.total_steps,
            r.mean_return,
            r.mean_length,
            r.trpo.kl,
            r.trpo.backtracks,
            r.trpo.entropy,
            ev,
            eval_cols.0,
            eval_cols.1
        );
        if let Some(f) = csv.as_mut() {
            writeln!(
                f,
                "{},{t:.3},{cpu:.3},{},{},{},{},{},{},{},{},{ev},{},{}",
                r.iteration,
                r.total_steps,
                r.mean_return,
                r.mean_length,
                r.episodes,
                r.trpo.kl,
                r.trpo.backtracks,
                r.trpo.accepted,
                r.trpo.entropy,
                eval_cols.0,
                eval_cols.1
            )
            .unwrap();
        }
        if evaluation.as_ref().is_some_and(|e| e.walks(target)) {
            break;
        }
    }
    let wall = start.elapsed().as_secs_f64();
    let cpu = cpu_seconds() - cpu0;
    let final_eval = training::evaluate(trainer.agent(), &env_cfg, 5);
    report(&final_eval);
    println!(
        "seed {seed}: {} iterations, {total_steps} steps, {wall:.1} s wall, {cpu:.1} s CPU",
        trainer.iteration()
    );
    if let Some(path) = out {
        let file = PolicyFile {
            kind: POLICY_FILE_KIND.into(),
            format: POLICY_FILE_FORMAT,
            env: env_cfg,
            train: cfg,
            training: TrainingRecord {
                seed,
                iterations: trainer.iteration(),
                total_steps,
                wall_seconds: wall,
                how: format!(
                    "native `walker train` (release build, one thread), default settings, seed {seed}: {wall:.0} s wall-clock, {cpu:.0} s CPU"
                ),
                evaluation: Some(final_eval),
            },
            agent: trainer.agent().clone(),
        };
        std::fs::write(&path, file.to_json()).expect("can write the policy file");
        println!("saved {path}");
    }
}

/// CPU seconds this process has used (user + system), from /proc on Linux; NaN elsewhere.
fn cpu_seconds() -> f64 {
    let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else {
        return f64::NAN;
    };
    // Fields after the parenthesised command name; utime and stime are the 12th and 13th.
    let rest = stat.rsplit(')').next().unwrap_or("");
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = |i: usize| {
        f.get(i)
            .and_then(|v| v.parse::<f64>().ok())
            .unwrap_or(f64::NAN)
    };
    (ticks(11) + ticks(12)) / 100.0
}

fn report(ev: &training::Evaluation) {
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
        "mean distance {:.2} m, falls {}/{}",
        ev.mean_distance,
        ev.falls,
        ev.episodes.len()
    );
}

fn eval(args: &Args) {
    let Some(path) = args.positional.first() else {
        eprintln!("usage: walker eval POLICY.json");
        std::process::exit(2)
    };
    let text = std::fs::read_to_string(path).expect("can read the policy file");
    let file = PolicyFile::from_json(&text).unwrap_or_else(|e| {
        eprintln!("{path}: {e}");
        std::process::exit(1)
    });
    println!("{path}: {}", file.training.how);
    report(&training::evaluate(
        &file.agent,
        &file.env,
        args.get("episodes", 5),
    ));
}

fn bench(args: &Args) {
    let steps: usize = args.get("steps", 30_000);
    let cfg = env_config(args);
    let start = Instant::now();
    let tp = training::throughput(&cfg, &train_config(args), steps, || {
        start.elapsed().as_secs_f64()
    });
    println!(
        "env alone: {:.0} control steps/s ({:.0} physics steps/s); with the policy and value function: {:.0} control steps/s",
        tp.env_steps_per_s, tp.physics_steps_per_s, tp.policy_steps_per_s
    );
    let mut rng = gae_explained::rng::seeded(1);
    // One iteration's phases with the default trainer settings.
    let tc = train_config(args);
    let trainer = Trainer::new(WalkerEnv::new(cfg.clone()), tc.clone(), 1);
    let mut agent = trainer.agent().clone();
    let mut env = WalkerEnv::new(cfg);
    let t = Instant::now();
    let batch = rollout::collect(
        &mut env,
        &agent.policy,
        agent.value.as_ref(),
        agent.obs_norm.as_ref(),
        tc.batch,
        &mut rng,
    );
    let t_collect = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let values = agent.value.as_ref().unwrap().predict(&batch.obs, batch.n);
    let adv = rollout::standardize(&rollout::gae_advantages(
        &batch, &values, tc.gamma, tc.lambda,
    ));
    let t_gae = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let pb = trpo::PolicyBatch {
        obs: &batch.obs,
        actions: &batch.actions,
        advantages: &adv,
        n: batch.n,
    };
    trpo::trpo_step(&mut agent.policy, &pb, &tc.trpo);
    let t_trpo = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let targets = rollout::value_targets(&batch, tc.gamma);
    value::fit(
        agent.value.as_mut().unwrap(),
        &batch.obs,
        &targets,
        batch.n,
        &tc.value,
        &mut rng,
    );
    let t_vf = t.elapsed().as_secs_f64();
    println!(
        "one iteration of {} steps: collect {t_collect:.3} s ({:.0} steps/s with the policy), GAE {t_gae:.3} s, TRPO {t_trpo:.3} s, value fit {t_vf:.3} s",
        batch.n,
        batch.n as f64 / t_collect
    );
}

fn render(args: &Args) {
    let file = args.positional.first().map(|path| {
        let text = std::fs::read_to_string(path).expect("can read the policy file");
        PolicyFile::from_json(&text).unwrap_or_else(|e| {
            eprintln!("{path}: {e}");
            std::process::exit(1)
        })
    });
    let cfg = file
        .as_ref()
        .map_or_else(|| env_config(args), |f| f.env.clone());
    let prefix = args.text("out").unwrap_or_else(|| "walker-frame".into());
    let every: usize = args.get("every", 15);
    let steps: usize = args.get("steps", 300);
    let mut env = WalkerEnv::new(cfg);
    let mut obs = env.reset(args.get("seed", 1_000_000));
    for t in 0..=steps {
        if t % every == 0 {
            let frame = Frame::of(&env);
            let path = format!("{prefix}-{t:04}.png");
            // `wasm-pack test` builds every target for wasm32, where there is no PNG backend.
            #[cfg(not(target_arch = "wasm32"))]
            gae_explained::render::png_with(std::path::Path::new(&path), 600, 300, |area| {
                draw_frame(area, &frame, &Theme::default())
            })
            .expect("the frame renders");
            #[cfg(target_arch = "wasm32")]
            let _ = (frame, path);
        }
        let a = file
            .as_ref()
            .map_or_else(|| vec![0.0; ACT_DIM], |f| f.agent.act(&obs));
        let s = env.step(&a);
        if s.terminated || s.truncated {
            println!("episode ended at step {t}: fell {}", s.terminated);
            break;
        }
        obs = s.observation;
    }
}

fn main() {
    let raw: Vec<String> = std::env::args().skip(1).collect();
    let Some((cmd, rest)) = raw.split_first() else {
        eprintln!("usage: walker train|eval|bench [flags]");
        std::process::exit(2)
    };
    let args = Args::parse(rest);
    match cmd.as_str() {
        "train" => train(&args),
        "eval" => eval(&args),
        "bench" => bench(&args),
        "render" => render(&args),
        other => {
            eprintln!("unknown command {other:?}: use train, eval or bench");
            std::process::exit(2)
        }
    }
}
