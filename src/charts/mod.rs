//! Shared look of every chart: scale for HiDPI, fonts, colours, and small drawing helpers.

pub mod theme;

pub use theme::Theme;
