//! "k-step estimators" (ch. 4): which rewards Â^(k) uses, and its measured bias² and variance.

use super::bench_params::{CriticControls, bias_text, critic_params, pm};
use crate::charts::DrawResult;
use crate::charts::Theme;
use crate::charts::{Frame, chart_on};
use crate::charts::{Swatch, legend_strip};
use crate::mdp::{Bench, BenchConfig, Estimator, EstimatorSet, Summary};
use crate::param_help;
use crate::pg::estimator_gradient_bias;
use crate::widget::{ParamSpec, Readout, Widget, param_methods};
use plotters::coord::Shift;
use plotters::prelude::*;

/// The largest finite k on the slider; the position after it is k = ∞ (Monte Carlo).
pub const MAX_K: usize = 20;
/// Continuations sampled for the measurements (redrawn only when the seed changes).
pub const SAMPLES: usize = 500;

critic_params! { KStep;
    first {
        K = ParamSpec::slider("k", "k (last position: ∞)", 1.0, (MAX_K + 1) as f64, 1.0, 3.0),
            help param_help::K, get |w| w.k as f64,
            // Only the marker and the readouts move.
            set |w, v| w.k = v as usize;
    }
    middle {}
}

/// Where slider position `pos` sits on the k axis: ∞ one step beyond MAX_K + 1, so a gap
/// sets it apart from the finite k.
fn x_of(pos: usize) -> f64 {
    if pos > MAX_K {
        (MAX_K + 2) as f64
    } else {
        pos as f64
    }
}

/// The model: the bench, the controls, and the summary of every k (index k−1; ∞ last).
#[derive(Clone, Debug)]
pub struct KStep {
    bench: Bench,
    k: usize,
    critic: CriticControls,
    summaries: Vec<Summary>,
    exact_bias: Vec<f64>,
    /// ‖E[ĝ] − g^γ‖ / ‖g^γ‖ per slider position (index position − 1; ∞ last), exact.
    grad_bias: Vec<f64>,
}

impl Default for KStep {
    fn default() -> Self {
        let critic = CriticControls::default();
        let config = critic.config(BenchConfig {
            estimators: EstimatorSet {
                max_k: MAX_K,
                lambdas: Vec::new(),
            },
            ..BenchConfig::default()
        });
        let mut w = KStep {
            bench: Bench::chain(config),
            k: K.default as usize,
            critic,
            summaries: Vec::new(),
            exact_bias: Vec::new(),
            grad_bias: Vec::new(),
        };
        w.bench.sample(SAMPLES);
        w.refresh();
        w
    }
}

impl KStep {
    /// The experiment behind the chart.
    pub fn bench(&self) -> &Bench {
        &self.bench
    }

    /// The estimator at slider position `pos` (1 … MAX_K, then ∞).
    pub fn estimator(pos: usize) -> Estimator {
        if pos > MAX_K {
            Estimator::MonteCarlo
        } else {
            Estimator::KStep(pos)
        }
    }

    /// Measured statistics per slider position 1 … MAX_K + 1 (index position − 1).
    pub fn summaries(&self) -> &[Summary] {
        &self.summaries
    }

    /// Whether the slider is at ∞.
    pub fn is_infinite(&self) -> bool {
        self.k > MAX_K
    }

    fn refresh(&mut self) {
        let positions = 1..=MAX_K + 1;
        self.summaries = positions
            .clone()
            .map(|p| self.bench.summary(Self::estimator(p)))
            .collect();
        self.exact_bias = positions
            .map(|p| self.bench.exact_bias(Self::estimator(p)))
            .collect();
        let b = &self.bench;
        self.grad_bias =
            match estimator_gradient_bias(b.mdp(), b.policy(), b.config().gamma, b.critic(), MAX_K)
            {
                Ok(e) => (1..=MAX_K)
                    .map(|k| e.relative_k_step(k))
                    .chain([e.relative_monte_carlo()])
                    .collect(),
                Err(_) => vec![f64::NAN; MAX_K + 1],
            };
    }

    /// ‖E[ĝ] − g^γ‖ / ‖g^γ‖ at slider position `pos` (1 … MAX_K, then ∞), a fraction.
    pub fn gradient_bias(&self, pos: usize) -> f64 {
        self.grad_bias[pos.clamp(1, MAX_K + 1) - 1]
    }

    /// Applies a change of the critic controls to the bench (a new seed draws `SAMPLES`
    /// continuations), then recomputes the summaries.
    fn with_critic(&mut self, change: impl FnOnce(&mut CriticControls, &mut Bench, usize)) {
        change(&mut self.critic, &mut self.bench, SAMPLES);
        self.refresh();
    }

    fn k_label(&self) -> String {
        if self.is_infinite() {
            "∞".to_string()
        } else {
            self.k.to_string()
        }
    }

    fn draw_timeline<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        t: &Theme,
    ) -> DrawResult {
        let (reward_c, boot_c, base_c) = (t.palette[2], t.palette[4], t.muted);
        let mut entries = vec![("reward r_(t+l)", Swatch::Block(reward_c))];
        if !self.is_infinite() {
            entries.push(("V(s_(t+k))", Swatch::Block(boot_c)));
        }
        entries.push(("−V(s_t)", Swatch::Block(base_c)));
        let plot = legend_strip(area, &entries, t)?;
        let shown = if self.is_infinite() {
            MAX_K + 1
        } else {
            (self.k + 1).max(8)
        };
        let gamma = self.bench.config().gamma;
        let mut chart = chart_on(
            &plot,
            Frame::new(8.0, 34.0, 44.0),
            t,
            -0.5f64..(shown as f64 - 0.5),
            -1.15f64..1.15f64,
        )?;
        t.axes(&mut chart, ("step t + l (l)", "weight"), (shown.min(11), 3))
            .disable_x_mesh()
            .x_label_formatter(&|x| format!("{}", x.round() as i64))
            .draw()?;
        let half = 0.38;
        let bar = |l: usize, h: f64, c: RGBColor| {
            Rectangle::new([(l as f64 - half, 0.0), (l as f64 + half, h)], c.filled())
        };
        let real = if self.is_infinite() { shown } else { self.k };
        chart.draw_series((0..real).map(|l| bar(l, libm::pow(gamma, l as f64), reward_c)))?;
        if !self.is_infinite() {
            chart.draw_series([bar(self.k, libm::pow(gamma, self.k as f64), boot_c)])?;
        }
        chart.draw_series([bar(0, -1.0, base_c)])?;
        Ok(())
    }

    fn draw_measurements<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        t: &Theme,
    ) -> DrawResult {
        let (bias_c, var_c, mark_c) = (t.palette[1], t.palette[0], t.palette[3]);
        let plot = legend_strip(
            area,
            &[
                ("bias²", Swatch::Line(bias_c)),
                ("exact bias²", Swatch::Dashed(bias_c)),
                ("noise level s²/n", Swatch::Line(t.muted)),
                ("variance", Swatch::Line(var_c)),
                ("current k", Swatch::Dashed(mark_c)),
            ],
            t,
        )?;
        let finite = 1..=MAX_K;
        let bias_sq: Vec<f64> = self.summaries.iter().map(Summary::bias_sq).collect();
        let variance: Vec<f64> = self.summaries.iter().map(|s| s.variance).collect();
        let exact_sq: Vec<f64> = self.exact_bias.iter().map(|b| b * b).collect();
        // A measured bias² below about s²/n cannot be told from zero with n samples.
        let noise: Vec<f64> = self
            .summaries
            .iter()
            .map(|s| s.variance / s.n as f64)
            .collect();
        let (floor, top) = log_range(
            bias_sq
                .iter()
                .chain(&variance)
                .chain(&exact_sq[..MAX_K])
                .chain(&noise),
        );
        let mut chart = chart_on(
            &plot,
            Frame::new(8.0, 34.0, 52.0),
            t,
            0.5f64..(x_of(MAX_K + 1) + 0.5),
            (floor..top).log_scale(),
        )?;
        t.axes(
            &mut chart,
            ("k (steps of real reward)", "bias², variance"),
            (11, 6),
        )
        .x_label_formatter(&|x| {
            let p = x.round() as usize;
            if p > MAX_K + 1 {
                "∞".to_string()
            } else if p > MAX_K {
                String::new()
            } else {
                p.to_string()
            }
        })
        .y_label_formatter(&|y| format!("{y}"))
        .draw()?;
        let at = |ys: &[f64], p: usize| (x_of(p), ys[p - 1].max(floor));
        let w = t.px(2.0);
        let r = t.px(3.0);
        for (ys, c) in [(&bias_sq, bias_c), (&variance, var_c)] {
            // The finite k joined by a line; ∞ stands apart as a lone point.
            chart.draw_series(LineSeries::new(
                finite.clone().map(|p| at(ys, p)),
                c.stroke_width(w),
            ))?;
            chart.draw_series((1..=MAX_K + 1).map(|p| Circle::new(at(ys, p), r, c.filled())))?;
        }
        chart.draw_series(LineSeries::new(
            finite.clone().map(|p| at(&noise, p)),
            t.muted.stroke_width(t.px(1.5)),
        ))?;
        chart.draw_series(t.dashed(finite.map(|p| at(&exact_sq, p)), bias_c, 1.5))?;
        let x = x_of(self.k);
        chart.draw_series(t.marker(x, (floor, top), mark_c))?;
        Ok(())
    }
}

/// A log-axis range covering the finite, positive `values` with some room (≥ 10⁻³ … ≥ 1).
pub(crate) fn log_range<'a>(values: impl Iterator<Item = &'a f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, 1.0f64);
    for v in values.filter(|v| v.is_finite() && **v > 0.0) {
        lo = lo.min(*v);
        hi = hi.max(*v);
    }
    let lo = if lo.is_finite() { lo / 3.0 } else { 0.01 };
    (lo.clamp(1e-3, 0.1), hi * 2.0)
}

impl<DB: DrawingBackend> Widget<DB> for KStep {
    param_methods!();

    fn readouts(&self) -> Vec<Readout> {
        let s = &self.summaries[self.k - 1];
        let exact = self.exact_bias[self.k - 1];
        vec![
            Readout::new("k", self.k_label()),
            Readout::new("samples", self.bench.samples()),
            Readout::new(
                "target Q^(π,γ)(s,a) − V(s)",
                format!("{:.3}", self.bench.target()),
            ),
            Readout::new(
                format!("estimate's bias of Â^({}) vs Q − V(s)", self.k_label()),
                bias_text(s, exact),
            ),
            Readout::new(
                format!(
                    "gradient's bias of Â^({}) ‖E[ĝ] − g^γ‖/‖g^γ‖",
                    self.k_label()
                ),
                super::td_vs_mc::percent(self.grad_bias[self.k - 1]),
            ),
            Readout::new("estimate's bias² (measured)", format!("{:.3}", s.bias_sq())),
            Readout::new("variance", pm(s.variance, s.se_variance)),
            Readout::new("MSE", pm(s.mse, s.se_mse)),
        ]
    }

    fn caption(&self) -> String {
        format!(
            "k-step estimator Â^(k) at {}: bias² and variance for k = 1…{MAX_K} and ∞, measured on {} sampled continuations, seed {}.",
            self.critic.setting(&self.bench),
            self.bench.samples(),
            self.critic.seed
        )
    }

    fn aspect(&self) -> f64 {
        0.85
    }

    fn draw(&self, area: &DrawingArea<DB, Shift>, t: &Theme) -> DrawResult {
        area.fill(&t.paper)?;
        let (_, h) = area.dim_in_pixel();
        let (top, bottom) = area.split_vertically((h as f64 * 0.42) as u32);
        self.draw_timeline(&top, t)?;
        self.draw_measurements(&bottom, t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::widget_svg;
    use plotters::prelude::SVGBackend;

    fn set(w: &mut KStep, key: &str, v: f64) {
        Widget::<SVGBackend>::set(w, key, v);
    }

    fn readouts(w: &KStep) -> Vec<Readout> {
        Widget::<SVGBackend>::readouts(w)
    }

    #[test]
    fn renders_both_panels_with_labels_at_both_widths() {
        let mut w = KStep::default();
        for width in [360, 720] {
            let svg = widget_svg(&w, width).expect("draws");
            for text in [
                "step t + l (l)",
                "weight",
                "k (steps of real reward)",
                "bias², variance",
                "V(s_(t+k))",
                "exact bias²",
            ] {
                assert!(svg.contains(text), "{width}px: SVG lacks {text:?}");
            }
        }
        set(&mut w, "k", (MAX_K + 1) as f64);
        let svg = widget_svg(&w, 360).expect("draws at ∞");
        assert!(
            !svg.contains("bootstrap V"),
            "k = ∞ has nothing to bootstrap"
        );
        assert!(svg.contains('∞'));
        assert_eq!(readouts(&w)[0].value, "∞");
    }

    #[test]
    fn the_k_slider_moves_readouts_without_resampling() {
        let mut w = KStep::default();
        let before = readouts(&w);
        let values = w.bench().values().td.clone();
        set(&mut w, "k", 10.0);
        assert_ne!(readouts(&w), before);
        assert_eq!(w.bench().values().td, values);
        set(&mut w, "error", 0.0);
        assert_eq!(w.bench().samples(), SAMPLES);
    }

    #[test]
    fn gradient_bias_readout_is_the_exact_computation_at_every_k() {
        let mut w = KStep::default();
        set(&mut w, "kind", 1.0);
        set(&mut w, "error", 1.5);
        let b = w.bench();
        let e = estimator_gradient_bias(b.mdp(), b.policy(), 0.99, b.critic(), MAX_K).unwrap();
        for k in 1..=MAX_K {
            assert_eq!(w.gradient_bias(k), e.relative_k_step(k), "k = {k}");
        }
        assert_eq!(w.gradient_bias(MAX_K + 1), e.relative_monte_carlo());
        set(&mut w, "k", 20.0);
        let label = "gradient's bias of Â^(20) ‖E[ĝ] − g^γ‖/‖g^γ‖";
        let row = readouts(&w)
            .into_iter()
            .find(|r| r.label == label)
            .expect(label);
        assert_eq!(
            row.value,
            super::super::td_vs_mc::percent(e.relative_k_step(20))
        );
    }

    #[test]
    fn bias_shrinks_and_variance_grows_with_k() {
        let w = KStep::default();
        let s = w.summaries();
        let exact_first = w.exact_bias[0].abs();
        assert!(
            exact_first > 0.3,
            "the default critic is visibly wrong: {exact_first}"
        );
        // Exact bias decays like γ^k E[err]; the measurement follows within sampling error.
        for (p, (m, e)) in s.iter().zip(&w.exact_bias).enumerate() {
            assert!(
                (m.bias - e).abs() < 4.0 * m.se_bias,
                "k={}: {} vs {e}",
                p + 1,
                m.bias
            );
        }
        assert!(w.exact_bias[MAX_K - 1].abs() < exact_first);
        assert!(
            s[0].variance * 5.0 < s[MAX_K].variance,
            "{} vs {}",
            s[0].variance,
            s[MAX_K].variance
        );
    }
}
