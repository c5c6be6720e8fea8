//! Timings of the experiment bench behind the estimator widgets (native; the browser budget is
//! "Sample 100" ≤ 30 ms and a slider redraw ≤ 8 ms).

use criterion::{Criterion, criterion_group, criterion_main};
use gae_explained::mdp::{Bench, BenchConfig, EstimatorSet};
use gae_explained::widget::Widget;
use gae_explained::widgets::{k_step::KStep, lambda_sweep::LambdaSweep, td_vs_mc::TdVsMc};
use plotters::prelude::SVGBackend;
use std::hint::black_box;

fn sample_100(c: &mut Criterion) {
    let all = BenchConfig {
        estimators: EstimatorSet {
            max_k: 20,
            lambdas: EstimatorSet::lambda_grid(21),
        },
        ..BenchConfig::default()
    };
    c.bench_function("bench: sample 100 paths, TD+MC+20 k-step+21 GAE", |b| {
        b.iter(|| {
            let mut bench = Bench::chain(all.clone());
            bench.sample(100);
            black_box(bench.samples())
        })
    });
    c.bench_function("td-vs-mc: Sample 100 button (with summaries)", |b| {
        let mut w = TdVsMc::default();
        b.iter(|| {
            Widget::<SVGBackend>::act(&mut w, "reset");
            Widget::<SVGBackend>::act(&mut w, "sample100");
            black_box(w.td().mean)
        })
    });
}

fn slider_changes(c: &mut Criterion) {
    let mut flip = false;
    let mut sweep = LambdaSweep::default();
    c.bench_function(
        "lambda-sweep: critic slider (re-score 400 paths × 21 λ)",
        |b| {
            b.iter(|| {
                flip = !flip;
                Widget::<SVGBackend>::set(&mut sweep, "error", if flip { 1.0 } else { 1.5 });
                black_box(sweep.best_lambda())
            })
        },
    );
    let mut k = KStep::default();
    c.bench_function("k-step: critic slider (re-score 500 paths × 20 k)", |b| {
        b.iter(|| {
            flip = !flip;
            Widget::<SVGBackend>::set(&mut k, "error", if flip { 1.0 } else { 1.5 });
            black_box(k.summaries().len())
        })
    });
    let mut td = TdVsMc::default();
    for _ in 0..9 {
        Widget::<SVGBackend>::act(&mut td, "sample100");
    }
    c.bench_function("td-vs-mc: critic slider with 1000 samples", |b| {
        b.iter(|| {
            flip = !flip;
            Widget::<SVGBackend>::set(&mut td, "error", if flip { 1.0 } else { 1.5 });
            black_box(td.td().mean)
        })
    });
    let mut bench = Bench::chain(BenchConfig::default());
    bench.sample(100);
    c.bench_function("bench: set_gamma (re-solve + re-score 100 paths)", |b| {
        b.iter(|| {
            flip = !flip;
            bench.set_gamma(if flip { 0.95 } else { 0.99 });
            black_box(bench.target())
        })
    });
}

fn draws(c: &mut Criterion) {
    let sweep = LambdaSweep::default();
    c.bench_function("lambda-sweep: draw to SVG at 720 px", |b| {
        b.iter(|| {
            black_box(
                gae_explained::render::widget_svg(&sweep, 720)
                    .unwrap()
                    .len(),
            )
        })
    });
    let td = TdVsMc::default();
    c.bench_function("td-vs-mc: draw to SVG at 720 px (100 samples)", |b| {
        b.iter(|| black_box(gae_explained::render::widget_svg(&td, 720).unwrap().len()))
    });
}

criterion_group!(benches, sample_100, slider_changes, draws);
criterion_main!(benches);
