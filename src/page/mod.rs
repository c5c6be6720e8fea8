//! What a mounted widget's page shows and does, worked out in plain Rust.
//!
//! The catalogue, the URL's pairs, the text equivalent and messages, the chart's size, the
//! pointer's mapping and which parts show: the browser edge ([`crate::web`]) only moves these
//! answers into the DOM, so everything here runs, and is tested, natively.

pub mod catalog;
#[cfg(test)]
mod fixture;
pub mod parts;
pub mod pointer;
pub mod size;
pub mod summary;
pub mod url;
