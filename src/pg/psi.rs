//! The choices of Ψ in the policy-gradient estimate g = Σ_t Ψ_t ∇_θ log π(a_t|s_t), scored on
//! the same sampled episodes against the exact gradient.
//!
//! The estimates run over whole undiscounted episodes (γ = 1) of the bench's chain, so every
//! choice but "δ with V̂" is unbiased for ∇J; δ with V̂ is biased whenever V̂ ≠ V^π.

use super::exact::{PgProblem, preference_theta};
use crate::estimators::{StepEnd, discounted_returns, td_residuals};
use crate::mdp::sampler::path_seed;
use crate::mdp::solve_values;
use crate::mdp::{CriticError, ExactValues, Path, Policy, Start, Trajectories, sample_into};
use crate::rng;
use rand::RngExt;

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
        let n = path.rewards.len();
        let states = || path.states.iter().map(|s| *s as usize);
        sc.v_true.clear();
        sc.v_true.extend(states().map(|s| self.exact.value(s)));
        sc.v_hat.clear();
        sc.v_hat.extend(states().map(|s| self.critic[s]));
        let end = |v: f64| {
            if path.terminated {
                StepEnd::Terminated
            } else {
                StepEnd::Truncated { next_value: v }
            }
        };
        sc.ends.clear();
        sc.ends.resize(n, StepEnd::Continues);
        sc.ends[n - 1] = end(self.exact.value(path.last_state));
        sc.to_go = discounted_returns(path.rewards, &sc.ends, 0.0, 1.0);
        sc.delta = td_residuals(path.rewards, &sc.v_true, &sc.ends, 0.0, 1.0);
        sc.ends[n - 1] = end(self.critic[path.last_state]);
        sc.delta_hat = td_residuals(path.rewards, &sc.v_hat, &sc.ends, 0.0, 1.0);
    }
}

/// Longest episode, in steps: the chain ends long before (tens of steps on average).
const MAX_STEPS: usize = 5000;
/// Most episodes kept; "Sample" stops adding beyond it so memory stays bounded.
pub const MAX_EPISODES: usize = 20_000;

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
    /// scratch, as many as there were.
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

    /// Changes the critic's error; only δ with V̂ is re-scored, on the same episodes.
    pub fn set_critic(&mut self, critic_error: CriticError) {
        self.critic_error = critic_error;
        self.refresh_critic();
        let k = Psi::TdCritic.index();
        self.stats[k].clear();
        self.score(0, &[Psi::TdCritic]);
    }

    /// Changes the seed; the episodes are redrawn, as many as there were.
    pub fn set_seed(&mut self, seed: u64) {
        self.seed = seed;
        self.redraw();
    }

    /// Draws `count` more episodes (up to [`MAX_EPISODES`] in all) and scores them.
    pub fn sample(&mut self, count: usize) {
        let from = self.paths.len();
        let count = count.min(MAX_EPISODES - from);
        for i in from..from + count {
            let start = Start::State(self.start_state(i as u64));
            let mdp = &self.problem.mdp;
            sample_into(
                &mut self.paths,
                mdp,
                &self.policy,
                start,
                MAX_STEPS,
                self.seed,
                (i as u64, 1),
            );
        }
        self.score(from, &Psi::ALL);
    }

    /// Forgets every episode.
    pub fn reset(&mut self) {
        self.paths.clear();
        self.stats.iter_mut().for_each(GradientStats::clear);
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

    /// The seed of the episodes.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// The start state of episode `i`: drawn from μ0 with its own generator, so episodes do
    /// not depend on how many were drawn at once.
    fn start_state(&self, i: u64) -> usize {
        let mut r = rng::seeded(path_seed(self.seed ^ 0x5747_4152_5453, i));
        let u: f64 = r.random();
        let mut cum = 0.0;
        for (s, p) in self.problem.start.iter().enumerate() {
            cum += p;
            if u < cum {
                return s;
            }
        }
        self.problem
            .start
            .iter()
            .rposition(|p| *p > 0.0)
            .unwrap_or(0)
    }

    fn refresh_critic(&mut self) {
        self.critic = self
            .critic_error
            .apply(&self.exact.v, self.problem.mdp.terminal());
    }

    fn redraw(&mut self) {
        let n = self.paths.len();
        self.reset();
        self.sample(n);
    }

    /// Adds the estimates of `which` for episodes `from…` to the statistics.
    fn score(&mut self, from: usize, which: &[Psi]) {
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
            for psi in which {
                ctx.gradient(&path, *psi, &mut sc, &mut g);
                self.stats[psi.index()].push(&g);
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
        e.sample(3000);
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
        assert_eq!(
            a.stats(Psi::TdCritic).mean(),
            fresh.stats(Psi::TdCritic).mean()
        );
        a.reset();
        assert_eq!(a.episodes(), 0);
        assert_eq!(a.stats(Psi::Q).n, 0);
    }
}
