//! GAE Explained: the estimators, experiments, learners and charts behind the explainer.
//!
//! Everything here is plain Rust that runs natively; the browser edge lives in [`web`].
// Unit tests are native (they use proptest and the SVG renderer); the browser tests live in
// tests/web.rs. wasm-pack builds every test target, so the unit-test crate is empty on wasm32.
#![cfg(not(all(test, target_arch = "wasm32")))]
#![warn(missing_docs)]

pub mod envs;
pub mod estimators;
#[cfg(feature = "walker")]
pub mod getup;
#[cfg(feature = "walker")]
pub mod locomotion;
pub mod mdp;
pub mod normal;
pub mod pg;
#[cfg(not(target_arch = "wasm32"))]
pub mod progress;
#[cfg(target_arch = "wasm32")]
#[path = "progress_wasm.rs"]
pub mod progress;
#[cfg(feature = "walker")]
pub mod quadruped;
pub mod rl;
pub mod rng;
#[cfg(feature = "walker")]
pub mod walker;

pub mod charts;
pub mod page;
pub mod param_help;
pub mod render;
#[cfg(target_arch = "wasm32")]
pub mod web;
pub mod widget;
pub mod widgets;
