//! The trainer: one call to [`Trainer::iterate`] runs one iteration of the paper's algorithm
//! (collect a batch, estimate advantages with the current V, TRPO on the policy, then fit V).
//!
//! No threads and no clocks: a browser Web Worker can call `iterate()` in a loop, and the same
//! seed gives the same bits on every target.
//!
//! ```
//! use gae_explained::envs::cartpole::CartPole;
//! use gae_explained::rl::agent::{TrainConfig, Trainer};
//!
//! let mut trainer = Trainer::new(CartPole::default(), TrainConfig::default(), 7);
//! let report = trainer.iterate();
//! assert_eq!(report.episodes, 20);
//! let action = trainer.act(&[0.0, 0.0, 0.01, 0.0]); // deterministic mean action
//! assert_eq!(action.len(), 1);
//! ```

use crate::envs::Env;
#[cfg(feature = "walker")]
use crate::rl::fit_order::{self, FittedValue};
use crate::rl::mirror::Mirror;
use crate::rl::mlp::Trace;
use crate::rl::policy::GaussianPolicy;
use crate::rl::rollout::Experience;
use crate::rl::rollout::{self, Batch, BatchSize, RunningNorm};
#[cfg(feature = "walker")]
use crate::rl::segments::{self, SegmentSpec};
use crate::rl::trpo::{PolicyBatch, TrpoConfig, TrpoDiagnostics, trpo_step};
use crate::rl::value::{self, ValueConfig, ValueDiagnostics, ValueFunction};
use crate::rng::{Rng, seeded};
#[cfg(feature = "walker")]
use rand::Rng as _;
use serde::{Deserialize, Serialize};

/// Version of the saved agent format.
pub const AGENT_FORMAT: u32 = 1;

/// What the policy gradient subtracts from the returns.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Baseline {
    /// A learned V_φ and GAE(γ, λ) advantages.
    ValueFunction,
    /// The paper's "no value function" curve: the mean return-to-go at each time index.
    TimeDependent,
}

/// Everything one training run is configured by. Defaults: the paper's cart-pole experiment.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrainConfig {
    /// Hidden widths of the policy's mean network; empty = linear (paper's cart-pole).
    pub policy_hidden: Vec<usize>,
    /// Hidden widths of the value network. Default [20] (paper's cart-pole).
    pub value_hidden: Vec<usize>,
    /// Initial ln σ of the policy. Default 0 (σ = 1, i.e. 10 N of noise on cart-pole); a choice
    /// of this project, the paper does not say.
    pub init_log_std: f64,
    /// Experience per iteration. Default 20 trajectories (paper's cart-pole).
    pub batch: BatchSize,
    /// Discount γ. Default 0.99 (paper's cart-pole).
    pub gamma: f64,
    /// GAE λ. Default 0.97 (inside the paper's best range; the λ sweep overrides it).
    pub lambda: f64,
    /// Learned value function or time-dependent baseline. Default: value function.
    pub baseline: Baseline,
    /// Normalise observations by running statistics. Default false (the paper's linear
    /// cart-pole policy sees the raw state).
    pub normalize_observations: bool,
    /// Standardise advantages to zero mean, unit std in each batch. Default true (authors' code).
    pub standardize_advantages: bool,
    /// Policy update settings.
    pub trpo: TrpoConfig,
    /// Value update settings.
    pub value: ValueConfig,
    /// A symmetry of the task: when set, the policy step also learns from every sample's
    /// mirror image (same advantage; see [`crate::rl::mirror`]). Default none (the paper's).
    #[serde(default)]
    pub mirror: Option<Mirror>,
    /// A symmetry the policy's mean is built to respect: μ(M s) = M μ(s) for every weight
    /// setting (see [`crate::rl::policy`]); the observation statistics are then kept symmetric
    /// too. Default none (the paper's plain network).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub symmetric_policy: Option<Mirror>,
    /// A batch of [`BatchSize::Steps`] is this many segments, each from a fresh episode start
    /// ([`crate::rl::segments`]), which any number of workers collect to the same bits.
    /// Default 1: one stream of episodes, the paper's layout (a trajectory-count batch is
    /// always one stream).
    #[serde(default = "one", skip_serializing_if = "is_one")]
    pub segments: usize,
}

fn one() -> usize {
    1
}

fn is_one(n: &usize) -> bool {
    *n == 1
}

impl Default for TrainConfig {
    fn default() -> Self {
        TrainConfig {
            policy_hidden: Vec::new(),
            value_hidden: vec![20],
            init_log_std: 0.0,
            batch: BatchSize::Trajectories(20),
            gamma: 0.99,
            lambda: 0.97,
            baseline: Baseline::ValueFunction,
            normalize_observations: false,
            standardize_advantages: true,
            trpo: TrpoConfig::default(),
            value: ValueConfig::default(),
            mirror: None,
            symmetric_policy: None,
            segments: 1,
        }
    }
}

/// What a trained agent is made of; serialise it to save, deserialise to load.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Agent {
    /// Format version ([`AGENT_FORMAT`] when written by this code).
    pub format: u32,
    /// The policy π_θ.
    pub policy: GaussianPolicy,
    /// The value function, absent for the time-dependent baseline.
    pub value: Option<ValueFunction>,
    /// Observation statistics, present when observations are normalised.
    pub obs_norm: Option<RunningNorm>,
}

impl Agent {
    /// The observation as the networks see it (normalised if the agent normalises).
    pub fn see(&self, obs: &[f64]) -> Vec<f64> {
        self.obs_norm
            .as_ref()
            .map_or_else(|| obs.to_vec(), |n| n.normalize(obs))
    }

    /// The deterministic action μ_θ(s) for a raw observation: what to show or evaluate.
    pub fn act(&self, obs: &[f64]) -> Vec<f64> {
        self.policy.mean_action(&self.see(obs))
    }

    /// The agent as JSON text (floats round-trip exactly).
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("an agent is plain data")
    }

    /// An agent from JSON written by [`Agent::to_json`]; errors on malformed text or an
    /// unknown format version.
    pub fn from_json(text: &str) -> Result<Agent, String> {
        let a: Agent = serde_json::from_str(text).map_err(|e| e.to_string())?;
        if a.format != AGENT_FORMAT {
            return Err(format!(
                "agent format {} is not the supported {AGENT_FORMAT}",
                a.format
            ));
        }
        Ok(a)
    }
}

/// The outcome of one iteration. Contains no wall-clock times, so it is reproducible.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct IterationReport {
    /// 1 for the first iteration.
    pub iteration: usize,
    /// Mean undiscounted return of the episodes that finished in this batch.
    pub mean_return: f64,
    /// Mean length of those episodes, in steps.
    pub mean_length: f64,
    /// Number of episodes that finished in this batch.
    pub episodes: usize,
    /// Steps in this batch.
    pub steps: usize,
    /// Steps collected since the trainer was made.
    pub total_steps: usize,
    /// The policy update's record.
    pub trpo: TrpoDiagnostics,
    /// The value update's record (absent with the time-dependent baseline).
    pub value: Option<ValueDiagnostics>,
}

/// Trains an agent in `E`, one iteration per call to [`Trainer::iterate`].
pub struct Trainer<E: Env> {
    env: E,
    /// More environments, one per extra collecting thread ([`Trainer::set_collectors`]).
    #[cfg(feature = "walker")]
    helpers: Vec<E>,
    /// The segments of the batch under way, between [`Trainer::plan`] and
    /// [`Trainer::learn_from`].
    #[cfg(feature = "walker")]
    planned: Option<Vec<SegmentSpec>>,
    /// The iteration being finished in steps, between [`Trainer::begin_learning`] and
    /// [`Trainer::end_learning`].
    #[cfg(feature = "walker")]
    learning: Option<Learning>,
    config: TrainConfig,
    agent: Agent,
    rng: Rng,
    iteration: usize,
    total_steps: usize,
    /// The iteration under way in [`Trainer::advance`], between its slices.
    #[cfg(feature = "widgets")]
    slice: Option<Slice>,
}

/// Steps of experience one collecting slice of [`Trainer::advance`] adds at most (it finishes
/// the episode it is in): a cart-pole batch of 20,000 steps in five or six slices.
#[cfg(feature = "widgets")]
pub const SLICE_STEPS: usize = 4_000;

/// Where an iteration run by [`Trainer::advance`] stands: what its next slice does.
#[cfg(feature = "widgets")]
enum Slice {
    /// Collecting the batch.
    Collect(Experience),
    /// The batch is in; next, V on it.
    Trace(Batch),
    /// Next, the advantages and the policy step.
    Policy(Batch, Option<Trace>),
    /// Fitting V, one CG iteration or trial a slice.
    Fit(Box<FitSlice>),
}

/// An iteration finished in steps ([`Trainer::begin_learning`]), by how far it has come.
#[cfg(feature = "walker")]
enum Learning {
    /// The batch is joined and V_old traced on it; the policy step is next.
    Joined { batch: Batch, trace: Option<Trace> },
    /// The policy step has run; the value fit (here or from elsewhere) and the report are next.
    Stepped {
        batch: Batch,
        trace: Option<Trace>,
        trpo: TrpoDiagnostics,
    },
}

/// The value fit of an iteration run in slices, with what its report needs.
#[cfg(feature = "widgets")]
struct FitSlice {
    batch: Batch,
    trace: Trace,
    targets: Vec<f64>,
    trpo: TrpoDiagnostics,
    fit: value::TrustRegionFit,
}

impl<E: Env> Trainer<E> {
    /// A fresh agent for `env` with `config`; `seed` fixes the initial weights, every episode's
    /// start and every action's noise.
    pub fn new(env: E, config: TrainConfig, seed: u64) -> Self {
        let mut init = seeded(seed);
        let (od, ad) = (env.observation_dim(), env.action_dim());
        #[cfg_attr(not(feature = "walker"), allow(unused_mut))]
        let mut policy = GaussianPolicy::new(
            od,
            &config.policy_hidden,
            ad,
            config.init_log_std,
            &mut init,
        );
        // Only the walker trains symmetric policies (see `GaussianPolicy::mirror`).
        #[cfg(feature = "walker")]
        if let Some(m) = &config.symmetric_policy {
            assert!(
                m.is_involution(od, ad),
                "the symmetric policy's mirror map must swap {od} observations and {ad} actions"
            );
            policy.symmetry = Some(m.clone());
        }
        let value = (config.baseline == Baseline::ValueFunction)
            .then(|| ValueFunction::new(od, &config.value_hidden, &mut init));
        let obs_norm = config.normalize_observations.then(|| RunningNorm::new(od));
        let agent = Agent {
            format: AGENT_FORMAT,
            policy,
            value,
            obs_norm,
        };
        Trainer::from_agent(env, config, agent, seed)
    }

    /// Continues training a saved `agent` (its networks must fit `env`); `seed` fixes the
    /// future episodes and noise.
    pub fn from_agent(env: E, config: TrainConfig, agent: Agent, seed: u64) -> Self {
        assert_eq!(
            agent.policy.obs_dim(),
            env.observation_dim(),
            "policy input width"
        );
        assert_eq!(
            agent.policy.act_dim(),
            env.action_dim(),
            "policy output width"
        );
        Trainer {
            env,
            #[cfg(feature = "walker")]
            helpers: Vec::new(),
            #[cfg(feature = "walker")]
            planned: None,
            #[cfg(feature = "walker")]
            learning: None,
            config,
            agent,
            rng: seeded(seed ^ 0x9E37_79B9_7F4A_7C15),
            iteration: 0,
            total_steps: 0,
            #[cfg(feature = "widgets")]
            slice: None,
        }
    }

    /// Runs one iteration: collect a batch with the current policy, compute advantages with
    /// the current value function, take a TRPO step, then fit the value function.
    pub fn iterate(&mut self) -> IterationReport {
        // An iteration begun in slices is finished, not dropped. (Only builds with the chapters'
        // widgets slice: the walker's module, whose workers train whole iterations, would
        // otherwise hold the slicing code once for each of its bodies, 7 KB gzipped.)
        #[cfg(feature = "widgets")]
        while self.slice.is_some() {
            if let Some(report) = self.advance() {
                return report;
            }
        }
        // Segmented batches are a walker option (the chapter pages' module leaves them out).
        #[cfg(feature = "walker")]
        if self.segmented() {
            let specs = self.plan().expect("a segmented batch has a plan");
            let parts = self.collect(&specs);
            let overlap = self.overlaps_value_fit();
            return self
                .finish_planned(parts, overlap)
                .expect("a batch collected from its own plan fits it");
        }
        let cfg = &self.config;
        let batch = rollout::collect(
            &mut self.env,
            &self.agent.policy,
            self.agent.value.as_ref(),
            self.agent.obs_norm.as_ref(),
            cfg.batch,
            &mut self.rng,
        );
        self.learn(batch)
    }

    /// The rest of an iteration, once its batch is in (one stream).
    fn learn(&mut self, batch: Batch) -> IterationReport {
        let value_trace = self.value_trace(&batch);
        // The walker's builds run every iteration through the steps its page's learner takes,
        // so its module holds one copy of them.
        #[cfg(feature = "walker")]
        {
            self.learning = Some(Learning::Joined {
                batch,
                trace: value_trace,
            });
            self.step_policy()
                .expect("a batch to learn from, set just above");
            self.end_learning(None)
                .expect("the policy step ran just above")
        }
        #[cfg(not(feature = "walker"))]
        {
            let trpo = self.update_policy(&batch, value_trace.as_ref());
            let value = value_trace.map(|trace| {
                let targets = rollout::value_targets(&batch, self.config.gamma);
                self.fit_value(&trace, &targets)
            });
            self.report(&batch, trpo, value)
        }
    }

    /// V_φ(s_t) on the batch with its trace: for GAE now, and as V_old (with its trace) for the
    /// fit after TRPO. `None` for the time-dependent baseline.
    fn value_trace(&self, batch: &Batch) -> Option<Trace> {
        self.agent
            .value
            .as_ref()
            .map(|vf| vf.net.forward_trace(&batch.obs, batch.n))
    }

    /// The policy's half of an iteration: advantages from `value_trace` (or the time-dependent
    /// baseline), the TRPO step, then the observation statistics.
    fn update_policy(&mut self, batch: &Batch, value_trace: Option<&Trace>) -> TrpoDiagnostics {
        let cfg = &self.config;
        let advantages = self.advantages(batch, value_trace.map(|t| t.output()));
        // Mirrored samples are an option of the walker's command line, not of its page (whose
        // tasks never set it): other builds, the page's module among them, leave the code out.
        #[cfg(not(all(feature = "walker", feature = "every-option")))]
        let mirrored: Option<(Vec<f64>, Vec<f64>, Vec<f64>)> = {
            debug_assert!(
                cfg.mirror.is_none(),
                "mirrored samples are not in this build"
            );
            None
        };
        #[cfg(all(feature = "walker", feature = "every-option"))]
        let mirrored = cfg.mirror.as_ref().map(|m| {
            // Mirror the raw observations, then normalise them as the policy sees states.
            let raw = m.observations(&batch.raw_obs);
            let seen = self
                .agent
                .obs_norm
                .as_ref()
                .map_or(raw.clone(), |nm| nm.normalize(&raw));
            (
                [batch.obs.as_slice(), &seen].concat(),
                [batch.actions.as_slice(), &m.actions(&batch.actions)].concat(),
                [advantages.as_slice(), &advantages].concat(),
            )
        });
        let pb = match &mirrored {
            None => PolicyBatch {
                obs: &batch.obs,
                actions: &batch.actions,
                advantages: &advantages,
                n: batch.n,
            },
            Some((obs, actions, advantages)) => PolicyBatch {
                obs,
                actions,
                advantages,
                n: 2 * batch.n,
            },
        };
        let trpo = trpo_step(&mut self.agent.policy, &pb, &cfg.trpo);
        // The statistics first: the fit below does not read them (its trace is taken), and a
        // batch collected during the fit must see them.
        if let Some(norm) = self.agent.obs_norm.as_mut() {
            match self.agent.policy.mirror() {
                None => norm.update(&batch.raw_obs, batch.n),
                // The statistics of the batch and its mirror image, made exactly symmetric, so
                // that normalising commutes with the mirror and the policy stays equivariant
                // in the raw states.
                Some(m) => {
                    let both = [batch.raw_obs.as_slice(), &m.observations(&batch.raw_obs)].concat();
                    norm.update(&both, 2 * batch.n);
                    norm.symmetrize(&m.obs);
                }
            }
        }
        trpo
    }

    /// Counts the iteration done and reports it.
    fn report(
        &mut self,
        batch: &Batch,
        trpo: TrpoDiagnostics,
        value: Option<ValueDiagnostics>,
    ) -> IterationReport {
        self.iteration += 1;
        self.total_steps += batch.n;
        let episodes = batch.episode_lengths.len();
        let per_episode = |sum: f64| {
            if episodes == 0 {
                f64::NAN
            } else {
                sum / episodes as f64
            }
        };
        IterationReport {
            iteration: self.iteration,
            mean_return: per_episode(batch.episode_returns.iter().sum()),
            mean_length: per_episode(batch.episode_lengths.iter().sum::<usize>() as f64),
            episodes,
            steps: batch.n,
            total_steps: self.total_steps,
            trpo,
            value,
        }
    }

    /// Runs one slice of an iteration, about one pass over the batch (a share of the episodes,
    /// V on the batch, the policy step, a CG iteration or a trial of the value fit), and
    /// returns the iteration's report when the slice finished it: for a widget that trains
    /// across animation frames. Slices until a report give what [`Trainer::iterate`] gives,
    /// bit for bit. A segmented batch is not sliced: its whole iteration is one slice, as is
    /// every iteration in a build without the chapters' widgets.
    #[cfg(feature = "widgets")]
    pub fn advance(&mut self) -> Option<IterationReport> {
        #[cfg(feature = "walker")]
        if self.segmented() {
            return Some(self.iterate());
        }
        let slice = match self.slice.take() {
            None => Slice::Collect(Experience::empty(
                self.env.observation_dim(),
                self.env.action_dim(),
            )),
            Some(s) => s,
        };
        let next = match slice {
            Slice::Collect(mut exp) => {
                let done = rollout::run_into(
                    &mut self.env,
                    &self.agent.policy,
                    self.agent.obs_norm.as_ref(),
                    self.config.batch,
                    &mut self.rng,
                    &mut exp,
                    SLICE_STEPS,
                );
                if done {
                    Slice::Trace(exp.into_batch(self.agent.value.as_ref()))
                } else {
                    Slice::Collect(exp)
                }
            }
            Slice::Trace(batch) => {
                let trace = self.value_trace(&batch);
                Slice::Policy(batch, trace)
            }
            Slice::Policy(batch, trace) => {
                let trpo = self.update_policy(&batch, trace.as_ref());
                let Some(trace) = trace else {
                    return Some(self.report(&batch, trpo, None));
                };
                let targets = rollout::value_targets(&batch, self.config.gamma);
                if self.config.value.fit != value::ValueFit::TrustRegion {
                    let value = self.fit_value(&trace, &targets);
                    return Some(self.report(&batch, trpo, Some(value)));
                }
                let vf = self.agent.value.as_ref().expect("a trace comes from V");
                let fit = value::TrustRegionFit::new(vf, &trace, &targets, &self.config.value);
                Slice::Fit(Box::new(FitSlice {
                    batch,
                    trace,
                    targets,
                    trpo,
                    fit,
                }))
            }
            Slice::Fit(mut f) => {
                let vf = self.agent.value.as_mut().expect("a fit needs V");
                match f
                    .fit
                    .step(vf, &f.trace, &f.targets, &self.config.value, None)
                {
                    Some(value) => return Some(self.report(&f.batch, f.trpo, Some(value))),
                    None => Slice::Fit(f),
                }
            }
        };
        self.slice = Some(next);
        None
    }

    /// Whether an iteration is under way in [`Trainer::advance`]'s slices.
    #[cfg(feature = "widgets")]
    pub fn mid_iteration(&self) -> bool {
        self.slice.is_some()
    }

    /// [`Trainer::advance`] without the chapters' widgets: a whole iteration each call.
    #[cfg(not(feature = "widgets"))]
    pub fn advance(&mut self) -> Option<IterationReport> {
        Some(self.iterate())
    }

    /// Never, without the chapters' widgets.
    #[cfg(not(feature = "widgets"))]
    pub fn mid_iteration(&self) -> bool {
        false
    }

    /// Fits V to `targets` from its `trace` on the batch (eq. 30 or the unconstrained fit).
    fn fit_value(&mut self, trace: &Trace, targets: &[f64]) -> ValueDiagnostics {
        let vf = self
            .agent
            .value
            .as_mut()
            .expect("a trace comes from a value function");
        value::fit_traced(vf, trace, targets, &self.config.value, &mut self.rng)
    }

    /// The advantages the policy step uses, standardised if configured.
    /// `values` are V(s_t) for the batch, or `None` for the time-dependent baseline.
    fn advantages(&self, batch: &Batch, values: Option<&[f64]>) -> Vec<f64> {
        let cfg = &self.config;
        let raw = match values {
            Some(values) => rollout::gae_advantages(batch, values, cfg.gamma, cfg.lambda),
            None => rollout::time_baseline_advantages(batch, cfg.gamma),
        };
        if cfg.standardize_advantages {
            rollout::standardize(&raw)
        } else {
            raw
        }
    }

    /// The deterministic action μ_θ(s) for a raw observation.
    pub fn act(&self, obs: &[f64]) -> Vec<f64> {
        self.agent.act(obs)
    }

    /// The current policy (its inputs are normalised observations if the agent normalises).
    pub fn policy(&self) -> &GaussianPolicy {
        &self.agent.policy
    }

    /// The whole agent: policy, value function, observation statistics.
    pub fn agent(&self) -> &Agent {
        &self.agent
    }

    /// The environment (e.g. to draw it).
    pub fn env(&self) -> &E {
        &self.env
    }

    /// The environment, mutably (e.g. to run an evaluation episode between iterations).
    pub fn env_mut(&mut self) -> &mut E {
        &mut self.env
    }

    /// The configuration in use.
    pub fn config(&self) -> &TrainConfig {
        &self.config
    }

    /// Iterations run so far.
    pub fn iteration(&self) -> usize {
        self.iteration
    }
}

/// Batches as segments, collected on threads or by other workers ([`crate::rl::segments`]).
#[cfg(feature = "walker")]
impl<E: Env> Trainer<E> {
    /// More environments to collect segments with, one thread each beside the trainer's own
    /// (natively; a wasm build collects with them one after another). The results do not
    /// depend on how many there are.
    pub fn set_collectors(&mut self, envs: Vec<E>) {
        self.helpers = envs;
    }

    /// Whether batches are collected as segments (else as one stream from the trainer's
    /// generator).
    pub fn segmented(&self) -> bool {
        self.config.segments > 1 && matches!(self.config.batch, BatchSize::Steps(_))
    }

    /// Starts an iteration whose batch is collected elsewhere: the segments it is made of, to
    /// hand out to workers ([`crate::rl::segments::share`]); `None` when batches are one
    /// stream. Each call draws a fresh batch seed.
    pub fn plan(&mut self) -> Option<Vec<SegmentSpec>> {
        let BatchSize::Steps(total) = self.config.batch else {
            return None;
        };
        if !self.segmented() {
            return None;
        }
        let specs = segments::plan(self.rng.next_u64(), total, self.config.segments);
        self.planned = Some(specs.clone());
        Some(specs)
    }

    /// Collects `specs` with this trainer's environment (and its helpers): the learner's own
    /// share of a planned batch.
    pub fn collect(&mut self, specs: &[SegmentSpec]) -> Vec<(usize, Experience)> {
        collect_on(
            &mut self.env,
            &mut self.helpers,
            &self.agent.policy,
            self.agent.obs_norm.as_ref(),
            specs,
        )
    }

    /// Finishes the iteration [`Trainer::plan`] started, from every one of its segments
    /// (collected anywhere, in any order). Segments that do not match the plan are refused and
    /// nothing changes.
    pub fn learn_from(
        &mut self,
        parts: Vec<(usize, Experience)>,
    ) -> Result<IterationReport, String> {
        self.begin_learning(parts, false)?;
        self.step_policy()?;
        self.end_learning(None)
    }

    /// Starts finishing the planned iteration from its segments, in three steps that a page's
    /// learner can spread over two workers: this one joins the batch and takes V_old's trace;
    /// [`Trainer::step_policy`] takes the TRPO step; [`Trainer::end_learning`] fits V (or takes
    /// the fit from elsewhere) and reports. With `order_fit` (and a trust-region fit) the value
    /// fit comes back as an order to run elsewhere meanwhile, as numbers
    /// ([`fit_order::encode`]; [`fit_order::FitOrder::decode`] and `run` run it).
    /// The three steps with no order make [`Trainer::learn_from`], bit for bit. Segments that
    /// do not match the plan are refused and nothing changes.
    pub fn begin_learning(
        &mut self,
        parts: Vec<(usize, Experience)>,
        order_fit: bool,
    ) -> Result<Option<Vec<f64>>, String> {
        let specs = self.planned.as_ref().ok_or("no batch was planned")?;
        let parts = segments::check(specs, parts)?;
        self.planned = None;
        let batch = segments::join(parts, self.agent.value.as_ref());
        let trace = self.value_trace(&batch);
        let order = match &self.agent.value {
            Some(vf) if order_fit && self.config.value.fit == value::ValueFit::TrustRegion => {
                let targets = rollout::value_targets(&batch, self.config.gamma);
                Some(fit_order::encode(
                    vf,
                    &self.config.value,
                    &batch.obs,
                    &targets,
                ))
            }
            _ => None,
        };
        self.learning = Some(Learning::Joined { batch, trace });
        Ok(order)
    }

    /// The TRPO step of the iteration [`Trainer::begin_learning`] started (once: a second
    /// call changes nothing).
    pub fn step_policy(&mut self) -> Result<(), String> {
        let l = self
            .learning
            .take()
            .ok_or("no batch is being learned from")?;
        self.learning = Some(match l {
            Learning::Joined { batch, trace } => {
                let trpo = self.update_policy(&batch, trace.as_ref());
                Learning::Stepped { batch, trace, trpo }
            }
            stepped @ Learning::Stepped { .. } => stepped,
        });
        Ok(())
    }

    /// Ends the iteration: V is `fitted` elsewhere (from this iteration's order), or, with
    /// `None`, fitted here (also what to do when the worker running the order failed). A
    /// fit that does not belong to this run is refused and the iteration stays where it was.
    pub fn end_learning(&mut self, fitted: Option<FittedValue>) -> Result<IterationReport, String> {
        match (&self.learning, &fitted, &self.agent.value) {
            (None, _, _) => return Err("no batch is being learned from".into()),
            (Some(Learning::Joined { .. }), _, _) => {
                return Err("the policy step has not run".into());
            }
            (Some(Learning::Stepped { trace: None, .. }), Some(_), _) | (_, Some(_), None) => {
                return Err("a value fit arrived for a run without one".into());
            }
            (_, Some(f), Some(vf)) if f.value.net.sizes != vf.net.sizes => {
                return Err("the fitted value network has the wrong shape".into());
            }
            _ => {}
        }
        let Some(Learning::Stepped { batch, trace, trpo }) = self.learning.take() else {
            unreachable!("checked above");
        };
        let diagnostics = match (fitted, trace) {
            (Some(f), _) => {
                self.agent.value = Some(f.value);
                Some(f.diagnostics)
            }
            (None, Some(trace)) => {
                let targets = rollout::value_targets(&batch, self.config.gamma);
                Some(self.fit_value(&trace, &targets))
            }
            (None, None) => None,
        };
        Ok(self.report(&batch, trpo, diagnostics))
    }

    /// [`Trainer::learn_from`], natively fitting V on a thread beside the policy step if
    /// `beside`: each half reads only the batch, V_old's trace and its own network, and the
    /// trust-region fit draws no random numbers, so the run is the same bits.
    fn finish_planned(
        &mut self,
        parts: Vec<(usize, Experience)>,
        beside: bool,
    ) -> Result<IterationReport, String> {
        self.begin_learning(parts, false)?;
        // Threads are native only: wasm leaves the code out (10 KB of the walker's module).
        #[cfg(not(target_arch = "wasm32"))]
        if beside && matches!(self.learning, Some(Learning::Joined { trace: Some(_), .. })) {
            let Some(Learning::Joined {
                batch,
                trace: Some(trace),
            }) = self.learning.take()
            else {
                unreachable!("matched just above");
            };
            let (trpo, value) = self.update_beside_fit(&batch, &trace);
            return Ok(self.report(&batch, trpo, Some(value)));
        }
        let _ = beside; // only native builds fit on a thread
        self.step_policy()?;
        self.end_learning(None)
    }

    /// Whether [`Trainer::iterate`] fits V on a thread beside the policy step: natively, with
    /// collecting threads (so cores to spare), and with the trust-region fit (the unconstrained
    /// one shuffles with the trainer's generator, which the policy step's half must not share).
    fn overlaps_value_fit(&self) -> bool {
        !cfg!(target_arch = "wasm32")
            && !self.helpers.is_empty()
            && self.agent.value.is_some()
            && self.config.value.fit == value::ValueFit::TrustRegion
    }

    #[cfg(not(target_arch = "wasm32"))]
    /// The policy step on this thread and the value fit on another, at once. The fit was the
    /// last serial stage after the policy step (the next batch needs the new policy, so it
    /// cannot be collected during the step); side by side, an iteration's update takes the
    /// longer of the two instead of their sum.
    fn update_beside_fit(
        &mut self,
        batch: &Batch,
        trace: &Trace,
    ) -> (TrpoDiagnostics, ValueDiagnostics) {
        let targets = rollout::value_targets(batch, self.config.gamma);
        let mut vf = self
            .agent
            .value
            .take()
            .expect("a trace comes from a value function");
        let config = self.config.value.clone();
        let (trpo, fit) = std::thread::scope(|scope| {
            let fitting = scope.spawn(|| {
                // The trust-region fit draws nothing from it (see `overlaps_value_fit`).
                let mut unused = seeded(0);
                value::fit_traced(&mut vf, trace, &targets, &config, &mut unused)
            });
            let trpo = self.update_policy(batch, Some(trace));
            (trpo, fitting.join().expect("the value-fit thread panicked"))
        });
        self.agent.value = Some(vf);
        (trpo, fit)
    }
}

/// Collects `specs` with a trainer's environment, worker 0 (segment 0, where a fault is
/// injected), and its helpers, one thread each.
#[cfg(feature = "walker")]
fn collect_on<E: Env>(
    env: &mut E,
    helpers: &mut [E],
    policy: &GaussianPolicy,
    norm: Option<&RunningNorm>,
    specs: &[SegmentSpec],
) -> Vec<(usize, Experience)> {
    let mut envs: Vec<&mut E> = std::iter::once(env).chain(helpers.iter_mut()).collect();
    segments::collect_all(&mut envs, policy, norm, specs)
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)] // index loops read like the formulas they check
mod tests {
    use super::*;
    use crate::envs::cartpole::CartPole;

    /// An iteration in slices is the iteration: the same reports and the same agent, bit for
    /// bit, whether the batch is many episodes of a step count (several collecting slices) or
    /// a trajectory count, with a value function (fit in slices) or the time-dependent baseline.
    #[test]
    #[cfg(feature = "widgets")]
    fn slices_of_an_iteration_add_up_to_the_iteration() {
        let configs = [
            TrainConfig::default(),
            TrainConfig {
                batch: BatchSize::Steps(2 * SLICE_STEPS + 500),
                ..TrainConfig::default()
            },
            TrainConfig {
                baseline: Baseline::TimeDependent,
                ..TrainConfig::default()
            },
            TrainConfig {
                value: ValueConfig {
                    fit: value::ValueFit::Unconstrained,
                    ..ValueConfig::default()
                },
                ..TrainConfig::default()
            },
        ];
        for config in configs {
            let mut whole = Trainer::new(CartPole::default(), config.clone(), 5);
            let mut sliced = Trainer::new(CartPole::default(), config.clone(), 5);
            let mut slices = 0;
            for _ in 0..6 {
                let expected = whole.iterate();
                let got = loop {
                    slices += 1;
                    if let Some(r) = sliced.advance() {
                        break r;
                    }
                    assert!(sliced.mid_iteration());
                };
                assert_eq!(got, expected, "{config:?}");
                assert!(!sliced.mid_iteration());
            }
            assert_eq!(sliced.agent(), whole.agent());
            // More than one slice an iteration: collection, V, the policy step and the fit.
            assert!(slices >= 6 * 3, "{slices} slices");
        }
        // `iterate` finishes an iteration begun in slices.
        let mut a = Trainer::new(CartPole::default(), TrainConfig::default(), 9);
        let mut b = Trainer::new(CartPole::default(), TrainConfig::default(), 9);
        assert!(a.advance().is_none() && a.advance().is_none());
        assert_eq!(a.iterate(), b.iterate());
        assert_eq!(a.iterate(), b.iterate());
    }

    fn short(iterations: usize, seed: u64, config: TrainConfig) -> Vec<IterationReport> {
        let mut t = Trainer::new(CartPole::new(200), config, seed);
        (0..iterations).map(|_| t.iterate()).collect()
    }

    #[test]
    #[cfg(feature = "walker")]
    fn segmented_batches_give_the_same_run_on_one_two_or_four_threads() {
        let config = TrainConfig {
            batch: BatchSize::Steps(900),
            segments: 5,
            ..TrainConfig::default()
        };
        let run = |threads: usize, config: &TrainConfig| {
            let mut t = Trainer::new(CartPole::new(200), config.clone(), 11);
            t.set_collectors((1..threads).map(|_| CartPole::new(200)).collect());
            let reports: Vec<IterationReport> = (0..4).map(|_| t.iterate()).collect();
            // With threads (and eq. 30), V was fitted beside the policy step.
            let eq30 = config.value.fit == value::ValueFit::TrustRegion;
            assert_eq!(t.overlaps_value_fit(), threads > 1 && eq30);
            (reports, t.agent().clone())
        };
        let one = run(1, &config);
        assert_eq!(run(2, &config), one);
        assert_eq!(run(4, &config), one);
        // The unconstrained fit shuffles with the generator that seeds the batches: it keeps
        // its turn (no overlap) and the run is still the same on any number of threads.
        let adam = TrainConfig {
            value: ValueConfig {
                fit: value::ValueFit::Unconstrained,
                ..ValueConfig::default()
            },
            ..config.clone()
        };
        let mut t = Trainer::new(CartPole::new(200), adam.clone(), 11);
        t.set_collectors(vec![CartPole::new(200)]);
        assert!(!t.overlaps_value_fit());
        assert_eq!(run(2, &adam), run(1, &adam));
        // Five segments start (at least) five episodes where one stream would start one.
        assert!(one.0.iter().all(|r| r.steps == 900));
        let stream = short(
            4,
            11,
            TrainConfig {
                segments: 1,
                ..config
            },
        );
        assert_ne!(stream, one.0, "segments change the batch");
    }

    #[test]
    #[cfg(feature = "walker")]
    fn a_plan_must_be_finished_with_its_own_segments() {
        let config = TrainConfig {
            batch: BatchSize::Steps(300),
            segments: 3,
            ..TrainConfig::default()
        };
        let mut t = Trainer::new(CartPole::new(200), config, 2);
        assert!(t.learn_from(Vec::new()).unwrap_err().contains("no batch"));
        let specs = t.plan().unwrap();
        let mut parts = t.collect(&specs);
        parts.pop();
        assert!(t.learn_from(parts).is_err());
        assert_eq!(t.iteration(), 0, "nothing was learnt from a partial batch");
        // A trajectory-count batch is always one stream.
        let mut cp = Trainer::new(
            CartPole::new(200),
            TrainConfig {
                segments: 4,
                ..TrainConfig::default()
            },
            2,
        );
        assert!(cp.plan().is_none());
    }

    #[test]
    fn same_seed_gives_a_bit_identical_learning_curve() {
        let cfg = TrainConfig {
            batch: BatchSize::Trajectories(5),
            ..Default::default()
        };
        let a = short(3, 11, cfg.clone());
        let b = short(3, 11, cfg.clone());
        assert_eq!(a, b);
        let c = short(3, 12, cfg);
        assert_ne!(a[0].mean_return, c[0].mean_return);
    }

    #[test]
    fn a_short_run_balances_far_longer_than_a_random_policy() {
        // A random policy (σ = 1, zero mean) keeps the pole up ~20 steps; cap episodes at 200.
        let cfg = TrainConfig {
            batch: BatchSize::Trajectories(10),
            ..Default::default()
        };
        let reports = short(12, 3, cfg);
        let first = reports[0].mean_length;
        let best_late = reports[8..]
            .iter()
            .map(|r| r.mean_length)
            .fold(0.0, f64::max);
        assert!(first < 40.0, "first iteration {first}");
        assert!(best_late > 3.0 * first, "late {best_late} vs first {first}");
        for r in &reports {
            if r.trpo.accepted {
                assert!(r.trpo.kl <= 0.01);
            }
        }
    }

    #[test]
    #[cfg(feature = "walker")] // symmetric policies exist only in walker builds
    fn a_symmetric_policy_stays_equivariant_through_training_with_normalised_inputs() {
        // Cart-pole seen from behind: every state entry and the force change sign.
        let flip = Mirror {
            obs: (0..4).map(|i| (i, -1.0)).collect(),
            act: vec![(0, -1.0)],
        };
        let cfg = TrainConfig {
            policy_hidden: vec![8],
            batch: BatchSize::Steps(400),
            normalize_observations: true,
            symmetric_policy: Some(flip.clone()),
            ..Default::default()
        };
        let mut t = Trainer::new(CartPole::new(100), cfg.clone(), 4);
        let plain = TrainConfig {
            symmetric_policy: None,
            ..cfg
        };
        let mut u = Trainer::new(CartPole::new(100), plain, 4);
        for _ in 0..3 {
            t.iterate();
            u.iterate();
        }
        let norm = t.agent().obs_norm.as_ref().expect("normalises");
        assert!(norm.mean.iter().all(|m| *m == 0.0), "{:?}", norm.mean);
        for s in [[0.1, -0.2, 0.03, 0.4], [1.0, 0.5, -0.1, -0.3]] {
            let ms = flip.observations(&s);
            assert_eq!(t.act(&ms), flip.actions(&t.act(&s)));
            assert_ne!(
                u.act(&ms),
                flip.actions(&u.act(&s)),
                "the plain policy is not"
            );
        }
    }

    #[test]
    fn the_time_baseline_runs_without_a_value_function() {
        let cfg = TrainConfig {
            batch: BatchSize::Trajectories(4),
            baseline: Baseline::TimeDependent,
            ..Default::default()
        };
        let mut t = Trainer::new(CartPole::new(100), cfg, 5);
        let r = t.iterate();
        assert!(r.value.is_none() && t.agent().value.is_none());
        assert_eq!(r.episodes, 4);
    }

    #[test]
    fn a_saved_agent_loads_back_identically_and_acts_the_same() {
        let cfg = TrainConfig {
            batch: BatchSize::Steps(300),
            normalize_observations: true,
            ..Default::default()
        };
        let mut t = Trainer::new(CartPole::new(100), cfg, 9);
        t.iterate();
        let text = t.agent().to_json();
        let back = Agent::from_json(&text).expect("loads");
        assert_eq!(&back, t.agent());
        let obs = [0.1, -0.2, 0.03, 0.1];
        assert_eq!(back.act(&obs), t.act(&obs));
        assert!(Agent::from_json(&text.replacen("\"format\":1", "\"format\":99", 1)).is_err());
    }
}
