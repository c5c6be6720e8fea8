//! The browser edge: every JS-facing export of the crate.
