//! "TD vs Monte Carlo" (ch. 3): sampled δ_t and Monte Carlo advantages against the true target.

use super::bench_params::{CriticControls, bias_text, critic_params, jitter, padded_range, pm};
use crate::charts::DrawResult;
use crate::charts::Theme;
use crate::charts::{Frame, chart_on};
use crate::charts::{Swatch, legend_strip};
use crate::mdp::{Bench, BenchConfig, Estimator, EstimatorSet, Summary};
use crate::pg::estimator_gradient_bias;
use crate::widget::{Action, Readout, Widget, param_methods};
use plotters::coord::Shift;
use plotters::prelude::*;

critic_params! { TdVsMc; first {} middle {} }

pub(crate) const ACTIONS: &[Action] = &[
    Action {
        id: "sample",
        label: "Sample",
    },
    Action {
        id: "sample100",
        label: "Sample 100",
    },
    Action {
        id: "reset",
        label: "Reset",
    },
];

/// Continuations drawn when the widget opens (and after a seed change).
pub const INITIAL: usize = 100;
/// No more continuations are kept than this (the buttons stop adding).
pub const MAX_SAMPLES: usize = 5_000;
/// At most this many dots per estimator are drawn (the statistics use all samples): 500 show
/// each cloud's spread as well as 1,500 did, and at a third of the drawing, a press with a full
/// store fits in a frame.
pub const DRAWN: usize = 500;

/// The model: the bench and the controls' values, with the two summaries cached.
#[derive(Clone, Debug)]
pub struct TdVsMc {
    bench: Bench,
    critic: CriticControls,
    td: Summary,
    mc: Summary,
    /// ‖E[ĝ] − g^γ‖ / ‖g^γ‖ of TD and of Monte Carlo, exact, on whole episodes of the chain.
    grad_bias: (f64, f64),
}

impl Default for TdVsMc {
    fn default() -> Self {
        let critic = CriticControls::default();
        let config = critic.config(BenchConfig {
            estimators: EstimatorSet {
                max_k: 1,
                lambdas: Vec::new(),
            },
            ..BenchConfig::default()
        });
        let mut w = TdVsMc {
            bench: Bench::chain(config),
            critic,
            td: Summary::of(&[], 0.0),
            mc: Summary::of(&[], 0.0),
            grad_bias: (f64::NAN, f64::NAN),
        };
        w.sample(INITIAL);
        w.grad_bias = gradient_bias(&w.bench);
        w
    }
}

impl TdVsMc {
    /// The experiment behind the chart.
    pub fn bench(&self) -> &Bench {
        &self.bench
    }

    /// The measured statistics of the TD residual.
    pub fn td(&self) -> &Summary {
        &self.td
    }

    /// The measured statistics of the Monte Carlo estimator.
    pub fn mc(&self) -> &Summary {
        &self.mc
    }

    /// Draws up to `count` more continuations (stopping at [`MAX_SAMPLES`]).
    pub fn sample(&mut self, count: usize) {
        let room = MAX_SAMPLES.saturating_sub(self.bench.samples());
        self.bench.sample(count.min(room));
        self.refresh();
    }

    /// The summaries of the samples. The exact gradient biases depend on the critic alone, not
    /// on the samples, so only a change of the critic solves for them again
    /// ([`TdVsMc::with_critic`]).
    fn refresh(&mut self) {
        self.td = self.bench.summary(Estimator::Td);
        self.mc = self.bench.summary(Estimator::MonteCarlo);
    }

    /// The exact gradient biases of TD and Monte Carlo, relative to ‖g^γ‖ (fractions).
    pub fn gradient_bias(&self) -> (f64, f64) {
        self.grad_bias
    }

    /// Applies a change of the critic controls to the bench, then recomputes the summaries. A
    /// new seed redraws as many continuations as there were (at least the initial ones).
    fn with_critic(&mut self, change: impl FnOnce(&mut CriticControls, &mut Bench, usize)) {
        let redraw = self.bench.samples().clamp(INITIAL, MAX_SAMPLES);
        change(&mut self.critic, &mut self.bench, redraw);
        self.refresh();
        self.grad_bias = gradient_bias(&self.bench);
    }

    /// The ends of the x axis: every drawn estimate, the target and A^π.
    fn x_range(&self) -> (f64, f64) {
        let v = self.bench.values();
        let n = v.len().min(DRAWN);
        let target = self.bench.target();
        let xs = v.td[..n].iter().chain(&v.mc[..n]).copied();
        let (lo, hi) = padded_range(xs, &[target, self.bench.true_advantage()]);
        if n == 0 {
            (lo - 5.0, hi + 5.0)
        } else {
            (lo, hi)
        }
    }
}

/// ‖E[ĝ] − g^γ‖ / ‖g^γ‖ of TD and Monte Carlo with the bench's critic (NaN if unsolvable).
fn gradient_bias(b: &Bench) -> (f64, f64) {
    let g = b.config().gamma;
    match estimator_gradient_bias(b.mdp(), b.policy(), g, b.critic(), 1) {
        Ok(e) => (e.relative_k_step(1), e.relative_monte_carlo()),
        Err(_) => (f64::NAN, f64::NAN),
    }
}

/// A relative gradient bias as a percentage ("15.3 %", the sign kept on the number's line).
pub(crate) fn percent(fraction: f64) -> String {
    if fraction.is_finite() {
        format!("{:.1}\u{a0}%", 100.0 * fraction)
    } else {
        "—".to_string()
    }
}

/// Rows of the two strips on the y axis.
const TD_ROW: f64 = 1.0;
const MC_ROW: f64 = 0.0;

impl<DB: DrawingBackend> Widget<DB> for TdVsMc {
    fn actions(&self) -> &'static [Action] {
        ACTIONS
    }

    fn act(&mut self, id: &str) {
        match id {
            "sample" => self.sample(1),
            "sample100" => self.sample(100),
            "reset" => {
                self.bench.reset();
                self.refresh();
            }
            _ => {}
        }
    }

    param_methods!();

    fn readouts(&self) -> Vec<Readout> {
        let b = &self.bench;
        let (td, mc) = (&self.td, &self.mc);
        vec![
            Readout::new("samples", b.samples()),
            Readout::new("target Q^(π,γ)(s,a) − V(s)", format!("{:.3}", b.target())),
            Readout::new("true A^(π,γ)(s,a)", format!("{:.3}", b.true_advantage())),
            Readout::new(
                "TD estimate's bias vs Q − V(s)",
                bias_text(td, b.exact_bias(Estimator::Td)),
            ),
            Readout::new(
                "TD gradient's bias ‖E[ĝ] − g^γ‖/‖g^γ‖",
                percent(self.grad_bias.0),
            ),
            Readout::new("TD variance", pm(td.variance, td.se_variance)),
            Readout::new("TD MSE", pm(td.mse, td.se_mse)),
            Readout::new(
                "MC estimate's bias vs Q − V(s)",
                bias_text(mc, b.exact_bias(Estimator::MonteCarlo)),
            ),
            Readout::new(
                "MC gradient's bias ‖E[ĝ] − g^γ‖/‖g^γ‖",
                percent(self.grad_bias.1),
            ),
            Readout::new("MC variance", pm(mc.variance, mc.se_variance)),
            Readout::new("MC MSE", pm(mc.mse, mc.se_mse)),
        ]
    }

    fn caption(&self) -> String {
        format!(
            "TD residual δ_t and Monte Carlo estimates of the advantage at {} (V is the critic): {} sampled continuations{}, seed {}.",
            self.critic.setting(&self.bench),
            self.bench.samples(),
            if self.bench.samples() > DRAWN {
                format!(" (the first {DRAWN} drawn)")
            } else {
                String::new()
            },
            self.critic.seed
        )
    }

    fn aspect(&self) -> f64 {
        0.6
    }

    fn draw(&self, area: &DrawingArea<DB, Shift>, t: &Theme) -> DrawResult {
        area.fill(&t.paper)?;
        let (td_c, mc_c) = (t.palette[0], t.palette[1]);
        let target = self.bench.target();
        let adv = self.bench.true_advantage();
        let shifted = (target - adv).abs() > 1e-9;
        let mut entries = vec![
            ("TD δ_t", Swatch::Dot(td_c)),
            ("Monte Carlo", Swatch::Dot(mc_c)),
            ("target Q^(π,γ)(s,a) − V(s)", Swatch::Line(t.ink)),
        ];
        if shifted {
            entries.push(("true A^(π,γ)", Swatch::Dashed(t.muted)));
        }
        entries.push(("mean ± 2 SE", Swatch::Line(t.palette[3])));
        let plot = legend_strip(area, &entries, t)?;

        let (lo, hi) = self.x_range();
        let mut chart = chart_on(
            &plot,
            Frame::new(10.0, 40.0, 36.0),
            t,
            lo..hi,
            -0.6f64..1.6f64,
        )?;
        t.axes(&mut chart, ("advantage estimate Â_t", "estimator"), (6, 3))
            .disable_y_mesh()
            .y_label_formatter(&|y| {
                if (y - TD_ROW).abs() < 1e-6 {
                    "TD".to_string()
                } else if (y - MC_ROW).abs() < 1e-6 {
                    "MC".to_string()
                } else {
                    String::new()
                }
            })
            .draw()?;

        let v = self.bench.values();
        let n = v.len().min(DRAWN);
        let r = t.px(2.5);
        for (col, row, c) in [(&v.td, TD_ROW, td_c), (&v.mc, MC_ROW, mc_c)] {
            chart.draw_series(
                col[..n].iter().enumerate().map(|(i, x)| {
                    Circle::new((*x, row + 0.3 * jitter(i)), r, c.mix(0.45).filled())
                }),
            )?;
        }
        let vertical = |x: f64| [(x, -0.6), (x, 1.6)];
        chart.draw_series(LineSeries::new(
            vertical(target),
            t.ink.stroke_width(t.px(2.0)),
        ))?;
        if shifted {
            chart.draw_series(t.dashed(vertical(adv), t.muted, 1.5))?;
        }
        let mean_c = t.palette[3];
        for (s, row) in [(&self.td, TD_ROW), (&self.mc, MC_ROW)] {
            if s.n >= 2 {
                let (a, b) = (s.mean - 2.0 * s.se_bias, s.mean + 2.0 * s.se_bias);
                let y = row + 0.42;
                chart.draw_series(LineSeries::new(
                    [(a, y), (b, y)],
                    mean_c.stroke_width(t.px(3.0)),
                ))?;
                chart.draw_series([Circle::new((s.mean, y), t.px(4.0), mean_c.filled())])?;
            }
        }
        if n == 0 {
            let style = t.label().pos(plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Center,
                plotters::style::text_anchor::VPos::Center,
            ));
            chart.draw_series([Text::new(
                "press Sample to draw estimates",
                ((lo + hi) / 2.0, 0.5),
                style,
            )])?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::widget_svg;
    use plotters::prelude::SVGBackend;

    fn set(w: &mut TdVsMc, key: &str, v: f64) {
        Widget::<SVGBackend>::set(w, key, v);
    }

    fn readout(w: &TdVsMc, label: &str) -> String {
        Widget::<SVGBackend>::readouts(w)
            .into_iter()
            .find(|r| r.label == label)
            .unwrap_or_else(|| panic!("no readout {label}"))
            .value
    }

    #[test]
    fn renders_with_labels_at_phone_and_desktop_width() {
        let w = TdVsMc::default();
        for width in [360, 720] {
            let svg = widget_svg(&w, width).expect("draws");
            for text in [
                "advantage estimate Â_t",
                "estimator",
                "TD δ_t",
                "Monte Carlo",
                "mean ± 2 SE",
            ] {
                assert!(svg.contains(text), "{width}px: SVG lacks {text:?}");
            }
        }
        let cap = Widget::<SVGBackend>::caption(&w);
        assert!(
            cap.contains("100 sampled") && cap.contains("seed 1"),
            "{cap}"
        );
    }

    #[test]
    fn buttons_add_and_reset_samples() {
        let mut w = TdVsMc::default();
        assert_eq!(w.bench().samples(), INITIAL);
        Widget::<SVGBackend>::act(&mut w, "sample");
        assert_eq!(readout(&w, "samples"), "101");
        Widget::<SVGBackend>::act(&mut w, "sample100");
        assert_eq!(w.td().n, 201);
        Widget::<SVGBackend>::act(&mut w, "reset");
        assert_eq!(w.bench().samples(), 0);
        let svg = widget_svg(&w, 360).expect("an empty chart draws too");
        assert!(svg.contains("press Sample"));
    }

    #[test]
    fn td_bias_vanishes_with_an_exact_critic_and_returns_with_a_wrong_one() {
        let mut w = TdVsMc::default();
        for _ in 0..19 {
            Widget::<SVGBackend>::act(&mut w, "sample100");
        }
        let wrong = *w.td();
        let exact_wrong = w.bench().exact_bias(Estimator::Td);
        assert!((wrong.bias - exact_wrong).abs() < 4.0 * wrong.se_bias);
        assert!(exact_wrong.abs() > 8.0 * wrong.se_bias, "{exact_wrong}");
        let before = readout(&w, "TD estimate's bias vs Q − V(s)");
        set(&mut w, "error", 0.0);
        assert_ne!(readout(&w, "TD estimate's bias vs Q − V(s)"), before);
        assert_eq!(
            readout(&w, "TD gradient's bias ‖E[ĝ] − g^γ‖/‖g^γ‖"),
            "0.0\u{a0}%"
        );
        assert_eq!(
            w.bench().samples(),
            2000,
            "the critic slider does not resample"
        );
        assert!(w.td().bias.abs() < 4.0 * w.td().se_bias, "{:?}", w.td());
        assert!(w.mc().bias.abs() < 4.0 * w.mc().se_bias, "{:?}", w.mc());
        // TD's variance is far below Monte Carlo's: one noisy step against a whole episode.
        assert!(w.td().variance * 5.0 < w.mc().variance);
    }

    #[test]
    fn gradient_bias_readouts_are_the_exact_computation() {
        let mut w = TdVsMc::default();
        set(&mut w, "kind", 1.0);
        set(&mut w, "error", 1.5);
        let b = w.bench();
        let e = estimator_gradient_bias(b.mdp(), b.policy(), 0.99, b.critic(), 1).unwrap();
        assert_eq!(
            w.gradient_bias(),
            (e.relative_k_step(1), e.relative_monte_carlo())
        );
        let (td_offset, mc) = w.gradient_bias();
        assert!(mc < 1e-12, "Monte Carlo is γ-just: {mc}");
        // A uniform offset moves the estimate by about γ·1.5 but the gradient far less than a
        // noise field of the same size does.
        assert!(w.bench().exact_bias(Estimator::Td) > 1.4);
        set(&mut w, "kind", 0.0);
        let td_noise = w.gradient_bias().0;
        assert!(td_noise > 3.0 * td_offset, "{td_noise} vs {td_offset}");
        assert_eq!(
            readout(&w, "TD gradient's bias ‖E[ĝ] − g^γ‖/‖g^γ‖"),
            percent(td_noise)
        );
    }

    #[test]
    fn a_new_seed_draws_new_paths() {
        let mut w = TdVsMc::default();
        let before = w.td().mean;
        set(&mut w, "seed", 2.0);
        assert_eq!(w.bench().samples(), INITIAL);
        assert_ne!(w.td().mean, before);
    }
}
