//! "Bias–variance across λ" (ch. 5): measured bias², variance and MSE of GAE(γ, λ) over λ.

use super::bench_params::{CriticControls, critic_params, pm};
use super::k_step::log_range;
use crate::charts::DrawResult;
use crate::charts::Theme;
use crate::charts::{Frame, chart_on};
use crate::charts::{Swatch, legend_strip};
use crate::mdp::{Bench, BenchConfig, Estimator, EstimatorSet, Summary};
use crate::param_help;
use crate::widget::{ParamSpec, Readout, Widget, param_methods};
use plotters::coord::Shift;
use plotters::prelude::*;

/// Number of λ values on the grid 0, 0.05, …, 1.
pub const POINTS: usize = 21;
/// Continuations sampled for the measurements (redrawn only when the seed changes).
pub const SAMPLES: usize = 400;
/// The λ at which the readouts state the two closed forms (a point of the grid).
pub const FORMULA_LAMBDA: f64 = 0.95;
/// Readout label: the bias formula's value at [`FORMULA_LAMBDA`].
pub const BIAS_FORMULA: &str =
    "λ = 0.95 estimate's bias vs Q − V(s), Σ_k (1−λ)λ^(k−1) γ^k E[e(s_(t+k))]";
/// Readout label: the exact-critic variance formula's value at [`FORMULA_LAMBDA`].
pub const VARIANCE_FORMULA: &str = "λ = 0.95 variance if V exact, Σ_l (γλ)^(2l) E[Var δ_(t+l)]";

critic_params! { LambdaSweep;
    first {}
    middle {
        GAMMA = ParamSpec::slider("gamma", "γ (discount)", 0.8, 1.0, 0.005, 0.99),
            help param_help::GAMMA, get |w| w.bench.config().gamma,
            // Re-solves and re-scores, with no new paths.
            set |w, v| { w.bench.set_gamma(v); w.refresh() };
    }
}

/// The model: the bench, the controls, and the statistics at every λ of the grid.
#[derive(Clone, Debug)]
pub struct LambdaSweep {
    bench: Bench,
    critic: CriticControls,
    summaries: Vec<Summary>,
    exact_bias: Vec<f64>,
    /// The two closed forms at [`FORMULA_LAMBDA`]: (bias vs Q − V̂(s), exact-critic variance).
    formulas: (f64, f64),
}

impl Default for LambdaSweep {
    fn default() -> Self {
        let critic = CriticControls::default();
        let config = critic.config(BenchConfig {
            gamma: GAMMA.default,
            estimators: EstimatorSet {
                max_k: 1,
                lambdas: EstimatorSet::lambda_grid(POINTS),
            },
            ..BenchConfig::default()
        });
        let mut w = LambdaSweep {
            bench: Bench::chain(config),
            critic,
            summaries: Vec::new(),
            exact_bias: Vec::new(),
            formulas: (f64::NAN, f64::NAN),
        };
        w.bench.sample(SAMPLES);
        w.refresh();
        w
    }
}

impl LambdaSweep {
    /// The experiment behind the chart.
    pub fn bench(&self) -> &Bench {
        &self.bench
    }

    /// Measured statistics at each λ of the grid.
    pub fn summaries(&self) -> &[Summary] {
        &self.summaries
    }

    /// The λ of the grid with the smallest measured MSE.
    pub fn best_lambda(&self) -> f64 {
        let best = (0..POINTS)
            .min_by(|&i, &j| self.summaries[i].mse.total_cmp(&self.summaries[j].mse))
            .expect("the grid is not empty");
        self.bench.lambda(best)
    }

    fn refresh(&mut self) {
        self.summaries = (0..POINTS)
            .map(|j| self.bench.summary(Estimator::Gae(j)))
            .collect();
        self.exact_bias = (0..POINTS)
            .map(|j| self.bench.exact_bias(Estimator::Gae(j)))
            .collect();
        self.formulas = (
            self.bench.gae_bias_formula(FORMULA_LAMBDA),
            self.bench.gae_variance_formula(FORMULA_LAMBDA),
        );
    }

    /// The closed forms at [`FORMULA_LAMBDA`]: GAE's bias against Q − V̂(s) with the current
    /// critic, and its variance were the critic exact.
    pub fn formulas(&self) -> (f64, f64) {
        self.formulas
    }

    /// Applies a change of the critic controls to the bench (a new seed draws `SAMPLES`
    /// continuations), then recomputes the summaries.
    fn with_critic(&mut self, change: impl FnOnce(&mut CriticControls, &mut Bench, usize)) {
        change(&mut self.critic, &mut self.bench, SAMPLES);
        self.refresh();
    }
}

impl<DB: DrawingBackend> Widget<DB> for LambdaSweep {
    param_methods!();

    fn readouts(&self) -> Vec<Readout> {
        let at = |lambda: f64| {
            let j = ((lambda * (POINTS - 1) as f64).round() as usize).min(POINTS - 1);
            &self.summaries[j]
        };
        let best = self.best_lambda();
        let b = at(best);
        let f = at(FORMULA_LAMBDA);
        vec![
            Readout::new(
                BIAS_FORMULA,
                format!(
                    "{:.3} (measured {})",
                    self.formulas.0,
                    pm(f.bias, f.se_bias)
                ),
            ),
            Readout::new(
                VARIANCE_FORMULA,
                format!(
                    "{:.3} (measured {})",
                    self.formulas.1,
                    pm(f.variance, f.se_variance)
                ),
            ),
            Readout::new("best λ (lowest measured MSE)", format!("{best:.2}")),
            Readout::new("MSE at best λ", pm(b.mse, b.se_mse)),
            Readout::new("MSE at λ = 0 (TD)", pm(at(0.0).mse, at(0.0).se_mse)),
            Readout::new("MSE at λ = 1 (MC)", pm(at(1.0).mse, at(1.0).se_mse)),
            Readout::new("samples", self.bench.samples()),
            Readout::new(
                "target Q^(π,γ)(s,a) − V(s)",
                format!("{:.3}", self.bench.target()),
            ),
        ]
    }

    fn caption(&self) -> String {
        format!(
            "GAE(γ, λ) at {}: bias², variance and MSE at {POINTS} values of λ, measured on the same {} sampled continuations, seed {}.",
            self.critic.setting(&self.bench),
            self.bench.samples(),
            self.critic.seed
        )
    }

    fn aspect(&self) -> f64 {
        0.65
    }

    fn draw(&self, area: &DrawingArea<DB, Shift>, t: &Theme) -> DrawResult {
        area.fill(&t.paper)?;
        let (bias_c, var_c, mse_c, best_c) = (t.palette[1], t.palette[0], t.ink, t.palette[2]);
        let plot = legend_strip(
            area,
            &[
                ("bias²", Swatch::Line(bias_c)),
                ("exact bias²", Swatch::Dashed(bias_c)),
                ("noise level s²/n", Swatch::Line(t.muted)),
                ("variance", Swatch::Line(var_c)),
                ("MSE", Swatch::Line(mse_c)),
                ("best λ", Swatch::Dashed(best_c)),
            ],
            t,
        )?;
        let lambdas = &self.bench.config().estimators.lambdas;
        let series = |f: &dyn Fn(usize) -> f64| -> Vec<(f64, f64)> {
            (0..POINTS).map(|j| (lambdas[j], f(j))).collect()
        };
        let bias_sq = series(&|j| self.summaries[j].bias_sq());
        let variance = series(&|j| self.summaries[j].variance);
        let mse = series(&|j| self.summaries[j].mse);
        let exact_sq = series(&|j| self.exact_bias[j] * self.exact_bias[j]);
        // A measured bias² below about s²/n cannot be told from zero with n samples.
        let noise = series(&|j| self.summaries[j].variance / self.summaries[j].n as f64);
        let all = [&bias_sq, &variance, &mse, &exact_sq, &noise];
        let (floor, top) = log_range(all.iter().flat_map(|s| s.iter().map(|p| &p.1)));
        let mut chart = chart_on(
            &plot,
            Frame::new(10.0, 38.0, 52.0),
            t,
            -0.02f64..1.02f64,
            (floor..top).log_scale(),
        )?;
        t.axes(&mut chart, ("λ", "bias², variance, MSE"), (6, 6))
            .x_label_formatter(&|x| format!("{x:.1}"))
            .y_label_formatter(&|y| format!("{y}"))
            .draw()?;
        let clip = |s: &[(f64, f64)]| -> Vec<(f64, f64)> {
            s.iter().map(|(x, y)| (*x, y.max(floor))).collect()
        };
        let (w, r) = (t.px(2.0), t.px(3.0));
        for (s, c) in [(&bias_sq, bias_c), (&variance, var_c), (&mse, mse_c)] {
            let pts = clip(s);
            chart.draw_series(LineSeries::new(pts.clone(), c.stroke_width(w)))?;
            chart.draw_series(pts.into_iter().map(|p| Circle::new(p, r, c.filled())))?;
        }
        chart.draw_series(LineSeries::new(
            clip(&noise),
            t.muted.stroke_width(t.px(1.5)),
        ))?;
        chart.draw_series(t.dashed(clip(&exact_sq), bias_c, 1.5))?;
        let best = self.best_lambda();
        chart.draw_series(t.marker(best, (floor, top), best_c))?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::widget_svg;
    use plotters::prelude::SVGBackend;

    fn set(w: &mut LambdaSweep, key: &str, v: f64) {
        Widget::<SVGBackend>::set(w, key, v);
    }

    #[test]
    fn renders_with_labels_at_both_widths() {
        let w = LambdaSweep::default();
        for width in [360, 720] {
            let svg = widget_svg(&w, width).expect("draws");
            for text in ["λ", "bias², variance, MSE", "exact bias²", "MSE", "best λ"] {
                assert!(svg.contains(text), "{width}px: SVG lacks {text:?}");
            }
        }
    }

    #[test]
    fn the_formula_readouts_are_the_closed_forms_and_the_samples_agree() {
        use crate::mdp::gae_moments::{gae_bias_formula, gae_moments, gae_variance_formula};
        let mut w = LambdaSweep::default();
        let at = |w: &LambdaSweep, label: &str| -> String {
            Widget::<SVGBackend>::readouts(w)
                .into_iter()
                .find(|r| r.label == label)
                .expect(label)
                .value
        };
        for error in [1.5, 0.0] {
            set(&mut w, "error", error);
            let b = w.bench();
            let c = b.config();
            let pair = (c.state, c.action);
            let bias = gae_bias_formula(
                b.mdp(),
                b.policy(),
                b.exact(),
                b.critic(),
                0.95,
                pair,
                c.max_steps,
            );
            let var = gae_variance_formula(b.mdp(), b.policy(), b.exact(), 0.95, pair, c.max_steps);
            assert_eq!(w.formulas(), (bias, var));
            assert!(at(&w, BIAS_FORMULA).starts_with(&format!("{bias:.3} (measured")));
            assert!(at(&w, VARIANCE_FORMULA).starts_with(&format!("{var:.3} (measured")));
            // The exact recursion over the paths' moments gives the same bias to 1e-9.
            let m = gae_moments(
                b.mdp(),
                b.policy(),
                b.critic(),
                (c.gamma, 0.95),
                pair,
                c.max_steps,
            );
            assert!((m.mean - b.target() - bias).abs() < 1e-9);
            let j = 19; // λ = 0.95 on the 21-point grid
            assert!((b.lambda(j) - 0.95).abs() < 1e-12);
            let s = w.summaries()[j];
            assert!(
                (s.bias - bias).abs() < 4.0 * s.se_bias,
                "{} vs {bias}",
                s.bias
            );
            if error == 0.0 {
                assert!((m.variance - var).abs() < 1e-9 * var);
                assert!(
                    (s.variance - var).abs() < 4.0 * s.se_variance,
                    "{} vs {var}",
                    s.variance
                );
            }
        }
    }

    #[test]
    fn a_better_critic_moves_the_best_lambda_down() {
        let mut w = LambdaSweep::default();
        let mut best = Vec::new();
        for error in [0.0, 1.0, 4.0] {
            set(&mut w, "error", error);
            best.push(w.best_lambda());
        }
        assert!(
            best[0] < best[1] && best[1] < best[2],
            "best λ by critic error: {best:?}"
        );
        assert!(best[0] <= 0.3 && best[2] >= 0.7, "{best:?}");
        assert_eq!(
            w.bench().samples(),
            SAMPLES,
            "the slider re-scores, never resamples"
        );
    }

    #[test]
    fn exact_critic_leaves_every_lambda_unbiased_and_readouts_react() {
        let mut w = LambdaSweep::default();
        let before = Widget::<SVGBackend>::readouts(&w);
        set(&mut w, "error", 0.0);
        for (j, s) in w.summaries().iter().enumerate() {
            assert!(
                s.bias.abs() < 4.0 * s.se_bias,
                "λ index {j}: {} ± {}",
                s.bias,
                s.se_bias
            );
        }
        assert_ne!(Widget::<SVGBackend>::readouts(&w), before);
        set(&mut w, "gamma", 0.9);
        assert_eq!(w.bench().config().gamma, 0.9);
        assert!(Widget::<SVGBackend>::caption(&w).contains("γ = 0.9"));
    }
}
