//! The walker, headless: train it with the crate's trainer (same code and seeds as the page),
//! evaluate a saved policy, measure where the time goes, render frames, or run the λ study.
//! `walker --help` and `walker SUBCOMMAND --help` list every flag.

#[cfg(not(target_arch = "wasm32"))]
use gae_explained::charts::Theme;
use gae_explained::charts::walker::Frame;
#[cfg(not(target_arch = "wasm32"))]
use gae_explained::charts::walker::draw_frame;
use gae_explained::envs::Env;
use gae_explained::locomotion::train_log::TrainRow;
use gae_explained::locomotion::{
    Course, CourseConfig, PolicyFile, TrainingRecord, course_train_config, study, throughput,
    train_config_for,
};
use gae_explained::progress::Progress;
use gae_explained::rl::agent::{Agent, TrainConfig, Trainer};
use gae_explained::rl::rollout::{self, BatchSize};
use gae_explained::rl::{trpo, value};
use gae_explained::walker::walk_test::{self, EVAL_EPISODES, Evaluation, walked};
use gae_explained::walker::{ACT_DIM, Task, WalkerConfig, WalkerEnv};
use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

use clap::{Args, Parser, Subcommand};

// The other courses' subcommands, in files of their own beside this one, and what they share.
#[path = "walker/course.rs"]
mod course;
#[path = "walker/getup.rs"]
mod getup;
#[path = "walker/quadruped.rs"]
mod quadruped;

#[derive(Parser)]
#[command(
    name = "walker",
    about = "Train, evaluate, benchmark and study the 2D ragdoll walker (GAE + TRPO)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Train from scratch, stopping when the walk test passes (or at a budget).
    Train(TrainArgs),
    /// Evaluate a saved policy file on the fixed 20 s evaluation episodes.
    Eval(EvalArgs),
    /// Throughput of the environment and of one iteration's phases.
    Bench(BenchArgs),
    /// Render frames of a policy (or of zero actions) to PNG files.
    Render(RenderArgs),
    /// λ ∈ {0, 0.9, 0.96, 0.99, 1} × seeds at a fixed iteration budget: CSV, SVG, Markdown.
    LambdaStudy(StudyArgs),
    /// Train the 2D quadruped (8 torque-driven joints) until it walks, or bench it.
    Quadruped(quadruped::QuadrupedArgs),
    /// Train the biped to get up from lying on the ground until it stands, or bench it.
    GetUp(getup::GetUpArgs),
}

/// Comma-separated layer widths, e.g. `64,64`.
#[derive(Clone, Debug)]
struct Widths(Vec<usize>);

fn widths(text: &str) -> Result<Widths, String> {
    text.split(',')
        .filter(|s| !s.trim().is_empty())
        .map(|s| {
            s.trim()
                .parse()
                .map_err(|_| format!("{s:?} is not a width (use widths like 64,64)"))
        })
        .collect::<Result<Vec<_>, _>>()
        .map(Widths)
}

fn task(text: &str) -> Result<Task, String> {
    Task::parse(text)
}

/// The task and every tunable of the environment and the trainer; unset flags keep the task's
/// defaults (the page's).
#[derive(Args, Clone, Debug)]
struct Tuning {
    /// The task: `torque` (actions are joint torques) or `pd-target` (PD servo targets).
    #[arg(long, default_value = "torque", value_parser = task)]
    task: Task,
    /// Hidden widths of both networks.
    #[arg(long, value_parser = widths)]
    hidden: Option<Widths>,
    /// Hidden widths of the value network only.
    #[arg(long, value_parser = widths)]
    vf_hidden: Option<Widths>,
    /// CG iterations of the policy step.
    #[arg(long)]
    cg: Option<usize>,
    /// CG iterations of the value fit.
    #[arg(long)]
    vf_cg: Option<usize>,
    /// CG damping of the policy step.
    #[arg(long)]
    cg_damping: Option<f64>,
    /// Steps per batch.
    #[arg(long)]
    batch: Option<usize>,
    /// TRPO's δ_KL, nats.
    #[arg(long)]
    kl: Option<f64>,
    /// Discount γ.
    #[arg(long)]
    gamma: Option<f64>,
    /// GAE λ.
    #[arg(long)]
    lambda: Option<f64>,
    /// Initial ln σ of the policy.
    #[arg(long)]
    log_std: Option<f64>,
    /// Fraction of the batch used for Fisher-vector products.
    #[arg(long)]
    fvp: Option<f64>,
    /// The value fit's trust-region ε.
    #[arg(long)]
    vf_eps: Option<f64>,
    /// Alive bonus per control step.
    #[arg(long)]
    alive: Option<f64>,
    /// Weight of ‖u‖² in the reward.
    #[arg(long)]
    ctrl: Option<f64>,
    /// Weight of the squared torso tilt in the reward.
    #[arg(long)]
    upright: Option<f64>,
    /// Passive joint damping of the torque task, N·m·s/rad.
    #[arg(long)]
    joint_damping: Option<f64>,
    /// Physics rate, Hz.
    #[arg(long)]
    hz: Option<f64>,
    /// Physics steps per action.
    #[arg(long)]
    repeat: Option<usize>,
    /// Constraint-solver iterations per physics step.
    #[arg(long)]
    solver: Option<usize>,
    /// Torso height below which the walker has fallen, m.
    #[arg(long)]
    fall_h: Option<f64>,
    /// Torso tilt beyond which the walker has fallen, rad.
    #[arg(long)]
    fall_tilt: Option<f64>,
    /// Half-width of the initial joint-angle noise, rad.
    #[arg(long)]
    noise: Option<f64>,
    /// PD stiffness, N·m/rad.
    #[arg(long)]
    stiff: Option<f64>,
    /// PD damping, N·m·s/rad.
    #[arg(long)]
    damp: Option<f64>,
    /// Multiplies every joint's peak torque.
    #[arg(long)]
    torque: Option<f64>,
    /// Mirrored samples in every policy batch (`true` or `false`).
    #[arg(long)]
    mirror: Option<bool>,
    /// A mirror-symmetric policy: its mean respects the left-right swap by construction
    /// (`true` or `false`).
    #[arg(long)]
    symmetric: Option<bool>,
    /// Period of the gait clock in the observation, s (0: no clock).
    #[arg(long)]
    clock_period: Option<f64>,
    /// Weight of the gait clock's reward term.
    #[arg(long)]
    clock_reward: Option<f64>,
    /// Reward per step in which the legs passed each other.
    #[arg(long)]
    step_reward: Option<f64>,
    /// Taken from the reward when the walker falls.
    #[arg(long)]
    fall_penalty: Option<f64>,
    /// Segments per batch, each from a fresh episode start (1: one stream of episodes, the
    /// layout of the records made before parallel collection).
    #[arg(long)]
    segments: Option<usize>,
}

fn set<T: Copy>(slot: &mut T, v: Option<T>) {
    if let Some(v) = v {
        *slot = v;
    }
}

impl Tuning {
    fn train_config(&self) -> TrainConfig {
        let mut c = train_config_for(self.task);
        // A flag turns a mirror option on or off; left unset, the task's default stays, with
        // its map remade for the (possibly changed) observation layout.
        let map = gae_explained::walker::env::mirror_map(&self.env_config());
        for (flag, slot) in [
            (self.mirror, &mut c.mirror),
            (self.symmetric, &mut c.symmetric_policy),
        ] {
            if flag.unwrap_or(slot.is_some()) {
                *slot = Some(map.clone());
            } else {
                *slot = None;
            }
        }
        if let Some(h) = &self.hidden {
            c.policy_hidden = h.0.clone();
            c.value_hidden = h.0.clone();
        }
        if let Some(h) = &self.vf_hidden {
            c.value_hidden = h.0.clone();
        }
        set(&mut c.trpo.cg_iterations, self.cg);
        set(&mut c.value.cg_iterations, self.vf_cg);
        set(&mut c.trpo.cg_damping, self.cg_damping);
        if let Some(n) = self.batch {
            c.batch = BatchSize::Steps(n);
        }
        set(&mut c.trpo.max_kl, self.kl);
        set(&mut c.gamma, self.gamma);
        set(&mut c.lambda, self.lambda);
        set(&mut c.init_log_std, self.log_std);
        set(&mut c.trpo.fvp_fraction, self.fvp);
        set(&mut c.value.epsilon, self.vf_eps);
        set(&mut c.segments, self.segments.map(|k| k.max(1)));
        c
    }

    /// "default settings", or which flags changed them, for the policy file's record.
    fn settings_words(&self) -> String {
        let task = self.task;
        if self.train_config() == train_config_for(task)
            && self.env_config() == WalkerConfig::for_task(task)
        {
            return "default settings".into();
        }
        let args: Vec<String> = std::env::args().skip(1).collect();
        format!("settings changed by flags (`walker {}`)", args.join(" "))
    }

    fn env_config(&self) -> WalkerConfig {
        let mut e = WalkerConfig::for_task(self.task);
        set(&mut e.alive_bonus, self.alive);
        set(&mut e.ctrl_cost, self.ctrl);
        set(&mut e.upright_cost, self.upright);
        set(&mut e.joint_damping, self.joint_damping);
        set(&mut e.physics_hz, self.hz);
        set(&mut e.action_repeat, self.repeat);
        set(&mut e.solver_iterations, self.solver);
        set(&mut e.fall_height, self.fall_h);
        set(&mut e.fall_tilt, self.fall_tilt);
        set(&mut e.init_noise, self.noise);
        set(&mut e.gains.stiffness, self.stiff);
        set(&mut e.gains.damping, self.damp);
        set(&mut e.gains.torque_scale, self.torque);
        set(&mut e.clock_period, self.clock_period);
        set(&mut e.clock_reward, self.clock_reward);
        set(&mut e.step_reward, self.step_reward);
        set(&mut e.fall_penalty, self.fall_penalty);
        e
    }
}

#[derive(Args)]
struct TrainArgs {
    #[command(flatten)]
    tuning: Tuning,
    /// Trainer seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Stop after this many CPU seconds.
    #[arg(long, default_value_t = 120.0)]
    cpu_secs: f64,
    /// Stop after this many wall-clock seconds.
    #[arg(long, default_value_t = f64::INFINITY)]
    secs: f64,
    /// Stop after this many iterations.
    #[arg(long, default_value_t = usize::MAX)]
    iters: usize,
    /// Run the walk test every K iterations (0: never): 5 evaluation episodes, ≥ 10 m on
    /// average with no fall, the landing foot ahead at ≥ 80 % of touchdowns, the leading foot
    /// changing at ≥ 80 %, each foot in front 35–65 % of the time.
    #[arg(long, default_value_t = 5)]
    eval_every: usize,
    /// Keep training after the walk test passes.
    #[arg(long)]
    no_stop: bool,
    /// Write the final policy file here.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Write one CSV row per iteration here.
    #[arg(long)]
    csv: Option<PathBuf>,
    /// Threads that collect each batch's segments (the run is the same bits for any count).
    #[arg(long, default_value_t = 1)]
    threads: usize,
}

#[derive(Args)]
struct EvalArgs {
    /// The policy file.
    policy: PathBuf,
    /// Evaluation episodes.
    #[arg(long, default_value_t = EVAL_EPISODES)]
    episodes: usize,
    /// Also write the file without its value network to OUT: what the walker page ships (it
    /// only plays a loaded policy, and the value network is nearly half of the file's bytes).
    #[arg(long, value_name = "OUT")]
    page_asset: Option<PathBuf>,
}

#[derive(Args)]
struct BenchArgs {
    #[command(flatten)]
    tuning: Tuning,
    /// Control steps per throughput run.
    #[arg(long, default_value_t = 30_000)]
    steps: usize,
}

#[derive(Args)]
struct RenderArgs {
    #[command(flatten)]
    tuning: Tuning,
    /// A policy file (zero actions without one).
    policy: Option<PathBuf>,
    /// File name prefix of the frames.
    #[arg(long, default_value = "walker-frame")]
    out: String,
    /// Render every K control steps.
    #[arg(long, default_value_t = 15)]
    every: usize,
    /// Control steps to run.
    #[arg(long, default_value_t = 300)]
    steps: usize,
    /// Episode seed.
    #[arg(long, default_value_t = 1_000_000)]
    seed: u64,
}

#[derive(Args)]
struct StudyArgs {
    #[command(flatten)]
    tuning: Tuning,
    /// Study the quadruped (its own settings) instead of the biped; of the biped's task and
    /// tuning flags only --batch and --segments are then used.
    #[arg(long, conflicts_with = "get_up")]
    quadruped: bool,
    /// Study getting up (its own settings, 2,000 iterations unless --iters) instead of the
    /// biped; as with --quadruped only --batch and --segments of the tuning flags are used.
    #[arg(long)]
    get_up: bool,
    /// Seeds per λ.
    #[arg(long, default_value_t = 5)]
    seeds: usize,
    /// Iterations per run (the fixed budget).
    #[arg(long)]
    iters: Option<usize>,
    /// Evaluate every K iterations.
    #[arg(long, default_value_t = 10)]
    eval_every: usize,
    /// λ values, comma-separated.
    #[arg(long, default_value = "0,0.9,0.96,0.99,1")]
    lambdas: String,
    /// Worker threads.
    #[arg(long, default_value_t = 2)]
    threads: usize,
    /// Folder for the CSV and SVG files.
    #[arg(long, default_value = "book/src/figures")]
    out: PathBuf,
    /// Folder for the Markdown summary.
    #[arg(long, default_value = "book/src/generated")]
    md: PathBuf,
    /// Redraw the figure and table from this study CSV instead of training (the CSV's λ values,
    /// seeds, iteration count and evaluation interval replace --lambdas, --seeds, --iters and
    /// --eval-every).
    #[arg(long)]
    from_csv: Option<PathBuf>,
    /// Run only shard K of N (0 ≤ K < N: every N-th run, starting at the K-th) and write its
    /// runs to `--out` as `walker-lambda-TASK.part-K-of-N.csv`, for a cluster's job array.
    #[arg(long, value_parser = shard, conflicts_with_all = ["from_csv", "merge"])]
    shard: Option<study::Shard>,
    /// Merge the N part CSVs that `--shard K/N` wrote to `--out` (with the same study flags)
    /// into the study's CSV, figure and table.
    #[arg(long, conflicts_with = "from_csv")]
    merge: Option<usize>,
}

fn shard(text: &str) -> Result<study::Shard, String> {
    study::Shard::parse(text)
}

/// Wall-clock and CPU seconds since a run started.
struct Clock {
    start: Instant,
    cpu0: f64,
}

impl Clock {
    fn start() -> Self {
        Clock {
            start: Instant::now(),
            cpu0: cpu_seconds(),
        }
    }

    fn wall(&self) -> f64 {
        self.start.elapsed().as_secs_f64()
    }

    fn cpu(&self) -> f64 {
        cpu_seconds() - self.cpu0
    }
}

/// The `--csv` log: [`TrainRow`]'s schema, one row per iteration.
struct CsvLog(std::fs::File);

impl CsvLog {
    fn create(path: &PathBuf) -> Result<CsvLog, String> {
        let mut f = std::fs::File::create(path).map_err(|e| format!("--csv {path:?}: {e}"))?;
        writeln!(f, "{}", TrainRow::header()).map_err(|e| e.to_string())?;
        Ok(CsvLog(f))
    }

    fn write(&mut self, row: &TrainRow) -> Result<(), String> {
        writeln!(self.0, "{}", row.csv()).map_err(|e| e.to_string())
    }
}

impl TrainArgs {
    fn within_budget(&self, trainer: &Trainer<WalkerEnv>, clock: &Clock) -> bool {
        trainer.iteration() < self.iters && clock.wall() < self.secs && clock.cpu() < self.cpu_secs
    }

    fn evaluates_at(&self, iteration: usize) -> bool {
        self.eval_every > 0 && iteration % self.eval_every == 0
    }
}

fn print_row(row: &TrainRow) {
    let (dist, falls) = row.eval_columns();
    println!(
        "it {:4} t {:6.1}s cpu {:6.1}s steps {:8} ret {:8.1} len {:6.1} kl {:.4} bt {} ent {:6.2} ev {:5.2} dist {dist:6.2} falls {falls}",
        row.iteration,
        row.wall_s,
        row.cpu_s,
        row.total_steps,
        row.mean_return,
        row.mean_length,
        row.kl,
        row.backtracks,
        row.entropy,
        row.vf_ev,
    );
}

fn train(a: &TrainArgs) -> Result<(), String> {
    let (env_cfg, cfg) = (a.tuning.env_config(), a.tuning.train_config());
    let mut log = a.csv.as_ref().map(CsvLog::create).transpose()?;
    let mut trainer = Trainer::new(WalkerEnv::new(env_cfg.clone()), cfg.clone(), a.seed);
    // The update's large forward passes use the threads too (the same bits for any count).
    gae_explained::rl::mlp::set_row_threads(a.threads);
    trainer.set_collectors(
        (1..a.threads.max(1))
            .map(|_| WalkerEnv::new(env_cfg.clone()))
            .collect(),
    );
    // The walk test, its episodes shared over the training's threads (the same evaluation).
    let course = CourseConfig::from(env_cfg.clone());
    let walk_test = |agent: &Agent| course.evaluate_threads(agent, EVAL_EPISODES, a.threads);
    let clock = Clock::start();
    let mut total_steps = 0;
    // One run, its iteration out of the budget (a run that walks stops early), on stderr when
    // it is a terminal. Without --iters the budget shown is the λ study's for the task, the
    // count by which a run is expected to have walked.
    let shown = a
        .iters
        .min(study::default_budget(Course::Biped(a.tuning.task)).max(1)) as u64;
    let shown = if a.iters < usize::MAX {
        a.iters as u64
    } else {
        shown
    };
    let progress = Progress::new("walker train", 1, shown);
    let line = progress.run(format!("seed {}", a.seed), shown);
    while a.within_budget(&trainer, &clock) {
        let r = trainer.iterate();
        line.iteration_done();
        total_steps = r.total_steps;
        let eval = a
            .evaluates_at(r.iteration)
            .then(|| walk_test(trainer.agent()));
        let walks = eval.as_ref().is_some_and(walked);
        if walks {
            progress.suspend(|| println!("target met at iteration {}", r.iteration));
        }
        let row = TrainRow::new(&r, clock.wall(), clock.cpu(), eval.as_ref());
        progress.suspend(|| {
            print_row(&row);
            if let Some(ev) = &eval {
                let g = &ev.gait;
                println!(
                    "     gait: landing foot ahead {:.2}, leading foot changes {:.2}, left foot in front {:.2}",
                    g.ahead_fraction, g.lead_change_fraction, g.front_share[0]
                );
            }
        });
        if let Some(log) = log.as_mut() {
            log.write(&row)?;
        }
        if walks && !a.no_stop {
            break;
        }
    }
    line.done();
    progress.finish();
    let (wall, cpu) = (clock.wall(), clock.cpu());
    let final_eval = walk_test(trainer.agent());
    report(&final_eval);
    println!(
        "seed {}: {} iterations, {total_steps} steps, {wall:.1} s wall, {cpu:.1} s CPU",
        a.seed,
        trainer.iteration()
    );
    if let Some(path) = &a.out {
        let how = format!(
            "native `walker train` (release build, {}), {} task, {}, seed {}: {wall:.0} s wall-clock, {cpu:.0} s CPU",
            threads_words(a.threads),
            a.tuning.task.name(),
            a.tuning.settings_words(),
            a.seed
        );
        let record = (a.seed, total_steps, wall, how, final_eval);
        save_policy(path, "--out", env_cfg.into(), cfg, &trainer, record)?;
    }
    Ok(())
}

/// CPU seconds this process has used (user + system), from /proc on Linux; NaN elsewhere.
/// The threads a run collected on, in words, for a policy file's record.
fn threads_words(threads: usize) -> String {
    match threads.max(1) {
        1 => "one thread".to_string(),
        n => format!("{n} threads collecting"),
    }
}

/// Writes `trainer`'s agent as a policy file at `path` (named `flag` in errors) with the
/// course's settings, the trainer's, and the `record` (seed, steps, wall-clock seconds, how in
/// words, the final evaluation).
fn save_policy<E: Env>(
    path: &PathBuf,
    flag: &str,
    env: CourseConfig,
    train: TrainConfig,
    trainer: &Trainer<E>,
    record: (u64, usize, f64, String, Evaluation),
) -> Result<(), String> {
    let (seed, total_steps, wall_seconds, how, evaluation) = record;
    let training = TrainingRecord {
        seed,
        iterations: trainer.iteration(),
        total_steps,
        wall_seconds,
        how,
        evaluation: Some(evaluation),
    };
    let file = PolicyFile::new(env, train, training, trainer.agent().clone());
    std::fs::write(path, file.to_json()).map_err(|e| format!("{flag} {path:?}: {e}"))?;
    println!("saved {}", path.display());
    Ok(())
}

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
        "mean distance {:.2} m, falls {}/{}",
        ev.mean_distance,
        ev.falls,
        ev.episodes.len()
    );
    let g = &ev.gait;
    println!(
        "gait: {} touchdowns, landing foot ahead {:.1} %, leading foot changes {:.1} % of {} front-foot touchdowns (pairs {}), left foot in front {:.1} %, right {:.1} %, touchdown order alternates {:.1} %, mean tilt {:.1}°, speed {:.2} m/s",
        g.touchdowns,
        100.0 * g.ahead_fraction,
        100.0 * g.lead_change_fraction,
        g.front_touchdowns,
        g.lead_pairs,
        100.0 * g.front_share[0],
        100.0 * g.front_share[1],
        100.0 * g.touchdown_alternation,
        g.mean_tilt_deg,
        g.speed
    );
    let why = walk_test::failures(ev);
    if why.is_empty() {
        println!("walk test: passes");
    } else {
        println!("walk test: fails ({})", why.join("; "));
    }
}

fn read_policy(path: &PathBuf) -> Result<PolicyFile, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    PolicyFile::from_json(&text).map_err(|e| format!("{}: {e}", path.display()))
}

fn eval(a: &EvalArgs) -> Result<(), String> {
    let file = read_policy(&a.policy)?;
    println!(
        "{}: {} task; {}",
        a.policy.display(),
        file.course().name(),
        file.training.how
    );
    let ev = file.env.evaluate(&file.agent, a.episodes);
    match file.env {
        // The biped's walk test has gait bounds to report; the other courses' tests do not.
        CourseConfig::Biped(_) => report(&ev),
        _ => course::report(&file.env, &ev),
    }
    if let Some(out) = &a.page_asset {
        let mut asset = file;
        asset.agent.value = None;
        std::fs::write(out, asset.to_json()).map_err(|e| format!("--page-asset {out:?}: {e}"))?;
        println!("wrote {} (no value network)", out.display());
    }
    Ok(())
}

fn bench(a: &BenchArgs) -> Result<(), String> {
    let cfg = a.tuning.env_config();
    let tc = a.tuning.train_config();
    // Process CPU time, not wall time: on a shared machine the wall clock measures the
    // neighbours too.
    let tp = throughput::throughput(&cfg, &tc, a.steps, cpu_seconds);
    println!(
        "{} task (per CPU second): env alone {:.0} control steps/s ({:.0} physics steps/s); with the policy and value function: {:.0} control steps/s",
        cfg.task.name(),
        tp.env_steps_per_s,
        tp.physics_steps_per_s,
        tp.policy_steps_per_s
    );
    let mut rng = gae_explained::rng::seeded(1);
    // One iteration's phases with the given trainer settings.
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
    let values = agent
        .value
        .as_ref()
        .ok_or("the walker trains with a value function")?
        .predict(&batch.obs, batch.n);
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
    if let Some(vf) = agent.value.as_mut() {
        value::fit(vf, &batch.obs, &targets, batch.n, &tc.value, &mut rng);
    }
    let t_vf = t.elapsed().as_secs_f64();
    println!(
        "one iteration of {} steps: collect {t_collect:.3} s ({:.0} steps/s with the policy), GAE {t_gae:.3} s, TRPO {t_trpo:.3} s, value fit {t_vf:.3} s",
        batch.n,
        batch.n as f64 / t_collect
    );
    bench_update_parts(&trainer, &batch, &adv, &targets, &tc, t_trpo, t_vf);
    Ok(())
}

/// The TRPO step and the value fit split into their parts, each part timed on its own with
/// the public pieces the two updates are made of; what is left of the whole is the line search
/// (trial steps, their forward passes and KLs) and the bookkeeping.
fn bench_update_parts(
    trainer: &Trainer<WalkerEnv>,
    batch: &rollout::Batch,
    adv: &[f64],
    targets: &[f64],
    tc: &TrainConfig,
    t_trpo: f64,
    t_vf: f64,
) {
    // The fastest of five runs of each part: a shared machine only ever adds time.
    let time = |f: &mut dyn FnMut()| {
        (0..5)
            .map(|_| {
                let t = Instant::now();
                f();
                t.elapsed().as_secs_f64()
            })
            .fold(f64::INFINITY, f64::min)
    };
    let agent = trainer.agent();
    let t_trpo = t_trpo.min(time(&mut || {
        let mut p = agent.policy.clone();
        trpo::trpo_step(
            &mut p,
            &trpo::PolicyBatch {
                obs: &batch.obs,
                actions: &batch.actions,
                advantages: adv,
                n: batch.n,
            },
            &tc.trpo,
        );
    }));
    let t_vf = t_vf.min(time(&mut || {
        if let Some(v) = agent.value.as_ref() {
            let mut v = v.clone();
            value::fit(
                &mut v,
                &batch.obs,
                targets,
                batch.n,
                &tc.value,
                &mut gae_explained::rng::seeded(1),
            );
        }
    }));
    let policy = &agent.policy;
    let pb = trpo::PolicyBatch {
        obs: &batch.obs,
        actions: &batch.actions,
        advantages: adv,
        n: batch.n,
    };
    // One forward pass serves the old policy's log-probabilities, the surrogate's gradient
    // and the Fisher products' subsample (`trpo_step`).
    let mut trace = None;
    let t_old = time(&mut || trace = Some(policy.trace(&batch.obs, batch.n)));
    let trace = trace.expect("traced just above");
    let logp = policy.log_prob_from_means(trace.output(), &batch.actions);
    let mut g = Vec::new();
    let t_grad = time(&mut || g = trpo::surrogate_and_grad_traced(policy, &pb, &logp, &trace).1);
    let mut sub = None;
    let stride = trpo::fvp_stride(tc.trpo.fvp_fraction);
    let t_sub = time(&mut || sub = Some(trace.every(stride)));
    let sub = sub.expect("taken just above");
    let m = sub.n;
    let fvps = tc.trpo.cg_iterations + 1; // CG's products and the step's sᵀFs
    let t_fvp = time(&mut || {
        for _ in 0..fvps {
            std::hint::black_box(trpo::fisher_vector_product(policy, &sub, &g, 0.1));
        }
    });
    let rest = t_trpo - t_old - t_grad - t_sub - t_fvp;
    println!("the updates' parts, each the fastest of 5 runs:");
    println!(
        "  TRPO {t_trpo:.3} s: the policy's forward pass (old log-probabilities) {t_old:.3} s, surrogate gradient {t_grad:.3} s, \
         the subsample's rows {t_sub:.3} s, {fvps} Fisher-vector products {t_fvp:.3} s ({:.1} ms each, {m} samples), \
         line search and the rest {rest:.3} s",
        1e3 * t_fvp / fvps as f64
    );
    let Some(vf) = agent.value.as_ref() else {
        return;
    };
    let mut trace = None;
    let t_fwd = time(&mut || trace = Some(vf.net.forward_trace(&batch.obs, batch.n)));
    let trace = trace.expect("traced just above");
    let mut vg = Vec::new();
    let t_vgrad = time(&mut || vg = value::squared_error_gradient(&vf.net, &trace, targets));
    let products = tc.value.cg_iterations + 1;
    let t_gn = time(&mut || {
        for _ in 0..products {
            std::hint::black_box(value::gauss_newton_product(&vf.net, &trace, &vg, 1e-3));
        }
    });
    println!(
        "  value fit {t_vf:.3} s: forward pass {t_fwd:.3} s, gradient {t_vgrad:.3} s, {products} Gauss-Newton products {t_gn:.3} s \
         ({:.1} ms each), trust-region steps and the rest {:.3} s",
        1e3 * t_gn / products as f64,
        t_vf - t_fwd - t_vgrad - t_gn
    );
}

fn render(a: &RenderArgs) -> Result<(), String> {
    let file = a.policy.as_ref().map(read_policy).transpose()?;
    let cfg = match &file {
        None => a.tuning.env_config(),
        Some(f) => f
            .walker()
            .cloned()
            .ok_or("render draws the biped; for the quadruped use `walker quadruped --frames`")?,
    };
    let mut env = WalkerEnv::new(cfg);
    let mut obs = env.reset(a.seed);
    for t in 0..=a.steps {
        if t % a.every.max(1) == 0 {
            let frame = Frame::of(&env);
            let path = format!("{}-{t:04}.png", a.out);
            // `wasm-pack test` builds every target for wasm32, where there is no PNG backend.
            #[cfg(not(target_arch = "wasm32"))]
            gae_explained::render::png_with(std::path::Path::new(&path), 600, 300, |area| {
                draw_frame(area, &frame, None, &Theme::default())
            })
            .map_err(|e| format!("{path}: {}", e.0))?;
            #[cfg(target_arch = "wasm32")]
            let _ = (frame, path);
        }
        let act = file
            .as_ref()
            .map_or_else(|| vec![0.0; ACT_DIM], |f| f.agent.act(&obs));
        let s = env.step(&act);
        if s.terminated || s.truncated {
            println!("episode ended at step {t}: fell {}", s.terminated);
            break;
        }
        obs = s.observation;
    }
    Ok(())
}

/// Trains every (λ, seed) run of `plan` on `threads` threads; the runs in (λ, seed) order and
/// the wall-clock seconds.
fn train_study(
    plan: &study::Plan,
    jobs: &[(f64, u64)],
    threads: usize,
) -> Result<(Vec<study::Run>, f64), String> {
    let start = Instant::now();
    let next = std::sync::atomic::AtomicUsize::new(0);
    let results = std::sync::Mutex::new(Vec::new());
    // On stderr, only when it is a terminal: runs done of all, each running run's iteration,
    // time left.
    let progress = Progress::new("walker λ study", jobs.len() as u64, plan.iterations as u64);
    std::thread::scope(|s| {
        for _ in 0..threads {
            s.spawn(|| {
                loop {
                    let j = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    let Some(&(lambda, seed)) = jobs.get(j) else {
                        break;
                    };
                    let line =
                        progress.run(format!("λ = {lambda}, seed {seed}"), plan.iterations as u64);
                    let run = study::run_observed(plan, lambda, seed, || line.iteration_done());
                    line.done();
                    progress.suspend(|| {
                        println!(
                            "λ {lambda}: seed {seed} done, walked at {} ({:.0} s elapsed)",
                            run.walked_at
                                .map_or("never".to_string(), |i| format!("iteration {i}")),
                            start.elapsed().as_secs_f64()
                        )
                    });
                    results.lock().expect("no thread panicked").push(run);
                }
            });
        }
    });
    progress.finish();
    let mut runs = results.into_inner().map_err(|e| e.to_string())?;
    study::sort_runs(&mut runs);
    Ok((runs, start.elapsed().as_secs_f64()))
}

fn lambda_study(a: &StudyArgs) -> Result<(), String> {
    let lambdas = a
        .lambdas
        .split(',')
        .map(|s| {
            s.trim()
                .parse::<f64>()
                .ok()
                .filter(|l| (0.0..=1.0).contains(l))
                .ok_or_else(|| format!("--lambdas: {s:?} is not a λ in [0, 1]"))
        })
        .collect::<Result<Vec<_>, _>>()?;
    // The quadruped and getting up have their own settings; of the biped's tuning flags only
    // the batch's layout (--batch, --segments) applies to them.
    let own = if a.quadruped {
        Some(Course::Quadruped)
    } else if a.get_up {
        Some(Course::GetUp)
    } else {
        None
    };
    let (env, train): (CourseConfig, _) = if let Some(course) = own {
        let mut train = course_train_config(course);
        if let Some(n) = a.tuning.batch {
            train.batch = BatchSize::Steps(n);
        }
        set(&mut train.segments, a.tuning.segments.map(|k| k.max(1)));
        (CourseConfig::for_course(course), train)
    } else {
        (a.tuning.env_config().into(), a.tuning.train_config())
    };
    let iters = a.iters.unwrap_or(study::default_budget(env.course()));
    let plan = study::Plan {
        env,
        train,
        lambdas,
        seeds: a.seeds.max(1),
        iterations: iters,
        eval_every: a.eval_every.max(1),
    };
    let name = format!("walker-lambda-{}", plan.env.course().name());
    std::fs::create_dir_all(&a.out).map_err(|e| format!("--out {:?}: {e}", a.out))?;
    std::fs::create_dir_all(&a.md).map_err(|e| format!("--md {:?}: {e}", a.md))?;
    if let Some(shard) = a.shard {
        let jobs = plan.shard_jobs(shard);
        let (runs, wall) = train_study(&plan, &jobs, a.threads.max(1))?;
        let path = a.out.join(shard.part_file(&name));
        std::fs::write(&path, study::csv(&runs)).map_err(|e| format!("{path:?}: {e}"))?;
        println!(
            "shard {}/{}: {} of the study's {} runs in {wall:.0} s; wrote {}",
            shard.index,
            shard.count,
            runs.len(),
            plan.jobs().len(),
            path.display()
        );
        return Ok(());
    }
    let (plan, runs, timing) = match &a.from_csv {
        Some(path) => {
            let text =
                std::fs::read_to_string(path).map_err(|e| format!("--from-csv {path:?}: {e}"))?;
            let runs = study::parse_csv(&text).map_err(|e| format!("--from-csv {path:?}: {e}"))?;
            if runs.is_empty() {
                return Err(format!("--from-csv {path:?}: the CSV holds no runs"));
            }
            let mut lambdas: Vec<f64> = Vec::new();
            for r in &runs {
                if !lambdas.contains(&r.lambda) {
                    lambdas.push(r.lambda);
                }
            }
            let iterations = runs.iter().map(|r| r.returns.len()).max().unwrap_or(0);
            let seeds = runs.iter().map(|r| r.seed).max().unwrap_or(0) as usize;
            let eval_every =
                study::eval_interval(&runs).map_err(|e| format!("--from-csv {path:?}: {e}"))?;
            (
                study::Plan {
                    lambdas,
                    iterations,
                    seeds,
                    eval_every,
                    ..plan
                },
                runs,
                None,
            )
        }
        None if a.merge.is_some() => {
            let count = a.merge.unwrap_or(1).max(1);
            let parts = (0..count)
                .map(|index| {
                    let path = a.out.join(study::Shard { index, count }.part_file(&name));
                    let text = std::fs::read_to_string(&path)
                        .map_err(|e| format!("--merge: part {index} of {count}: {path:?}: {e}"))?;
                    study::parse_csv(&text).map_err(|e| format!("--merge: {path:?}: {e}"))
                })
                .collect::<Result<Vec<_>, String>>()?;
            let runs = study::merge(&plan, parts).map_err(|e| format!("--merge: {e}"))?;
            std::fs::write(a.out.join(format!("{name}.csv")), study::csv(&runs))
                .map_err(|e| e.to_string())?;
            (plan, runs, None)
        }
        None => {
            let threads = a.threads.max(1);
            let (runs, wall) = train_study(&plan, &plan.jobs(), threads)?;
            std::fs::write(a.out.join(format!("{name}.csv")), study::csv(&runs))
                .map_err(|e| e.to_string())?;
            (plan, runs, Some((wall, threads)))
        }
    };
    #[cfg(not(target_arch = "wasm32"))]
    {
        let svg = gae_explained::render::svg_with(900, 620, |area| {
            gae_explained::charts::walker::study::draw(area, &plan, &runs, &Theme::default())
        })
        .map_err(|e| e.0)?;
        std::fs::write(a.out.join(format!("{name}.svg")), svg).map_err(|e| e.to_string())?;
    }
    let md = study::markdown(&plan, &runs, timing);
    std::fs::write(a.md.join(format!("{name}.md")), &md).map_err(|e| e.to_string())?;
    println!("{md}");
    Ok(())
}

fn main() {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Train(a) => train(a),
        Command::Eval(a) => eval(a),
        Command::Bench(a) => bench(a),
        Command::Render(a) => render(a),
        Command::LambdaStudy(a) => lambda_study(a),
        Command::Quadruped(a) => quadruped::run(a),
        Command::GetUp(a) => getup::run(a),
    };
    if let Err(e) = result {
        eprintln!("walker: {e}");
        std::process::exit(1);
    }
}
