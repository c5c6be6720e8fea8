//! What a mounted widget's page shows and does, worked out in plain Rust.
//!
//! The catalogue, the URL's pairs, the text equivalent and messages, the chart's size, the
//! pointer's mapping, which parts show, how typed input is checked, how much background work
//! a frame runs and whether the page is dark: the browser edge ([`crate::web`]) only moves these
//! answers into the DOM, so everything here runs, and is tested, natively.

pub mod catalog;
pub mod dark;
#[cfg(test)]
mod fixture;
pub mod frame;
pub mod input;
pub mod parts;
pub mod pointer;
pub mod size;
pub mod summary;
pub mod url;
