//! One TRPO update of a Gaussian policy: the surrogate's gradient, the analytic Fisher-vector
//! product, conjugate gradient, the step β = √(2δ/sᵀFs), and a backtracking line search that
//! checks both the improvement and the KL, restoring the old parameters when nothing passes.

use crate::rl::cg::{conjugate_gradient_observed, dot};
use crate::rl::policy::{GaussianPolicy, PolicyTrace};
use serde::{Deserialize, Serialize};

/// Settings of one TRPO update. Defaults follow the paper's sources (see each field).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrpoConfig {
    /// δ_KL: the bound on the mean KL(π_old ‖ π_new) over the batch, in nats.
    /// Default 0.01 (TRPO paper and the GAE authors' code).
    pub max_kl: f64,
    /// Conjugate-gradient iterations for F s = g. Default 10 (TRPO paper).
    pub cg_iterations: usize,
    /// λ added to the Fisher matrix, F + λI, so CG sees a well-conditioned system.
    /// Default 0.1 (the GAE paper's settings as summarised in PAPER.md; the authors' code uses 1e-3).
    pub cg_damping: f64,
    /// CG stops once ‖r‖² falls below this. Default 1e-10 (reference code).
    pub cg_residual_tol: f64,
    /// Step fractions tried by the line search: 1, ratio, ratio², … (this many). Default 10.
    pub max_backtracks: usize,
    /// Factor by which each backtrack shrinks the step. Default 0.5 (reference code).
    pub backtrack_ratio: f64,
    /// A step is accepted only if actual/expected improvement exceeds this. Default 0.1
    /// (the `accept_ratio` of the authors' line search). 0 keeps just "improves".
    pub accept_ratio: f64,
    /// Share of the batch used for Fisher-vector products (every k-th sample), in (0, 1].
    /// Default 1.0; the TRPO paper notes 0.1 works as well and is ten times cheaper.
    pub fvp_fraction: f64,
}

impl Default for TrpoConfig {
    fn default() -> Self {
        TrpoConfig {
            max_kl: 0.01,
            cg_iterations: 10,
            cg_damping: 0.1,
            cg_residual_tol: 1e-10,
            max_backtracks: 10,
            backtrack_ratio: 0.5,
            accept_ratio: 0.1,
            fvp_fraction: 1.0,
        }
    }
}

/// The data one policy update sees; all slices row-major.
#[derive(Clone, Copy, Debug)]
pub struct PolicyBatch<'a> {
    /// Observations, `n × obs_dim` (already normalised if the agent normalises).
    pub obs: &'a [f64],
    /// Actions taken, `n × act_dim`.
    pub actions: &'a [f64],
    /// Advantage estimates Â, one per sample (standardised or not, as the caller chose).
    pub advantages: &'a [f64],
    /// Number of samples.
    pub n: usize,
}

/// Everything about one TRPO update that a chart or a log may want.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TrpoDiagnostics {
    /// Whether new parameters were kept.
    pub accepted: bool,
    /// Why the update was rejected (non-finite data, no improving step …), if it was.
    pub rejection: Option<String>,
    /// ‖g‖ of the surrogate's gradient at the old parameters.
    pub grad_norm: f64,
    /// CG residual norms, one per iteration.
    pub cg_residuals: Vec<f64>,
    /// sᵀ F s of the CG direction (with damping).
    pub shs: f64,
    /// β = √(2δ_KL / sᵀFs), the full step's scale.
    pub beta: f64,
    /// Linearised improvement gᵀ(step) of the accepted (or last tried) step.
    pub expected_improvement: f64,
    /// Surrogate(new) − surrogate(old) of the accepted (or last tried) step.
    pub actual_improvement: f64,
    /// Mean KL(old ‖ new) of the accepted (or last tried) step, in nats.
    pub kl: f64,
    /// Backtracks taken before acceptance (or all of them when rejected).
    pub backtracks: usize,
    /// Policy entropy after the update, in nats.
    pub entropy: f64,
}

/// What the surrogate needs from the old policy, computed once per update.
struct OldPolicy {
    means: Vec<f64>,
    log_std: Vec<f64>,
    log_probs: Vec<f64>,
}

/// The surrogate L(θ) = mean_i exp(ln π_θ(a_i|s_i) − ln π_old(a_i|s_i)) Â_i and its gradient.
pub fn surrogate_and_grad(
    policy: &GaussianPolicy,
    batch: &PolicyBatch,
    old_log_probs: &[f64],
) -> (f64, Vec<f64>) {
    surrogate_and_grad_traced(
        policy,
        batch,
        old_log_probs,
        &policy.trace(batch.obs, batch.n),
    )
}

/// [`surrogate_and_grad`] from the policy's `trace` on the batch.
pub fn surrogate_and_grad_traced(
    policy: &GaussianPolicy,
    batch: &PolicyBatch,
    old_log_probs: &[f64],
    trace: &PolicyTrace,
) -> (f64, Vec<f64>) {
    let means = trace.output();
    let logp = policy.log_prob_from_means(means, batch.actions);
    let d = policy.act_dim();
    let n = batch.n as f64;
    let inv_var: Vec<f64> = policy.log_std.iter().map(|l| libm::exp(-2.0 * l)).collect();
    let mut value = 0.0;
    let mut dmean = vec![0.0; means.len()];
    let mut dlog_std = vec![0.0; d];
    for i in 0..batch.n {
        let w = libm::exp(logp[i] - old_log_probs[i]) * batch.advantages[i] / n;
        value += w;
        for j in 0..d {
            let diff = batch.actions[i * d + j] - means[i * d + j];
            // ∂ ln π/∂μ = (a − μ)/σ²;  ∂ ln π/∂ ln σ = (a − μ)²/σ² − 1.
            dmean[i * d + j] = w * diff * inv_var[j];
            dlog_std[j] += w * (diff * diff * inv_var[j] - 1.0);
        }
    }
    let mut grad = policy.mean_backward(trace, &dmean);
    grad.extend(dlog_std);
    (value, grad)
}

/// F v + damping·v, with F the Fisher matrix of the Gaussian policy averaged over the samples of
/// `trace` (taken at the current parameters).
///
/// For a diagonal Gaussian the Fisher matrix in (μ, ln σ) is diag(1/σ², 2), so
/// F = mean_n J_nᵀ diag(1/σ²) J_n for the mean's parameters (J_n = ∂μ(s_n)/∂θ) and 2·I for ln σ:
/// one JVP gives J v, one reverse pass gives Jᵀ(·).
pub fn fisher_vector_product(
    policy: &GaussianPolicy,
    trace: &PolicyTrace,
    v: &[f64],
    damping: f64,
) -> Vec<f64> {
    let m = policy.mean.params.len();
    let scale = 1.0 / trace.n as f64;
    let w: Vec<f64> = policy
        .log_std
        .iter()
        .map(|l| libm::exp(-2.0 * l) * scale)
        .collect();
    let mut out = policy.mean_jtwj_vp(trace, &v[..m], &w);
    out.extend(v[m..].iter().map(|x| 2.0 * x));
    out.iter_mut().zip(v).for_each(|(o, x)| *o += damping * x);
    out
}

/// k = round(1/fraction): the FVP's deterministic subsample is every k-th observation.
pub fn fvp_stride(fraction: f64) -> usize {
    if fraction >= 1.0 || !fraction.is_finite() || fraction <= 0.0 {
        1
    } else {
        (1.0 / fraction).round().max(1.0) as usize
    }
}

fn all_finite(xs: &[f64]) -> bool {
    xs.iter().all(|x| x.is_finite())
}

fn reject(mut diag: TrpoDiagnostics, why: &str, policy: &GaussianPolicy) -> TrpoDiagnostics {
    diag.accepted = false;
    diag.rejection = Some(why.to_string());
    diag.entropy = policy.entropy();
    diag
}

/// Performs one TRPO update of `policy` on `batch`. On any rejection the parameters are left
/// exactly as they were (bit for bit), and the record says why.
pub fn trpo_step(
    policy: &mut GaussianPolicy,
    batch: &PolicyBatch,
    cfg: &TrpoConfig,
) -> TrpoDiagnostics {
    trpo_step_recorded(policy, batch, cfg, None)
}

/// The line search's four tests of one trial step; a step is accepted when all pass.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LineSearchCheck {
    /// The trial's surrogate and KL are finite numbers.
    pub finite: bool,
    /// Surrogate(new) − surrogate(old) > 0.
    pub improves: bool,
    /// actual / expected improvement > `accept_ratio`.
    pub ratio_ok: bool,
    /// Mean KL(old ‖ new) ≤ `max_kl`.
    pub within_kl: bool,
}

impl LineSearchCheck {
    /// The tests of a trial with these numbers under `cfg`.
    pub fn of(surrogate: f64, actual: f64, expected: f64, kl: f64, cfg: &TrpoConfig) -> Self {
        LineSearchCheck {
            finite: surrogate.is_finite() && kl.is_finite(),
            improves: actual > 0.0,
            ratio_ok: actual / expected > cfg.accept_ratio,
            within_kl: kl <= cfg.max_kl,
        }
    }

    /// Whether every test passed.
    pub fn passed(&self) -> bool {
        self.finite && self.improves && self.ratio_ok && self.within_kl
    }
}

/// One trial step of the line search.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LineSearchTrial {
    /// The fraction of the full step tried (1, ratio, ratio², …).
    pub fraction: f64,
    /// The parameters tried, θ_old + fraction·β·s.
    pub theta: Vec<f64>,
    /// Surrogate(new) − surrogate(old).
    pub actual_improvement: f64,
    /// gᵀ(fraction·β·s), the linearised improvement.
    pub expected_improvement: f64,
    /// Mean KL(old ‖ new) over the batch, in nats.
    pub kl: f64,
    /// Which tests passed.
    pub check: LineSearchCheck,
}

/// The path one TRPO update took, for charts (filled by [`trpo_step_recorded`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TrpoRecord {
    /// θ_old.
    pub theta_old: Vec<f64>,
    /// The surrogate's gradient g at θ_old (the "vanilla" gradient).
    pub gradient: Vec<f64>,
    /// The CG iterates x_k of (F + damping·I) x = g, one per iteration.
    pub cg_iterates: Vec<Vec<f64>>,
    /// The CG solution s ≈ (F + damping·I)⁻¹ g (the natural-gradient direction).
    pub direction: Vec<f64>,
    /// The full step β·s.
    pub full_step: Vec<f64>,
    /// Every trial of the line search, in order.
    pub trials: Vec<LineSearchTrial>,
}

/// [`trpo_step`] that also writes every intermediate into `record` when given one. The numbers
/// computed are the same either way.
pub fn trpo_step_recorded(
    policy: &mut GaussianPolicy,
    batch: &PolicyBatch,
    cfg: &TrpoConfig,
    mut record: Option<&mut TrpoRecord>,
) -> TrpoDiagnostics {
    let mut diag = TrpoDiagnostics::default();
    if batch.n == 0 {
        return reject(diag, "empty batch", policy);
    }
    if !all_finite(batch.obs) || !all_finite(batch.actions) || !all_finite(batch.advantages) {
        return reject(diag, "non-finite values in the batch", policy);
    }
    let theta_old = policy.params();
    // One forward pass gives the old policy's means, the surrogate's gradient and the FVP's
    // subsample (every row of a pass is computed on its own, so these are the bits of three).
    let trace = policy.trace(batch.obs, batch.n);
    let old = OldPolicy {
        log_probs: policy.log_prob_from_means(trace.output(), batch.actions),
        means: trace.output().to_vec(),
        log_std: policy.log_std.clone(),
    };
    let (surr_old, g) = surrogate_and_grad_traced(policy, batch, &old.log_probs, &trace);
    diag.grad_norm = dot(&g, &g).sqrt();
    if !surr_old.is_finite() || !all_finite(&g) {
        return reject(diag, "non-finite surrogate gradient", policy);
    }
    let sub_trace = trace.every(fvp_stride(cfg.fvp_fraction));
    drop(trace);
    let fvp = |v: &[f64]| fisher_vector_product(policy, &sub_trace, v, cfg.cg_damping);
    let mut iterates = Vec::new();
    let cg = conjugate_gradient_observed(fvp, &g, cfg.cg_iterations, cfg.cg_residual_tol, |x| {
        if record.is_some() {
            iterates.push(x.to_vec());
        }
    });
    diag.cg_residuals = cg.residual_norms;
    let s = cg.x;
    diag.shs = dot(
        &s,
        &fisher_vector_product(policy, &sub_trace, &s, cfg.cg_damping),
    );
    if !(diag.shs.is_finite() && diag.shs > 0.0 && all_finite(&s)) {
        return reject(diag, "non-finite or non-positive step direction", policy);
    }
    diag.beta = (2.0 * cfg.max_kl / diag.shs).sqrt();
    let full_step: Vec<f64> = s.iter().map(|x| diag.beta * x).collect();
    let full_expected = dot(&g, &full_step);
    if let Some(r) = record.as_deref_mut() {
        *r = TrpoRecord {
            theta_old: theta_old.clone(),
            gradient: g.clone(),
            cg_iterates: iterates,
            direction: s.clone(),
            full_step: full_step.clone(),
            trials: Vec::new(),
        };
    }
    let mut frac = 1.0;
    for k in 0..cfg.max_backtracks {
        let theta: Vec<f64> = theta_old
            .iter()
            .zip(&full_step)
            .map(|(a, b)| a + frac * b)
            .collect();
        policy.set_params(&theta);
        let new_means = policy.means(batch.obs, batch.n);
        let new_logp = policy.log_prob_from_means(&new_means, batch.actions);
        let surr: f64 = (0..batch.n)
            .map(|i| libm::exp(new_logp[i] - old.log_probs[i]) * batch.advantages[i])
            .sum::<f64>()
            / batch.n as f64;
        diag.kl = policy.mean_kl_from(&old.means, &old.log_std, &new_means);
        diag.actual_improvement = surr - surr_old;
        diag.expected_improvement = frac * full_expected;
        diag.backtracks = k;
        let check = LineSearchCheck::of(
            surr,
            diag.actual_improvement,
            diag.expected_improvement,
            diag.kl,
            cfg,
        );
        if let Some(r) = record.as_deref_mut() {
            r.trials.push(LineSearchTrial {
                fraction: frac,
                theta: theta.clone(),
                actual_improvement: diag.actual_improvement,
                expected_improvement: diag.expected_improvement,
                kl: diag.kl,
                check,
            });
        }
        if check.passed() {
            diag.accepted = true;
            diag.entropy = policy.entropy();
            return diag;
        }
        frac *= cfg.backtrack_ratio;
    }
    diag.backtracks = cfg.max_backtracks;
    policy.set_params(&theta_old);
    reject(
        diag,
        "no step improved the surrogate within the KL bound",
        policy,
    )
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)] // index loops read like the formulas they check
mod tests {
    use super::*;
    use crate::rl::mirror::Mirror;
    use crate::rng::seeded;
    use rand::RngExt;

    struct Data {
        obs: Vec<f64>,
        actions: Vec<f64>,
        advantages: Vec<f64>,
        n: usize,
    }

    fn data(policy: &GaussianPolicy, n: usize, seed: u64) -> Data {
        let mut r = seeded(seed);
        let obs: Vec<f64> = (0..n * policy.obs_dim())
            .map(|_| r.random_range(-1.0..1.0))
            .collect();
        let mut actions = Vec::new();
        for row in obs.chunks_exact(policy.obs_dim()) {
            actions.extend(policy.sample(row, &mut r));
        }
        // Advantages that reward actions above the mean in the first dimension: a learnable signal.
        let means = policy.means(&obs, n);
        let d = policy.act_dim();
        let advantages = (0..n)
            .map(|i| actions[i * d] - means[i * d] + r.random_range(-0.1..0.1))
            .collect();
        Data {
            obs,
            actions,
            advantages,
            n,
        }
    }

    fn batch(d: &Data) -> PolicyBatch<'_> {
        PolicyBatch {
            obs: &d.obs,
            actions: &d.actions,
            advantages: &d.advantages,
            n: d.n,
        }
    }

    fn perturbed(p: &GaussianPolicy, seed: u64, size: f64) -> GaussianPolicy {
        let mut r = seeded(seed);
        let mut q = p.clone();
        let theta: Vec<f64> = p
            .params()
            .iter()
            .map(|x| x + size * r.random_range(-1.0..1.0))
            .collect();
        q.set_params(&theta);
        q
    }

    /// A small symmetry of 3 observations and 2 actions: the first observation changes sign,
    /// the other two swap, and so do the actions.
    fn small_mirror() -> Mirror {
        Mirror {
            obs: vec![(0, -1.0), (2, 1.0), (1, 1.0)],
            act: vec![(1, 1.0), (0, 1.0)],
        }
    }

    /// The policy as made, and the same weights made mirror-symmetric.
    fn both_kinds(p: GaussianPolicy) -> [GaussianPolicy; 2] {
        let mut s = p.clone();
        s.symmetry = Some(small_mirror());
        [p, s]
    }

    #[test]
    fn surrogate_gradient_matches_finite_differences() {
        for base in both_kinds(GaussianPolicy::new(3, &[4], 2, -0.3, &mut seeded(1))) {
            surrogate_gradient_check(base);
        }
    }

    fn surrogate_gradient_check(base: GaussianPolicy) {
        let dat = data(&base, 12, 2);
        let old_logp = base.log_prob(&dat.obs, &dat.actions, dat.n);
        let p = perturbed(&base, 3, 0.1); // away from θ_old, so the ratio is not 1
        let (_, g) = surrogate_and_grad(&p, &batch(&dat), &old_logp);
        let theta = p.params();
        for k in 0..theta.len() {
            let h = 1e-6;
            let at = |dx: f64| {
                let mut q = p.clone();
                let mut t = theta.clone();
                t[k] += dx;
                q.set_params(&t);
                surrogate_and_grad(&q, &batch(&dat), &old_logp).0
            };
            let fd = (at(h) - at(-h)) / (2.0 * h);
            assert!(
                (fd - g[k]).abs() < 1e-6 * (1.0 + fd.abs()),
                "param {k}: {} vs fd {fd}",
                g[k]
            );
        }
    }

    /// ∇_θ' mean KL(π_θ ‖ π_θ') in closed form, for the finite-difference Fisher check.
    fn kl_grad(old: &GaussianPolicy, new: &GaussianPolicy, obs: &[f64], n: usize) -> Vec<f64> {
        let d = new.act_dim();
        let mo = old.means(obs, n);
        let tr = new.trace(obs, n);
        let mn = tr.output().to_vec();
        let mut dmean = vec![0.0; mn.len()];
        let mut dls = vec![0.0; d];
        for i in 0..n {
            for j in 0..d {
                let var1 = libm::exp(2.0 * new.log_std[j]);
                let var0 = libm::exp(2.0 * old.log_std[j]);
                let diff = mn[i * d + j] - mo[i * d + j];
                dmean[i * d + j] = diff / var1 / n as f64;
                dls[j] += (1.0 - (var0 + diff * diff) / var1) / n as f64;
            }
        }
        let mut g = new.mean_backward(&tr, &dmean);
        g.extend(dls);
        g
    }

    #[test]
    fn kl_gradient_formula_matches_finite_differences_of_the_kl() {
        for old in both_kinds(GaussianPolicy::new(3, &[5], 2, -0.2, &mut seeded(30))) {
            kl_gradient_check(old);
        }
    }

    fn kl_gradient_check(old: GaussianPolicy) {
        let new = perturbed(&old, 31, 0.2);
        let dat = data(&old, 6, 32);
        let mo = old.means(&dat.obs, dat.n);
        let g = kl_grad(&old, &new, &dat.obs, dat.n);
        let theta = new.params();
        for k in 0..theta.len() {
            let at = |dx: f64| {
                let mut q = new.clone();
                let mut t = theta.clone();
                t[k] += dx;
                q.set_params(&t);
                q.mean_kl_from(&mo, &old.log_std, &q.means(&dat.obs, dat.n))
            };
            let fd = (at(1e-6) - at(-1e-6)) / 2e-6;
            assert!(
                (fd - g[k]).abs() < 1e-6 * (1.0 + fd.abs()),
                "param {k}: {} vs {fd}",
                g[k]
            );
        }
    }

    #[test]
    fn fisher_vector_product_matches_finite_difference_of_the_kl_gradient() {
        // The Fisher matrix is the Hessian of θ' ↦ KL(π_θ ‖ π_θ') at θ' = θ.
        let kinds = [vec![], vec![5], vec![4, 3]]
            .into_iter()
            .flat_map(|h| both_kinds(GaussianPolicy::new(3, &h, 2, -0.4, &mut seeded(10))));
        for p in kinds {
            let hidden = (p.mean.sizes.clone(), p.symmetry.is_some());
            let p = perturbed(&p, 11, 0.3);
            let dat = data(&p, 9, 12);
            let mut r = seeded(13);
            let v: Vec<f64> = (0..p.num_params())
                .map(|_| r.random_range(-1.0..1.0))
                .collect();
            let fv = fisher_vector_product(&p, &p.trace(&dat.obs, dat.n), &v, 0.0);
            let h = 1e-5;
            let shifted = |s: f64| {
                let mut q = p.clone();
                let t: Vec<f64> = p.params().iter().zip(&v).map(|(a, b)| a + s * b).collect();
                q.set_params(&t);
                kl_grad(&p, &q, &dat.obs, dat.n)
            };
            let (up, down) = (shifted(h), shifted(-h));
            for k in 0..fv.len() {
                let fd = (up[k] - down[k]) / (2.0 * h);
                assert!(
                    (fd - fv[k]).abs() < 1e-6 * (1.0 + fd.abs()),
                    "{hidden:?} {k}: fvp {} vs fd {fd}",
                    fv[k]
                );
            }
            let damped = fisher_vector_product(&p, &p.trace(&dat.obs, dat.n), &v, 0.1);
            for k in 0..fv.len() {
                assert!((damped[k] - fv[k] - 0.1 * v[k]).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn accepted_steps_respect_the_kl_bound_and_improve() {
        for (seed, hidden) in [(20, vec![]), (21, vec![6]), (22, vec![8, 4])] {
            let mut p = GaussianPolicy::new(4, &hidden, 2, -0.5, &mut seeded(seed));
            for round in 0..3 {
                let dat = data(&p, 200, seed * 10 + round);
                let before = p.clone();
                let cfg = TrpoConfig::default();
                let diag = trpo_step(&mut p, &batch(&dat), &cfg);
                assert!(
                    diag.accepted,
                    "seed {seed} round {round}: {:?}",
                    diag.rejection
                );
                assert!(diag.kl <= cfg.max_kl, "KL {} > {}", diag.kl, cfg.max_kl);
                assert!(diag.actual_improvement > 0.0);
                let kl = p.mean_kl_from(
                    &before.means(&dat.obs, dat.n),
                    &before.log_std,
                    &p.means(&dat.obs, dat.n),
                );
                assert!((kl - diag.kl).abs() < 1e-15 && kl <= cfg.max_kl);
                assert!(
                    !diag.cg_residuals.is_empty() && diag.cg_residuals.len() <= cfg.cg_iterations
                );
            }
        }
    }

    #[test]
    fn a_step_with_no_acceptable_fraction_restores_the_parameters_bit_for_bit() {
        let mut p = GaussianPolicy::new(3, &[5], 1, -0.3, &mut seeded(40));
        let dat = data(&p, 50, 41);
        let before = p.params();
        // A KL bound no step can meet after backtracking: every fraction is rejected.
        let cfg = TrpoConfig {
            max_kl: 1e-300,
            max_backtracks: 3,
            ..TrpoConfig::default()
        };
        let diag = trpo_step(&mut p, &batch(&dat), &cfg);
        assert!(!diag.accepted && diag.rejection.is_some());
        assert_eq!(diag.backtracks, 3);
        let after = p.params();
        assert!(
            before
                .iter()
                .zip(&after)
                .all(|(a, b)| a.to_bits() == b.to_bits())
        );
    }

    #[test]
    fn a_nan_in_the_batch_is_rejected_and_the_parameters_kept() {
        let mut p = GaussianPolicy::new(3, &[4], 1, -0.3, &mut seeded(50));
        for field in 0..3 {
            let mut dat = data(&p, 30, 51);
            match field {
                0 => dat.obs[7] = f64::NAN,
                1 => dat.actions[3] = f64::INFINITY,
                _ => dat.advantages[5] = f64::NAN,
            }
            let before = p.params();
            let diag = trpo_step(&mut p, &batch(&dat), &TrpoConfig::default());
            assert!(!diag.accepted);
            assert!(
                diag.rejection
                    .as_deref()
                    .unwrap_or("")
                    .contains("non-finite"),
                "{:?}",
                diag.rejection
            );
            assert!(
                before
                    .iter()
                    .zip(p.params())
                    .all(|(a, b)| a.to_bits() == b.to_bits())
            );
        }
    }

    #[test]
    fn subsampled_fisher_products_use_every_kth_sample() {
        assert_eq!(
            (
                fvp_stride(0.25),
                fvp_stride(1.0),
                fvp_stride(0.0),
                fvp_stride(0.3)
            ),
            (4, 1, 1, 3)
        );
        // The subsample taken from the batch's trace is the trace of the subsample, bit for
        // bit, for a plain and a symmetric policy.
        for p in both_kinds(GaussianPolicy::new(3, &[5], 2, -0.2, &mut seeded(31))) {
            let mut r = seeded(32);
            let obs: Vec<f64> = (0..3 * 10).map(|_| r.random_range(-1.0..1.0)).collect();
            let picked: Vec<f64> = obs.chunks_exact(3).step_by(4).flatten().copied().collect();
            let (from_batch, own) = (p.trace(&obs, 10).every(4), p.trace(&picked, 3));
            assert_eq!(from_batch.n, 3);
            assert_eq!(from_batch.output(), own.output());
            let v: Vec<f64> = (0..p.num_params()).map(|i| (i as f64).sin()).collect();
            let bits = |t: &PolicyTrace| -> Vec<u64> {
                fisher_vector_product(&p, t, &v, 0.1)
                    .iter()
                    .map(|x| x.to_bits())
                    .collect()
            };
            assert_eq!(bits(&from_batch), bits(&own));
        }
    }
}
