//! The learning engine: an MLP with hand-written derivatives, a Gaussian policy, TRPO, the
//! paper's trust-region value function, rollouts, and a trainer that runs one iteration a call.
//!
//! - [`mlp`]: tanh MLP, flat parameters, batch forward, reverse gradients, JVPs.
//! - [`policy`]: diagonal Gaussian π_θ (mean MLP + learned log σ), log-prob, KL, entropy.
//! - [`cg`]: conjugate gradient with per-iteration residuals.
//! - [`trpo`]: surrogate, analytic Fisher-vector product, KL-checked line search.
//! - [`value`]: V_φ, eq.-30 trust-region fit, unconstrained Adam fit.
//! - [`rollout`]: batches with termination/truncation bootstraps, GAE, targets, baselines.
//! - [`segments`]: a batch as a fixed list of segments, the same bits for any worker count.
//! - [`fit_order`]: an iteration's value fit as an order another worker runs.
//! - [`mirror`]: a task's symmetry map, for mirrored samples in the policy batch.
//! - [`agent`]: [`agent::Trainer`] (`new`, `iterate`, `act`), the saved [`agent::Agent`].
//! - [`experiment`]: the paper's cart-pole sweeps as pure per-seed functions.
//!
//! Everything is deterministic given its seed and uses `libm` for transcendental functions, so
//! native and wasm runs agree bit for bit.

pub mod agent;
pub mod cg;
pub mod experiment;
#[cfg(feature = "walker")]
pub mod fit_order;
pub mod mirror;
pub mod mlp;
pub mod policy;
pub mod rollout;
#[cfg(feature = "walker")]
pub mod segments;
pub mod tanh;
pub mod trpo;
pub mod value;
