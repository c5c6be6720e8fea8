//! Timings of the Ψ-choices, weighted-average and γ-vs-λ widgets (native, release). The browser
//! budget: a slider change plus redraw ≤ 8 ms median, "Sample 100" ≤ 30 ms.

use criterion::{Criterion, criterion_group, criterion_main};
use gae_explained::charts::Theme;
use gae_explained::render::svg_with;
use gae_explained::widget::Widget;
use gae_explained::widgets::{
    gamma_vs_lambda::GammaVsLambda, psi_choices::PsiChoices, weighted_average::WeightedAverage,
};
use plotters::prelude::SVGBackend;
use std::hint::black_box;

type B = SVGBackend<'static>;

/// Alternates a parameter between two values so every iteration really recomputes.
fn toggle<W: Widget<B>>(w: &mut W, key: &str, a: f64, b: f64, flip: &mut bool) {
    *flip = !*flip;
    w.set(key, if *flip { a } else { b });
}

fn psi(c: &mut Criterion) {
    c.bench_function(
        "psi-choices: Sample 100 trajectories (from 100 to 200)",
        |b| {
            let w0 = PsiChoices::default();
            b.iter_batched(
                || w0.clone(),
                |mut w| {
                    Widget::<B>::act(&mut w, "sample100");
                    black_box(w.experiment().episodes())
                },
                criterion::BatchSize::SmallInput,
            )
        },
    );
    let mut w = PsiChoices::default();
    for _ in 0..49 {
        Widget::<B>::act(&mut w, "sample100");
    }
    let mut flip = false;
    c.bench_function(
        "psi-choices: critic slider at 5000 episodes (the cap)",
        |b| {
            b.iter(|| {
                toggle(&mut w, "error", 0.5, 1.5, &mut flip);
                black_box(w.experiment().episodes())
            })
        },
    );
    c.bench_function(
        "psi-choices: β slider, 100 episodes redrawn + FD check",
        |b| {
            let mut w = PsiChoices::default();
            b.iter(|| {
                toggle(&mut w, "beta", 0.5, 0.6, &mut flip);
                black_box(w.experiment().episodes())
            })
        },
    );
    c.bench_function("psi-choices: draw 720 px (SVG)", |b| {
        let w = PsiChoices::default();
        b.iter(|| {
            svg_with(720, 720, |a| w.draw(a, &Theme::default()))
                .unwrap()
                .len()
        })
    });
}

fn gamma_lambda(c: &mut Criterion) {
    let mut w = GammaVsLambda::default();
    let mut flip = false;
    c.bench_function(
        "gamma-vs-lambda: γ slider (101-point curve + episode)",
        |b| b.iter(|| toggle(&mut w, "gamma", 0.95, 0.96, &mut flip)),
    );
    c.bench_function(
        "gamma-vs-lambda: critic slider (2 × 101-point curves)",
        |b| b.iter(|| toggle(&mut w, "error", 0.3, 0.4, &mut flip)),
    );
    c.bench_function("gamma-vs-lambda: λ slider + readouts", |b| {
        b.iter(|| {
            toggle(&mut w, "lambda", 0.9, 0.8, &mut flip);
            black_box(Widget::<B>::readouts(&w).len())
        })
    });
    c.bench_function("gamma-vs-lambda: λ slider at 500 measured episodes", |b| {
        let mut w = GammaVsLambda::default();
        for _ in 0..4 {
            Widget::<B>::act(&mut w, "sample100");
        }
        b.iter(|| toggle(&mut w, "lambda", 0.9, 0.8, &mut flip))
    });
    c.bench_function(
        "gamma-vs-lambda: Sample 100 episodes (from 100 to 200)",
        |b| {
            let w0 = GammaVsLambda::default();
            b.iter_batched(
                || w0.clone(),
                |mut w| {
                    Widget::<B>::act(&mut w, "sample100");
                    black_box(w.measured_episodes())
                },
                criterion::BatchSize::SmallInput,
            )
        },
    );
    c.bench_function("gamma-vs-lambda: draw 720 px (SVG)", |b| {
        let w = GammaVsLambda::default();
        b.iter(|| {
            svg_with(720, 1044, |a| w.draw(a, &Theme::default()))
                .unwrap()
                .len()
        })
    });
}

fn weighted(c: &mut Criterion) {
    let mut w = WeightedAverage::default();
    let mut flip = false;
    c.bench_function("weighted-average: λ slider + readouts", |b| {
        b.iter(|| {
            toggle(&mut w, "lambda", 0.8, 0.7, &mut flip);
            black_box(Widget::<B>::readouts(&w).len())
        })
    });
    c.bench_function("weighted-average: draw 720 px (SVG)", |b| {
        let w = WeightedAverage::default();
        b.iter(|| {
            svg_with(720, 648, |a| w.draw(a, &Theme::default()))
                .unwrap()
                .len()
        })
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).measurement_time(std::time::Duration::from_secs(2));
    targets = psi, gamma_lambda, weighted
}
criterion_main!(benches);
