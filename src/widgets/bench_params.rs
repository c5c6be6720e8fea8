//! Controls and wording shared by the estimator widgets that run on the experiment bench.

use crate::mdp::{Bench, CriticError, ErrorKind, Summary};
use crate::widget::ParamSpec;

/// The critic's error size, in reward units (or relative, for the scale kind).
pub const ERROR: ParamSpec = ParamSpec::slider("error", "critic error", 0.0, 4.0, 0.1, 1.5);
/// The critic error's shape: a random field, a constant offset, or a relative scale.
pub const KIND: ParamSpec = ParamSpec::choice("kind", "error kind", ErrorKind::LABELS, 0);
/// Seed of the sampled continuations and of the critic's noise field.
pub const SEED: ParamSpec = ParamSpec::integer("seed", "seed", 1.0, 99_999.0, 1.0);

/// The critic error a widget's `error`, `kind` and `seed` controls describe.
///
/// The scale kind reads the slider in tenths (error 1.5 → V̂ = 1.15 V^π), so one slider range
/// suits all three kinds.
pub fn critic_error(size: f64, kind: usize, seed: u64) -> CriticError {
    let kind = ErrorKind::from_index(kind);
    let size = if kind == ErrorKind::Scale {
        size / 10.0
    } else {
        size
    };
    CriticError::of_kind(kind, size, seed)
}

/// A short description of the critic error, for captions: "noise field σ = 1.5".
pub fn describe_error(size: f64, kind: usize) -> String {
    match ErrorKind::from_index(kind) {
        _ if size == 0.0 => "exact critic".to_string(),
        ErrorKind::Noise => format!("critic noise σ = {size:.1}"),
        ErrorKind::Offset => format!("critic offset {size:+.1}"),
        ErrorKind::Scale => format!("critic scaled by {:.2}", 1.0 + size / 10.0),
    }
}

/// The experiment's start pair as text: "A(4, right)".
pub fn start_pair(b: &Bench) -> String {
    let c = b.config();
    let action = if c.action == crate::mdp::RIGHT {
        "right"
    } else {
        "left"
    };
    format!("s = {}, a = {action}", c.state)
}

/// "value ± standard error" with sensible digits.
pub fn pm(value: f64, se: f64) -> String {
    if value.is_finite() && se.is_finite() {
        format!("{value:.3} ± {se:.3}")
    } else {
        "—".to_string()
    }
}

/// The bias readout: measured ± SE, and the exact expectation.
pub fn bias_text(s: &Summary, exact: f64) -> String {
    format!("{} (exact {exact:.3})", pm(s.bias, s.se_bias))
}

/// A deterministic jitter in [−1, 1] for point `i` (so redraws do not shuffle the dots).
pub fn jitter(i: usize) -> f64 {
    let h = crate::mdp::sampler::path_seed(0x6A17_7E12, i as u64);
    (h >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
}

/// Smallest and largest of `xs` together with `extra`, widened by 5 % (never empty).
pub fn padded_range(xs: impl Iterator<Item = f64>, extra: &[f64]) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for x in xs.chain(extra.iter().copied()).filter(|x| x.is_finite()) {
        lo = lo.min(x);
        hi = hi.max(x);
    }
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let pad = ((hi - lo) * 0.05).max(0.1);
    (lo - pad, hi + pad)
}
