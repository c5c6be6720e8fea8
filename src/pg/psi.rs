//! The choices of Ψ in the policy-gradient estimate g = Σ_t Ψ_t ∇_θ log π(a_t|s_t), scored on
//! the same sampled episodes against the exact gradient.
//!
//! The estimates run over whole undiscounted episodes (γ = 1) of the bench's chain, so every
//! choice but "δ with V̂" is unbiased for ∇J; δ with V̂ is biased whenever V̂ ≠ V^π.

use super::exact::{PgProblem, preference_theta};
use crate::estimators::{StepEnd, discounted_returns, td_residuals};
use crate::mdp::solve_values;
use crate::mdp::{CriticError, ExactValues, Path, Policy, Trajectories, path_inputs_into};

/// One choice of Ψ_t (the paper's list, eq. 1, plus δ with an imperfect critic).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Psi {
    /// Σ_{t'≥0} r_{t'}: the whole episode's return, for every step.
    TotalReturn,
    /// Σ_{t'≥t} r_{t'}: the reward that follows the action.
    RewardToGo,
    /// Σ_{t'≥t} r_{t'} − V^π(s_t): reward-to-go with the true value as baseline.
    RewardToGoBaseline,
    /// Q^π(s_t, a_t), known exactly on the bench.
    Q,
    /// A^π(s_t, a_t) = Q^π − V^π, known exactly on the bench.
    Advantage,
    /// δ_t = r_t + V^π(s_{t+1}) − V^π(s_t) with the true value.
    TdExact,
    /// δ_t with the approximate critic V̂ in place of V^π.
    TdCritic,
}

impl Psi {
    /// Every choice, in the order the chart lists them.
    pub const ALL: [Psi; 7] = [
        Psi::TotalReturn,
        Psi::RewardToGo,
        Psi::RewardToGoBaseline,
        Psi::Q,
        Psi::Advantage,
        Psi::TdExact,
        Psi::TdCritic,
    ];

    /// A short label for charts.
    pub fn label(self) -> &'static str {
        match self {
            Psi::TotalReturn => "total return",
            Psi::RewardToGo => "reward-to-go",
            Psi::RewardToGoBaseline => "to-go − V^π",
            Psi::Q => "Q^π",
            Psi::Advantage => "A^π",
            Psi::TdExact => "δ with V^π",
            Psi::TdCritic => "δ with critic",
        }
    }

    /// Whether theory says the estimate is unbiased for ∇J (with any critic).
    pub fn unbiased(self) -> bool {
        self != Psi::TdCritic
    }

    fn index(self) -> usize {
        Psi::ALL
            .iter()
            .position(|p| *p == self)
            .expect("ALL lists every Ψ")
    }
}

/// Running per-component sums of per-episode gradient estimates g_i ∈ R^D.
#[derive(Clone, Debug, PartialEq)]
pub struct GradientStats {
    /// Number of episodes n.
    pub n: usize,
    sum: Vec<f64>,
    sum_sq: Vec<f64>,
}

impl GradientStats {
    /// No episodes yet, `dim` components.
    pub fn new(dim: usize) -> Self {
        GradientStats {
            n: 0,
            sum: vec![0.0; dim],
            sum_sq: vec![0.0; dim],
        }
    }

    /// Adds one episode's estimate.
    pub fn push(&mut self, g: &[f64]) {
        self.n += 1;
        for ((s, q), x) in self.sum.iter_mut().zip(&mut self.sum_sq).zip(g) {
            *s += x;
            *q += x * x;
        }
    }

    /// Forgets every episode.
    pub fn clear(&mut self) {
        self.n = 0;
        self.sum.iter_mut().for_each(|x| *x = 0.0);
        self.sum_sq.iter_mut().for_each(|x| *x = 0.0);
    }

    /// The mean estimate ḡ, per component.
    pub fn mean(&self) -> Vec<f64> {
        let n = self.n.max(1) as f64;
        self.sum.iter().map(|s| s / n).collect()
    }

    /// The unbiased sample variance of each component (0 for fewer than two episodes).
    pub fn variances(&self) -> Vec<f64> {
        if self.n < 2 {
            return vec![0.0; self.sum.len()];
        }
        let n = self.n as f64;
        self.sum
            .iter()
            .zip(&self.sum_sq)
            .map(|(s, q)| ((q - s * s / n) / (n - 1.0)).max(0.0))
            .collect()
    }

    /// Σ_j Var(g_j): the total variance of one episode's estimate, in (reward·logit⁻¹)².
    pub fn total_variance(&self) -> f64 {
        self.variances().iter().sum()
    }

    /// ‖ḡ − g_exact‖: the measured bias (Euclidean norm over the components).
    pub fn bias(&self, exact: &[f64]) -> f64 {
        self.mean()
            .iter()
            .zip(exact)
            .map(|(m, e)| (m - e) * (m - e))
            .sum::<f64>()
            .sqrt()
    }

    /// √(Σ_j Var(g_j) / n): the size ‖ḡ − g_exact‖ has from sampling alone when there is no
    /// bias (its root-mean-square value).
    pub fn noise_floor(&self) -> f64 {
        (self.total_variance() / self.n.max(1) as f64).sqrt()
    }

    /// The largest |ḡ_j − g_j| / SE_j over components with nonzero variance, in standard errors.
    pub fn worst_z(&self, exact: &[f64]) -> f64 {
        let n = self.n.max(1) as f64;
        self.mean()
            .iter()
            .zip(self.variances())
            .zip(exact)
            .filter(|((_, v), _)| *v > 0.0)
            .map(|((m, v), e)| (m - e).abs() / (v / n).sqrt())
            .fold(0.0, f64::max)
    }
}

/// Sums that give the statistics of "δ with V̂" for any critic V̂ = V^π + e without revisiting
/// the episodes.
///
/// δ̂_t = δ_t + e(s_{t+1}) − e(s_t), so an episode's estimate is linear in e:
/// g_i(e) = g_i(0) + M_i e with M_i = Σ_t ∇log π(a_t|s_t) (1_{s_{t+1}} − 1_{s_t})ᵀ (D×S), and
/// g_i(0) is the estimate with V^π. Its per-component sums and sums of squares then need only
/// Σ M_i, Σ g_i(0)_j M_i[j,·] and Σ M_i[j,·]ᵀ M_i[j,·].
#[derive(Clone, Debug, PartialEq)]
struct CriticMoments {
    dim: usize,
    states: usize,
    /// Σ_i M_i, D×S row-major.
    m: Vec<f64>,
    /// Σ_i g_i(0)_j M_i[j,·], D×S.
    gm: Vec<f64>,
    /// Σ_i M_i[j,·]ᵀ M_i[j,·] for each j, D×S×S.
    mm: Vec<f64>,
    /// Scratch for one episode's M_i.
    one: Vec<f64>,
}

impl CriticMoments {
    fn new(dim: usize, states: usize) -> Self {
        CriticMoments {
            dim,
            states,
            m: vec![0.0; dim * states],
            gm: vec![0.0; dim * states],
            mm: vec![0.0; dim * states * states],
            one: vec![0.0; dim * states],
        }
    }

    fn clear(&mut self) {
        for v in [&mut self.m, &mut self.gm, &mut self.mm] {
            v.iter_mut().for_each(|x| *x = 0.0);
        }
    }

    /// Adds one episode, given its estimate with V^π (`g0`).
    fn push(&mut self, policy: &Policy, path: &Path, g0: &[f64]) {
        let (na, ns) = (policy.n_actions(), self.states);
        self.one.iter_mut().for_each(|x| *x = 0.0);
        for t in 0..path.rewards.len() {
            let (s, a) = (path.states[t] as usize, path.actions[t] as usize);
            let next = path
                .states
                .get(t + 1)
                .map_or(path.last_state, |x| *x as usize);
            for b in 0..na {
                let phi = policy.softmax_grad_log_prob(s, a, b);
                let row = (s * na + b) * ns;
                self.one[row + next] += phi;
                self.one[row + s] -= phi;
            }
        }
        for (j, g) in g0.iter().enumerate().take(self.dim) {
            let row = &self.one[j * ns..(j + 1) * ns];
            if row.iter().all(|x| *x == 0.0) {
                continue; // a state the episode never visited
            }
            for (k, x) in row.iter().enumerate() {
                self.m[j * ns + k] += x;
                self.gm[j * ns + k] += g * x;
                for (l, y) in row.iter().enumerate() {
                    self.mm[(j * ns + k) * ns + l] += x * y;
                }
            }
        }
    }

    /// The statistics of δ with V^π + `e`, from those of δ with V^π (`base`).
    fn stats(&self, base: &GradientStats, e: &[f64]) -> GradientStats {
        let ns = self.states;
        let mut out = base.clone();
        for j in 0..self.dim {
            let dot = |v: &[f64]| v.iter().zip(e).map(|(a, b)| a * b).sum::<f64>();
            let me = dot(&self.m[j * ns..(j + 1) * ns]);
            let gme = dot(&self.gm[j * ns..(j + 1) * ns]);
            let quad: f64 = (0..ns)
                .map(|k| e[k] * dot(&self.mm[(j * ns + k) * ns..(j * ns + k + 1) * ns]))
                .sum();
            out.sum[j] += me;
            out.sum_sq[j] += 2.0 * gme + quad;
        }
        out
    }
}

/// The per-step Ψ_t of every choice along one episode, reused between episodes.
#[derive(Clone, Debug, Default)]
struct Scratch {
    ends: Vec<StepEnd>,
    v_true: Vec<f64>,
    v_hat: Vec<f64>,
    to_go: Vec<f64>,
    delta: Vec<f64>,
    delta_hat: Vec<f64>,
}

/// What the Ψ's are computed from: the policy, its exact values and the critic.
struct Context<'a> {
    policy: &'a Policy,
    exact: &'a ExactValues,
    critic: &'a [f64],
}

impl Context<'_> {
    /// Fills `out` (D = S·A) with Σ_t Ψ_t ∇_θ log π(a_t|s_t) for `psi` on `path`.
    fn gradient(&self, path: &Path, psi: Psi, sc: &mut Scratch, out: &mut [f64]) {
        out.iter_mut().for_each(|x| *x = 0.0);
        let na = self.policy.n_actions();
        for t in 0..path.rewards.len() {
            let (s, a) = (path.states[t] as usize, path.actions[t] as usize);
            let value = match psi {
                Psi::TotalReturn => sc.to_go[0],
                Psi::RewardToGo => sc.to_go[t],
                Psi::RewardToGoBaseline => sc.to_go[t] - sc.v_true[t],
                Psi::Q => self.exact.q_value(s, a),
                Psi::Advantage => self.exact.advantage(s, a),
                Psi::TdExact => sc.delta[t],
                Psi::TdCritic => sc.delta_hat[t],
            };
            for b in 0..na {
                out[s * na + b] += value * self.policy.softmax_grad_log_prob(s, a, b);
            }
        }
    }

    /// Computes the returns and residuals of `path` (through [`crate::estimators`]).
    fn prepare(&self, path: &Path, sc: &mut Scratch) {
        path_inputs_into(path, &self.exact.v, &mut sc.v_true, &mut sc.ends);
        sc.to_go = discounted_returns(path.rewards, &sc.ends, 0.0, 1.0);
        sc.delta = td_residuals(path.rewards, &sc.v_true, &sc.ends, 0.0, 1.0);
        path_inputs_into(path, self.critic, &mut sc.v_hat, &mut sc.ends);
        sc.delta_hat = td_residuals(path.rewards, &sc.v_hat, &sc.ends, 0.0, 1.0);
    }
}

/// Longest episode, in steps: the chain ends long before (tens of steps on average).
const MAX_STEPS: usize = 5000;
/// Most episodes kept; "Sample" stops adding beyond it, so memory stays bounded (the chain's
/// episodes average about fifty steps of 16 bytes each).
pub const MAX_EPISODES: usize = 5_000;
/// A new policy or seed redraws at most this many episodes, for the same reason.
pub const REDRAW: usize = 100;

/// The Ψ experiment: a softmax policy on the chain, sampled episodes, and the statistics of
/// every Ψ's gradient estimate against the exact gradient.
#[derive(Clone, Debug)]
pub struct PsiExperiment {
    problem: PgProblem,
    beta: f64,
    policy: Policy,
    exact: ExactValues,
    gradient: Vec<f64>,
    critic_error: CriticError,
    critic: Vec<f64>,
    seed: u64,
    paths: Trajectories,
    stats: Vec<GradientStats>,
    moments: CriticMoments,
}

impl PsiExperiment {
    /// The chain with a policy preferring "right" by logit `beta` (β ≥ 0.2 keeps episodes
    /// short), the critic V̂ = V^π + `critic_error`, episodes seeded by `seed`.
    pub fn new(beta: f64, critic_error: CriticError, seed: u64) -> Self {
        let problem = PgProblem::chain();
        let dim = problem.n_params();
        let mut e = PsiExperiment {
            policy: problem.policy(&vec![0.0; dim]),
            exact: solve_values(&problem.mdp, &problem.policy(&vec![0.0; dim]), 1.0)
                .expect("the uniform policy ends episodes"),
            gradient: vec![0.0; dim],
            critic: Vec::new(),
            stats: vec![GradientStats::new(dim); Psi::ALL.len()],
            moments: CriticMoments::new(dim, problem.mdp.n_states()),
            paths: Trajectories::new(),
            problem,
            beta,
            critic_error,
            seed,
        };
        e.set_beta(beta);
        e
    }

    /// Changes the policy's preference β for "right" (logits); the episodes are redrawn from
    /// scratch, as many as there were up to [`REDRAW`].
    pub fn set_beta(&mut self, beta: f64) {
        self.beta = beta;
        let theta = preference_theta(self.problem.mdp.n_states(), beta);
        self.policy = self.problem.policy(&theta);
        self.exact = solve_values(&self.problem.mdp, &self.policy, 1.0)
            .expect("a policy that prefers right ends every episode");
        self.gradient = self
            .problem
            .exact_gradient(&theta, 1.0)
            .expect("the visitation exists when episodes end");
        self.refresh_critic();
        self.redraw();
    }

    /// Changes the critic's error; only δ with V̂ changes, and its statistics come from sums
    /// kept while sampling (no episode is revisited, so the cost does not grow with their number).
    pub fn set_critic(&mut self, critic_error: CriticError) {
        self.critic_error = critic_error;
        self.refresh_critic();
        let e: Vec<f64> = self
            .critic
            .iter()
            .zip(&self.exact.v)
            .map(|(c, v)| c - v)
            .collect();
        let base = &self.stats[Psi::TdExact.index()];
        self.stats[Psi::TdCritic.index()] = self.moments.stats(base, &e);
    }

    /// Changes the seed; the episodes are redrawn, as many as there were up to [`REDRAW`].
    pub fn set_seed(&mut self, seed: u64) {
        self.seed = seed;
        self.redraw();
    }

    /// Draws `count` more episodes (up to [`MAX_EPISODES`] in all) and scores them.
    pub fn sample(&mut self, count: usize) {
        let from = self.paths.len();
        let count = count.min(MAX_EPISODES - from);
        self.problem.sample_episodes(
            &mut self.paths,
            &self.policy,
            self.seed,
            (from as u64, count as u64),
            MAX_STEPS,
        );
        self.score(from);
    }

    /// Forgets every episode.
    pub fn reset(&mut self) {
        self.paths.clear();
        self.stats.iter_mut().for_each(GradientStats::clear);
        self.moments.clear();
    }

    /// Number of episodes sampled.
    pub fn episodes(&self) -> usize {
        self.paths.len()
    }

    /// Total steps over all episodes.
    pub fn steps(&self) -> usize {
        self.paths.total_steps()
    }

    /// The statistics of `psi`'s estimates.
    pub fn stats(&self, psi: Psi) -> &GradientStats {
        &self.stats[psi.index()]
    }

    /// ∇J, the exact gradient (policy gradient theorem, undiscounted).
    pub fn exact_gradient(&self) -> &[f64] {
        &self.gradient
    }

    /// The problem (MDP and start distribution).
    pub fn problem(&self) -> &PgProblem {
        &self.problem
    }

    /// The policy's logits θ.
    pub fn theta(&self) -> Vec<f64> {
        preference_theta(self.problem.mdp.n_states(), self.beta)
    }

    /// The current policy.
    pub fn policy(&self) -> &Policy {
        &self.policy
    }

    /// The critic V̂ per state.
    pub fn critic(&self) -> &[f64] {
        &self.critic
    }

    /// The critic's error, V̂ − V^π, as set.
    pub fn critic_error(&self) -> CriticError {
        self.critic_error
    }

    /// The current policy's exact values (γ = 1).
    pub fn exact(&self) -> &ExactValues {
        &self.exact
    }

    /// The seed of the episodes.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    fn refresh_critic(&mut self) {
        self.critic = self
            .critic_error
            .apply(&self.exact.v, self.problem.mdp.terminal());
    }

    fn redraw(&mut self) {
        let n = self.paths.len().min(REDRAW);
        self.reset();
        self.sample(n);
    }

    /// Adds every Ψ's estimates for episodes `from…` to the statistics.
    fn score(&mut self, from: usize) {
        let ctx = Context {
            policy: &self.policy,
            exact: &self.exact,
            critic: &self.critic,
        };
        let mut sc = Scratch::default();
        let mut g = vec![0.0; self.problem.n_params()];
        for i in from..self.paths.len() {
            let path = self.paths.path(i);
            if path.rewards.is_empty() {
                continue;
            }
            ctx.prepare(&path, &mut sc);
            for psi in Psi::ALL {
                ctx.gradient(&path, psi, &mut sc, &mut g);
                self.stats[psi.index()].push(&g);
                if psi == Psi::TdExact {
                    self.moments.push(&self.policy, &path, &g);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mdp::ErrorKind;

    #[test]
    fn unbiased_choices_converge_to_the_exact_gradient() {
        let critic = CriticError::of_kind(ErrorKind::Noise, 2.0, 3);
        let mut e = PsiExperiment::new(0.6, critic, 11);
        e.sample(2000);
        assert_eq!(e.episodes(), 2000);
        let g = e.exact_gradient().to_vec();
        for psi in Psi::ALL {
            let s = e.stats(psi);
            println!(
                "{:>14}: bias {:.4} (noise floor {:.4}), variance {:.3}, worst z {:.2}",
                psi.label(),
                s.bias(&g),
                s.noise_floor(),
                s.total_variance(),
                s.worst_z(&g)
            );
            if psi.unbiased() {
                assert!(
                    s.worst_z(&g) < 4.0,
                    "{}: z = {}",
                    psi.label(),
                    s.worst_z(&g)
                );
            }
        }
        // The wrong critic's δ misses the gradient by many standard errors.
        let wrong = e.stats(Psi::TdCritic);
        assert!(wrong.bias(&g) > 5.0 * wrong.noise_floor());
        assert!(wrong.worst_z(&g) > 6.0);
        // Variance falls along the paper's list: total return is the noisiest, A^π beats Q^π.
        let var = |p| e.stats(p).total_variance();
        assert!(var(Psi::TotalReturn) > var(Psi::RewardToGo));
        assert!(var(Psi::RewardToGo) > var(Psi::RewardToGoBaseline));
        assert!(var(Psi::Q) > var(Psi::Advantage));
    }

    #[test]
    fn critic_changes_match_scoring_from_scratch() {
        // The moment sums give the same statistics as sampling afresh with the new critic.
        let mut e = PsiExperiment::new(0.5, CriticError::NONE, 9);
        e.sample(300);
        for (kind, size) in [
            (ErrorKind::Noise, 1.3),
            (ErrorKind::Offset, -2.0),
            (ErrorKind::Scale, 0.4),
        ] {
            let c = CriticError::of_kind(kind, size, 21);
            e.set_critic(c);
            let mut fresh = PsiExperiment::new(0.5, c, 9);
            fresh.sample(300);
            let (x, y) = (e.stats(Psi::TdCritic), fresh.stats(Psi::TdCritic));
            let g = e.exact_gradient();
            assert!((x.bias(g) - y.bias(g)).abs() < 1e-9, "{kind:?}");
            let (vx, vy) = (x.total_variance(), y.total_variance());
            assert!((vx - vy).abs() < 1e-8 * vy, "{kind:?}: {vx} vs {vy}");
        }
    }

    #[test]
    fn a_perfect_critic_makes_both_deltas_agree() {
        let mut e = PsiExperiment::new(0.6, CriticError::NONE, 5);
        e.sample(200);
        assert_eq!(e.stats(Psi::TdCritic), e.stats(Psi::TdExact));
    }

    #[test]
    fn batches_and_resets_are_reproducible() {
        let mut a = PsiExperiment::new(0.8, CriticError::of_kind(ErrorKind::Offset, 1.0, 0), 2);
        a.sample(50);
        a.sample(50);
        let mut b = PsiExperiment::new(0.8, CriticError::of_kind(ErrorKind::Offset, 1.0, 0), 2);
        b.sample(100);
        for psi in Psi::ALL {
            let (x, y) = (a.stats(psi).mean(), b.stats(psi).mean());
            for (p, q) in x.iter().zip(&y) {
                assert!((p - q).abs() < 1e-12 * (1.0 + p.abs()));
            }
        }
        // Re-scoring after a critic change equals scoring from scratch with that critic.
        let c = CriticError::of_kind(ErrorKind::Noise, 0.5, 4);
        a.set_critic(c);
        let mut fresh = PsiExperiment::new(0.8, c, 2);
        fresh.sample(100);
        let (x, y) = (a.stats(Psi::TdCritic), fresh.stats(Psi::TdCritic));
        for (p, q) in x.mean().iter().zip(y.mean()) {
            assert!((p - q).abs() < 1e-9 * (1.0 + q.abs()), "mean {p} vs {q}");
        }
        for (p, q) in x.variances().iter().zip(y.variances()) {
            assert!(
                (p - q).abs() < 1e-7 * (1.0 + q.abs()),
                "variance {p} vs {q}"
            );
        }
        a.reset();
        assert_eq!(a.episodes(), 0);
        assert_eq!(a.stats(Psi::Q).n, 0);
    }
}
