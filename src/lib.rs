//! GAE Explained: the estimators, experiments, learners and charts behind the explainer.
//!
//! Everything here is plain Rust that runs natively; the browser edge lives in [`web`].

pub mod env;
pub mod envs;
pub mod estimators;
pub mod rl;
pub mod rng;
pub mod walker;

pub mod charts;
#[cfg(target_arch = "wasm32")]
pub mod web;
pub mod widget;
pub mod widgets;

#[cfg(not(target_arch = "wasm32"))]
pub mod render;
