//! The parameter table the page modules' tests share: lambda-bars' γ, λ and bars, plus a
//! choice, so that each rule (URL text, summaries, folding) is checked against the same rows.

use crate::widget::ParamSpec;

/// γ and λ sliders, an integer, and a two-way choice (in that order).
pub(crate) const PARAMS: &[ParamSpec] = &[
    ParamSpec::slider("gamma", "γ", 0.0, 1.0, 0.01, 0.99),
    ParamSpec::slider("lambda", "λ", 0.0, 1.0, 0.01, 0.95),
    ParamSpec::integer("bars", "bars", 5.0, 60.0, 60.0),
    ParamSpec::choice("kind", "error", &["noise", "offset"], 0),
];
