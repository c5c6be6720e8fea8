//! Every widget of the explainer, and the catalogue the page loader mounts them from.

pub mod bench_params;
pub mod chain;
pub mod gamma_vs_lambda;
pub mod k_step;
pub mod k_triangle;
pub mod lambda_bars;
pub mod lambda_learning;
pub mod lambda_sweep;
pub mod psi_choices;
pub mod td_vs_mc;
pub mod trust_ball;
pub mod value_trust_region;
pub mod weighted_average;

#[cfg(test)]
mod snapshots;

use crate::widget::{ParamSpec, Widget};
use plotters::prelude::DrawingBackend;

/// One entry of the catalogue: the name used in `data-widget="…"` and `?widget=…`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Entry {
    /// Name in page markup and URLs, e.g. `"lambda-bars"`.
    pub name: &'static str,
    /// Title shown above the widget.
    pub title: &'static str,
}

/// All widgets, in the order the book first shows them.
pub const CATALOG: &[Entry] = &[
    Entry {
        name: "lambda-bars",
        title: "GAE(γ, λ): the weight on each TD residual",
    },
    Entry {
        name: "chain",
        title: "The test problem: a ten-state chain, one episode, and the critic",
    },
    Entry {
        name: "weighted-average",
        title: "Two views of GAE: averaging k-step estimators, summing TD residuals",
    },
    Entry {
        name: "psi-choices",
        title: "Choices of Ψ: variance and bias of the policy-gradient estimate",
    },
    Entry {
        name: "td-vs-mc",
        title: "TD residual vs Monte Carlo: bias against variance",
    },
    Entry {
        name: "k-step",
        title: "k-step estimators: real rewards, then one bootstrap",
    },
    Entry {
        name: "k-triangle",
        title: "The derivation as a picture: each k-step estimator's weight on each δ",
    },
    Entry {
        name: "lambda-sweep",
        title: "Bias and variance of GAE across λ",
    },
    Entry {
        name: "gamma-vs-lambda",
        title: "Why γ and λ differ: the bias each one costs",
    },
    Entry {
        name: "value-trust-region",
        title: "Fitting the critic: eq. 30's trust region against an unconstrained fit",
    },
    Entry {
        name: "trust-ball",
        title: "The trust-region ball: eq. 30's ellipse and TRPO's KL ball in parameter space",
    },
    Entry {
        name: "lambda-learning",
        title: "Cart-pole learning curves for different λ, trained live",
    },
];

/// Evaluates `$make` with the type alias `$w` naming the concrete type of the widget called
/// `$name` (a `&str`), as `Some(..)`; `None` for a name not in the catalogue.
///
/// The one table from names to types: [`create`] boxes a widget for one backend with it, and
/// the browser edge boxes one for its canvas and SVG at once (which no single `DB` can name).
macro_rules! with_widget {
    ($name:expr, $w:ident => $make:expr) => {{
        use $crate::widgets::*;
        match $name {
            "lambda-bars" => {
                type $w = lambda_bars::LambdaBars;
                Some($make)
            }
            "chain" => {
                type $w = chain::ChainView;
                Some($make)
            }
            "weighted-average" => {
                type $w = weighted_average::WeightedAverage;
                Some($make)
            }
            "psi-choices" => {
                type $w = psi_choices::PsiChoices;
                Some($make)
            }
            "td-vs-mc" => {
                type $w = td_vs_mc::TdVsMc;
                Some($make)
            }
            "k-step" => {
                type $w = k_step::KStep;
                Some($make)
            }
            "k-triangle" => {
                type $w = k_triangle::KTriangle;
                Some($make)
            }
            "lambda-sweep" => {
                type $w = lambda_sweep::LambdaSweep;
                Some($make)
            }
            "gamma-vs-lambda" => {
                type $w = gamma_vs_lambda::GammaVsLambda;
                Some($make)
            }
            "value-trust-region" => {
                type $w = value_trust_region::ValueTrustRegion;
                Some($make)
            }
            "trust-ball" => {
                type $w = trust_ball::TrustBall;
                Some($make)
            }
            "lambda-learning" => {
                type $w = lambda_learning::LambdaLearning;
                Some($make)
            }
            _ => None,
        }
    }};
}
// Used by name outside this module only by the browser edge (src/web/) and the snapshot test.
#[cfg_attr(
    not(any(test, all(target_arch = "wasm32", feature = "widgets"))),
    allow(unused_imports)
)]
pub(crate) use with_widget;

/// The parameter table of the widget called `name` (its module's `PARAMS`), read without
/// building the widget; `None` for a name not in the catalogue.
pub fn params_of(name: &str) -> Option<&'static [ParamSpec]> {
    with_widget!(name, W => W::PARAMS)
}

/// A fresh widget called `name` with its default parameters, or `None` for an unknown name.
pub fn create<DB: DrawingBackend>(name: &str) -> Option<Box<dyn Widget<DB>>> {
    with_widget!(name, W => Box::new(W::default()) as Box<dyn Widget<DB>>)
}

#[cfg(test)]
mod tests {
    use super::*;
    use plotters::prelude::SVGBackend;

    #[test]
    fn every_catalogue_entry_can_be_created_and_drawn() {
        for e in CATALOG {
            let w = create::<SVGBackend>(e.name)
                .unwrap_or_else(|| panic!("{} is in the catalogue", e.name));
            let height = (600.0 * w.aspect()) as u32;
            assert!(!w.caption().is_empty());
            let svg = crate::render::svg_with(600, height, |a| {
                let w = create(e.name).expect("created above");
                w.draw(a, &Default::default())
            })
            .unwrap_or_else(|err| panic!("{}: {err}", e.name));
            assert!(svg.len() > 1000, "{} drew almost nothing", e.name);
        }
        assert!(create::<SVGBackend>("no-such-widget").is_none());
    }

    /// A widget held for a screen and SVG at once ([`crate::render::OrSvg`]; here the screen is
    /// a bitmap, in the browser a canvas) renders its current state as SVG exactly as its twin,
    /// put through the same steps, draws through [`crate::render::svg_with`], including state
    /// no parameter holds: trust-ball's steps, lambda-learning's trained curves, chain's episode.
    #[test]
    fn a_widget_held_for_a_screen_draws_its_current_state_as_svg() {
        use crate::charts::Theme;
        use crate::render::{ExportableWidget, svg_of, svg_with};
        use plotters::prelude::BitMapBackend;
        /// Small runs, the first button, then a few slices of background work: enough to change
        /// the picture, cheap in a debug build.
        fn steps<DB: DrawingBackend>(w: &mut dyn Widget<DB>, name: &str) {
            if name == "lambda-learning" {
                w.set("seeds", 1.0);
                w.set("iterations", 2.0);
            }
            if let Some(a) = w.actions().first() {
                w.act(a.id);
            }
            for _ in 0..12 {
                if !(w.pending() && w.tick()) {
                    break;
                }
            }
        }
        type Held = Box<ExportableWidget<BitMapBackend<'static>>>;
        for theme in [Theme::default(), Theme::new(2.0).dark()] {
            for e in CATALOG {
                let mut w: Held = with_widget!(e.name, W => Box::new(W::default()) as Held)
                    .expect("in the catalogue");
                let fresh = svg_of(w.as_ref(), 480, 300, &theme).expect("draws");
                steps(w.as_mut(), e.name);
                let svg = svg_of(w.as_ref(), 480, 300, &theme).expect("draws");
                let same = svg_with(480, 300, |a| {
                    let mut twin = create(e.name).expect("in the catalogue");
                    steps(twin.as_mut(), e.name);
                    twin.draw(a, &theme)
                });
                assert_eq!(svg, same.expect("draws"), "{}", e.name);
                assert!(
                    svg.starts_with("<svg width=\"480\" height=\"300\""),
                    "{}",
                    e.name
                );
                if ["chain", "trust-ball", "lambda-learning"].contains(&e.name) {
                    assert_ne!(
                        svg, fresh,
                        "{}: the SVG shows the state after acting",
                        e.name
                    );
                }
            }
        }
    }

    /// Every parameter of every widget keeps a clamped value it is given: the page's controls
    /// and URL show exactly what the model uses.
    #[test]
    fn every_parameter_round_trips_through_set_and_get() {
        for e in CATALOG {
            let mut w = create::<SVGBackend>(e.name).expect("in the catalogue");
            for spec in w.params() {
                let mid = (spec.min + spec.max) / 2.0;
                for raw in [spec.max, spec.min + spec.step, mid, spec.min, spec.default] {
                    let v = spec.clamp(raw);
                    w.set(spec.key, v);
                    assert_eq!(w.get(spec.key), v, "{}: {} = {v}", e.name, spec.key);
                }
            }
            assert!(w.get("no-such-key").is_nan(), "{}", e.name);
        }
    }

    /// The same (kind, size, seed) gives the same critic in every widget that offers the knob:
    /// V̂ = V^π + the error [`crate::mdp::CriticKnob`] builds, on each widget's own V^π.
    #[test]
    fn one_critic_knob_gives_the_same_critic_everywhere() {
        use crate::mdp::{CriticKnob, solve_values};
        type B = SVGBackend<'static>;
        for (kind, size, seed) in [(0, 1.3, 7), (1, 0.8, 3), (2, 2.5, 11), (0, 0.0, 5)] {
            let knob = CriticKnob::new(kind, size, seed);
            let set = |w: &mut dyn Widget<B>| {
                for (key, v) in [
                    ("seed", seed as f64),
                    ("kind", kind as f64),
                    ("error", size),
                ] {
                    w.set(key, v);
                    assert_eq!(w.get(key), v);
                }
            };
            let mut benches = (
                td_vs_mc::TdVsMc::default(),
                k_step::KStep::default(),
                lambda_sweep::LambdaSweep::default(),
            );
            set(&mut benches.0);
            set(&mut benches.1);
            set(&mut benches.2);
            for b in [benches.0.bench(), benches.1.bench(), benches.2.bench()] {
                assert_eq!(b.config().critic, knob.error());
                assert_eq!(b.critic(), knob.apply(&b.exact().v, b.mdp().terminal()));
            }
            let mut psi = psi_choices::PsiChoices::default();
            set(&mut psi);
            let e = psi.experiment();
            assert_eq!(e.critic_error(), knob.error());
            assert_eq!(
                e.critic(),
                knob.apply(&e.exact().v, e.problem().mdp.terminal())
            );
            let mut gvl = gamma_vs_lambda::GammaVsLambda::default();
            set(&mut gvl);
            assert_eq!(gvl.critic_error(), knob.error());
            let m = gvl.model();
            let gamma = Widget::<B>::get(&gvl, "gamma");
            let v = solve_values(&m.problem().mdp, m.policy(), gamma)
                .expect("episodic")
                .v;
            assert_eq!(gvl.critic(), knob.apply(&v, m.problem().mdp.terminal()));
        }
    }
}
