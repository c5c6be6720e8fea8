//! Controls and wording shared by the estimator widgets that run on the experiment bench.

use crate::mdp::{Bench, BenchConfig, CriticError, CriticKnob, ErrorKind, Summary};
use crate::widget::ParamSpec;

/// The critic-error size slider from 0 to `max` in steps of 0.1; units as [`CriticKnob`]
/// reads them (reward units for noise and offset, tenths of V^π for scale).
pub const fn error_size(max: f64, default: f64) -> ParamSpec {
    ParamSpec::slider("error", "critic error size", 0.0, max, 0.1, default)
}

/// The critic error's size on the bench widgets.
pub const ERROR: ParamSpec = error_size(4.0, 1.5);
/// The critic error's shape: a random field, a constant offset, or a relative scale.
pub const KIND: ParamSpec = ParamSpec::choice("kind", "critic error kind", ErrorKind::LABELS, 0);
/// Seed of the sampled continuations and of the critic's noise field.
pub const SEED: ParamSpec = ParamSpec::integer("seed", "seed", 1.0, 99_999.0, 1.0);

/// The critic error a widget's `error`, `kind` and `seed` controls describe.
pub fn critic_error(size: f64, kind: usize, seed: u64) -> CriticError {
    CriticKnob::new(kind, size, seed).error()
}

/// A short description of the critic error, for captions: "critic noise σ = 1.5".
pub fn describe_error(size: f64, kind: usize) -> String {
    CriticKnob::new(kind, size, 0).describe()
}

/// [`params!`](crate::widget::params) for a widget on the experiment bench: its own `first`
/// parameters, then [`ERROR`] and [`KIND`], then its `middle` ones, then [`SEED`], with the
/// critic's three bound to the widget's `critic: CriticControls` through its
/// `with_critic(change)` (which applies `change` to the controls and the bench, with the number
/// of continuations a new seed draws, then refreshes). One declaration of the three for every
/// bench widget.
macro_rules! critic_params {
    ($w:ty; first { $($first:tt)* } middle { $($middle:tt)* }) => {
        $crate::widget::params! { $w;
            $($first)*
            ERROR = $crate::widgets::bench_params::ERROR, help $crate::param_help::ERROR,
                get |w| w.critic.error,
                set |w, v| w.with_critic(|c, b, _| c.set_error(v, b));
            KIND = $crate::widgets::bench_params::KIND, help $crate::param_help::KIND,
                get |w| w.critic.kind as f64,
                set |w, v| w.with_critic(|c, b, _| c.set_kind(v, b));
            $($middle)*
            SEED = $crate::widgets::bench_params::SEED, help $crate::param_help::SEED,
                get |w| w.critic.seed as f64,
                set |w, v| w.with_critic(|c, b, redraw| c.set_seed(v, b, redraw));
        }
    };
}

pub(crate) use critic_params;

/// The values of the [`ERROR`], [`KIND`] and [`SEED`] controls of a bench widget, and what
/// changing each does to its bench.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CriticControls {
    /// The critic error's size (units as [`CriticKnob`] reads them).
    pub error: f64,
    /// Index of the error's kind in [`ErrorKind::LABELS`].
    pub kind: usize,
    /// Seed of the continuations and of the critic's noise field.
    pub seed: u64,
}

impl Default for CriticControls {
    fn default() -> Self {
        CriticControls {
            error: ERROR.default,
            kind: KIND.default as usize,
            seed: SEED.default as u64,
        }
    }
}

impl CriticControls {
    /// The critic error these controls describe.
    pub fn critic(&self) -> CriticError {
        critic_error(self.error, self.kind, self.seed)
    }

    /// `base` with this critic error and seed.
    pub fn config(&self, base: BenchConfig) -> BenchConfig {
        BenchConfig {
            critic: self.critic(),
            seed: self.seed,
            ..base
        }
    }

    /// A new error size: the stored continuations are re-scored with the new critic.
    pub fn set_error(&mut self, error: f64, bench: &mut Bench) {
        self.error = error;
        bench.set_critic(self.critic());
    }

    /// A new error kind (an index into [`ErrorKind::LABELS`]): the continuations are re-scored.
    pub fn set_kind(&mut self, kind: f64, bench: &mut Bench) {
        self.kind = kind as usize;
        bench.set_critic(self.critic());
    }

    /// A new seed replaces the continuations with `redraw` fresh ones, scored by the new
    /// critic; the same seed again changes nothing.
    pub fn set_seed(&mut self, seed: f64, bench: &mut Bench, redraw: usize) {
        let seed = seed as u64;
        if seed != self.seed {
            self.seed = seed;
            bench.set_seed(seed);
            bench.set_critic(self.critic());
            bench.sample(redraw);
        }
    }

    /// The setting for captions: "the chain's s = 4, a = right, γ = 0.99, critic noise σ = 1.5"
    /// (the chain is the test problem the book introduces once, in its own widget).
    pub fn setting(&self, bench: &Bench) -> String {
        format!(
            "the chain's {}, γ = {}, {}",
            start_pair(bench),
            bench.config().gamma,
            describe_error(self.error, self.kind)
        )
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
