//! The λ study on locomotion: the same seeds trained with several λ at a fixed iteration
//! budget, recording each run's learning curve, its evaluation distance, and when it first
//! walked; then the CSV and the Markdown summary the book shows (its figure is
//! [`crate::charts::walker::study`]).
//!
//! Runs are independent, so the CLI spreads them over threads; each run is a pure function of
//! (settings, λ, seed). For the same reason a study can be cut into shards ([`Shard`]) that
//! run on different machines (a cluster's job array, one process each), each writing its runs
//! as a part CSV, and [`merge`] puts the parts back together: the merged CSV is byte for byte the
//! one a single process writes.

use super::course::{Course, CourseConfig};
use crate::rl::agent::{TrainConfig, Trainer};
use crate::rl::experiment::{CurveStats, summarize};
use crate::walker::Task;
use crate::walker::walk_test::EVAL_EPISODES;

/// The λ pair the page's race starts with. Run natively the way the page trains (segmented
/// batches), seed 1 walks at iteration 290 with 0.96 and not by 400 with 1 (book chapter 8; the
/// one-stream study does not separate the two, which the chapter says).
pub const RACE_LAMBDAS: [f64; 2] = [0.96, 1.0];

/// The iteration budget the study uses for `task` unless told otherwise.
pub fn default_budget(course: Course) -> usize {
    match course {
        Course::Biped(Task::Torque) => 400,
        Course::Biped(Task::PdTarget) => 150,
        Course::Quadruped => 100,
        Course::GetUp => 2_000,
    }
}

/// What the study runs.
#[derive(Clone, Debug)]
pub struct Plan {
    /// The course (body and task) and its settings.
    pub env: CourseConfig,
    /// Trainer settings; λ is overridden per run.
    pub train: TrainConfig,
    /// The λ values compared.
    pub lambdas: Vec<f64>,
    /// Seeds per λ (seeds 1…n, the same for every λ).
    pub seeds: usize,
    /// Iterations per run.
    pub iterations: usize,
    /// Evaluate every this many iterations.
    pub eval_every: usize,
}

impl Plan {
    /// Every (λ, seed) pair to run.
    pub fn jobs(&self) -> Vec<(f64, u64)> {
        self.lambdas
            .iter()
            .flat_map(|&l| (1..=self.seeds as u64).map(move |s| (l, s)))
            .collect()
    }

    /// The (λ, seed) pairs that `shard` runs.
    pub fn shard_jobs(&self, shard: Shard) -> Vec<(f64, u64)> {
        self.jobs()
            .into_iter()
            .enumerate()
            .filter(|(i, _)| i % shard.count == shard.index)
            .map(|(_, j)| j)
            .collect()
    }
}

/// One share of a study's runs: shard `index` of `count` (0-based, as cluster job arrays number
/// their tasks) takes the jobs whose position in [`Plan::jobs`] is `index` modulo `count`, so
/// every λ and every seed is spread over the shards.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// This shard's number, `0 ≤ index < count`.
    pub index: usize,
    /// How many shards the study is cut into.
    pub count: usize,
}

impl Shard {
    /// Reads `K/N` (0 ≤ K < N); anything else is refused with the reason.
    pub fn parse(text: &str) -> Result<Shard, String> {
        let bad = || format!("{text:?} is not a shard K/N with 0 ≤ K < N (e.g. 0/4)");
        let (k, n) = text.trim().split_once('/').ok_or_else(bad)?;
        let index: usize = k.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }

    /// The file name of this shard's part of study `name`: `{name}.part-K-of-N.csv`.
    pub fn part_file(&self, name: &str) -> String {
        format!("{name}.part-{}-of-{}.csv", self.index, self.count)
    }
}

/// Puts runs in the order the study's CSV lists them: by λ, then by seed.
pub fn sort_runs(runs: &mut [Run]) {
    runs.sort_by(|x, y| {
        (x.lambda, x.seed)
            .partial_cmp(&(y.lambda, y.seed))
            .expect("λ and seeds are finite")
    });
}

/// The runs of every part, checked against `plan` (each of its jobs exactly once, each run of
/// its full length) and in the CSV's order.
pub fn merge(plan: &Plan, parts: Vec<Vec<Run>>) -> Result<Vec<Run>, String> {
    let mut runs: Vec<Run> = parts.into_iter().flatten().collect();
    for (lambda, seed) in plan.jobs() {
        let n = runs
            .iter()
            .filter(|r| r.lambda == lambda && r.seed == seed)
            .count();
        if n != 1 {
            return Err(format!(
                "the parts hold {n} runs of λ = {lambda}, seed {seed}, instead of one"
            ));
        }
    }
    if runs.len() != plan.jobs().len() {
        return Err(format!(
            "the parts hold {} runs; the study has {} (λ or seeds outside the study?)",
            runs.len(),
            plan.jobs().len()
        ));
    }
    if let Some(r) = runs.iter().find(|r| r.returns.len() != plan.iterations) {
        return Err(format!(
            "λ = {}, seed {} has {} iterations; the study runs {}",
            r.lambda,
            r.seed,
            r.returns.len(),
            plan.iterations
        ));
    }
    sort_runs(&mut runs);
    Ok(runs)
}

/// One run's record.
#[derive(Clone, Debug, PartialEq)]
pub struct Run {
    /// λ of this run.
    pub lambda: f64,
    /// Trainer seed.
    pub seed: u64,
    /// Mean batch return per iteration.
    pub returns: Vec<f64>,
    /// (iteration, mean evaluation distance m, falls) at every evaluation.
    pub evals: Vec<(usize, f64, usize)>,
    /// First evaluated iteration at which the policy walked.
    pub walked_at: Option<usize>,
}

/// Trains one run of `plan` with `lambda` and `seed`.
pub fn run(plan: &Plan, lambda: f64, seed: u64) -> Run {
    run_observed(plan, lambda, seed, || {})
}

/// As [`run`], calling `iteration_done` after each training iteration (for a progress display).
pub fn run_observed(plan: &Plan, lambda: f64, seed: u64, mut iteration_done: impl FnMut()) -> Run {
    let mut train = plan.train.clone();
    train.lambda = lambda;
    let mut trainer = Trainer::new(plan.env.env(), train, seed);
    let mut r = Run {
        lambda,
        seed,
        returns: Vec::with_capacity(plan.iterations),
        evals: Vec::new(),
        walked_at: None,
    };
    for i in 1..=plan.iterations {
        r.returns.push(trainer.iterate().mean_return);
        if i % plan.eval_every == 0 {
            let ev = plan.env.evaluate(trainer.agent(), EVAL_EPISODES);
            if r.walked_at.is_none() && plan.env.walked(&ev) {
                r.walked_at = Some(i);
            }
            r.evals.push((i, ev.mean_distance, ev.falls));
        }
        iteration_done();
    }
    r
}

/// One row per run and iteration:
/// `lambda,seed,iteration,mean_return,eval_distance,eval_falls,first_walk` (the evaluation
/// columns empty where no evaluation ran; `first_walk` 1 at the evaluation where the run first
/// passed the walk test, which needs the gait measures the CSV does not keep).
pub fn csv(runs: &[Run]) -> String {
    let mut s =
        String::from("lambda,seed,iteration,mean_return,eval_distance,eval_falls,first_walk\n");
    for r in runs {
        for (i, ret) in r.returns.iter().enumerate() {
            let it = i + 1;
            let ev = r.evals.iter().find(|e| e.0 == it);
            let (d, f) = ev.map_or((String::new(), String::new()), |e| {
                (format!("{}", e.1), format!("{}", e.2))
            });
            let first = if r.walked_at == Some(it) { "1" } else { "" };
            s.push_str(&format!(
                "{},{},{it},{ret},{d},{f},{first}\n",
                r.lambda, r.seed
            ));
        }
    }
    s
}

/// The runs of a CSV written by [`csv`], so the figure and table can be redrawn from the shipped
/// data without training again. Each run's first walk is the first evaluation that meets the
/// target, as [`run`] decides it.
pub fn parse_csv(text: &str) -> Result<Vec<Run>, String> {
    let mut lines = text.lines().enumerate();
    match lines.next() {
        Some((_, h))
            if h.trim()
                == "lambda,seed,iteration,mean_return,eval_distance,eval_falls,first_walk" => {}
        Some((_, h))
            if h.trim() == "lambda,seed,iteration,mean_return,eval_distance,eval_falls" =>
        {
            return Err(
                "a λ-study CSV from before the walk test required a walk (no first_walk \
                 column): run the study again"
                    .into(),
            );
        }
        _ => return Err("not a λ-study CSV (its header line differs)".into()),
    }
    let mut runs: Vec<Run> = Vec::new();
    for (n, line) in lines.filter(|(_, l)| !l.trim().is_empty()) {
        let bad = |what: &str| format!("line {}: {what}", n + 1);
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != 7 {
            return Err(bad("expected 7 fields"));
        }
        let lambda: f64 = f[0].parse().map_err(|_| bad("λ is not a number"))?;
        let seed: u64 = f[1].parse().map_err(|_| bad("seed is not an integer"))?;
        let it: usize = f[2]
            .parse()
            .map_err(|_| bad("iteration is not an integer"))?;
        let ret: f64 = f[3].parse().map_err(|_| bad("return is not a number"))?;
        let same = runs
            .last()
            .is_some_and(|r| r.lambda == lambda && r.seed == seed);
        if !same {
            runs.push(Run {
                lambda,
                seed,
                returns: Vec::new(),
                evals: Vec::new(),
                walked_at: None,
            });
        }
        let r = runs.last_mut().expect("pushed above");
        if it != r.returns.len() + 1 {
            return Err(bad("iterations of a run must count up from 1"));
        }
        r.returns.push(ret);
        if !f[4].is_empty() {
            let d: f64 = f[4].parse().map_err(|_| bad("distance is not a number"))?;
            let falls: usize = f[5].parse().map_err(|_| bad("falls is not an integer"))?;
            // The walk test read the gait measures, which the CSV does not keep: it records
            // where the run first passed.
            if r.walked_at.is_none() && f[6].trim() == "1" {
                r.walked_at = Some(it);
            }
            r.evals.push((it, d, falls));
        }
    }
    Ok(runs)
}

/// The evaluation interval the runs were recorded with: the first evaluated iteration of each
/// run, which [`run`] makes `eval_every`. Refused if the runs disagree or none was evaluated,
/// since the table quotes the interval in its "regenerate with" command.
pub fn eval_interval(runs: &[Run]) -> Result<usize, String> {
    let mut found = None;
    for r in runs {
        let Some(&(first, ..)) = r.evals.first() else {
            continue;
        };
        match found {
            None => found = Some(first),
            Some(k) if k != first => {
                return Err(format!(
                    "runs were evaluated every {k} and every {first} iterations"
                ));
            }
            _ => {}
        }
    }
    found.ok_or_else(|| "no run in the CSV was ever evaluated".into())
}

/// The runs with `lambda`, in their order.
pub fn runs_of(runs: &[Run], lambda: f64) -> Vec<&Run> {
    runs.iter().filter(|r| r.lambda == lambda).collect()
}

/// Mean ± standard error of the batch return, per iteration, over the runs with `lambda`.
pub fn return_stats(runs: &[Run], lambda: f64) -> CurveStats {
    let curves: Vec<Vec<f64>> = runs_of(runs, lambda)
        .iter()
        .map(|r| {
            r.returns
                .iter()
                .map(|v| if v.is_finite() { *v } else { 0.0 })
                .collect()
        })
        .collect();
    summarize(&curves)
}

/// Mean ± standard error of the evaluation distance at each evaluation, over the runs with
/// `lambda`; with the iterations evaluated.
pub fn distance_stats(runs: &[Run], lambda: f64) -> (Vec<usize>, CurveStats) {
    let rs = runs_of(runs, lambda);
    let its: Vec<usize> = rs
        .first()
        .map_or(Vec::new(), |r| r.evals.iter().map(|e| e.0).collect());
    let curves: Vec<Vec<f64>> = rs
        .iter()
        .map(|r| r.evals.iter().map(|e| e.1).collect())
        .collect();
    (its, summarize(&curves))
}

fn fmt_mean_se(xs: &[f64]) -> String {
    fmt_mean_se_digits(xs, 1)
}

/// Mean ± standard error over `xs`, with `digits` decimals.
fn fmt_mean_se_digits(xs: &[f64], digits: usize) -> String {
    let k = xs.len() as f64;
    let m = xs.iter().sum::<f64>() / k;
    let se = if xs.len() > 1 {
        (xs.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (k - 1.0) / k).sqrt()
    } else {
        0.0
    };
    format!("{m:.digits$} ± {se:.digits$}")
}

/// The Markdown summary: one table row per λ.
/// `timing` is the training's wall-clock seconds and thread count, or `None` when the table was
/// redrawn from a CSV.
pub fn markdown(plan: &Plan, runs: &[Run], timing: Option<(f64, usize)>) -> String {
    let words = plan.env.course().words();
    let (passed, measure) = (words.passed, words.measure);
    let mut s = format!(
        "| λ | seeds that {passed} | iteration first {passed}, per seed | final mean return | final {measure} (m) |\n|---|---|---|---|---|\n",
    );
    for &l in &plan.lambdas {
        let rs = runs_of(runs, l);
        let walked = rs.iter().filter(|r| r.walked_at.is_some()).count();
        let when: Vec<String> = rs
            .iter()
            .map(|r| r.walked_at.map_or("–".into(), |w| w.to_string()))
            .collect();
        let last_ret: Vec<f64> = rs
            .iter()
            .filter_map(|r| r.returns.last().copied())
            .collect();
        let last_d: Vec<f64> = rs
            .iter()
            .filter_map(|r| r.evals.last().map(|e| e.1))
            .collect();
        s.push_str(&format!(
            "| {l} | {walked} of {} | {} | {} | {} |\n",
            rs.len(),
            when.join(", "),
            fmt_mean_se(&last_ret),
            fmt_mean_se_digits(&last_d, words.digits)
        ));
    }
    // The batch flags the run needs beyond its course's defaults.
    let defaults = crate::locomotion::course_train_config(plan.env.course());
    let mut batch_flags = String::new();
    if plan.train.batch != defaults.batch {
        if let crate::rl::rollout::BatchSize::Steps(n) = plan.train.batch {
            batch_flags.push_str(&format!(" --batch {n}"));
        }
    }
    if plan.train.segments != defaults.segments {
        batch_flags.push_str(&format!(" --segments {}", plan.train.segments));
    }
    s.push_str(&format!(
        "\n{} task, {} iterations of {} steps per run, seeds 1–{}, γ {}, evaluation every {} iterations; \
         mean ± standard error over seeds. Regenerate with \
         `walker lambda-study {}{batch_flags} --iters {} --eval-every {}`{}.\n",
        plan.env.course().name(),
        plan.iterations,
        match plan.train.batch {
            crate::rl::rollout::BatchSize::Steps(n) => n,
            crate::rl::rollout::BatchSize::Trajectories(n) => n,
        },
        plan.seeds,
        plan.train.gamma,
        plan.eval_every,
        match plan.env.course() {
            Course::Quadruped => "--quadruped".to_string(),
            Course::GetUp => "--get-up".to_string(),
            c => format!("--task {}", c.name()),
        },
        plan.iterations,
        plan.eval_every,
        timing.map_or(String::new(), |(wall_s, threads)| format!(
            " ({wall_s:.0} s wall-clock on {threads} threads)"
        ))
    ));
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::walker::WalkerConfig;

    fn sample() -> Vec<Run> {
        vec![
            Run {
                lambda: 0.96,
                seed: 1,
                returns: vec![1.5, 2.25, -0.125, 7.0],
                evals: vec![(2, 11.0, 1), (4, 12.5, 0)],
                walked_at: Some(4),
            },
            Run {
                lambda: 0.96,
                seed: 2,
                returns: vec![0.1, 0.2, 0.3, 0.4],
                evals: vec![(2, 3.0, 0), (4, 9.99, 0)],
                walked_at: None,
            },
            Run {
                lambda: 1.0,
                seed: 1,
                returns: vec![f64::MIN_POSITIVE, 1e300, 3.0, 4.0],
                evals: vec![(2, 10.0, 0), (4, 10.0, 0)],
                walked_at: Some(2),
            },
        ]
    }

    /// A study small enough to train in a test: 2 λ × 2 seeds, 2 iterations of 200 steps, 0.4 s
    /// episodes, evaluated every iteration.
    fn tiny_plan() -> Plan {
        let env = WalkerConfig {
            time_limit: 0.4,
            ..WalkerConfig::default()
        };
        let mut train = crate::locomotion::default_train_config();
        train.policy_hidden = vec![4];
        train.value_hidden = vec![4];
        train.batch = crate::rl::rollout::BatchSize::Steps(200);
        Plan {
            env: env.into(),
            train,
            lambdas: vec![0.9, 0.0],
            seeds: 2,
            iterations: 2,
            eval_every: 1,
        }
    }

    #[test]
    fn a_study_cut_into_shards_merges_to_the_same_bytes() {
        let plan = tiny_plan();
        let mut whole: Vec<Run> = plan.jobs().iter().map(|&(l, s)| run(&plan, l, s)).collect();
        sort_runs(&mut whole);
        let want = csv(&whole);
        for count in [1, 3, 5] {
            // Each shard's runs as its part CSV, read back. Three shards train their own jobs
            // from scratch; the other cuts reuse the whole study's runs (each run is a pure
            // function of its λ and seed, which the three trained shards check).
            let parts: Vec<Vec<Run>> = (0..count)
                .map(|index| {
                    let jobs = plan.shard_jobs(Shard { index, count });
                    let runs: Vec<Run> = jobs
                        .iter()
                        .map(|&(l, s)| match count {
                            3 => run(&plan, l, s),
                            _ => whole
                                .iter()
                                .find(|r| (r.lambda, r.seed) == (l, s))
                                .expect("a job of the study")
                                .clone(),
                        })
                        .collect();
                    parse_csv(&csv(&runs)).expect("a part reads back")
                })
                .collect();
            let jobs: usize = parts.iter().map(Vec::len).sum();
            assert_eq!(jobs, 4, "{count} shards cover every job once");
            let merged = merge(&plan, parts.clone()).expect("the parts merge");
            assert_eq!(csv(&merged), want, "{count} shards");
            // A missing part, or one given twice, is refused.
            let mut missing = parts.clone();
            missing.remove(0);
            assert!(
                merge(&plan, missing)
                    .unwrap_err()
                    .contains("instead of one")
            );
            let mut twice = parts.clone();
            twice.push(parts[0].clone());
            assert!(merge(&plan, twice).unwrap_err().contains("instead of one"));
        }
    }

    #[test]
    fn a_shard_is_k_of_n_and_anything_else_is_refused() {
        assert_eq!(Shard::parse("3/8"), Ok(Shard { index: 3, count: 8 }));
        assert_eq!(Shard::parse(" 0 / 1 "), Ok(Shard { index: 0, count: 1 }));
        for bad in ["8/8", "1/0", "-1/4", "2", "a/b", "1/2/3", ""] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
        let s = Shard { index: 2, count: 5 };
        assert_eq!(
            s.part_file("walker-lambda-torque"),
            "walker-lambda-torque.part-2-of-5.csv"
        );
    }

    #[test]
    fn the_csv_reads_back_into_the_same_runs() {
        let runs = sample();
        assert_eq!(parse_csv(&csv(&runs)).expect("parses"), runs);
    }

    #[test]
    fn a_run_first_walks_where_its_csv_says_and_an_old_csv_is_refused() {
        // The walk test needs the gait, which the CSV does not keep: `first_walk` carries it.
        let text = csv(&sample());
        assert!(text.contains("\n0.96,1,4,7,12.5,0,1\n"), "{text}");
        let walked: Vec<_> = parse_csv(&text)
            .expect("parses")
            .iter()
            .map(|r| r.walked_at)
            .collect();
        assert_eq!(walked, vec![Some(4), None, Some(2)]);
        let old = "lambda,seed,iteration,mean_return,eval_distance,eval_falls\n0.9,1,1,2.0,10,0\n";
        assert!(parse_csv(old).unwrap_err().contains("run the study again"));
    }

    #[test]
    fn the_evaluation_interval_comes_from_the_runs() {
        assert_eq!(eval_interval(&sample()), Ok(2));
        let mut odd = sample();
        odd[1].evals = vec![(3, 1.0, 0)];
        assert!(
            eval_interval(&odd)
                .unwrap_err()
                .contains("every 2 and every 3")
        );
        for r in &mut odd {
            r.evals.clear();
        }
        assert!(eval_interval(&odd).is_err());
    }

    #[test]
    fn a_malformed_csv_is_refused_with_the_line() {
        assert!(parse_csv("a,b\n").unwrap_err().contains("header"));
        let head = "lambda,seed,iteration,mean_return,eval_distance,eval_falls,first_walk\n";
        let e = parse_csv(&format!("{head}0.9,1,1,2.0,,,\n0.9,1,3,2.0,,,\n")).unwrap_err();
        assert!(e.starts_with("line 3"), "{e}");
        let e = parse_csv(&format!("{head}0.9,x,1,2.0,,,\n")).unwrap_err();
        assert!(e.contains("seed"), "{e}");
    }

    #[test]
    fn the_table_has_a_row_per_lambda_and_says_how_it_was_made() {
        let plan = Plan {
            env: WalkerConfig::default().into(),
            train: TrainConfig::default(),
            lambdas: vec![0.96, 1.0],
            seeds: 2,
            iterations: 4,
            eval_every: 2,
        };
        let md = markdown(&plan, &sample(), Some((12.0, 2)));
        assert!(md.contains("| 0.96 | 1 of 2 | 4, – |"), "{md}");
        assert!(md.contains("| 1 | 1 of 1 | 2 |"), "{md}");
        assert!(md.contains("(12 s wall-clock on 2 threads)"), "{md}");
        assert!(!markdown(&plan, &sample(), None).contains("wall-clock"));
    }

    /// The quadruped's study runs through the same code: its runs are its own trainer's (the
    /// same bits as training it directly), judged by its walk test, and its table names it and
    /// how to regenerate it.
    #[test]
    fn a_quadruped_study_trains_the_quadruped() {
        use crate::quadruped::env::QuadrupedConfig;
        let env = QuadrupedConfig {
            time_limit: 0.4,
            ..QuadrupedConfig::default()
        };
        let mut train = crate::locomotion::course_train_config(Course::Quadruped);
        train.policy_hidden = vec![4];
        train.value_hidden = vec![4];
        train.batch = crate::rl::rollout::BatchSize::Steps(200);
        let plan = Plan {
            env: env.clone().into(),
            train: train.clone(),
            lambdas: vec![0.9],
            seeds: 1,
            iterations: 2,
            eval_every: 1,
        };
        let r = run(&plan, 0.9, 1);
        train.lambda = 0.9;
        let mut direct = Trainer::new(crate::quadruped::env::QuadrupedEnv::new(env), train, 1);
        let want: Vec<f64> = (0..2).map(|_| direct.iterate().mean_return).collect();
        assert_eq!(r.returns, want);
        // 0.4 s episodes cannot cover 10 m: evaluated, and not walked.
        assert_eq!(r.evals.len(), 2);
        assert_eq!(r.walked_at, None);
        let md = markdown(&plan, &[r], None);
        assert!(
            md.contains("quadruped task")
                && md.contains("`walker lambda-study --quadruped --batch 200 --iters 2"),
            "{md}"
        );
        assert_eq!(default_budget(Course::Quadruped), 100);
    }

    /// Getting up's study too: its runs are its own trainer's, judged by its test, and its
    /// table and regenerate line speak of standing up and the head, not walking and distance.
    #[test]
    fn a_get_up_study_trains_getting_up_and_says_so() {
        use crate::getup::GetUpConfig;
        let env = GetUpConfig {
            time_limit: 0.5,
            ..GetUpConfig::default()
        };
        let mut train = crate::locomotion::course_train_config(Course::GetUp);
        train.policy_hidden = vec![4];
        train.value_hidden = vec![4];
        train.batch = crate::rl::rollout::BatchSize::Steps(150);
        let plan = Plan {
            env: env.clone().into(),
            train: train.clone(),
            lambdas: vec![0.96],
            seeds: 1,
            iterations: 2,
            eval_every: 1,
        };
        let r = run(&plan, 0.96, 1);
        train.lambda = 0.96;
        let mut direct = Trainer::new(crate::getup::GetUpEnv::new(env), train, 1);
        let want: Vec<f64> = (0..2).map(|_| direct.iterate().mean_return).collect();
        assert_eq!(r.returns, want);
        // Lying down after 0.5 s: evaluated (the head's height recorded), and not stood up.
        assert_eq!(r.evals.len(), 2);
        assert!(
            r.evals.iter().all(|e| e.1 > 0.0 && e.1 < 1.0),
            "{:?}",
            r.evals
        );
        assert_eq!(r.walked_at, None);
        let md = markdown(&plan, &[r], None);
        assert!(
            md.contains("| λ | seeds that stood up | iteration first stood up, per seed |")
                && md.contains("final head height, lowest of the last 2 s (m)")
                && md.contains("`walker lambda-study --get-up --batch 150 --iters 2"),
            "{md}"
        );
        assert_eq!(default_budget(Course::GetUp), 2_000);
    }
}
