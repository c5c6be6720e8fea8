//! "Why γ and λ differ": the policy-gradient bias from λ < 1 (small with a good critic) against
//! the bias from γ < 1 (there whatever the critic), with the reward-shaping view of one
//! sampled episode and the exact response function χ(l).

use super::bench_params::{self, critic_error, describe_error, error_size};
use crate::charts::DrawResult;
use crate::charts::Theme;
use crate::charts::frame::Chart;
use crate::charts::{DrawError, Frame, chart_on};
use crate::charts::{Swatch, legend_strip};
use crate::estimators::td_residuals;
use crate::mdp::{CriticError, RIGHT, Start, Trajectories, path_inputs, sample_into, solve_values};
use crate::param_help;
use crate::pg::{DiscountBias, response, shaped_response};
use crate::widget::{Action, ParamSpec, Readout, Widget, param_methods, params};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::ops::Range;

params! { GammaVsLambda;
    GAMMA = ParamSpec::slider("gamma", "γ (discount)", 0.5, 1.0, 0.001, 0.95),
        help param_help::GAMMA, get |w| w.gamma, set GammaVsLambda::set_gamma;
    LAMBDA = ParamSpec::slider("lambda", "λ (GAE)", 0.0, 1.0, 0.01, 0.9),
        help param_help::LAMBDA, get |w| w.lambda, set GammaVsLambda::set_lambda;
    ERROR = error_size(3.0, 0.3), help param_help::ERROR,
        get |w| w.error, set |w, v| { w.error = v; w.critic_changed() };
    KIND = bench_params::KIND, help param_help::KIND,
        get |w| w.kind as f64, set |w, v| { w.kind = v as usize; w.critic_changed() };
    STATE = ParamSpec::integer("state", "state s_t", 0.0, 9.0, 7.0), help param_help::STATE,
        get |w| w.state as f64, set GammaVsLambda::set_state;
    SEED = ParamSpec::integer("seed", "seed", 0.0, 1e9, 1.0),
        help "Seed of the sampled episodes and of the critic's noise field.",
        get |w| w.seed as f64, set GammaVsLambda::set_seed;
}

/// The frame of each of the widget's charts.
const FRAME: Frame<'static> = Frame::new(8.0, 34.0, 48.0);

/// A chart over steps 0 … `n` − 1 (whole-number ticks) and values `lo` … `hi` widened by
/// `pad` of their span on each side, its axes described by `axes`.
fn steps_chart<'a, DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    t: &Theme,
    n: usize,
    (lo, hi, pad): (f64, f64, f64),
    axes: (&str, &str),
) -> Result<Chart<'a, DB, Range<f64>, Range<f64>>, DrawError> {
    let pad = pad * (hi - lo);
    let x = -0.5f64..(n as f64 - 0.5);
    let mut chart = chart_on(area, FRAME, t, x, (lo - pad)..(hi + pad))?;
    t.axes(&mut chart, axes, (8, 5))
        .x_label_formatter(&|x| format!("{}", x.round() as i64))
        .draw()?;
    Ok(chart)
}

pub(crate) const ACTIONS: &[Action] = &[
    Action {
        id: "sample100",
        label: "Sample 100 episodes",
    },
    Action {
        id: "new",
        label: "New trajectory",
    },
];

/// Most episodes kept for the measured biases: each slider change re-scores all of them three
/// times, so this bounds its cost.
pub const MAX_MEASURED: usize = 500;

/// A bias measured from samples: the relative bias and the size noise alone would give it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measured {
    /// ‖ḡ − ∇J‖ / ‖∇J‖ from the sampled episodes.
    pub bias: f64,
    /// √(Σ Var / n) / ‖∇J‖: what an unbiased estimator would show on as many episodes.
    pub noise: f64,
    /// Σ Var / ‖∇J‖²: the variance of one episode's gradient estimate, relative to the size
    /// of the true gradient (what the bias is bought with).
    pub variance: f64,
}

/// What a measured readout says while its episodes are still being drawn.
pub const SAMPLING: &str = "sampling…";

/// The policy's preference for "right" (logit), the same as the Ψ widget's default.
const BETA: f64 = 0.4;
/// Points on each bias curve: every 0.025 in λ. The curves are smooth, and each point is a
/// linear solve, so this sets most of a γ slider move's cost (101 points took 11 ms in wasm).
const CURVE_POINTS: usize = 41;
/// Lags l = 0 … LAGS−1 of the response function shown.
const LAGS: usize = 40;
/// Steps of the sampled episode shown (it usually ends sooner).
const SHOWN_STEPS: usize = 150;
/// Episodes drawn per slice of background work: a few milliseconds in wasm, so the page's
/// pump fits several into a frame beside the redraw (100 at once cost a press 15–30 ms).
const SLICE: usize = 20;

/// The widget's state and everything cached from it.
#[derive(Clone, Debug)]
pub struct GammaVsLambda {
    gamma: f64,
    lambda: f64,
    error: f64,
    kind: usize,
    state: usize,
    seed: u64,
    model: DiscountBias,
    /// Bias of GAE(γ = x, λ = 1), x on the grid: depends on nothing the reader sets.
    gamma_curve: Vec<(f64, f64)>,
    /// Bias of GAE(γ = 1, λ = x) with the current critic error.
    lambda_curve: Vec<(f64, f64)>,
    /// Bias of GAE(γ, λ = x) at the current γ and critic error.
    both_curve: Vec<(f64, f64)>,
    chi: Vec<f64>,
    /// The shaped response χ̃(l): the same, for the TD residuals under the current critic.
    chi_shaped: Vec<f64>,
    rewards: Vec<f64>,
    shaped: Vec<f64>,
    /// Episodes from μ0 for the measured biases.
    episodes: Trajectories,
    /// Measured biases: γ alone, λ alone, both (at the slider values); `None` while episodes
    /// are still being drawn.
    measured: [Option<Measured>; 3],
    /// Episodes still to draw, a [`SLICE`] per tick; they are measured when all are in.
    queued: usize,
    /// The exact biases (γ alone, λ alone, both) at the current settings: each is a linear
    /// solve, and the chart and the readouts both show them.
    exact: [f64; 3],
    /// A^π(s_t, →) undiscounted and at γ (two more solves), for the readouts.
    advantages: (f64, f64),
}

impl Default for GammaVsLambda {
    fn default() -> Self {
        let model = DiscountBias::new(BETA);
        let mut w = GammaVsLambda {
            gamma: GAMMA.default,
            lambda: LAMBDA.default,
            error: ERROR.default,
            kind: KIND.default as usize,
            state: STATE.default as usize,
            seed: SEED.default as u64,
            gamma_curve: Vec::new(),
            lambda_curve: Vec::new(),
            both_curve: Vec::new(),
            chi: Vec::new(),
            chi_shaped: Vec::new(),
            rewards: Vec::new(),
            shaped: Vec::new(),
            episodes: Trajectories::new(),
            measured: [None; 3],
            queued: 0,
            exact: [f64::NAN; 3],
            advantages: (f64::NAN, f64::NAN),
            model,
        };
        let none = CriticError::NONE;
        w.gamma_curve = grid()
            .map(|x| (x, w.model.relative_bias(x, 1.0, &none)))
            .collect();
        w.refresh_critic_curves();
        w.refresh_response();
        w.resample();
        w.refresh_exact();
        // The first episodes are part of opening the widget, not of a press.
        w.sample_episodes(100);
        while w.sample_slice() {}
        w
    }
}

fn grid() -> impl Iterator<Item = f64> {
    (0..CURVE_POINTS).map(|i| i as f64 / (CURVE_POINTS - 1) as f64)
}

impl GammaVsLambda {
    /// The critic's error at the current settings (its noise field follows the seed).
    pub fn critic_error(&self) -> CriticError {
        critic_error(self.error, self.kind, self.seed)
    }

    /// The critic V̂ = V^{π,γ} + error per state at the current γ and critic settings.
    pub fn critic(&self) -> Vec<f64> {
        self.model.critic(self.gamma, &self.critic_error())
    }

    /// The model behind the curves (the chain, its policy, the exact gradient).
    pub fn model(&self) -> &DiscountBias {
        &self.model
    }

    /// Relative gradient bias of GAE(γ, λ = 1): the price of discounting alone.
    pub fn bias_from_gamma(&self) -> f64 {
        self.exact[0]
    }

    /// Relative gradient bias of GAE(γ = 1, λ) with the current critic: the price of λ alone.
    pub fn bias_from_lambda(&self) -> f64 {
        self.exact[1]
    }

    /// Relative gradient bias of GAE(γ, λ) with the current critic.
    pub fn bias_of_both(&self) -> f64 {
        self.exact[2]
    }

    /// Solves again for the exact biases and advantages at the current settings.
    fn refresh_exact(&mut self) {
        let err = self.critic_error();
        self.exact = [
            self.model
                .relative_bias(self.gamma, 1.0, &CriticError::NONE),
            self.model.relative_bias(1.0, self.lambda, &err),
            self.model.relative_bias(self.gamma, self.lambda, &err),
        ];
        self.advantages = self.solve_advantages();
    }

    /// χ(l) for l = 0 … LAGS−1 at (s_t, right).
    pub fn response(&self) -> &[f64] {
        &self.chi
    }

    /// The sampled episode's rewards r_t and shaped rewards δ_t (critic V̂ at the current γ).
    pub fn episode(&self) -> (&[f64], &[f64]) {
        (&self.rewards, &self.shaped)
    }

    /// The biases measured from the sampled episodes: γ alone, λ alone, and both.
    pub fn measured(&self) -> [Option<Measured>; 3] {
        self.measured
    }

    /// Number of episodes the measured biases use (once those still being drawn are in).
    pub fn measured_episodes(&self) -> usize {
        self.episodes.len() + self.queued
    }

    /// A new γ: the curves that use it, the shaped episode and the measured biases.
    fn set_gamma(&mut self, gamma: f64) {
        self.gamma = gamma;
        self.refresh_both_curve();
        self.resample();
        self.refresh_exact();
        self.measure();
        self.refresh_shaped_response();
    }

    /// A new λ: the biases at it.
    fn set_lambda(&mut self, lambda: f64) {
        self.lambda = lambda;
        self.refresh_exact();
        self.measure();
    }

    /// A new critic error (size or kind): everything the critic enters.
    fn critic_changed(&mut self) {
        self.refresh_critic_curves();
        self.resample();
        self.refresh_exact();
        self.measure();
        self.refresh_shaped_response();
    }

    /// A new state s_t: its response function and a new shaped episode from it.
    fn set_state(&mut self, state: f64) {
        self.state = (state as usize).min(9);
        self.refresh_response();
        self.resample();
        self.advantages = self.solve_advantages();
    }

    /// A new seed: a new critic noise field, shaped episode and measured episodes (as many as
    /// before, at least two; drawn in the background, see [`Widget::tick`]).
    fn set_seed(&mut self, seed: f64) {
        self.seed = seed as u64;
        self.refresh_critic_curves();
        self.resample();
        self.refresh_exact();
        let n = self.measured_episodes().max(2);
        self.episodes.clear();
        self.queued = 0;
        self.sample_episodes(n);
        self.refresh_shaped_response();
    }

    /// Queues `count` more episodes (up to [`MAX_MEASURED`] in all); the measured biases wait
    /// for them.
    fn sample_episodes(&mut self, count: usize) {
        let have = self.measured_episodes();
        self.queued += count.min(MAX_MEASURED - have);
        self.measure();
    }

    /// Draws up to [`SLICE`] of the queued episodes, and measures all of them once the last is
    /// in; says whether more remain. Episode i has its own seed, so slices draw the same
    /// episodes as one call would.
    fn sample_slice(&mut self) -> bool {
        if self.queued == 0 {
            return false;
        }
        let from = self.episodes.len();
        let count = self.queued.min(SLICE);
        // The episodes' own seed stream, apart from the shaping view's.
        let seed = self.seed ^ 0x6D65_6173_7572_6564;
        self.model
            .sample_episodes(&mut self.episodes, seed, (from as u64, count as u64));
        self.queued -= count;
        self.measure();
        self.queued > 0
    }

    /// Re-scores the stored episodes at the current sliders (nothing while more are queued:
    /// the last slice measures them all).
    fn measure(&mut self) {
        if self.queued > 0 {
            self.measured = [None; 3];
            return;
        }
        if self.episodes.len() < 2 {
            self.measured = [None; 3];
            return;
        }
        let err = self.critic_error();
        let at = |gamma: f64, lambda: f64| {
            let v_hat = self.model.critic(gamma, &err);
            let stats = self
                .model
                .sampled_estimates(&self.episodes, &v_hat, gamma, lambda);
            let (bias, noise) = self.model.measured_bias(&stats);
            let variance = noise * noise * self.episodes.len() as f64;
            Some(Measured {
                bias,
                noise,
                variance,
            })
        };
        self.measured = [
            at(self.gamma, 1.0),
            at(1.0, self.lambda),
            at(self.gamma, self.lambda),
        ];
    }

    fn refresh_critic_curves(&mut self) {
        self.lambda_curve = self.curve(1.0);
        self.refresh_both_curve();
    }

    fn refresh_both_curve(&mut self) {
        self.both_curve = self.curve(self.gamma);
    }

    /// The bias of GAE(γ, λ) over the λ grid at `gamma`, with the current critic error.
    fn curve(&self, gamma: f64) -> Vec<(f64, f64)> {
        let xs: Vec<f64> = grid().collect();
        let ys = self.model.lambda_curve(gamma, &xs, &self.critic_error());
        xs.into_iter().zip(ys).collect()
    }

    fn refresh_response(&mut self) {
        let m = &self.model.problem().mdp;
        self.chi = response(m, self.model.policy(), self.state, RIGHT, LAGS);
        self.refresh_shaped_response();
    }

    /// χ̃ depends on the critic and γ as well as the state.
    fn refresh_shaped_response(&mut self) {
        let v_hat = self.critic();
        let m = &self.model.problem().mdp;
        self.chi_shaped = shaped_response(
            m,
            self.model.policy(),
            &v_hat,
            self.gamma,
            self.state,
            RIGHT,
            LAGS,
        );
    }

    /// The shaped response χ̃(l), l < 40 (see [`shaped_response`]).
    pub fn shaped_chi(&self) -> &[f64] {
        &self.chi_shaped
    }

    /// Draws one episode from (s_t, right) and shapes its rewards with the current critic.
    fn resample(&mut self) {
        let mdp = &self.model.problem().mdp;
        let mut t = Trajectories::new();
        let start = Start::StateAction(self.state, RIGHT);
        sample_into(
            &mut t,
            mdp,
            self.model.policy(),
            start,
            SHOWN_STEPS,
            self.seed,
            (0, 1),
        );
        let p = t.path(0);
        let v_hat = self.critic();
        let (values, ends) = path_inputs(&p, &v_hat);
        self.rewards = p.rewards.to_vec();
        self.shaped = td_residuals(p.rewards, &values, &ends, 0.0, self.gamma);
    }

    fn solve_advantages(&self) -> (f64, f64) {
        let m = &self.model.problem().mdp;
        let pi = self.model.policy();
        let adv = |g: f64| {
            solve_values(m, pi, g)
                .expect("values exist on the episodic chain")
                .advantage(self.state, RIGHT)
        };
        (adv(1.0), adv(self.gamma))
    }
}

impl<DB: DrawingBackend> Widget<DB> for GammaVsLambda {
    fn actions(&self) -> &'static [Action] {
        ACTIONS
    }

    fn act(&mut self, id: &str) {
        match id {
            "sample100" => self.sample_episodes(100),
            "new" => {
                // The next seed (so the URL names it): a new episode to shape, a new critic
                // noise field, and new episodes for the measured biases.
                self.seed = (self.seed + 1) % (SEED.max as u64 + 1);
                Widget::<DB>::set(self, "seed", self.seed as f64);
            }
            _ => {}
        }
    }

    fn tick(&mut self) -> bool {
        self.sample_slice()
    }

    fn pending(&self) -> bool {
        self.queued > 0
    }

    /// The chart shows the measurement, which waits for the last slice.
    fn draws_progress(&self) -> bool {
        false
    }

    param_methods!();

    fn readouts(&self) -> Vec<Readout> {
        let (a1, ag) = self.advantages;
        let pct = |x: f64| format!("{:.1} %", 100.0 * x);
        let mut discounted = 0.0;
        let mut w = 1.0;
        for c in &self.chi {
            discounted += w * c;
            w *= self.gamma;
        }
        // While episodes are still being drawn the measured numbers wait for them.
        let measured = |f: &dyn Fn(Measured) -> String| {
            if self.queued > 0 {
                return SAMPLING.to_string();
            }
            self.measured
                .iter()
                .map(|m| m.map_or("—".to_string(), f))
                .collect::<Vec<_>>()
                .join("; ")
        };
        vec![
            Readout::new(
                "gradient bias from γ alone (λ = 1)",
                pct(self.bias_from_gamma()),
            ),
            Readout::new(
                "gradient bias from λ alone (γ = 1)",
                pct(self.bias_from_lambda()),
            ),
            Readout::new("gradient bias of GAE(γ, λ)", pct(self.bias_of_both())),
            Readout::new(
                format!("A^π(s = {}, →), undiscounted", self.state),
                format!("{a1:.3}"),
            ),
            Readout::new(
                format!("A^(π,γ)(s = {}, →)", self.state),
                format!("{ag:.3}"),
            ),
            Readout::new(format!("Σ_(l<{LAGS}) γ^l χ(l)"), format!("{discounted:.3}")),
            Readout::new(
                "horizons 1/(1−γ), 1/(1−γλ)",
                format!(
                    "{}, {}",
                    horizon(self.gamma),
                    horizon(self.gamma * self.lambda)
                ),
            ),
            Readout::new(
                format!(
                    "measured on {} episodes: γ alone, λ alone, both",
                    self.measured_episodes()
                ),
                measured(&|m| format!("{} ± {}", pct(m.bias), pct(m.noise))),
            ),
            Readout::new(
                "variance per episode ÷ ‖∇J‖²: γ alone, λ alone, both",
                measured(&|m| format!("{:.2}", m.variance)),
            ),
            Readout::new(
                "shaped response: largest |χ̃(l)|, l ≥ 1",
                format!(
                    "{:.3}",
                    self.chi_shaped
                        .iter()
                        .skip(1)
                        .fold(0.0, |m: f64, c| m.max(c.abs()))
                ),
            ),
            Readout::new(
                "episode length (seed)",
                format!("{} ({})", self.rewards.len(), self.seed),
            ),
        ]
    }

    fn caption(&self) -> String {
        format!(
            "Policy-gradient bias against the undiscounted ∇J on the 10-state chain, exact (curves) \
             and measured on {} sampled episodes (rings), {}; one sampled episode from s = {} (seed {}) with r_t and δ_t at γ = {:.3}; \
             the exact response χ(l), l < {LAGS}.",
            self.measured_episodes(),
            describe_error(self.error, self.kind),
            self.state,
            self.seed,
            self.gamma
        )
    }

    fn aspect(&self) -> f64 {
        1.45
    }

    fn draw(&self, area: &DrawingArea<DB, Shift>, t: &Theme) -> DrawResult {
        area.fill(&t.paper)?;
        let h = area.dim_in_pixel().1;
        let (top, rest) = area.split_vertically(h * 40 / 100);
        let (middle, bottom) = rest.split_vertically(h * 30 / 100);
        self.draw_bias(&top, t)?;
        self.draw_shaping(&middle, t)?;
        self.draw_response(&bottom, t)
    }
}

fn horizon(d: f64) -> String {
    if d < 1.0 {
        format!("{:.0}", 1.0 / (1.0 - d))
    } else {
        "∞".to_string()
    }
}

impl GammaVsLambda {
    fn draw_bias<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        t: &Theme,
    ) -> DrawResult {
        let (gc, lc) = (t.palette[1], t.palette[0]);
        let both = format!("λ varies, γ = {:.3}", self.gamma);
        let area = legend_strip(
            area,
            &[
                ("γ varies, λ = 1", Swatch::Line(gc)),
                ("λ varies, γ = 1", Swatch::Line(lc)),
                (both.as_str(), Swatch::Dashed(lc)),
                ("dot: exact; ring: measured ± noise", Swatch::Dot(t.ink)),
            ],
            t,
        )?;
        let cap = 1.5;
        let top = self
            .gamma_curve
            .iter()
            .chain(&self.lambda_curve)
            .chain(&self.both_curve)
            .map(|p| p.1)
            .fold(0.05, f64::max)
            .min(cap)
            * 1.08;
        let mut chart = chart_on(&area, FRAME, t, 0f64..1f64, 0f64..top)?;
        t.axes(
            &mut chart,
            ("value of γ or λ", "gradient bias (rel.)"),
            (6, 5),
        )
        .y_label_formatter(&|y| format!("{:.0}%", 100.0 * y))
        .draw()?;
        let clip = |c: &[(f64, f64)]| c.iter().map(|(x, y)| (*x, y.min(top))).collect::<Vec<_>>();
        let w = t.px(2.0);
        chart.draw_series(LineSeries::new(clip(&self.gamma_curve), gc.stroke_width(w)))?;
        chart.draw_series(LineSeries::new(
            clip(&self.lambda_curve),
            lc.stroke_width(w),
        ))?;
        chart.draw_series(t.dashed(clip(&self.both_curve), lc, 2.0))?;
        let r = t.px(5.0);
        let marks = [
            (self.gamma, self.bias_from_gamma(), gc),
            (self.lambda, self.bias_from_lambda(), lc),
            (self.lambda, self.bias_of_both(), lc),
        ];
        chart.draw_series(
            marks
                .iter()
                .map(|(x, y, c)| Circle::new((*x, y.min(top)), r, c.filled())),
        )?;
        // Measured from samples: hollow rings with a whisker of ± the noise floor.
        for ((x, _, c), m) in marks.iter().zip(self.measured) {
            let Some(m) = m else { continue };
            let style = c.stroke_width(t.px(1.5));
            let (lo, hi) = ((m.bias - m.noise).max(0.0), (m.bias + m.noise).min(top));
            chart.draw_series(std::iter::once(PathElement::new(
                [(*x, lo), (*x, hi)],
                style,
            )))?;
            chart.draw_series(std::iter::once(Circle::new(
                (*x, m.bias.min(top)),
                t.px(7.0),
                style,
            )))?;
        }
        Ok(())
    }

    fn draw_shaping<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        t: &Theme,
    ) -> DrawResult {
        let (rc, dc) = (t.palette[4], t.palette[2]);
        let area = legend_strip(
            area,
            &[
                ("reward r_t", Swatch::Line(rc)),
                ("shaped reward δ_t = r_t + γV(s′) − V(s)", Swatch::Line(dc)),
            ],
            t,
        )?;
        let n = self.rewards.len().max(1);
        let all = self.rewards.iter().chain(&self.shaped);
        let lo = all.clone().copied().fold(-0.5, f64::min);
        let hi = all.copied().fold(0.5, f64::max);
        let axes = ("t (step of the sampled episode)", "reward");
        let mut chart = steps_chart(&area, t, n, (lo, hi, 0.08), axes)?;
        let w = t.px(1.5);
        let r = t.px(2.5);
        for (series, c) in [(&self.rewards, rc), (&self.shaped, dc)] {
            let pts: Vec<(f64, f64)> = series
                .iter()
                .enumerate()
                .map(|(i, v)| (i as f64, *v))
                .collect();
            chart.draw_series(LineSeries::new(pts.clone(), c.stroke_width(w)))?;
            chart.draw_series(pts.into_iter().map(|p| Circle::new(p, r, c.filled())))?;
        }
        Ok(())
    }

    fn draw_response<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        t: &Theme,
    ) -> DrawResult {
        let (bc, lc, sc) = (t.palette[0], t.palette[1], t.palette[2]);
        let area = legend_strip(
            area,
            &[
                ("χ(l), raw rewards", Swatch::Block(bc)),
                ("χ̃(l), shaped by V", Swatch::Block(sc)),
                ("γ^l χ(l): what A^(π,γ) keeps", Swatch::Line(lc)),
            ],
            t,
        )?;
        let both = || self.chi.iter().chain(&self.chi_shaped).copied();
        let lo = both().fold(0.0, f64::min);
        let hi = both().fold(0.0, f64::max).max(1e-6);
        let axes = ("l (delay after (s_t, a_t), steps)", "response (reward)");
        let mut chart = steps_chart(&area, t, LAGS, (lo, hi, 0.1), axes)?;
        // Raw and shaped side by side at each lag: the shaping moves the credit to l = 0.
        let half = 0.38;
        chart.draw_series(self.chi.iter().enumerate().map(|(l, c)| {
            let x = l as f64;
            Rectangle::new([(x - half, 0.0), (x, *c)], bc.mix(0.85).filled())
        }))?;
        chart.draw_series(self.chi_shaped.iter().enumerate().map(|(l, c)| {
            let x = l as f64;
            Rectangle::new([(x, 0.0), (x + half, *c)], sc.mix(0.85).filled())
        }))?;
        let mut w = 1.0;
        let kept: Vec<(f64, f64)> = self
            .chi
            .iter()
            .enumerate()
            .map(|(l, c)| {
                let p = (l as f64, w * c);
                w *= self.gamma;
                p
            })
            .collect();
        chart.draw_series(LineSeries::new(kept, lc.stroke_width(t.px(2.0))))?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use plotters::prelude::SVGBackend;

    type B = SVGBackend<'static>;

    #[test]
    fn reacts_to_set_and_act() {
        let mut w = GammaVsLambda::default();
        let readouts = |w: &GammaVsLambda| Widget::<B>::readouts(w);
        let before = readouts(&w);
        Widget::<B>::set(&mut w, "error", 0.0);
        assert!(
            w.bias_from_lambda() < 1e-9,
            "a perfect critic: λ costs nothing"
        );
        assert!(w.bias_from_gamma() > 0.1, "γ = 0.95 still costs");
        assert_eq!(
            before[0],
            readouts(&w)[0],
            "the γ bias does not move with the critic"
        );
        let (r, d) = w.episode();
        assert_eq!(r.len(), d.len());
        let old = r.to_vec();
        Widget::<B>::act(&mut w, "new");
        assert_eq!(Widget::<B>::get(&w, "seed"), 2.0);
        assert_ne!(w.episode().0, old.as_slice());
        Widget::<B>::set(&mut w, "gamma", 1.0);
        assert!(w.bias_from_gamma() < 1e-9);
        Widget::<B>::set(&mut w, "state", 9.0);
        assert!(Widget::<B>::caption(&w).contains("s = 9"));
        assert_eq!(w.measured_episodes(), 100);
        settle(&mut w);
        Widget::<B>::act(&mut w, "sample100");
        assert_eq!(w.measured_episodes(), 200);
        assert!(Widget::<B>::caption(&w).contains("200 sampled episodes"));
        let sampling = readouts(&w);
        assert_eq!(sampling[7].value, SAMPLING, "{sampling:?}");
        settle(&mut w);
        assert!(readouts(&w)[7].value.contains('±'));
    }

    /// Episodes drawn a slice at a time, after a new seed, are the episodes one call draws:
    /// the measured biases do not depend on how the work was cut.
    #[test]
    fn sliced_sampling_measures_what_one_call_does() {
        let mut sliced = GammaVsLambda::default();
        Widget::<B>::act(&mut sliced, "sample100");
        Widget::<B>::set(&mut sliced, "seed", 7.0);
        assert_eq!(settle(&mut sliced), 200 / SLICE);
        let mut whole = GammaVsLambda {
            seed: 7,
            ..GammaVsLambda::default()
        };
        whole.episodes.clear();
        let seed = whole.seed ^ 0x6D65_6173_7572_6564;
        whole
            .model
            .sample_episodes(&mut whole.episodes, seed, (0, 200));
        whole.refresh_critic_curves();
        whole.refresh_exact();
        whole.measure();
        assert!(sliced.measured()[0].is_some());
        assert_eq!(sliced.measured(), whole.measured());
        assert_eq!(sliced.bias_of_both(), whole.bias_of_both());
    }

    /// Runs the queued sampling to its end, as the page's pump does; returns the slices.
    fn settle(w: &mut GammaVsLambda) -> usize {
        let mut slices = 0;
        while Widget::<B>::pending(w) {
            Widget::<B>::tick(w);
            slices += 1;
        }
        slices
    }

    #[test]
    fn measured_biases_agree_with_the_exact_ones() {
        let mut w = GammaVsLambda::default();
        for _ in 0..4 {
            Widget::<B>::act(&mut w, "sample100");
        }
        assert_eq!(
            w.measured(),
            [None; 3],
            "nothing is measured until all are drawn"
        );
        assert_eq!(settle(&mut w), 400 / SLICE);
        assert_eq!(w.measured_episodes(), MAX_MEASURED);
        let exact = [w.bias_from_gamma(), w.bias_from_lambda(), w.bias_of_both()];
        for (e, m) in exact.iter().zip(w.measured()) {
            let m = m.expect("500 episodes are measured");
            println!("exact {e:.4}, measured {:.4} ± {:.4}", m.bias, m.noise);
            assert!((m.bias - e).abs() < 4.0 * m.noise + 0.02, "{e} vs {m:?}");
        }
        // On 500 episodes γ's bias stands out of the sampling noise (3σ); λ's (good critic) does not.
        let [g, l, _] = w.measured().map(|m| m.unwrap());
        assert!(g.bias > 2.5 * g.noise, "{g:?}");
        assert!(l.bias < 2.0 * l.noise, "{l:?}");
    }

    #[test]
    fn shaped_rewards_are_the_residuals_of_the_critic() {
        let mut w = GammaVsLambda::default();
        Widget::<B>::set(&mut w, "error", 0.0);
        while w.episode().0.len() >= SHOWN_STEPS {
            Widget::<B>::act(&mut w, "new"); // a seed whose episode ends on screen
        }
        // With V̂ = V^{π,γ}, Σ_t γ^t δ_t telescopes to Σ_t γ^t r_t − V(s_0) on a finished episode.
        let (r, d) = w.episode();
        let v0 = w.model.critic(w.gamma, &CriticError::NONE)[w.state];
        let (mut sr, mut sd, mut g) = (0.0, 0.0, 1.0);
        for (ri, di) in r.iter().zip(d) {
            sr += g * ri;
            sd += g * di;
            g *= w.gamma;
        }
        assert!((sd - (sr - v0)).abs() < 1e-9, "{sd} vs {}", sr - v0);
    }

    #[test]
    fn the_shaped_response_vanishes_after_the_first_step_only_for_an_exact_critic() {
        let mut w = GammaVsLambda::default();
        let largest_later = |w: &GammaVsLambda| {
            w.shaped_chi()[1..]
                .iter()
                .fold(0.0, |m: f64, c| m.max(c.abs()))
        };
        assert!(largest_later(&w) > 1e-3, "the default critic is not exact");
        Widget::<SVGBackend>::set(&mut w, "error", 0.0);
        assert!(largest_later(&w) < 1e-9);
        // Lowering λ lowers the variance of the gradient estimate it buys with bias.
        let before = w.measured()[1].expect("measured").variance;
        Widget::<SVGBackend>::set(&mut w, "lambda", 0.5);
        assert!(w.measured()[1].expect("measured").variance < before);
    }

    #[test]
    fn renders_at_phone_and_desktop_widths() {
        let w = GammaVsLambda::default();
        for width in [360, 720] {
            let svg = crate::render::widget_svg(&w, width).expect("draws");
            for text in [
                "value of γ or λ",
                "gradient bias (rel.)",
                "t (step of the sampled episode)",
                "l (delay after (s_t, a_t), steps)",
                "χ(l), raw rewards",
                "χ̃(l), shaped by V",
                "γ varies, λ = 1",
                "λ varies, γ = 1",
                "reward r_t",
            ] {
                assert!(svg.contains(text), "{width}px SVG lacks {text:?}");
            }
        }
    }
}
