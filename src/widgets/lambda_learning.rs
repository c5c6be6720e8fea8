//! "λ and learning": the paper's cart-pole experiment, trained live, a slice of an iteration per tick.
//!
//! Each curve is a set of independent TRPO runs (linear policy, 20-unit value network, 20
//! trajectories per batch, as in the paper) that differ only in λ, or that use the paper's
//! time-dependent baseline instead of a value function. Runs advance round-robin so all curves
//! grow together while the page stays responsive.

use crate::charts::DrawResult;
use crate::charts::Theme;
use crate::charts::{Frame, chart_on};
use crate::envs::cartpole::CartPole;
use crate::param_help;
use crate::rl::agent::{Baseline, TrainConfig, Trainer};
use crate::widget::{Action, ParamSpec, Readout, Widget, param_methods, params};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::cell::Cell;

// Anything but the iteration count changes what the runs are: they start again.
params! { LambdaLearning;
    SEEDS = ParamSpec::integer("seeds", "runs per curve", 1.0, 8.0, 3.0),
        help param_help::SEEDS, get |w| w.seeds as f64,
        set |w, v| { w.seeds = v as usize; w.reset() };
    ITERATIONS = ParamSpec::integer("iterations", "iterations", 2.0, 50.0, 20.0),
        help param_help::ITERATIONS, get |w| w.iterations as f64,
        set LambdaLearning::set_iterations;
    GAMMA = ParamSpec::slider("gamma", "γ", 0.9, 1.0, 0.005, 0.99),
        help "Discount γ the cart-pole trainer uses for its returns and advantages.",
        get |w| w.gamma, set |w, v| { w.gamma = v; w.reset() };
    SEED = ParamSpec::integer("seed", "first seed", 0.0, 9999.0, 1.0),
        help "Seed of the first run of each curve; the other runs take the seeds after it.",
        get |w| w.seed as f64, set |w, v| { w.seed = v as u64; w.reset() };
}

pub(crate) const ACTIONS: &[Action] = &[
    Action {
        id: "run",
        label: "Train",
    },
    Action {
        id: "reset",
        label: "Reset",
    },
];

/// The curves: λ values from the paper's sweep, and `None` for "no value function".
pub const CURVES: &[Option<f64>] = &[
    Some(0.0),
    Some(0.84),
    Some(0.96),
    Some(0.99),
    Some(1.0),
    None,
];

fn label(c: Option<f64>) -> String {
    c.map_or("no value function".into(), |l| format!("λ = {l}"))
}

/// One training run and the mean return after each of its iterations.
struct Run {
    curve: usize,
    trainer: Trainer<CartPole>,
    returns: Vec<f64>,
}

/// The model: the runs of every curve, trained a step at a time.
pub struct LambdaLearning {
    seeds: usize,
    iterations: usize,
    gamma: f64,
    seed: u64,
    runs: Vec<Run>,
    running: bool,
    /// An iteration finished since the chart was last drawn: only then does a frame of
    /// training change the picture (most frames hold slices of an iteration still under way).
    unseen: Cell<bool>,
}

impl Default for LambdaLearning {
    fn default() -> Self {
        LambdaLearning {
            seeds: SEEDS.default as usize,
            iterations: ITERATIONS.default as usize,
            gamma: GAMMA.default,
            seed: SEED.default as u64,
            runs: Vec::new(),
            running: false,
            unseen: Cell::new(false),
        }
    }
}

/// Mean and standard error of `xs`.
fn mean_se(xs: &[f64]) -> (f64, f64) {
    let n = xs.len() as f64;
    let m = xs.iter().sum::<f64>() / n;
    if xs.len() < 2 {
        return (m, 0.0);
    }
    let var = xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0);
    (m, (var / n).sqrt())
}

impl LambdaLearning {
    /// Fresh runs for every curve and seed (seeds `seed`, `seed + 1`, …; the same seeds on every
    /// curve, so curves differ only by λ).
    pub fn start(&mut self) {
        self.runs.clear();
        for (curve, c) in CURVES.iter().enumerate() {
            for k in 0..self.seeds {
                let config = TrainConfig {
                    gamma: self.gamma,
                    lambda: c.unwrap_or(1.0),
                    baseline: if c.is_some() {
                        Baseline::ValueFunction
                    } else {
                        Baseline::TimeDependent
                    },
                    ..TrainConfig::default()
                };
                let trainer = Trainer::new(CartPole::default(), config, self.seed + k as u64);
                self.runs.push(Run {
                    curve,
                    trainer,
                    returns: Vec::new(),
                });
            }
        }
        self.running = true;
    }

    /// More iterations extend the current runs; fewer just stop them earlier.
    fn set_iterations(&mut self, iterations: f64) {
        self.iterations = iterations as usize;
        self.running = self.runs.iter().any(|r| r.returns.len() < self.iterations);
    }

    /// Stops and forgets every run.
    pub fn reset(&mut self) {
        self.runs.clear();
        self.running = false;
    }

    /// Advances the run that is furthest behind by one slice of an iteration (a share of its
    /// episodes, or one pass of its update over the batch: [`Trainer::advance`]), so that a
    /// frame of the page's pump holds a few slices instead of one whole iteration of up to
    /// 20,000 steps; false when all are done. A run that began an iteration finishes it first.
    pub fn advance(&mut self) -> bool {
        let target = self.iterations;
        let Some(run) = self
            .runs
            .iter_mut()
            .filter(|r| r.returns.len() < target)
            .min_by_key(|r| (!r.trainer.mid_iteration(), r.returns.len()))
        else {
            self.running = false;
            return false;
        };
        let Some(report) = run.trainer.advance() else {
            return true;
        };
        run.returns.push(report.mean_return);
        self.unseen.set(true);
        let more = self.runs.iter().any(|r| r.returns.len() < target);
        self.running = more;
        more
    }

    /// For each curve, per iteration, the mean and standard error over its runs (only the
    /// iterations every run of the curve has reached).
    pub fn curves(&self) -> Vec<Vec<(f64, f64)>> {
        (0..CURVES.len())
            .map(|c| {
                let runs: Vec<&Run> = self.runs.iter().filter(|r| r.curve == c).collect();
                let done = runs.iter().map(|r| r.returns.len()).min().unwrap_or(0);
                (0..done)
                    .map(|i| mean_se(&runs.iter().map(|r| r.returns[i]).collect::<Vec<_>>()))
                    .collect()
            })
            .collect()
    }

    fn iterations_done(&self) -> usize {
        self.runs.iter().map(|r| r.returns.len()).sum()
    }
}

impl<DB: DrawingBackend> Widget<DB> for LambdaLearning {
    fn actions(&self) -> &'static [Action] {
        ACTIONS
    }

    fn act(&mut self, id: &str) {
        match id {
            "run" => self.start(),
            "reset" => self.reset(),
            _ => {}
        }
    }

    fn tick(&mut self) -> bool {
        self.advance()
    }

    fn pending(&self) -> bool {
        self.running
    }

    fn draws_progress(&self) -> bool {
        self.unseen.get()
    }

    param_methods!();

    fn readouts(&self) -> Vec<Readout> {
        let total = CURVES.len() * self.seeds * self.iterations;
        let mut out = vec![Readout::new(
            "iterations trained",
            format!("{} of {total}", self.iterations_done()),
        )];
        for (c, pts) in self.curves().iter().enumerate() {
            let value = pts.last().map_or("—".into(), |(m, se)| {
                format!("{m:.0} ± {se:.0} (it. {})", pts.len())
            });
            out.push(Readout::new(format!("return, {}", label(CURVES[c])), value));
        }
        out
    }

    fn caption(&self) -> String {
        format!(
            "Cart-pole, trained live with TRPO: linear policy, 20-unit value net, 20 trajectories per batch, γ = {}, {} runs per curve (seeds {}…{}); mean ± standard error. Press Train.",
            self.gamma,
            self.seeds,
            self.seed,
            self.seed + self.seeds as u64 - 1
        )
    }

    fn aspect(&self) -> f64 {
        0.55
    }

    fn draw(&self, area: &DrawingArea<DB, Shift>, t: &Theme) -> DrawResult {
        self.unseen.set(false);
        area.fill(&t.paper)?;
        let curves = self.curves();
        let top = curves
            .iter()
            .flatten()
            .map(|(m, se)| m + se)
            .fold(100.0f64, f64::max)
            * 1.05;
        let mut chart = chart_on(
            area,
            Frame::new(10.0, 38.0, 52.0),
            t,
            1f64..self.iterations.max(2) as f64,
            0f64..top,
        )?;
        t.axes(
            &mut chart,
            ("iteration", "mean episode return (max 1000)"),
            (8, 6),
        )
        .x_label_formatter(&|x| format!("{x:.0}"))
        .y_label_formatter(&|y| format!("{y:.0}"))
        .draw()?;
        for (c, pts) in curves.iter().enumerate() {
            let colour = if CURVES[c].is_none() {
                t.ink
            } else {
                t.colour(c)
            };
            let band: Vec<(f64, f64)> = pts
                .iter()
                .enumerate()
                .map(|(i, (m, se))| ((i + 1) as f64, m + se))
                .chain(
                    pts.iter()
                        .enumerate()
                        .rev()
                        .map(|(i, (m, se))| ((i + 1) as f64, m - se)),
                )
                .collect();
            if pts.len() > 1 {
                chart.draw_series(std::iter::once(Polygon::new(
                    band,
                    colour.mix(0.15).filled(),
                )))?;
            }
            chart
                .draw_series(LineSeries::new(
                    pts.iter()
                        .enumerate()
                        .map(|(i, (m, _))| ((i + 1) as f64, *m)),
                    colour.stroke_width(t.px(2.0)),
                ))?
                .label(label(CURVES[c]))
                .legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 14, y)], colour.stroke_width(2))
                });
        }
        crate::charts::legend_box(&mut chart, SeriesLabelPosition::UpperLeft, t)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use plotters::prelude::SVGBackend;

    fn small() -> LambdaLearning {
        LambdaLearning {
            seeds: 1,
            iterations: 3,
            ..LambdaLearning::default()
        }
    }

    #[test]
    fn ticks_train_every_run_round_robin_then_stop() {
        let mut w = small();
        Widget::<SVGBackend>::act(&mut w, "run");
        let mut ticks = 0;
        while Widget::<SVGBackend>::pending(&w) {
            Widget::<SVGBackend>::tick(&mut w);
            ticks += 1;
            // Round robin: no run is ever more than one iteration ahead of another.
            let lens: Vec<usize> = w.runs.iter().map(|r| r.returns.len()).collect();
            assert!(
                lens.iter().max().unwrap() - lens.iter().min().unwrap() <= 1,
                "{lens:?}"
            );
        }
        // Each iteration takes several ticks (its collection, V, the policy step, the fit's
        // CG iterations and trials), so no tick holds a whole iteration.
        assert!(ticks > 4 * CURVES.len() * 3, "{ticks} ticks");
        let curves = w.curves();
        assert!(curves.iter().all(|c| c.len() == 3));
        assert!(
            curves
                .iter()
                .flatten()
                .all(|(m, se)| m.is_finite() && *se == 0.0)
        );
    }

    /// The pump redraws after a frame of training only when an iteration finished in it.
    #[test]
    fn only_a_finished_iteration_asks_for_a_redraw() {
        let mut w = small();
        Widget::<SVGBackend>::act(&mut w, "run");
        let done = |w: &LambdaLearning| w.runs.iter().map(|r| r.returns.len()).sum::<usize>();
        let (mut quiet, mut fresh) = (0, 0);
        while Widget::<SVGBackend>::pending(&w) {
            let before = done(&w);
            Widget::<SVGBackend>::tick(&mut w);
            let progress = Widget::<SVGBackend>::draws_progress(&w);
            assert_eq!(progress, done(&w) > before);
            if progress {
                fresh += 1;
                crate::render::widget_svg(&w, 400).expect("draws");
                assert!(!Widget::<SVGBackend>::draws_progress(&w));
            } else {
                quiet += 1;
            }
        }
        assert_eq!(fresh, CURVES.len() * 3);
        assert!(quiet > fresh, "{quiet} ticks without a finished iteration");
    }

    #[test]
    fn curves_match_the_trainer_run_directly() {
        let mut w = small();
        w.start();
        while w.advance() {}
        let config = TrainConfig {
            lambda: 0.96,
            ..TrainConfig::default()
        };
        let mut direct = Trainer::new(CartPole::default(), config, 1);
        let expect: Vec<f64> = (0..3).map(|_| direct.iterate().mean_return).collect();
        let got: Vec<f64> = w.curves()[2].iter().map(|p| p.0).collect();
        assert_eq!(got, expect, "the λ = 0.96 curve is that trainer's returns");
    }

    #[test]
    fn mean_and_standard_error() {
        let (m, se) = mean_se(&[1.0, 2.0, 3.0, 4.0]);
        assert_eq!(m, 2.5);
        assert!((se - (5.0f64 / 3.0 / 4.0).sqrt()).abs() < 1e-12);
    }

    #[test]
    fn renders_with_labelled_axes_and_legend() {
        let mut w = small();
        w.start();
        for _ in 0..12 {
            w.advance();
        }
        let svg = crate::render::widget_svg(&w, 720).expect("draws");
        for text in [
            "iteration",
            "mean episode return",
            "λ = 0.96",
            "no value function",
        ] {
            assert!(svg.contains(text), "SVG lacks {text:?}");
        }
    }
}
