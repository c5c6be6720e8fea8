//! The value function V_φ and two ways to fit it: the paper's trust-region step (eq. 30) and a
//! plain unconstrained minibatch fit for comparison.
//!
//! Eq. 30: minimise Σ_n ‖V_φ(s_n) − V̂_n‖² subject to
//! (1/N) Σ_n ‖V_φ(s_n) − V_old(s_n)‖² / (2σ²) ≤ ε, with σ² the old mean squared error.
//! Linearising V around φ_old, the constraint is ½ Δᵀ (H/σ²) Δ with the Gauss-Newton matrix
//! H = (1/N) Σ j_n j_nᵀ; CG on H gives the direction, which is scaled to the boundary.

use crate::rl::cg::{CgState, dot};
use crate::rl::mlp::{Mlp, Trace};
use crate::rng::Rng;
use rand::RngExt;
use serde::{Deserialize, Serialize};

/// Version of the saved value-function format.
pub const VALUE_FORMAT: u32 = 1;

/// A state-value network V_φ(s) with one linear output, in reward units.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ValueFunction {
    /// Format version ([`VALUE_FORMAT`] when written by this code).
    pub format: u32,
    /// The network: `obs_dim` inputs, tanh hidden layers, one output.
    pub net: Mlp,
}

impl ValueFunction {
    /// A value network with the given hidden widths (the paper's cart-pole: `[20]`).
    pub fn new(obs_dim: usize, hidden: &[usize], rng: &mut Rng) -> Self {
        let mut sizes = vec![obs_dim];
        sizes.extend_from_slice(hidden);
        sizes.push(1);
        ValueFunction {
            format: VALUE_FORMAT,
            net: Mlp::new(&sizes, 0.1, rng),
        }
    }

    /// V(s_n) for `n` observations (row-major).
    pub fn predict(&self, obs: &[f64], n: usize) -> Vec<f64> {
        self.net.forward(obs, n)
    }
}

/// How the value function is fitted each iteration.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum ValueFit {
    /// The paper's eq. 30 step (Gauss-Newton direction, KL-like constraint).
    TrustRegion,
    /// Minibatch Adam on the squared error, no constraint.
    Unconstrained,
}

/// Settings of both value fits. Defaults: see each field.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ValueConfig {
    /// Which fit to run.
    pub fit: ValueFit,
    /// ε of eq. 30: the bound on (1/N)Σ(V − V_old)²/(2σ²). The paper gives no number; 0.01 is
    /// this project's choice, mirroring δ_KL.
    pub epsilon: f64,
    /// CG iterations on H s = −g. Default 10, as for the policy.
    pub cg_iterations: usize,
    /// Damping added to H (in units of H, i.e. squared value per squared parameter). Default 1e-3.
    pub cg_damping: f64,
    /// CG stops once ‖r‖² falls below this. Default 1e-10.
    pub cg_residual_tol: f64,
    /// Halvings of the step allowed when the true constraint (not its quadratic model) is
    /// violated or the loss does not fall. Default 10.
    pub max_backoffs: usize,
    /// Passes over the batch of the unconstrained fit. Default 10.
    pub epochs: usize,
    /// Minibatch size of the unconstrained fit. Default 64.
    pub minibatch: usize,
    /// Adam step size of the unconstrained fit. Default 1e-3 (Adam's usual default).
    pub learning_rate: f64,
}

impl Default for ValueConfig {
    fn default() -> Self {
        ValueConfig {
            fit: ValueFit::TrustRegion,
            epsilon: 0.01,
            cg_iterations: 10,
            cg_damping: 1e-3,
            cg_residual_tol: 1e-10,
            max_backoffs: 10,
            epochs: 10,
            minibatch: 64,
            learning_rate: 1e-3,
        }
    }
}

/// What one value fit did.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ValueDiagnostics {
    /// Whether the parameters changed.
    pub accepted: bool,
    /// Why not, when they did not.
    pub rejection: Option<String>,
    /// Mean squared error (1/N)Σ(V − V̂)² before the fit (this is σ²), in reward².
    pub loss_before: f64,
    /// Mean squared error after the fit, in reward².
    pub loss_after: f64,
    /// (1/N)Σ(V_new − V_old)²/(2σ²) after the fit: eq. 30's constraint value.
    pub constraint: f64,
    /// The bound ε it was held to (reported for the unconstrained fit too, for comparison).
    pub epsilon: f64,
    /// 1 − Var(V̂ − V)/Var(V̂) before the fit.
    pub explained_variance_before: f64,
    /// 1 − Var(V̂ − V)/Var(V̂) after the fit.
    pub explained_variance_after: f64,
    /// CG residual norms (trust region only).
    pub cg_residuals: Vec<f64>,
    /// Halvings taken after the first trial step (trust region only).
    pub backoffs: usize,
    /// The scale α applied to the Gauss-Newton step (1 = full step; < 1 = on the boundary).
    pub alpha: f64,
}

fn mse(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>() / a.len().max(1) as f64
}

fn variance(a: &[f64]) -> f64 {
    let m = a.iter().sum::<f64>() / a.len().max(1) as f64;
    a.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / a.len().max(1) as f64
}

/// 1 − Var(target − prediction)/Var(target): 1 is perfect, 0 is no better than a constant.
pub fn explained_variance(pred: &[f64], target: &[f64]) -> f64 {
    let vt = variance(target);
    if vt == 0.0 {
        return 0.0;
    }
    let resid: Vec<f64> = target.iter().zip(pred).map(|(t, p)| t - p).collect();
    1.0 - variance(&resid) / vt
}

/// Eq. 30's constraint (1/N)Σ(V_new − V_old)²/(2σ²).
pub fn constraint_value(new: &[f64], old: &[f64], sigma2: f64) -> f64 {
    mse(new, old) / (2.0 * sigma2)
}

fn finished(
    new: &[f64],
    targets: &[f64],
    old: &[f64],
    mut d: ValueDiagnostics,
) -> ValueDiagnostics {
    d.loss_after = mse(new, targets);
    d.constraint = constraint_value(new, old, d.loss_before);
    d.explained_variance_after = explained_variance(new, targets);
    d
}

fn start(old: Vec<f64>, targets: &[f64], cfg: &ValueConfig) -> (Vec<f64>, ValueDiagnostics) {
    let d = ValueDiagnostics {
        loss_before: mse(&old, targets),
        explained_variance_before: explained_variance(&old, targets),
        epsilon: cfg.epsilon,
        ..Default::default()
    };
    (old, d)
}

/// One eq.-30 trust-region step of `vf` towards `targets` on `n` observations. Leaves the
/// parameters untouched (bit for bit) when no step passes the true constraint.
pub fn fit_trust_region(
    vf: &mut ValueFunction,
    obs: &[f64],
    targets: &[f64],
    n: usize,
    cfg: &ValueConfig,
) -> ValueDiagnostics {
    let trace = vf.net.forward_trace(obs, n);
    fit_trust_region_traced(vf, &trace, targets, cfg)
}

/// [`fit_trust_region`] given the forward trace of `vf` on the batch (its output is V_old),
/// for callers that already computed it to get the values for GAE.
pub fn fit_trust_region_traced(
    vf: &mut ValueFunction,
    trace: &Trace,
    targets: &[f64],
    cfg: &ValueConfig,
) -> ValueDiagnostics {
    fit_trust_region_recorded(vf, trace, targets, cfg, None)
}

/// One trial step of the eq.-30 back-off loop.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ValueTrial {
    /// The scale α applied to the Gauss-Newton step.
    pub alpha: f64,
    /// (1/N)Σ(V_trial − V_old)²/(2σ²), the true constraint at this trial.
    pub constraint: f64,
    /// Mean squared error of the trial, in reward².
    pub loss: f64,
    /// Whether the trial was kept (constraint ≤ ε and loss < σ²).
    pub accepted: bool,
}

/// The path one eq.-30 step took, for charts (filled by [`fit_trust_region_recorded`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TrustRegionRecord {
    /// The gradient g = ∇_φ (1/N)Σ(V − V̂)² at φ_old.
    pub gradient: Vec<f64>,
    /// The CG iterates x_k of (H + damping·I) x = g, one per iteration.
    pub cg_iterates: Vec<Vec<f64>>,
    /// The unscaled Gauss-Newton step s = −x/2.
    pub direction: Vec<f64>,
    /// sᵀ(H + damping·I)s, in squared reward units.
    pub shs: f64,
    /// Every trial of the back-off loop, in order.
    pub trials: Vec<ValueTrial>,
}

/// (H + damping·I) v with the Gauss-Newton matrix H = (1/N) Σ j_n j_nᵀ, j_n = ∂V_φ(s_n)/∂φ at
/// the point of `trace` (N = `trace.n`).
pub fn gauss_newton_product(net: &Mlp, trace: &Trace, v: &[f64], damping: f64) -> Vec<f64> {
    let mut out = net.jtwj_vp(trace, v, &[1.0 / trace.n as f64]);
    out.iter_mut().zip(v).for_each(|(o, x)| *o += damping * x);
    out
}

/// g = ∇_φ (1/N)Σ(V_φ(s_n) − V̂_n)² = (2/N) Σ (V − V̂) j_n at the point of `trace`.
pub fn squared_error_gradient(net: &Mlp, trace: &Trace, targets: &[f64]) -> Vec<f64> {
    let n = trace.n;
    let dout: Vec<f64> = trace
        .output()
        .iter()
        .zip(targets)
        .map(|(v, t)| 2.0 * (v - t) / n as f64)
        .collect();
    net.backward(trace, &dout)
}

/// [`fit_trust_region_traced`] that also writes every intermediate into `record` when given
/// one. The numbers computed are the same either way.
pub fn fit_trust_region_recorded(
    vf: &mut ValueFunction,
    trace: &Trace,
    targets: &[f64],
    cfg: &ValueConfig,
    mut record: Option<&mut TrustRegionRecord>,
) -> ValueDiagnostics {
    let mut fit = TrustRegionFit::new(vf, trace, targets, cfg);
    loop {
        if let Some(d) = fit.step(vf, trace, targets, cfg, record.as_deref_mut()) {
            return d;
        }
    }
}

/// An eq.-30 fit in progress, for callers that spread it over animation frames: each
/// [`TrustRegionFit::step`] does one pass over the batch or so (a CG iteration, or one trial of
/// the back-off loop). Stepping it to the end is [`fit_trust_region_recorded`], bit for bit
/// (that function is this loop).
pub struct TrustRegionFit {
    /// V_old on the batch.
    old: Vec<f64>,
    stage: FitStage,
}

enum FitStage {
    /// Solving (H + damping·I) x = g.
    Solve {
        d: ValueDiagnostics,
        g: Vec<f64>,
        cg: CgState,
        iterates: Vec<Vec<f64>>,
    },
    /// Trying α s, α halving after each rejected trial; `k` trials so far.
    Trials {
        d: ValueDiagnostics,
        s: Vec<f64>,
        alpha: f64,
        phi_old: Vec<f64>,
        k: usize,
    },
    /// Over: the diagnostics until a step takes them, then none.
    Done(Option<ValueDiagnostics>),
}

fn rejected(mut d: ValueDiagnostics, why: &str) -> ValueDiagnostics {
    d.rejection = Some(why.into());
    d.loss_after = d.loss_before;
    d.explained_variance_after = d.explained_variance_before;
    d
}

impl TrustRegionFit {
    /// Starts a fit of `vf` to `targets` from its `trace` on the batch: checks the data and
    /// takes the gradient (one reverse pass).
    pub fn new(vf: &ValueFunction, trace: &Trace, targets: &[f64], cfg: &ValueConfig) -> Self {
        let (obs, n) = (&trace.acts[0][..], trace.n);
        let (old, d) = start(trace.output().to_vec(), targets, cfg);
        let stage = if n == 0 || !obs.iter().chain(targets).all(|x| x.is_finite()) {
            FitStage::Done(Some(rejected(d, "empty batch or non-finite data")))
        } else if d.loss_before <= 1e-300 || !d.loss_before.is_finite() {
            FitStage::Done(Some(rejected(
                d,
                "the value function already fits the targets",
            )))
        } else {
            let g = squared_error_gradient(&vf.net, trace, targets);
            FitStage::Solve {
                d,
                cg: CgState::new(&g, cfg.cg_iterations),
                g,
                iterates: Vec::new(),
            }
        };
        TrustRegionFit { old, stage }
    }

    /// Does the next piece of the fit; `Some` with the fit's diagnostics once it is over (the
    /// parameters then hold the accepted step, or the old ones bit for bit). Given the same
    /// `record` at every step, it is filled as [`fit_trust_region_recorded`] fills it.
    pub fn step(
        &mut self,
        vf: &mut ValueFunction,
        trace: &Trace,
        targets: &[f64],
        cfg: &ValueConfig,
        record: Option<&mut TrustRegionRecord>,
    ) -> Option<ValueDiagnostics> {
        let (obs, n) = (&trace.acts[0][..], trace.n);
        let h_apply = |net: &Mlp, v: &[f64]| gauss_newton_product(net, trace, v, cfg.cg_damping);
        // The stage is taken and the next one put back; `Done(None)` ends the fit.
        match std::mem::replace(&mut self.stage, FitStage::Done(None)) {
            FitStage::Done(d) => d,
            FitStage::Solve {
                mut d,
                g,
                mut cg,
                mut iterates,
            } => {
                if cg.step(&mut |v: &[f64]| h_apply(&vf.net, v), cfg.cg_residual_tol) {
                    if record.is_some() {
                        iterates.push(cg.x().to_vec());
                    }
                    self.stage = FitStage::Solve { d, g, cg, iterates };
                    return None;
                }
                let cg = cg.finish();
                d.cg_residuals = cg.residual_norms;
                // The loss's Gauss-Newton Hessian is 2H, so the full Gauss-Newton step is −H⁻¹g / 2.
                let s: Vec<f64> = cg.x.iter().map(|x| -0.5 * x).collect();
                let shs = dot(&s, &h_apply(&vf.net, &s));
                if let Some(r) = record {
                    *r = TrustRegionRecord {
                        gradient: g,
                        cg_iterates: iterates,
                        direction: s.clone(),
                        shs,
                        trials: Vec::new(),
                    };
                }
                if !(shs.is_finite() && shs > 0.0 && s.iter().all(|x| x.is_finite())) {
                    return Some(rejected(d, "non-finite or non-positive step direction"));
                }
                // ½ (αs)ᵀ (H/σ²) (αs) = ε; never past the Gauss-Newton minimum (α ≤ 1).
                let alpha = (2.0 * cfg.epsilon * d.loss_before / shs).sqrt().min(1.0);
                self.stage = FitStage::Trials {
                    d,
                    s,
                    alpha,
                    phi_old: vf.net.params.clone(),
                    k: 0,
                };
                None
            }
            FitStage::Trials {
                mut d,
                s,
                alpha,
                phi_old,
                k,
            } => {
                let sigma2 = d.loss_before;
                vf.net.params = phi_old.iter().zip(&s).map(|(p, x)| p + alpha * x).collect();
                let new = vf.predict(obs, n);
                let c = constraint_value(&new, &self.old, sigma2);
                let loss = mse(&new, targets);
                let accepted = c <= cfg.epsilon && loss < sigma2;
                if let Some(r) = record {
                    r.trials.push(ValueTrial {
                        alpha,
                        constraint: c,
                        loss,
                        accepted,
                    });
                }
                if accepted {
                    d.accepted = true;
                    d.backoffs = k;
                    d.alpha = alpha;
                    return Some(finished(&new, targets, &self.old, d));
                }
                if k + 1 > cfg.max_backoffs {
                    vf.net.params = phi_old;
                    d.backoffs = cfg.max_backoffs;
                    return Some(rejected(
                        d,
                        "no step met the constraint and lowered the loss",
                    ));
                }
                self.stage = FitStage::Trials {
                    d,
                    s,
                    alpha: alpha * 0.5,
                    phi_old,
                    k: k + 1,
                };
                None
            }
        }
    }
}

/// The unconstrained comparison: `epochs` passes of minibatch Adam on (1/B)Σ(V − V̂)², with
/// the minibatches shuffled by `rng`.
pub fn fit_unconstrained(
    vf: &mut ValueFunction,
    obs: &[f64],
    targets: &[f64],
    n: usize,
    cfg: &ValueConfig,
    rng: &mut Rng,
) -> ValueDiagnostics {
    let (old, mut d) = start(vf.predict(obs, n), targets, cfg);
    if n == 0 || !obs.iter().chain(targets).all(|x| x.is_finite()) {
        d.rejection = Some("empty batch or non-finite data".into());
        return finished(&old, targets, &old, d);
    }
    let dim = vf.net.n_in();
    let p = vf.net.params.len();
    let (mut m, mut v) = (vec![0.0; p], vec![0.0; p]);
    let (b1, b2, eps) = (0.9, 0.999, 1e-8);
    let mut t = 0;
    let mut order: Vec<usize> = (0..n).collect();
    for _ in 0..cfg.epochs {
        for i in (1..n).rev() {
            order.swap(i, rng.random_range(0..=i));
        }
        for chunk in order.chunks(cfg.minibatch.max(1)) {
            let x: Vec<f64> = chunk
                .iter()
                .flat_map(|&i| obs[i * dim..(i + 1) * dim].iter().copied())
                .collect();
            let tr = vf.net.forward_trace(&x, chunk.len());
            let dout: Vec<f64> = tr
                .output()
                .iter()
                .zip(chunk)
                .map(|(y, &i)| 2.0 * (y - targets[i]) / chunk.len() as f64)
                .collect();
            let g = vf.net.backward(&tr, &dout);
            t += 1;
            let (c1, c2) = (1.0 - libm::pow(b1, t as f64), 1.0 - libm::pow(b2, t as f64));
            for k in 0..p {
                m[k] = b1 * m[k] + (1.0 - b1) * g[k];
                v[k] = b2 * v[k] + (1.0 - b2) * g[k] * g[k];
                vf.net.params[k] -= cfg.learning_rate * (m[k] / c1) / ((v[k] / c2).sqrt() + eps);
            }
        }
    }
    d.accepted = true;
    d.alpha = 1.0;
    finished(&vf.predict(obs, n), targets, &old, d)
}

/// Runs the fit `cfg.fit` names.
pub fn fit(
    vf: &mut ValueFunction,
    obs: &[f64],
    targets: &[f64],
    n: usize,
    cfg: &ValueConfig,
    rng: &mut Rng,
) -> ValueDiagnostics {
    match cfg.fit {
        ValueFit::TrustRegion => fit_trust_region(vf, obs, targets, n, cfg),
        ValueFit::Unconstrained => fit_unconstrained(vf, obs, targets, n, cfg, rng),
    }
}

/// [`fit`] given the forward trace of `vf` on the batch (see [`fit_trust_region_traced`]).
pub fn fit_traced(
    vf: &mut ValueFunction,
    trace: &Trace,
    targets: &[f64],
    cfg: &ValueConfig,
    rng: &mut Rng,
) -> ValueDiagnostics {
    match cfg.fit {
        ValueFit::TrustRegion => fit_trust_region_traced(vf, trace, targets, cfg),
        // The walker page's module fits by eq. 30 only, as every task of that page does: the
        // plain fit's code would cost it 2.6 KB gzipped.
        #[cfg(not(feature = "every-option"))]
        ValueFit::Unconstrained => {
            let _ = (vf, rng);
            let d = start(trace.output().to_vec(), targets, cfg).1;
            rejected(d, "this build fits V by eq. 30 only")
        }
        #[cfg(feature = "every-option")]
        ValueFit::Unconstrained => {
            fit_unconstrained(vf, &trace.acts[0], targets, trace.n, cfg, rng)
        }
    }
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)] // index loops read like the formulas they check
mod tests {
    use super::*;
    use crate::rng::seeded;

    /// Observations in [−1, 1]² with a smooth target that a 20-unit network can learn.
    fn problem(n: usize, seed: u64) -> (Vec<f64>, Vec<f64>) {
        let mut r = seeded(seed);
        let obs: Vec<f64> = (0..2 * n).map(|_| r.random_range(-1.0..1.0)).collect();
        let targets = obs
            .chunks_exact(2)
            .map(|s| 5.0 * libm::sin(2.0 * s[0]) + 3.0 * s[1] * s[1] + 10.0)
            .collect();
        (obs, targets)
    }

    #[test]
    fn trust_region_steps_meet_the_constraint_and_lower_the_loss() {
        for eps in [0.001, 0.01, 0.1, 0.5] {
            let (obs, t) = problem(300, 1);
            let mut vf = ValueFunction::new(2, &[20], &mut seeded(2));
            let cfg = ValueConfig {
                epsilon: eps,
                ..Default::default()
            };
            for round in 0..5 {
                let before = vf.predict(&obs, 300);
                let d = fit_trust_region(&mut vf, &obs, &t, 300, &cfg);
                assert!(d.accepted, "ε={eps} round {round}: {:?}", d.rejection);
                let after = vf.predict(&obs, 300);
                let c = constraint_value(&after, &before, d.loss_before);
                assert!(c <= eps, "ε={eps}: constraint {c}");
                assert!((c - d.constraint).abs() < 1e-12);
                assert!(
                    d.loss_after < d.loss_before,
                    "{} !< {}",
                    d.loss_after,
                    d.loss_before
                );
                // Far from the fit the step sits on the boundary: the constraint is nearly tight.
                if round == 0 && d.alpha < 1.0 && d.backoffs == 0 {
                    assert!(
                        c > 0.5 * eps,
                        "ε={eps}: constraint {c} far inside the region"
                    );
                }
            }
        }
    }

    #[test]
    fn the_unconstrained_fit_fits_better_but_moves_further() {
        let (obs, t) = problem(400, 3);
        let vf0 = ValueFunction::new(2, &[20], &mut seeded(4));
        let cfg = ValueConfig {
            epochs: 50,
            learning_rate: 1e-2,
            ..Default::default()
        };
        let mut free = vf0.clone();
        let df = fit_unconstrained(&mut free, &obs, &t, 400, &cfg, &mut seeded(5));
        let mut tr = vf0.clone();
        let dt = fit_trust_region(&mut tr, &obs, &t, 400, &cfg);
        assert!(
            df.loss_after < dt.loss_after,
            "{} vs {}",
            df.loss_after,
            dt.loss_after
        );
        assert!(df.constraint > cfg.epsilon && dt.constraint <= cfg.epsilon);
        assert!(df.explained_variance_after > df.explained_variance_before);
    }

    #[test]
    fn explained_variance_is_one_for_a_perfect_fit_and_zero_for_the_mean() {
        let t = [1.0, 2.0, 4.0];
        assert_eq!(explained_variance(&t, &t), 1.0);
        assert!(explained_variance(&[7.0 / 3.0; 3], &t).abs() < 1e-15);
    }

    #[test]
    fn non_finite_targets_leave_the_value_function_unchanged() {
        let (obs, mut t) = problem(50, 6);
        t[3] = f64::NAN;
        let mut vf = ValueFunction::new(2, &[5], &mut seeded(7));
        let before = vf.clone();
        let d = fit_trust_region(&mut vf, &obs, &t, 50, &ValueConfig::default());
        assert!(!d.accepted && d.rejection.is_some());
        assert_eq!(vf, before);
    }
}
