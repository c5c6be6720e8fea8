//! An iteration's value fit as an order another worker can run: the page's learner hands it to
//! a collector, which would otherwise wait, and takes its TRPO step meanwhile.
//!
//! The fit needs V_old, the batch's observations (as the policy saw them), the targets and the
//! eq. 30 settings, nothing else: not the policy, not the observation statistics, and (the
//! trust-region fit) no random numbers. So the same code run elsewhere returns the same bits as
//! the fit run in place, and the run does not depend on where its fits ran.

use crate::rl::mlp::Mlp;
use crate::rl::value::{self, ValueConfig, ValueDiagnostics, ValueFit, ValueFunction};
use crate::rng::seeded;

/// A value fit to run elsewhere ([`FitOrder::run`]).
#[derive(Clone, Debug, PartialEq)]
pub struct FitOrder {
    /// V_old, the network the fit starts from (and whose outputs bound its step).
    pub value: ValueFunction,
    /// The fit's settings; only the trust-region fit is ever ordered, and only its settings
    /// travel (a decoded order has Adam's at their defaults).
    pub config: ValueConfig,
    /// The batch's observations, normalised as the policy saw them, `n × obs_dim`.
    pub obs: Vec<f64>,
    /// The regression targets V̂, one per observation.
    pub targets: Vec<f64>,
}

/// What a fit order returns: the fitted network and the fit's record.
#[derive(Clone, Debug, PartialEq)]
pub struct FittedValue {
    /// V after the fit.
    pub value: ValueFunction,
    /// What the fit did.
    pub diagnostics: ValueDiagnostics,
}

// Both travel as plain numbers (a worker message transfers them without copying), not JSON:
// JSON has no NaN for a refused fit's losses, and serde's readers for these types would cost
// the walker's module 6 KB gzipped. Every f64 goes through unchanged, so nothing is rounded.

/// Reads numbers off the front of a message, refusing one that ends early.
struct Reader<'a>(&'a [f64]);

impl<'a> Reader<'a> {
    fn take(&mut self, k: usize, what: &str) -> Result<&'a [f64], String> {
        if self.0.len() < k {
            return Err(format!("a value fit's message ends before its {what}"));
        }
        let (head, rest) = self.0.split_at(k);
        self.0 = rest;
        Ok(head)
    }

    fn count(&mut self, what: &str) -> Result<usize, String> {
        as_count(self.take(1, what)?[0], what)
    }
}

fn as_count(x: f64, what: &str) -> Result<usize, String> {
    if x >= 0.0 && x.fract() == 0.0 && x < 1e9 {
        Ok(x as usize)
    } else {
        Err(format!("a value fit's message has {x} for its {what}"))
    }
}

/// The order to fit `value` (V_old) to `targets` on `obs` (`n × obs_dim`, as the policy saw
/// them) by eq. 30 with `config`, as numbers: the layer widths (their count first), the
/// parameters, the trust region's settings, then the observations and the targets. Written
/// straight from the learner's batch, so the observations are copied once.
pub fn encode(
    value: &ValueFunction,
    config: &ValueConfig,
    obs: &[f64],
    targets: &[f64],
) -> Vec<f64> {
    let net = &value.net;
    let c = config;
    let head = 1 + net.sizes.len() + net.params.len() + 5;
    let mut out = Vec::with_capacity(head + obs.len() + targets.len());
    out.push(net.sizes.len() as f64);
    out.extend(net.sizes.iter().map(|&w| w as f64));
    out.extend_from_slice(&net.params);
    out.extend([
        c.epsilon,
        c.cg_iterations as f64,
        c.cg_damping,
        c.cg_residual_tol,
        c.max_backoffs as f64,
    ]);
    out.extend_from_slice(obs);
    out.extend_from_slice(targets);
    out
}

impl FitOrder {
    /// Fits the order's network: V_old's trace on the batch, then eq. 30, exactly as the
    /// trainer fits in place.
    pub fn run(self) -> FittedValue {
        let FitOrder {
            mut value,
            config,
            obs,
            targets,
        } = self;
        let trace = value.net.forward_trace(&obs, targets.len());
        // The trust-region fit draws nothing; only it is ordered (see `Trainer::begin_learning`).
        debug_assert_eq!(config.fit, ValueFit::TrustRegion);
        let diagnostics = value::fit_traced(&mut value, &trace, &targets, &config, &mut seeded(0));
        FittedValue { value, diagnostics }
    }

    /// The order as numbers ([`encode`]).
    pub fn encode(&self) -> Vec<f64> {
        encode(&self.value, &self.config, &self.obs, &self.targets)
    }

    /// Reads an order [`FitOrder::encode`] wrote; refuses one that is cut short or whose rows
    /// do not fit its network.
    pub fn decode(data: &[f64]) -> Result<FitOrder, String> {
        let mut r = Reader(data);
        let layers = r.count("layer count")?;
        if !(2..=16).contains(&layers) {
            return Err(format!("a value network of {layers} layers"));
        }
        let sizes = (0..layers)
            .map(|_| r.count("layer widths"))
            .collect::<Result<Vec<_>, _>>()?;
        let dim = sizes[0];
        if dim == 0 || sizes.last() != Some(&1) || sizes.iter().any(|&w| w == 0 || w > 4096) {
            return Err(format!("a value network of widths {sizes:?}"));
        }
        let params = r.take(Mlp::count(&sizes), "parameters")?.to_vec();
        let epsilon = r.take(1, "settings")?[0];
        let cg_iterations = r.count("settings")?;
        let cg_damping = r.take(1, "settings")?[0];
        let cg_residual_tol = r.take(1, "settings")?[0];
        let max_backoffs = r.count("settings")?;
        let rows = r.0;
        let n = rows.len() / (dim + 1);
        if n == 0 || rows.len() != n * (dim + 1) {
            return Err(format!(
                "a value fit's {} numbers are not whole rows of {dim} observations and a target",
                rows.len()
            ));
        }
        let (obs, targets) = rows.split_at(n * dim);
        Ok(FitOrder {
            value: ValueFunction {
                format: value::VALUE_FORMAT,
                net: Mlp { sizes, params },
            },
            config: ValueConfig {
                fit: ValueFit::TrustRegion,
                epsilon,
                cg_iterations,
                cg_damping,
                cg_residual_tol,
                max_backoffs,
                // Adam's settings: an eq. 30 fit never reads them.
                ..ValueConfig::default()
            },
            obs: obs.to_vec(),
            targets: targets.to_vec(),
        })
    }
}

impl FittedValue {
    /// The fitted value as numbers: the parameters, then the record (its rejection, if any, as
    /// its UTF-8 bytes, their count first).
    pub fn encode(&self) -> Vec<f64> {
        let d = &self.diagnostics;
        let mut out = self.value.net.params.clone();
        out.extend([
            f64::from(u8::from(d.accepted)),
            d.loss_before,
            d.loss_after,
            d.constraint,
            d.epsilon,
            d.explained_variance_before,
            d.explained_variance_after,
            d.alpha,
            d.backoffs as f64,
            d.cg_residuals.len() as f64,
        ]);
        out.extend_from_slice(&d.cg_residuals);
        let why = d.rejection.as_deref().map(str::as_bytes);
        out.push(why.map_or(-1.0, |b| b.len() as f64));
        out.extend(why.unwrap_or_default().iter().map(|&b| f64::from(b)));
        out
    }

    /// Reads what [`FittedValue::encode`] wrote for the fit of `like` (the learner's V_old: the
    /// fit changes its parameters, not its shape); refuses anything else.
    pub fn decode(data: &[f64], like: &ValueFunction) -> Result<FittedValue, String> {
        let mut r = Reader(data);
        let params = r.take(like.net.params.len(), "parameters")?.to_vec();
        let head = r.take(8, "record")?;
        let backoffs = r.count("record")?;
        let k = r.count("record")?;
        let cg_residuals = r.take(k, "record")?.to_vec();
        let len = r.take(1, "record")?[0];
        let rejection = if len == -1.0 {
            None
        } else {
            let bytes = r.take(as_count(len, "rejection")?, "rejection")?;
            let bytes: Vec<u8> = bytes.iter().map(|&b| b as u8).collect();
            Some(String::from_utf8(bytes).map_err(|_| "a value fit's rejection is not text")?)
        };
        if !r.0.is_empty() {
            return Err(format!(
                "a value fit's message has {} numbers too many",
                r.0.len()
            ));
        }
        let diagnostics = ValueDiagnostics {
            accepted: head[0] == 1.0,
            rejection,
            loss_before: head[1],
            loss_after: head[2],
            constraint: head[3],
            epsilon: head[4],
            explained_variance_before: head[5],
            explained_variance_after: head[6],
            alpha: head[7],
            cg_residuals,
            backoffs,
        };
        let mut value = like.clone();
        value.net.params = params;
        Ok(FittedValue { value, diagnostics })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::RngExt;

    fn order(n: usize) -> FitOrder {
        let mut r = seeded(4);
        let value = ValueFunction::new(3, &[8], &mut r);
        let obs: Vec<f64> = (0..3 * n).map(|_| r.random_range(-1.0..1.0)).collect();
        let targets = obs
            .chunks_exact(3)
            .map(|s| 2.0 * s[0] - s[1] * s[2] + 1.0)
            .collect();
        FitOrder {
            value,
            config: ValueConfig::default(),
            obs,
            targets,
        }
    }

    /// The fit as the page runs it: the order's numbers to a collector, the fitted value's
    /// numbers back.
    fn through_messages(o: &FitOrder) -> FittedValue {
        let there = FitOrder::decode(&o.encode())
            .expect("its own encoding")
            .run();
        FittedValue::decode(&there.encode(), &o.value).expect("its own encoding")
    }

    #[test]
    fn an_order_run_elsewhere_is_the_fit_run_in_place() {
        let o = order(300);
        assert_eq!(FitOrder::decode(&o.encode()).unwrap(), o);
        let mut here = o.value.clone();
        let trace = here.net.forward_trace(&o.obs, 300);
        let d = value::fit_traced(&mut here, &trace, &o.targets, &o.config, &mut seeded(9));
        assert!(d.accepted, "the fit moved: {d:?}");
        assert_ne!(here, o.value);
        let there = through_messages(&o);
        assert_eq!(there.value, here, "the same bits");
        assert_eq!(there.diagnostics, d);
    }

    #[test]
    fn a_refused_fit_comes_back_with_its_reason_and_its_nans() {
        let mut poisoned = order(50);
        poisoned.obs[4] = f64::NAN;
        let f = through_messages(&poisoned);
        assert!(!f.diagnostics.accepted);
        assert!(f.diagnostics.loss_before.is_nan());
        assert_eq!(
            f.diagnostics.rejection.as_deref(),
            Some("empty batch or non-finite data")
        );
        assert_eq!(f.value, poisoned.value, "a refused fit leaves V as it was");
    }

    #[test]
    fn a_malformed_message_is_refused_with_the_reason() {
        let o = order(10);
        let data = o.encode();
        let short = FitOrder::decode(&data[..data.len() - 1]).unwrap_err();
        assert!(short.contains("whole rows"), "{short}");
        assert!(FitOrder::decode(&[]).unwrap_err().contains("layer count"));
        assert!(
            FitOrder::decode(&data[..5])
                .unwrap_err()
                .contains("ends before")
        );
        let mut wide = data.clone();
        wide[1] = 2.5;
        assert!(FitOrder::decode(&wide).unwrap_err().contains("2.5"));
        let back = o.run().encode();
        let v = order(10).value;
        assert!(FittedValue::decode(&back[..back.len() - 1], &v).is_err());
        let long = [back.as_slice(), &[0.0]].concat();
        assert!(
            FittedValue::decode(&long, &v)
                .unwrap_err()
                .contains("too many")
        );
    }
}
