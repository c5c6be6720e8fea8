//! "Value trust region" (chapter 7): fitting a value function to one batch of cart-pole
//! returns, by repeated eq.-30 trust-region steps or by an unconstrained minibatch fit, and what
//! each does to the error on a second, held-out batch and to the constraint.

use crate::charts::Theme;
use crate::charts::theme::{GRID, INK, PALETTE};
use crate::envs::cartpole::CartPole;
use crate::rl::policy::GaussianPolicy;
use crate::rl::rollout::{self, BatchSize};
use crate::rl::value::{self, ValueConfig, ValueFit, ValueFunction};
use crate::rng::seeded;
use crate::widget::{Action, DrawResult, ParamSpec, Readout, Widget};
use plotters::coord::Shift;
use plotters::prelude::*;

const PARAMS: &[ParamSpec] = &[
    ParamSpec::slider("epsilon", "ε (trust region)", 0.001, 0.2, 0.001, 0.01),
    ParamSpec::integer("updates", "updates on the batch", 1.0, 30.0, 12.0),
    ParamSpec::integer("seed", "batch seed", 0.0, 9999.0, 1.0),
];

const ACTIONS: &[Action] = &[Action {
    id: "new-batch",
    label: "New batch",
}];

/// Episodes in each of the two batches (fit and held-out).
const EPISODES: usize = 10;
/// Episode cap, steps: keeps the batches small enough to refit on every slider move.
const MAX_STEPS: usize = 200;
/// Unconstrained fit: passes over the batch per update.
const EPOCHS_PER_UPDATE: usize = 2;

/// One fitting method's record over the updates.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FitPath {
    /// Mean squared error on the fitted batch after 0, 1, … updates (reward²).
    pub train_mse: Vec<f64>,
    /// Mean squared error on the held-out batch after 0, 1, … updates (reward²).
    pub heldout_mse: Vec<f64>,
    /// Eq. 30's constraint value of each update (relative to the V before that update).
    pub constraint: Vec<f64>,
}

/// The model: two batches from a fixed noisy linear controller, and both fits' paths.
#[derive(Clone, Debug, PartialEq)]
pub struct ValueTrustRegion {
    /// ε of eq. 30.
    pub epsilon: f64,
    /// How many updates each method makes on the same batch.
    pub updates: usize,
    /// Seed of the batches and of the initial value network.
    pub seed: u64,
    /// The trust-region path.
    pub trust: FitPath,
    /// The unconstrained path.
    pub free: FitPath,
}

impl Default for ValueTrustRegion {
    fn default() -> Self {
        let mut m = ValueTrustRegion {
            epsilon: PARAMS[0].default,
            updates: PARAMS[1].default as usize,
            seed: PARAMS[2].default as u64,
            trust: FitPath::default(),
            free: FitPath::default(),
        };
        m.recompute();
        m
    }
}

fn mse(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>() / a.len().max(1) as f64
}

/// Observations and λ = 1 targets of `EPISODES` cart-pole episodes under a noisy PD controller.
fn batch(seed: u64) -> (Vec<f64>, Vec<f64>, usize) {
    let mut r = seeded(seed);
    let mut policy = GaussianPolicy::new(4, &[], 1, libm::log(0.6), &mut r);
    // A deliberately mediocre controller: episodes of varied length give varied returns.
    policy.mean.params = vec![0.05, 0.1, 1.0, 0.2, 0.0];
    let b = rollout::collect(
        &mut CartPole::new(MAX_STEPS),
        &policy,
        None,
        None,
        BatchSize::Trajectories(EPISODES),
        &mut r,
    );
    let targets = rollout::value_targets(&b, 0.99);
    (b.obs, targets, b.n)
}

impl ValueTrustRegion {
    /// Refits both methods from the same initial network.
    pub fn recompute(&mut self) {
        let (obs, targets, n) = batch(self.seed * 2);
        let (hobs, htargets, hn) = batch(self.seed * 2 + 1);
        let start = ValueFunction::new(4, &[20], &mut seeded(self.seed));
        let cfg = ValueConfig {
            epsilon: self.epsilon,
            epochs: EPOCHS_PER_UPDATE,
            learning_rate: 0.01,
            ..ValueConfig::default()
        };
        for (fit, path) in [
            (ValueFit::TrustRegion, &mut self.trust),
            (ValueFit::Unconstrained, &mut self.free),
        ] {
            let mut vf = start.clone();
            let mut rng = seeded(self.seed + 7);
            *path = FitPath::default();
            path.train_mse.push(mse(&vf.predict(&obs, n), &targets));
            path.heldout_mse
                .push(mse(&vf.predict(&hobs, hn), &htargets));
            let cfg = ValueConfig { fit, ..cfg.clone() };
            for _ in 0..self.updates {
                let d = value::fit(&mut vf, &obs, &targets, n, &cfg, &mut rng);
                path.train_mse.push(d.loss_after);
                path.heldout_mse
                    .push(mse(&vf.predict(&hobs, hn), &htargets));
                path.constraint
                    .push(if d.accepted { d.constraint } else { 0.0 });
            }
        }
    }
}

impl<DB: DrawingBackend> Widget<DB> for ValueTrustRegion {
    fn params(&self) -> &'static [ParamSpec] {
        PARAMS
    }

    fn get(&self, key: &str) -> f64 {
        match key {
            "epsilon" => self.epsilon,
            "updates" => self.updates as f64,
            "seed" => self.seed as f64,
            _ => f64::NAN,
        }
    }

    fn set(&mut self, key: &str, value: f64) {
        match key {
            "epsilon" => self.epsilon = value,
            "updates" => self.updates = value as usize,
            "seed" => self.seed = value as u64,
            _ => return,
        }
        self.recompute();
    }

    fn actions(&self) -> &'static [Action] {
        ACTIONS
    }

    fn act(&mut self, id: &str) {
        if id == "new-batch" {
            self.seed = (self.seed + 1) % 10_000;
            self.recompute();
        }
    }

    fn readouts(&self) -> Vec<Readout> {
        let last = |v: &[f64]| v.last().copied().unwrap_or(f64::NAN);
        let max = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
        vec![
            Readout::new(
                "trust region: batch / held-out MSE",
                format!(
                    "{:.1} / {:.1}",
                    last(&self.trust.train_mse),
                    last(&self.trust.heldout_mse)
                ),
            ),
            Readout::new(
                "unconstrained: batch / held-out MSE",
                format!(
                    "{:.1} / {:.1}",
                    last(&self.free.train_mse),
                    last(&self.free.heldout_mse)
                ),
            ),
            Readout::new(
                "largest constraint value, trust region",
                format!(
                    "{:.4} (ε = {:.3})",
                    max(&self.trust.constraint),
                    self.epsilon
                ),
            ),
            Readout::new(
                "largest constraint value, unconstrained",
                format!("{:.4}", max(&self.free.constraint)),
            ),
        ]
    }

    fn caption(&self) -> String {
        format!(
            "Mean squared error of V on one batch of {EPISODES} cart-pole episodes (solid) and on a held-out batch (dashed), after each of {} updates: eq.-30 trust-region steps with ε = {:.3}, or {EPOCHS_PER_UPDATE} Adam epochs per update. Batch seed {}.",
            self.updates, self.epsilon, self.seed
        )
    }

    fn aspect(&self) -> f64 {
        0.55
    }

    fn draw(&self, area: &DrawingArea<DB, Shift>, t: &Theme) -> DrawResult {
        area.fill(&WHITE)?;
        let top = self
            .trust
            .train_mse
            .iter()
            .chain(&self.free.train_mse)
            .chain(&self.trust.heldout_mse)
            .chain(&self.free.heldout_mse)
            .copied()
            .fold(1.0, f64::max);
        let mut chart = ChartBuilder::on(area)
            .margin(t.px(12.0))
            .x_label_area_size(t.px(40.0))
            .y_label_area_size(t.px(60.0))
            .build_cartesian_2d(0f64..self.updates.max(1) as f64, 0f64..top * 1.05)?;
        chart
            .configure_mesh()
            .light_line_style(GRID)
            .bold_line_style(GRID)
            .axis_style(INK)
            .x_desc("updates on the same batch")
            .y_desc("mean squared error of V (reward²)")
            .label_style(t.tick())
            .axis_desc_style(t.label())
            .draw()?;
        for (path, color, name) in [
            (&self.trust, PALETTE[0], "trust region (eq. 30)"),
            (&self.free, PALETTE[1], "unconstrained Adam"),
        ] {
            let solid = ShapeStyle::from(color).stroke_width(t.px(2.0));
            let pts = |v: &[f64]| {
                v.iter()
                    .enumerate()
                    .map(|(i, y)| (i as f64, *y))
                    .collect::<Vec<_>>()
            };
            chart
                .draw_series(LineSeries::new(pts(&path.train_mse), solid))?
                .label(format!("{name}: fitted batch"))
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 14, y)], solid));
            chart
                .draw_series(DashedLineSeries::new(
                    pts(&path.heldout_mse),
                    t.px(6.0),
                    t.px(4.0),
                    solid,
                ))?
                .label(format!("{name}: held-out batch"))
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 5, y)], solid));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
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

    #[test]
    fn every_trust_region_update_meets_its_constraint() {
        let m = ValueTrustRegion::default();
        assert_eq!(m.trust.constraint.len(), m.updates);
        assert!(
            m.trust.constraint.iter().all(|c| *c <= m.epsilon),
            "{:?}",
            m.trust.constraint
        );
        // Each accepted trust-region step lowers the batch error.
        for w in m.trust.train_mse.windows(2) {
            assert!(w[1] <= w[0], "{w:?}");
        }
        // The unconstrained fit is not held to ε: some of its updates move V further.
        let widest = m.free.constraint.iter().copied().fold(0.0, f64::max);
        assert!(widest > m.epsilon, "{:?}", m.free.constraint);
    }

    #[test]
    fn a_larger_epsilon_fits_the_batch_faster() {
        let mut small = ValueTrustRegion {
            epsilon: 0.002,
            updates: 3,
            ..Default::default()
        };
        small.recompute();
        let mut large = ValueTrustRegion {
            epsilon: 0.1,
            updates: 3,
            ..Default::default()
        };
        large.recompute();
        assert!(large.trust.train_mse[1] < small.trust.train_mse[1]);
    }

    #[test]
    fn chart_names_its_axes_and_series() {
        let svg = crate::render::widget_svg(&ValueTrustRegion::default(), 640).expect("draws");
        for text in [
            "updates on the same batch",
            "mean squared error of V",
            "trust region (eq. 30): fitted batch",
            "unconstrained Adam: held-out batch",
        ] {
            assert!(svg.contains(text), "SVG lacks {text:?}");
        }
    }
}
