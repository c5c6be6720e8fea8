//! "λ learning curves" (chapter 8): cart-pole trained live for a few values of λ (and the
//! no-value-function baseline), a few seeds each, drawn as mean learning curves.
//!
//! Training is incremental: the "step" action runs one iteration of every run, so the page can
//! animate; "run" resets and trains to the end in one call.

use crate::charts::Theme;
use crate::charts::theme::{GRID, INK, PALETTE};
use crate::envs::cartpole::CartPole;
use crate::rl::agent::{Baseline, TrainConfig, Trainer};
use crate::rl::experiment;
use crate::rl::rollout::BatchSize;
use crate::widget::{Action, DrawResult, ParamSpec, Readout, Widget};
use plotters::coord::Shift;
use plotters::prelude::*;

/// The curves shown: λ values, then the time-dependent baseline (`None`).
pub const VARIANTS: [Option<f64>; 5] = [Some(0.0), Some(0.84), Some(0.96), Some(1.0), None];

const PARAMS: &[ParamSpec] = &[
    ParamSpec::integer("iterations", "iterations", 2.0, 50.0, 15.0),
    ParamSpec::integer("seeds", "seeds per curve", 1.0, 8.0, 3.0),
    ParamSpec::integer("episodes", "episodes per batch", 2.0, 20.0, 10.0),
    ParamSpec::integer("max_steps", "episode cap (steps)", 50.0, 1000.0, 200.0),
    ParamSpec::slider("gamma", "γ", 0.9, 1.0, 0.01, 0.99),
];

const ACTIONS: &[Action] = &[
    Action {
        id: "step",
        label: "Train one iteration",
    },
    Action {
        id: "run",
        label: "Run",
    },
    Action {
        id: "reset",
        label: "Reset",
    },
];

/// The model: one trainer per (variant, seed) and the returns each has produced so far.
pub struct LambdaLearning {
    /// Iterations a full run trains for.
    pub iterations: usize,
    /// Seeds averaged per curve.
    pub seeds: usize,
    /// Episodes per batch.
    pub episodes: usize,
    /// Episode length cap, steps (the return's maximum).
    pub max_steps: usize,
    /// Discount γ.
    pub gamma: f64,
    trainers: Vec<Trainer<CartPole>>,
    /// returns[variant][seed][iteration]: mean return of each iteration's batch.
    returns: Vec<Vec<Vec<f64>>>,
}

impl Default for LambdaLearning {
    fn default() -> Self {
        let mut m = LambdaLearning {
            iterations: PARAMS[0].default as usize,
            seeds: PARAMS[1].default as usize,
            episodes: PARAMS[2].default as usize,
            max_steps: PARAMS[3].default as usize,
            gamma: PARAMS[4].default,
            trainers: Vec::new(),
            returns: Vec::new(),
        };
        m.reset();
        m
    }
}

/// Legend text of a variant.
pub fn label(v: Option<f64>) -> String {
    v.map_or("no value function".into(), |l| format!("λ = {l}"))
}

impl LambdaLearning {
    /// Discards all training and starts fresh trainers (seeds 1 … `seeds`, shared by all curves).
    pub fn reset(&mut self) {
        self.trainers.clear();
        for v in VARIANTS {
            for s in 0..self.seeds {
                let cfg = TrainConfig {
                    gamma: self.gamma,
                    lambda: v.unwrap_or(1.0),
                    baseline: if v.is_some() {
                        Baseline::ValueFunction
                    } else {
                        Baseline::TimeDependent
                    },
                    batch: BatchSize::Trajectories(self.episodes),
                    ..TrainConfig::default()
                };
                self.trainers.push(Trainer::new(
                    CartPole::new(self.max_steps),
                    cfg,
                    1 + s as u64,
                ));
            }
        }
        self.returns = vec![vec![Vec::new(); self.seeds]; VARIANTS.len()];
    }

    /// Iterations done so far.
    pub fn done(&self) -> usize {
        self.returns
            .first()
            .and_then(|r| r.first())
            .map_or(0, Vec::len)
    }

    /// Runs one iteration of every trainer, unless all iterations are done.
    pub fn step(&mut self) {
        if self.done() >= self.iterations {
            return;
        }
        for (k, t) in self.trainers.iter_mut().enumerate() {
            let r = t.iterate();
            self.returns[k / self.seeds][k % self.seeds].push(r.mean_return);
        }
    }

    /// Mean and standard error across seeds of each variant's curve so far.
    pub fn curves(&self) -> Vec<experiment::CurveStats> {
        self.returns
            .iter()
            .map(|runs| experiment::summarize(runs))
            .collect()
    }
}

impl<DB: DrawingBackend> Widget<DB> for LambdaLearning {
    fn params(&self) -> &'static [ParamSpec] {
        PARAMS
    }

    fn get(&self, key: &str) -> f64 {
        match key {
            "iterations" => self.iterations as f64,
            "seeds" => self.seeds as f64,
            "episodes" => self.episodes as f64,
            "max_steps" => self.max_steps as f64,
            "gamma" => self.gamma,
            _ => f64::NAN,
        }
    }

    fn set(&mut self, key: &str, value: f64) {
        match key {
            "iterations" => self.iterations = value as usize,
            "seeds" => self.seeds = value as usize,
            "episodes" => self.episodes = value as usize,
            "max_steps" => self.max_steps = value as usize,
            "gamma" => self.gamma = value,
            _ => return,
        }
        if key != "iterations" {
            self.reset(); // everything but the run length changes the experiment itself
        }
    }

    fn actions(&self) -> &'static [Action] {
        ACTIONS
    }

    fn act(&mut self, id: &str) {
        match id {
            "step" => self.step(),
            "run" => {
                self.reset();
                while self.done() < self.iterations {
                    self.step();
                }
            }
            "reset" => self.reset(),
            _ => {}
        }
    }

    fn readouts(&self) -> Vec<Readout> {
        let mut out = vec![Readout::new(
            "iterations trained",
            format!("{} of {}", self.done(), self.iterations),
        )];
        for (v, c) in VARIANTS.iter().zip(self.curves()) {
            let value = c.mean.last().map_or("–".to_string(), |m| {
                format!(
                    "{m:.0} (mean of all: {:.0})",
                    c.mean.iter().sum::<f64>() / c.mean.len() as f64
                )
            });
            out.push(Readout::new(format!("{}: latest return", label(*v)), value));
        }
        out
    }

    fn caption(&self) -> String {
        format!(
            "Cart-pole trained in the page: mean return (= steps balanced, at most {}) per iteration of {} episodes, averaged over {} seeds; γ = {:.2}; iterations done: {} of {}.",
            self.max_steps,
            self.episodes,
            self.seeds,
            self.gamma,
            self.done(),
            self.iterations
        )
    }

    fn aspect(&self) -> f64 {
        0.55
    }

    fn draw(&self, area: &DrawingArea<DB, Shift>, t: &Theme) -> DrawResult {
        area.fill(&WHITE)?;
        let mut chart = ChartBuilder::on(area)
            .margin(t.px(12.0))
            .x_label_area_size(t.px(40.0))
            .y_label_area_size(t.px(56.0))
            .build_cartesian_2d(
                1f64..self.iterations.max(2) as f64,
                0f64..self.max_steps as f64 * 1.05,
            )?;
        chart
            .configure_mesh()
            .light_line_style(GRID)
            .bold_line_style(GRID)
            .axis_style(INK)
            .x_desc("iteration")
            .y_desc("mean return (steps balanced)")
            .label_style(t.tick())
            .axis_desc_style(t.label())
            .draw()?;
        for (i, (v, c)) in VARIANTS.iter().zip(self.curves()).enumerate() {
            let color = if v.is_none() {
                INK
            } else {
                PALETTE[i % PALETTE.len()]
            };
            let style = ShapeStyle::from(color).stroke_width(t.px(2.0));
            let pts: Vec<(f64, f64)> = c
                .mean
                .iter()
                .enumerate()
                .map(|(k, m)| ((k + 1) as f64, *m))
                .collect();
            let mut band: Vec<(f64, f64)> = pts
                .iter()
                .zip(&c.stderr)
                .map(|((x, m), e)| (*x, m + e))
                .collect();
            band.extend(
                pts.iter()
                    .zip(&c.stderr)
                    .rev()
                    .map(|((x, m), e)| (*x, m - e)),
            );
            if band.len() > 2 {
                chart.draw_series(std::iter::once(Polygon::new(
                    band,
                    color.mix(0.12).filled(),
                )))?;
            }
            chart
                .draw_series(LineSeries::new(pts, style))?
                .label(label(*v))
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 14, y)], style));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.85))
            .border_style(GRID)
            .label_font(t.legend())
            .draw()?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tiny() -> LambdaLearning {
        let mut m = LambdaLearning {
            seeds: 1,
            episodes: 3,
            max_steps: 60,
            iterations: 2,
            ..LambdaLearning::default()
        };
        m.reset();
        m
    }

    #[test]
    fn step_adds_one_point_per_curve_and_stops_at_the_end() {
        let mut m = tiny();
        assert_eq!(m.done(), 0);
        m.step();
        assert_eq!(m.done(), 1);
        assert!(
            m.curves()
                .iter()
                .all(|c| c.mean.len() == 1 && c.mean[0] > 0.0 && c.mean[0] <= 60.0)
        );
        m.step();
        m.step();
        assert_eq!(m.done(), 2);
    }

    #[test]
    fn run_is_reproducible() {
        let mut a = tiny();
        let mut b = tiny();
        <LambdaLearning as Widget<SVGBackend>>::act(&mut a, "run");
        <LambdaLearning as Widget<SVGBackend>>::act(&mut b, "run");
        assert_eq!(a.curves(), b.curves());
        assert_eq!(a.done(), 2);
    }

    #[test]
    fn chart_names_its_axes_and_curves() {
        let mut m = tiny();
        m.step();
        let svg = crate::render::widget_svg(&m, 640).expect("draws");
        for text in [
            "iteration",
            "mean return (steps balanced)",
            "λ = 0.96",
            "no value function",
        ] {
            assert!(svg.contains(text), "SVG lacks {text:?}");
        }
    }
}
