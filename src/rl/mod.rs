//! The learning engine: an MLP with hand-written derivatives, a Gaussian policy, TRPO, the
//! paper's trust-region value function, rollouts, and a trainer that runs one iteration a call.

pub mod agent;
pub mod cg;
pub mod mlp;
pub mod policy;
pub mod rollout;
pub mod trpo;
pub mod value;
