//! A diagonal Gaussian policy: the mean comes from an MLP, the log standard deviation is a
//! learned vector independent of the state, and both are one parameter vector for TRPO.
//!
//! # Symmetric policies
//! Given a task's mirror map M (a signed permutation of observations and actions that is its own
//! inverse, [`Mirror`]), a policy can be made mirror-equivariant by construction: its mean is
//! μ(s) = ½·(f(s) + M f(M s)) with f the network, so μ(M s) = M μ(s) exactly, whatever the
//! weights (the "NET" architecture of Abdolhosseini et al., 2019, "On learning symmetric
//! locomotion"). Each leg is then driven by the same function of its own and the other leg's
//! state, so a learned gait cannot favour one leg by having learned the legs separately.

use crate::rl::mirror::Mirror;

use crate::rl::mlp::{Mlp, Trace};
use crate::rng::Rng;
use serde::{Deserialize, Serialize};

/// Version of the saved policy format; bump it when the fields change meaning.
pub const POLICY_FORMAT: u32 = 1;

/// ln(2π).
const LN_2PI: f64 = 1.837_877_066_409_345_5;

/// π_θ(a | s) = N(μ_θ(s), diag(exp(2·log_std))).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GaussianPolicy {
    /// Format version of this record ([`POLICY_FORMAT`] when written by this code).
    pub format: u32,
    /// The mean network μ_θ(s); a linear policy is an MLP without hidden layers.
    pub mean: Mlp,
    /// ln σ for each action dimension (σ in action units).
    pub log_std: Vec<f64>,
    /// The mirror map the mean is made equivariant to (see the module docs), in the units the
    /// network sees; none for a plain policy. Absent from the JSON of a plain policy.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub symmetry: Option<Mirror>,
}

/// The activations of one forward pass of a policy's mean over a batch, kept for the gradient
/// and the Fisher-vector products.
#[derive(Clone, Debug)]
pub struct PolicyTrace {
    /// Samples in the batch.
    pub n: usize,
    /// The network's pass: `n` rows, or `2n` for a symmetric policy (the states, then their
    /// mirror images).
    net: Trace,
    /// The symmetric policy's means ½(f(s) + M f(M s)), `n × act_dim`; none for a plain one
    /// (its means are the network's output).
    means: Option<Vec<f64>>,
}

impl PolicyTrace {
    /// The policy's means for the batch, row-major `n × act_dim`.
    pub fn output(&self) -> &[f64] {
        self.means.as_deref().unwrap_or_else(|| self.net.output())
    }

    /// The trace of every `k`-th sample (0, k, 2k, …): the same bits as the policy's trace of
    /// those samples, without a second forward pass.
    pub fn every(&self, k: usize) -> PolicyTrace {
        let picked: Vec<usize> = (0..self.n).step_by(k.max(1)).collect();
        let m = picked.len();
        // A symmetric policy's pass ran over the states, then their mirror images (symmetric
        // policies are the walker's: other builds leave this out).
        #[cfg(feature = "walker")]
        if let Some(means) = &self.means {
            let both: Vec<usize> = (0..2 * m)
                .map(|j| {
                    if j < m {
                        picked[j]
                    } else {
                        picked[j - m] + self.n
                    }
                })
                .collect();
            return PolicyTrace {
                n: m,
                net: self.net.select(&both),
                means: Some(crate::rl::mlp::pick_rows(
                    means,
                    means.len() / self.n.max(1),
                    &picked,
                )),
            };
        }
        PolicyTrace {
            n: m,
            net: self.net.select(&picked),
            means: None,
        }
    }
}

/// ½(f(s_i) + M f(M s_i)) for each i, from the network's outputs on the `n` states and then
/// their `n` mirror images (`f`, `2n × d`).
fn symmetric_means(mirror: &Mirror, f: &[f64], n: usize) -> Vec<f64> {
    let d = mirror.act.len();
    let (direct, mirrored) = f.split_at(n * d);
    let back = mirror.actions(mirrored);
    direct
        .iter()
        .zip(&back)
        .map(|(a, b)| 0.5 * (a + b))
        .collect()
}

/// The cotangent of the network's `2n` outputs for a cotangent `g` of the `n` symmetric means:
/// ½g for the direct rows, ½Mᵀg = ½Mg (M is a signed permutation and its own inverse) for the
/// mirrored ones.
fn split_cotangent(mirror: &Mirror, g: &[f64]) -> Vec<f64> {
    let mut out: Vec<f64> = g.iter().map(|x| 0.5 * x).collect();
    out.extend(mirror.actions(g).iter().map(|x| 0.5 * x));
    out
}

impl GaussianPolicy {
    /// A policy for `obs_dim` inputs and `act_dim` actions with the given hidden widths
    /// (empty: linear). The mean's last layer starts at 0.01 scale so early actions are
    /// mostly noise; σ starts at exp(`init_log_std`).
    pub fn new(
        obs_dim: usize,
        hidden: &[usize],
        act_dim: usize,
        init_log_std: f64,
        rng: &mut Rng,
    ) -> Self {
        let mut sizes = vec![obs_dim];
        sizes.extend_from_slice(hidden);
        sizes.push(act_dim);
        GaussianPolicy {
            format: POLICY_FORMAT,
            mean: Mlp::new(&sizes, 0.01, rng),
            log_std: vec![init_log_std; act_dim],
            symmetry: None,
        }
    }

    /// The mirror map the mean respects, if any. Only the walker trains symmetric policies, so
    /// a build without it (the widgets' module, which every chapter page downloads) compiles the
    /// symmetric paths out.
    pub fn mirror(&self) -> Option<&Mirror> {
        #[cfg(feature = "walker")]
        {
            self.symmetry.as_ref()
        }
        #[cfg(not(feature = "walker"))]
        {
            None
        }
    }

    /// The means μ(s) for `n` observations (row-major), `n × act_dim`.
    pub fn means(&self, obs: &[f64], n: usize) -> Vec<f64> {
        match self.mirror() {
            None => self.mean.forward(obs, n),
            Some(m) => {
                let both = [obs, &m.observations(obs)].concat();
                symmetric_means(m, &self.mean.forward(&both, 2 * n), n)
            }
        }
    }

    /// Observation width.
    pub fn obs_dim(&self) -> usize {
        self.mean.n_in()
    }

    /// Action width.
    pub fn act_dim(&self) -> usize {
        self.log_std.len()
    }

    /// Length of the flat parameter vector: the mean's parameters, then log σ.
    pub fn num_params(&self) -> usize {
        self.mean.params.len() + self.log_std.len()
    }

    /// The flat parameter vector θ = (mean parameters, log σ).
    pub fn params(&self) -> Vec<f64> {
        let mut p = self.mean.params.clone();
        p.extend_from_slice(&self.log_std);
        p
    }

    /// Sets θ from a flat vector laid out as [`GaussianPolicy::params`] returns it.
    pub fn set_params(&mut self, theta: &[f64]) {
        assert_eq!(theta.len(), self.num_params());
        let m = self.mean.params.len();
        self.mean.params.copy_from_slice(&theta[..m]);
        self.log_std.copy_from_slice(&theta[m..]);
    }

    /// The deterministic action μ_θ(s) for one observation (for evaluation and display).
    pub fn mean_action(&self, obs: &[f64]) -> Vec<f64> {
        self.means(obs, 1)
    }

    /// Samples a ~ N(μ_θ(s), σ²) for one observation.
    pub fn sample(&self, obs: &[f64], rng: &mut Rng) -> Vec<f64> {
        let mu = self.mean_action(obs);
        mu.iter()
            .zip(&self.log_std)
            .map(|(m, ls)| {
                let z = crate::normal::standard_normal(rng);
                m + libm::exp(*ls) * z
            })
            .collect()
    }

    /// ln π(a | s) for each sample, given the batch's means (row-major `n × act_dim`).
    pub fn log_prob_from_means(&self, means: &[f64], actions: &[f64]) -> Vec<f64> {
        let d = self.act_dim();
        let inv_std: Vec<f64> = self.log_std.iter().map(|l| libm::exp(-l)).collect();
        let norm: f64 = self.log_std.iter().sum::<f64>() + 0.5 * d as f64 * LN_2PI;
        means
            .chunks_exact(d)
            .zip(actions.chunks_exact(d))
            .map(|(m, a)| {
                let q: f64 = (0..d)
                    .map(|j| {
                        let z = (a[j] - m[j]) * inv_std[j];
                        z * z
                    })
                    .sum();
                -0.5 * q - norm
            })
            .collect()
    }

    /// ln π(a | s) for `n` observations and actions (both row-major).
    pub fn log_prob(&self, obs: &[f64], actions: &[f64], n: usize) -> Vec<f64> {
        self.log_prob_from_means(&self.means(obs, n), actions)
    }

    /// Entropy of π(· | s) in nats (the same for every state): Σ_j (ln σ_j + ½ ln 2πe).
    pub fn entropy(&self) -> f64 {
        self.log_std.iter().map(|l| l + 0.5 * (LN_2PI + 1.0)).sum()
    }

    /// Mean over the batch of KL(old ‖ self), given the old policy's means and log σ.
    pub fn mean_kl_from(&self, old_means: &[f64], old_log_std: &[f64], new_means: &[f64]) -> f64 {
        let d = self.act_dim();
        let n = new_means.len() / d;
        let total: f64 = old_means
            .chunks_exact(d)
            .zip(new_means.chunks_exact(d))
            .map(|(mo, mn)| gaussian_kl(mo, old_log_std, mn, &self.log_std))
            .sum();
        total / n as f64
    }

    /// Forward pass of the mean, with the trace the gradient and the Fisher products need.
    pub fn trace(&self, obs: &[f64], n: usize) -> PolicyTrace {
        match self.mirror() {
            None => PolicyTrace {
                n,
                net: self.mean.forward_trace(obs, n),
                means: None,
            },
            Some(m) => {
                let both = [obs, &m.observations(obs)].concat();
                let net = self.mean.forward_trace(&both, 2 * n);
                let means = Some(symmetric_means(m, net.output(), n));
                PolicyTrace { n, net, means }
            }
        }
    }

    /// Σ_i (dL/dμ_i)·∂μ_i/∂θ over the mean's parameters, given `dmean` = dL/dμ for every sample
    /// of `trace` (row-major `n × act_dim`).
    pub fn mean_backward(&self, trace: &PolicyTrace, dmean: &[f64]) -> Vec<f64> {
        match self.mirror() {
            None => self.mean.backward(&trace.net, dmean),
            Some(m) => self.mean.backward(&trace.net, &split_cotangent(m, dmean)),
        }
    }

    /// Σ_i J_iᵀ diag(w) J_i v with J_i = ∂μ_i/∂θ (the mean's parameters only), at `trace`.
    pub fn mean_jtwj_vp(&self, trace: &PolicyTrace, v: &[f64], w: &[f64]) -> Vec<f64> {
        match self.mirror() {
            None => self.mean.jtwj_vp(&trace.net, v, w),
            Some(m) => {
                // J v for the symmetric means, weighted, then pulled back through the same map.
                let jv = self.mean.jvp(&trace.net, v);
                let mut u = symmetric_means(m, &jv, trace.n);
                for (k, x) in u.iter_mut().enumerate() {
                    *x *= w[k % w.len()];
                }
                self.mean.backward(&trace.net, &split_cotangent(m, &u))
            }
        }
    }
}

/// KL(N(μ₀, σ₀²) ‖ N(μ₁, σ₁²)) for diagonal Gaussians, in nats:
/// Σ_j [ln σ₁/σ₀ + (σ₀² + (μ₀ − μ₁)²) / (2σ₁²) − ½].
pub fn gaussian_kl(mu0: &[f64], log_std0: &[f64], mu1: &[f64], log_std1: &[f64]) -> f64 {
    (0..mu0.len())
        .map(|j| {
            let var_ratio = libm::exp(2.0 * (log_std0[j] - log_std1[j]));
            let diff = (mu0[j] - mu1[j]) * libm::exp(-log_std1[j]);
            log_std1[j] - log_std0[j] + 0.5 * (var_ratio + diff * diff) - 0.5
        })
        .sum()
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)] // index loops read like the formulas they check
mod tests {
    use super::*;
    use crate::rng::seeded;
    use rand::RngExt;

    #[test]
    fn log_prob_matches_the_closed_form_density() {
        let mut p = GaussianPolicy::new(2, &[], 2, -0.3, &mut seeded(0));
        p.log_std = vec![-0.3, 0.4];
        let obs = [0.5, -1.0];
        let mu = p.mean_action(&obs);
        let a = [0.2, -0.7];
        let mut want = 0.0;
        for j in 0..2 {
            let s = libm::exp(p.log_std[j]);
            let dens = (-(a[j] - mu[j]).powi(2) / (2.0 * s * s)).exp()
                / (s * (2.0 * std::f64::consts::PI).sqrt());
            want += dens.ln();
        }
        let got = p.log_prob(&obs, &a, 1)[0];
        assert!((got - want).abs() < 1e-12, "{got} vs {want}");
    }

    #[test]
    fn kl_is_zero_for_equal_policies_and_matches_a_hand_value() {
        assert_eq!(gaussian_kl(&[1.0], &[0.2], &[1.0], &[0.2]), 0.0);
        // σ₀ = 1, σ₁ = e, Δμ = 1: 1 + (1 + 1)/(2e²) − ½.
        let want = 1.0 + 2.0 / (2.0 * std::f64::consts::E.powi(2)) - 0.5;
        let got = gaussian_kl(&[0.0], &[0.0], &[1.0], &[1.0]);
        assert!((got - want).abs() < 1e-14, "{got} vs {want}");
    }

    #[test]
    fn samples_have_the_policy_mean_and_std() {
        let mut p = GaussianPolicy::new(1, &[], 1, 0.0, &mut seeded(1));
        p.mean.params = vec![0.0, 2.0]; // μ(s) = 2
        p.log_std = vec![libm::log(0.5)];
        let mut r = seeded(2);
        let xs: Vec<f64> = (0..20_000).map(|_| p.sample(&[0.3], &mut r)[0]).collect();
        let m = xs.iter().sum::<f64>() / xs.len() as f64;
        let v = xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / xs.len() as f64;
        // Standard errors: 0.5/√20000 ≈ 0.0035 for the mean; ≈ 0.0025 for the variance.
        assert!((m - 2.0).abs() < 0.02, "mean {m}");
        assert!((v - 0.25).abs() < 0.015, "variance {v}");
    }

    #[test]
    #[cfg(feature = "walker")] // symmetric policies exist only in walker builds
    fn a_symmetric_mean_is_exactly_equivariant_and_a_plain_one_is_not() {
        // Observations: the first changes sign, the next two swap; the two actions swap.
        let mirror = Mirror {
            obs: vec![(0, -1.0), (2, 1.0), (1, 1.0)],
            act: vec![(1, 1.0), (0, 1.0)],
        };
        let plain = GaussianPolicy::new(3, &[6, 5], 2, 0.0, &mut seeded(8));
        let mut p = plain.clone();
        // Weights far from the small initial scale, so the network is clearly not symmetric.
        let mut r = seeded(9);
        let theta: Vec<f64> = (0..p.num_params())
            .map(|_| r.random_range(-1.0..1.0))
            .collect();
        p.set_params(&theta);
        let asym = p.clone();
        p.symmetry = Some(mirror.clone());
        for _ in 0..20 {
            let s: Vec<f64> = (0..3).map(|_| r.random_range(-2.0..2.0)).collect();
            let ms = mirror.observations(&s);
            assert_eq!(p.mean_action(&ms), mirror.actions(&p.mean_action(&s)));
            // The batch path agrees with the one-state path up to rounding.
            let both = p.means(&[s.as_slice(), &ms].concat(), 2);
            let one = p.mean_action(&s);
            assert!((both[0] - one[0]).abs() < 1e-12 && (both[1] - one[1]).abs() < 1e-12);
        }
        let s = [0.7, -0.3, 1.1];
        let gap = (asym.mean_action(&mirror.observations(&s))[0] - asym.mean_action(&s)[1]).abs();
        assert!(
            gap > 1e-3,
            "the plain network is not symmetric by accident: {gap}"
        );
        // A plain policy's JSON does not mention the field; a symmetric one's round-trips.
        assert!(!serde_json::to_string(&plain).unwrap().contains("symmetry"));
        let text = serde_json::to_string(&p).unwrap();
        assert_eq!(serde_json::from_str::<GaussianPolicy>(&text).unwrap(), p);
    }

    #[test]
    fn entropy_matches_the_closed_form() {
        let mut p = GaussianPolicy::new(3, &[4], 2, 0.0, &mut seeded(3));
        p.log_std = vec![0.1, -0.2];
        let want = 0.5 * (2.0 * std::f64::consts::PI * std::f64::consts::E * libm::exp(0.2)).ln()
            + 0.5 * (2.0 * std::f64::consts::PI * std::f64::consts::E * libm::exp(-0.4)).ln();
        assert!((p.entropy() - want).abs() < 1e-12);
    }

    #[test]
    fn params_round_trip_and_serde_round_trip() {
        let mut p = GaussianPolicy::new(4, &[5], 2, -0.5, &mut seeded(4));
        let mut r = seeded(5);
        let theta: Vec<f64> = (0..p.num_params())
            .map(|_| r.random_range(-1.0..1.0))
            .collect();
        p.set_params(&theta);
        assert_eq!(p.params(), theta);
        let text = serde_json::to_string(&p).expect("serialises");
        let back: GaussianPolicy = serde_json::from_str(&text).expect("deserialises");
        assert_eq!(back, p);
        assert!(text.contains("\"format\":1"));
    }
}
