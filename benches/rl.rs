//! Speed of the learning engine's hot paths: GAE, a TRPO iteration, a Fisher-vector product,
//! and cart-pole steps. Run with `cargo bench --bench rl`.

use criterion::{Criterion, Throughput, black_box, criterion_group, criterion_main};
use gae_explained::envs::Env;
use gae_explained::envs::cartpole::CartPole;
use gae_explained::estimators::gae::{StepEnd, gae};
use gae_explained::rl::agent::{TrainConfig, Trainer};
use gae_explained::rl::policy::GaussianPolicy;
use gae_explained::rl::rollout::BatchSize;
use gae_explained::rl::trpo::fisher_vector_product;
use gae_explained::rl::value::{ValueFunction, gauss_newton_product};
use gae_explained::rng::seeded;
use rand::RngExt;

fn bench_gae(c: &mut Criterion) {
    let n = 1_000_000;
    let mut r = seeded(1);
    let rewards: Vec<f64> = (0..n).map(|_| r.random::<f64>()).collect();
    let values: Vec<f64> = (0..n).map(|_| r.random::<f64>()).collect();
    let ends: Vec<StepEnd> = (0..n)
        .map(|i| {
            if i % 1000 == 999 {
                StepEnd::Terminated
            } else {
                StepEnd::Continues
            }
        })
        .collect();
    let mut g = c.benchmark_group("gae");
    g.throughput(Throughput::Elements(n as u64));
    g.bench_function("gae_1e6_steps", |b| {
        b.iter(|| gae(black_box(&rewards), &values, &ends, 0.0, 0.99, 0.97))
    });
    g.finish();
}

fn bench_trpo_iteration(c: &mut Criterion) {
    // One whole iteration at a fixed 5,000-step batch: rollout, GAE, TRPO, value trust region.
    let cfg = TrainConfig {
        batch: BatchSize::Steps(5_000),
        ..TrainConfig::default()
    };
    let mut trainer = Trainer::new(CartPole::default(), cfg, 3);
    let mut g = c.benchmark_group("trainer");
    g.sample_size(20);
    g.throughput(Throughput::Elements(5_000));
    g.bench_function("cartpole_iteration_5000_steps", |b| {
        b.iter(|| trainer.iterate())
    });
    g.finish();
}

fn bench_fvp(c: &mut Criterion) {
    // A 64×64 tanh policy on 17-dimensional observations with 6 actions, 1,000 samples.
    let policy = GaussianPolicy::new(17, &[64, 64], 6, -0.5, &mut seeded(4));
    let n = 1_000;
    let mut r = seeded(5);
    let obs: Vec<f64> = (0..n * 17).map(|_| r.random_range(-1.0..1.0)).collect();
    let trace = policy.trace(&obs, n);
    let v: Vec<f64> = (0..policy.num_params())
        .map(|_| r.random_range(-1.0..1.0))
        .collect();
    let mut g = c.benchmark_group("fvp");
    g.throughput(Throughput::Elements(n as u64));
    g.bench_function("fvp_64x64_policy_1000_samples", |b| {
        b.iter(|| fisher_vector_product(&policy, &trace, black_box(&v), 0.1))
    });
    g.finish();
}

fn bench_value_net(c: &mut Criterion) {
    // The cart-pole value network (4 → 20 tanh → 1) on a late batch's worth of states: its
    // forward pass and one Gauss-Newton product (each fit takes 11 of them).
    let n = 14_000;
    let mut r = seeded(6);
    let obs: Vec<f64> = (0..n * 4).map(|_| r.random_range(-1.5..1.5)).collect();
    let vf = ValueFunction::new(4, &[20], &mut r);
    let trace = vf.net.forward_trace(&obs, n);
    let v: Vec<f64> = (0..vf.net.params.len())
        .map(|_| r.random_range(-1.0..1.0))
        .collect();
    let mut g = c.benchmark_group("value_net");
    g.throughput(Throughput::Elements(n as u64));
    g.bench_function("forward_4x20x1_14000_states", |b| {
        b.iter(|| vf.predict(black_box(&obs), n))
    });
    g.bench_function("gauss_newton_product_4x20x1_14000_states", |b| {
        b.iter(|| gauss_newton_product(&vf.net, &trace, black_box(&v), 1e-3))
    });
    g.finish();
}

fn bench_env(c: &mut Criterion) {
    let mut env = CartPole::default();
    env.reset(0);
    let mut seed = 0;
    let mut g = c.benchmark_group("env");
    g.throughput(Throughput::Elements(1));
    g.bench_function("cartpole_step", |b| {
        b.iter(|| {
            let s = env.step(black_box(&[0.3]));
            if s.terminated || s.truncated {
                seed += 1;
                env.reset(seed);
            }
        })
    });
    g.finish();
}

criterion_group!(
    benches,
    bench_gae,
    bench_trpo_iteration,
    bench_fvp,
    bench_value_net,
    bench_env
);
criterion_main!(benches);
