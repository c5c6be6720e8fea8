//! Environments implementing [`crate::env::Env`].

pub mod cartpole;
