//! "The weighted average": GAE as a λ-weighted mean of k-step estimators, and as a (γλ)-
//! discounted sum of TD residuals, evaluated both ways on the same sampled trajectory.
//!
//! On a trajectory with n steps left, the paper's average (1−λ) Σ_k λ^{k−1} Â^(k) is finite:
//! the estimators for k ≥ n all equal Â^(n), so Â^(n) takes the whole tail weight λ^{n−1}
//! and the n weights still sum to one.

use crate::charts::Theme;
use crate::charts::theme::{GRID, INK, PALETTE};
use crate::estimators::kstep::k_step;
use crate::estimators::{StepEnd, gae, td_residuals};
use crate::rng;
use crate::widget::{Action, DrawResult, ParamSpec, Readout, Widget};
use plotters::coord::Shift;
use plotters::prelude::*;
use rand_distr::{Distribution, StandardNormal};

const PARAMS: &[ParamSpec] = &[
    ParamSpec::slider("gamma", "γ (discount)", 0.0, 1.0, 0.001, 0.99),
    ParamSpec::slider("lambda", "λ (GAE)", 0.0, 1.0, 0.01, 0.8),
    ParamSpec::integer("steps", "trajectory length n", 1.0, 40.0, 12.0),
    ParamSpec::integer("seed", "seed", 0.0, 1e9, 1.0),
];

const ACTIONS: &[Action] = &[Action {
    id: "new",
    label: "New trajectory",
}];

/// A finite stretch of experience: rewards, the critic's values, and the value it bootstraps
/// from after the last step.
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory {
    /// r_t … r_{t+n−1}, in reward units.
    pub rewards: Vec<f64>,
    /// V(s_t) … V(s_{t+n−1}), in reward units.
    pub values: Vec<f64>,
    /// V(s_{t+n}): the stretch was cut by the batch, so the last residual bootstraps from it.
    pub last_value: f64,
}

impl Trajectory {
    /// A random stretch of `n` steps from `seed`: rewards and values drawn from wide normals,
    /// so that no term of either sum is negligible by accident.
    pub fn random(seed: u64, n: usize) -> Self {
        let mut r = rng::seeded(seed);
        let mut normal = |scale: f64| -> f64 {
            let z: f64 = StandardNormal.sample(&mut r);
            scale * z
        };
        let rewards = (0..n).map(|_| normal(1.0)).collect();
        let values = (0..n).map(|_| normal(3.0)).collect();
        let last_value = normal(3.0);
        Trajectory {
            rewards,
            values,
            last_value,
        }
    }

    /// Number of steps n.
    pub fn len(&self) -> usize {
        self.rewards.len()
    }

    /// Whether the stretch has no steps.
    pub fn is_empty(&self) -> bool {
        self.rewards.is_empty()
    }

    /// The TD residuals δ_t … δ_{t+n−1} for discount γ (from the spine's estimator).
    pub fn deltas(&self, gamma: f64) -> Vec<f64> {
        td_residuals(
            &self.rewards,
            &self.values,
            &self.ends(),
            self.last_value,
            gamma,
        )
    }

    fn ends(&self) -> Vec<StepEnd> {
        vec![StepEnd::Continues; self.len()]
    }
}

/// The weights on Â^(1) … Â^(n): (1−λ)λ^{k−1} for k < n and the tail λ^{n−1} for k = n.
pub fn k_step_weights(lambda: f64, n: usize) -> Vec<f64> {
    let mut out = Vec::with_capacity(n);
    let mut lk = 1.0; // λ^{k−1}, by repeated products so every target gets the same bits
    for k in 1..=n {
        out.push(if k < n { (1.0 - lambda) * lk } else { lk });
        lk *= lambda;
    }
    out
}

/// The weights (γλ)^l on δ_{t+l} for l = 0 … n−1.
pub fn residual_weights(gamma: f64, lambda: f64, n: usize) -> Vec<f64> {
    std::iter::successors(Some(1.0), |w| Some(w * gamma * lambda))
        .take(n)
        .collect()
}

/// Â_t as the weighted average of the k-step estimators Â^(k) = Σ_{l<k} γ^l δ_{t+l}.
pub fn average_of_k_step(deltas: &[f64], gamma: f64, lambda: f64) -> f64 {
    k_step_weights(lambda, deltas.len())
        .iter()
        .enumerate()
        .map(|(i, w)| w * k_step(deltas, gamma, i + 1))
        .sum()
}

/// The two views of GAE evaluated at the first step of one trajectory.
#[derive(Clone, Debug, PartialEq)]
pub struct Check {
    /// (1−λ) Σ_k λ^{k−1} Â^(k) with the tail weight on Â^(n).
    pub by_k_step: f64,
    /// Σ_l (γλ)^l δ_{t+l}, from the spine's backward sweep [`gae`].
    pub by_residuals: f64,
    /// The largest |difference| of the two over every start t of the trajectory.
    pub max_gap: f64,
}

/// Evaluates both views on `traj` (first step, and the worst gap over all starts).
pub fn check(traj: &Trajectory, gamma: f64, lambda: f64) -> Check {
    let deltas = traj.deltas(gamma);
    let sweep = gae(
        &traj.rewards,
        &traj.values,
        &traj.ends(),
        traj.last_value,
        gamma,
        lambda,
    )
    .advantages;
    let averages: Vec<f64> = (0..deltas.len())
        .map(|t| average_of_k_step(&deltas[t..], gamma, lambda))
        .collect();
    let max_gap = averages
        .iter()
        .zip(&sweep)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    Check {
        by_k_step: averages.first().copied().unwrap_or(0.0),
        by_residuals: sweep.first().copied().unwrap_or(0.0),
        max_gap,
    }
}

/// The widget's state: γ, λ, the trajectory and its seed.
#[derive(Clone, Debug, PartialEq)]
pub struct WeightedAverage {
    /// Discount γ ∈ [0, 1].
    pub gamma: f64,
    /// GAE parameter λ ∈ [0, 1].
    pub lambda: f64,
    /// Trajectory length n (steps from t to the cut).
    pub steps: usize,
    /// Seed of the current trajectory.
    pub seed: u64,
    traj: Trajectory,
}

impl Default for WeightedAverage {
    fn default() -> Self {
        let seed = PARAMS[3].default as u64;
        let steps = PARAMS[2].default as usize;
        WeightedAverage {
            gamma: PARAMS[0].default,
            lambda: PARAMS[1].default,
            steps,
            seed,
            traj: Trajectory::random(seed, steps),
        }
    }
}

impl WeightedAverage {
    /// The trajectory both averages are evaluated on.
    pub fn trajectory(&self) -> &Trajectory {
        &self.traj
    }

    /// Both views of Â_t at the current parameters.
    pub fn check(&self) -> Check {
        check(&self.traj, self.gamma, self.lambda)
    }

    fn resample(&mut self) {
        self.traj = Trajectory::random(self.seed, self.steps);
    }
}

impl<DB: DrawingBackend> Widget<DB> for WeightedAverage {
    fn params(&self) -> &'static [ParamSpec] {
        PARAMS
    }

    fn get(&self, key: &str) -> f64 {
        match key {
            "gamma" => self.gamma,
            "lambda" => self.lambda,
            "steps" => self.steps as f64,
            "seed" => self.seed as f64,
            _ => f64::NAN,
        }
    }

    fn set(&mut self, key: &str, value: f64) {
        match key {
            "gamma" => self.gamma = value,
            "lambda" => self.lambda = value,
            "steps" => {
                self.steps = (value as usize).max(1);
                self.resample();
            }
            "seed" => {
                self.seed = value as u64;
                self.resample();
            }
            _ => {}
        }
    }

    fn actions(&self) -> &'static [Action] {
        ACTIONS
    }

    fn act(&mut self, id: &str) {
        if id == "new" {
            // The next seed, so the URL still names the trajectory on screen.
            self.seed = (self.seed + 1) % (PARAMS[3].max as u64 + 1);
            self.resample();
        }
    }

    fn readouts(&self) -> Vec<Readout> {
        let c = self.check();
        vec![
            Readout::new(
                "Â_t = Σ_k w_k Â^(k) (k-step average)",
                format!("{:.9}", c.by_k_step),
            ),
            Readout::new(
                "Â_t = Σ_l (γλ)^l δ_(t+l) (residual sum)",
                format!("{:.9}", c.by_residuals),
            ),
            Readout::new(
                "|difference| at t",
                format!("{:.1e}", (c.by_k_step - c.by_residuals).abs()),
            ),
            Readout::new(
                format!("largest |difference| over all {} starts", self.steps),
                format!("{:.1e}", c.max_gap),
            ),
            Readout::new(
                "tail weight λ^(n−1) on Â^(n)",
                format!(
                    "{:.4}",
                    k_step_weights(self.lambda, self.steps)
                        .last()
                        .copied()
                        .unwrap_or(1.0)
                ),
            ),
        ]
    }

    fn caption(&self) -> String {
        format!(
            "GAE at the first step of one random {}-step trajectory (seed {}), γ = {:.3}, λ = {:.2}: \
             weights on the k-step estimators (top) and on the TD residuals (bottom), both sums evaluated exactly.",
            self.steps, self.seed, self.gamma, self.lambda
        )
    }

    fn aspect(&self) -> f64 {
        0.9
    }

    fn draw(&self, area: &DrawingArea<DB, Shift>, t: &Theme) -> DrawResult {
        area.fill(&WHITE)?;
        let (top, bottom) = area.split_vertically(area.dim_in_pixel().1 / 2);
        let n = self.steps;
        let c = self.check();
        let kw = k_step_weights(self.lambda, n);
        let bars: Vec<(f64, f64, bool)> = kw
            .iter()
            .enumerate()
            .map(|(i, w)| ((i + 1) as f64, *w, i + 1 == n))
            .collect();
        let deltas = self.traj.deltas(self.gamma);
        let estimators: Vec<f64> = (1..=n).map(|k| k_step(&deltas, self.gamma, k)).collect();
        panel(
            &top,
            t,
            &format!("Σ_k w_k Â^(k) = {:.6}", c.by_k_step),
            ("k (estimator Â^(k))", "weight w_k", "value of Â^(k)"),
            1.0,
            &bars,
            &estimators,
            ["(1−λ)λ^(k−1)", "tail λ^(n−1)", "Â^(k)"],
        )?;
        let bars: Vec<(f64, f64, bool)> = residual_weights(self.gamma, self.lambda, n)
            .into_iter()
            .enumerate()
            .map(|(l, w)| (l as f64, w, false))
            .collect();
        panel(
            &bottom,
            t,
            &format!("Σ_l (γλ)^l δ_(t+l) = {:.6}", c.by_residuals),
            ("l (residual δ_(t+l))", "weight (γλ)^l", "value of δ_(t+l)"),
            0.0,
            &bars,
            &deltas,
            ["(γλ)^l", "", "δ_(t+l)"],
        )
    }
}

/// One panel: weight bars (x, height, highlighted) on the left axis, and the values they weight
/// as dots on the right axis. `desc` is (x, left y, right y); `first` is the smallest x.
#[allow(clippy::too_many_arguments)]
fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    t: &Theme,
    title: &str,
    desc: (&str, &str, &str),
    first: f64,
    bars: &[(f64, f64, bool)],
    values: &[f64],
    names: [&str; 3],
) -> DrawResult {
    let x_range = (first - 0.5)..(first + bars.len() as f64 - 0.5);
    let top = bars.iter().map(|b| b.1).fold(0.0, f64::max).max(1e-3) * 1.3;
    let mut chart = ChartBuilder::on(area)
        .margin(t.px(8.0))
        .caption(title, t.font(13.0))
        .x_label_area_size(t.px(34.0))
        .y_label_area_size(t.px(44.0))
        .right_y_label_area_size(t.px(44.0))
        .build_cartesian_2d(x_range.clone(), 0f64..top)?
        .set_secondary_coord(x_range, value_range(values));
    chart
        .configure_mesh()
        .disable_x_mesh()
        .light_line_style(TRANSPARENT)
        .bold_line_style(GRID)
        .axis_style(INK)
        .x_desc(desc.0)
        .y_desc(desc.1)
        .label_style(t.tick())
        .axis_desc_style(t.label())
        .x_labels(bars.len().min(8))
        .y_labels(5)
        .x_label_formatter(&|x| format!("{}", x.round() as i64))
        .draw()?;
    chart
        .configure_secondary_axes()
        .axis_style(INK)
        .y_desc(desc.2)
        .label_style(t.tick())
        .axis_desc_style(t.label())
        .y_labels(5)
        .draw()?;
    let half = 0.38;
    let rect = |b: &(f64, f64, bool), c: RGBColor| {
        Rectangle::new([(b.0 - half, 0.0), (b.0 + half, b.1)], c.mix(0.8).filled())
    };
    let (plain, tail, dot) = (PALETTE[0], PALETTE[1], INK);
    chart
        .draw_series(bars.iter().filter(|b| !b.2).map(|b| rect(b, plain)))?
        .label(names[0])
        .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 12, y + 5)], plain.filled()));
    if bars.iter().any(|b| b.2) {
        chart
            .draw_series(bars.iter().filter(|b| b.2).map(|b| rect(b, tail)))?
            .label(names[1])
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 12, y + 5)], tail.filled()));
    }
    let r = t.px(3.5);
    chart
        .draw_secondary_series(
            bars.iter()
                .zip(values)
                .map(|(b, v)| Circle::new((b.0, *v), r, dot.filled())),
        )?
        .label(names[2])
        .legend(move |(x, y)| Circle::new((x + 6, y), 4, dot.filled()));
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(GRID)
        .label_font(t.legend())
        .draw()?;
    Ok(())
}

/// A y range holding every value and zero, padded so dots clear the frame and the legend.
fn value_range(values: &[f64]) -> std::ops::Range<f64> {
    let lo = values.iter().copied().fold(0.0, f64::min);
    let hi = values.iter().copied().fold(0.0, f64::max);
    let pad = ((hi - lo) * 0.1).max(1e-3);
    (lo - pad)..(hi + (hi - lo) * 0.6 + pad)
}

#[cfg(test)]
mod tests {
    use super::*;
    use plotters::prelude::SVGBackend;
    use rand::RngExt;

    type W = dyn Widget<SVGBackend<'static>>;

    #[test]
    fn weights_sum_to_one_with_the_tail() {
        for &(l, n) in &[(0.0, 1), (0.0, 5), (0.5, 7), (0.95, 30), (1.0, 4)] {
            let w = k_step_weights(l, n);
            let s: f64 = w.iter().sum();
            assert!((s - 1.0).abs() < 1e-12, "λ={l} n={n}: sum {s}");
            assert_eq!(w.len(), n);
        }
        // λ = 1: all the weight sits on the longest estimator (Monte Carlo plus bootstrap).
        assert_eq!(k_step_weights(1.0, 4), [0.0, 0.0, 0.0, 1.0]);
        // λ = 0: all of it on Â^(1) = δ_t.
        assert_eq!(k_step_weights(0.0, 3), [1.0, 0.0, 0.0]);
    }

    #[test]
    fn the_two_averages_agree_on_random_trajectories() {
        let mut r = rng::seeded(99);
        for seed in 0..200u64 {
            let n = r.random_range(1..40usize);
            let gamma: f64 = r.random();
            let lambda: f64 = r.random();
            let traj = Trajectory::random(seed, n);
            let c = check(&traj, gamma, lambda);
            assert!(
                c.max_gap < 1e-9,
                "seed {seed} n={n} γ={gamma} λ={lambda}: gap {}",
                c.max_gap
            );
            assert!((c.by_k_step - c.by_residuals).abs() < 1e-9);
        }
    }

    #[test]
    fn edge_lambdas_recover_td_and_monte_carlo() {
        let traj = Trajectory::random(3, 9);
        let g = 0.9;
        let d = traj.deltas(g);
        assert!((check(&traj, g, 0.0).by_k_step - d[0]).abs() < 1e-12);
        // λ = 1: Σ γ^l r_l + γ^n V(s_n) − V(s_0).
        let mut mc = -traj.values[0];
        let mut w = 1.0;
        for r in &traj.rewards {
            mc += w * r;
            w *= g;
        }
        mc += w * traj.last_value;
        let c = check(&traj, g, 1.0);
        assert!((c.by_k_step - mc).abs() < 1e-9, "{} vs {mc}", c.by_k_step);
        assert!((c.by_residuals - mc).abs() < 1e-9);
    }

    #[test]
    fn widget_reacts_to_set_and_act() {
        let mut w: Box<W> = Box::<WeightedAverage>::default();
        let before = w.readouts();
        w.set("lambda", 0.3);
        assert_eq!(w.get("lambda"), 0.3);
        assert_ne!(w.readouts()[0], before[0]);
        let seed = w.get("seed");
        w.act("new");
        assert_eq!(w.get("seed"), seed + 1.0);
        assert!(w.caption().contains(&format!("seed {}", seed + 1.0)));
        w.set("steps", 5.0);
        assert!(w.caption().contains("5-step"));
    }

    #[test]
    fn renders_at_phone_and_desktop_widths() {
        let w = WeightedAverage::default();
        for width in [360, 720] {
            let svg = crate::render::widget_svg(&w, width).expect("draws");
            for text in [
                "k (estimator Â^(k))",
                "weight w_k",
                "l (residual δ_(t+l))",
                "weight (γλ)^l",
                "tail λ^(n−1)",
                "(1−λ)λ^(k−1)",
                "value of Â^(k)",
                "value of δ_(t+l)",
            ] {
                assert!(svg.contains(text), "{width}px SVG lacks {text:?}");
            }
        }
    }
}
