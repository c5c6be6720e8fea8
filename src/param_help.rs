//! What each widget parameter means, in one sentence: the gallery's parameter tables.
//!
//! Kept apart from the widgets' [`crate::widget::ParamSpec`]s (which carry key, label, range and
//! default) so the gallery can explain a parameter without every widget repeating the prose.
//! A widget-specific sentence wins over the shared one for the same key.

/// Sentences for a key in one widget only: (widget, key, meaning).
const SPECIFIC: &[(&str, &str, &str)] = &[
    (
        "lambda-learning",
        "gamma",
        "Discount γ the cart-pole trainer uses for its returns and advantages.",
    ),
    (
        "lambda-learning",
        "seed",
        "Seed of the first run of each curve; the other runs take the seeds after it.",
    ),
    (
        "value-trust-region",
        "seed",
        "Seed of the batches of noisy targets and of both networks' starting weights.",
    ),
    (
        "weighted-average",
        "seed",
        "Seed of the sampled trajectory and of the critic's noise.",
    ),
    (
        "gamma-vs-lambda",
        "seed",
        "Seed of the sampled episodes and of the critic's noise field.",
    ),
    (
        "psi-choices",
        "seed",
        "Seed of the sampled trajectories and of the critic's noise field.",
    ),
    (
        "chain",
        "start",
        "The state (0 to 9) each sampled episode starts from; the goal is at state 9.",
    ),
    (
        "chain",
        "seed",
        "Seed of the sampled episode and of the critic's noise field.",
    ),
    (
        "k-triangle",
        "rows",
        "How many k-step estimators (k = 1 … n) the triangle stacks, one row each.",
    ),
    (
        "trust-ball",
        "delta",
        "TRPO's bound δ on the mean KL divergence between the old and the new policy, in nats.",
    ),
    (
        "trust-ball",
        "mu",
        "Mean μ of the old policy's push at the first batch: where the policy panel starts.",
    ),
    (
        "trust-ball",
        "logstd",
        "Log standard deviation ln σ of the old policy's push at the first batch.",
    ),
    (
        "trust-ball",
        "phi1",
        "The old critic's weight on the state feature s/10 at the first batch.",
    ),
    (
        "trust-ball",
        "phi2",
        "The old critic's constant term at the first batch.",
    ),
    (
        "trust-ball",
        "seed",
        "Seed of the sampled batches: the same seed gives the same batches and steps.",
    ),
];

/// Sentences shared by every widget with that key: (key, meaning).
const SHARED: &[(&str, &str)] = &[
    (
        "gamma",
        "Discount factor γ: how much a reward one step later counts against one now.",
    ),
    (
        "lambda",
        "GAE's λ: how fast the weight on later TD residuals decays (0: one TD residual; \
         1: the Monte Carlo return minus the critic).",
    ),
    (
        "bars",
        "How many TD residuals, one per future step, the chart shows.",
    ),
    (
        "steps",
        "Steps n left in the sampled trajectory, so the number of k-step estimators averaged.",
    ),
    (
        "seed",
        "Seed of the random sample and of the critic's noise field: the same seed, the same numbers.",
    ),
    (
        "error",
        "Size of the critic's error: how far the approximate values V̂ are from the true V^π \
         (in reward units; tenths of V^π for the scale kind).",
    ),
    (
        "kind",
        "Shape of the critic's error: an independent error per state (noise), the same shift \
         everywhere (offset), or a proportional one (scale).",
    ),
    (
        "beta",
        "The policy's logit for moving right: the larger it is, the more often it steps →.",
    ),
    (
        "k",
        "How many real rewards the estimator sums before it bootstraps from the critic; the last \
         position means none (Monte Carlo).",
    ),
    (
        "state",
        "The state s_t of the chain whose advantage bias is measured.",
    ),
    (
        "epsilon",
        "Eq. 30's trust region ε: the bound on the mean squared change of the value function per \
         batch, relative to twice its previous error.",
    ),
    (
        "epochs",
        "Adam epochs the unconstrained fit runs on each batch.",
    ),
    (
        "noise",
        "Standard deviation σ of the noise on each regression target.",
    ),
    ("n", "States (regression targets) in each batch."),
    (
        "seeds",
        "Independent training runs averaged into each curve.",
    ),
    ("iterations", "Policy updates in each training run."),
];

/// The meaning of parameter `key` of widget `widget`, if one is written down.
pub fn meaning(widget: &str, key: &str) -> Option<&'static str> {
    SPECIFIC
        .iter()
        .find(|(w, k, _)| *w == widget && *k == key)
        .map(|(_, _, m)| *m)
        .or_else(|| SHARED.iter().find(|(k, _)| *k == key).map(|(_, m)| *m))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::widgets::{CATALOG, create};
    use plotters::prelude::SVGBackend;

    #[test]
    fn every_parameter_of_every_widget_has_a_meaning() {
        for e in CATALOG {
            let w = create::<SVGBackend>(e.name).expect("catalogue entries exist");
            for spec in w.params() {
                assert!(
                    meaning(e.name, spec.key).is_some(),
                    "{}: parameter {} has no meaning for the gallery",
                    e.name,
                    spec.key
                );
            }
        }
    }

    #[test]
    fn a_widget_specific_sentence_wins_and_unknown_keys_have_none() {
        assert!(
            meaning("lambda-learning", "seed")
                .unwrap()
                .contains("first run")
        );
        assert!(meaning("k-step", "seed").unwrap().contains("same seed"));
        assert_eq!(meaning("k-step", "no-such-key"), None);
    }

    #[test]
    fn no_specific_sentence_names_a_widget_or_key_that_does_not_exist() {
        for (w, k, _) in SPECIFIC {
            let widget = create::<SVGBackend>(w).unwrap_or_else(|| panic!("{w} exists"));
            assert!(widget.params().iter().any(|s| s.key == *k), "{w} has {k}");
        }
    }
}
