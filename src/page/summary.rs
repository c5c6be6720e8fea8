//! The words a mounted widget shows beside its chart: its text equivalent, its status line, and
//! the messages for a widget or parameter name it does not know.

use crate::widget::{ParamSpec, Readout};

/// The chart's text equivalent: its caption, then each readout as "label: value", joined by
/// ". " (the canvas's `aria-label` and the exported SVG's description).
pub fn summary(caption: &str, readouts: &[Readout]) -> String {
    std::iter::once(caption.to_string())
        .chain(readouts.iter().map(|r| format!("{}: {}", r.label, r.value)))
        .collect::<Vec<_>>()
        .join(". ")
}

/// The status line after a redraw that took `ms` milliseconds.
pub fn drawn_in(ms: f64) -> String {
    format!("drawn in {ms:.1} ms")
}

/// `raw` cut to `max` printable characters (an ellipsis marks a cut): names quoted in a
/// message come from URLs and markup, and are set as text, never as HTML.
fn printable(raw: &str, max: usize) -> String {
    let clean: String = raw.chars().filter(|c| !c.is_control()).collect();
    if clean.chars().count() > max {
        format!("{}…", clean.chars().take(max).collect::<String>())
    } else {
        clean
    }
}

/// The message for a page asking for a widget `name` that is not among `known`.
pub fn unknown_widget(name: &str, known: &[&str]) -> String {
    format!(
        "There is no widget called \"{}\". Available: {}.",
        printable(name, 40),
        known.join(", ")
    )
}

/// The message for setting a parameter `key` that widget `widget` does not have: it names the
/// widget's parameters, and the nearest one when `key` is a likely typo of it.
pub fn unknown_key(widget: &str, key: &str, params: &[ParamSpec]) -> String {
    let keys: Vec<&str> = params.iter().map(|p| p.key).collect();
    let shown = printable(key, 24);
    let guess = keys
        .iter()
        .map(|k| (edits(key, k), *k))
        .filter(|(d, k)| *d <= 2 && *d < k.chars().count())
        .min_by_key(|(d, _)| *d);
    let list = if keys.is_empty() {
        "it has none".to_string()
    } else {
        format!("its parameters are {}", keys.join(", "))
    };
    match guess {
        Some((_, k)) => {
            format!("{widget} has no parameter \"{shown}\" (did you mean \"{k}\"?); {list}.")
        }
        None => format!("{widget} has no parameter \"{shown}\"; {list}."),
    }
}

/// Levenshtein distance: the fewest one-character insertions, deletions and substitutions
/// that turn `a` into `b`.
fn edits(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diag = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let next = (diag + usize::from(ca != *cb))
                .min(row[j] + 1)
                .min(row[j + 1] + 1);
            diag = row[j + 1];
            row[j + 1] = next;
        }
    }
    row[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::page::fixture::PARAMS;

    /// The shared table without its choice: lambda-bars' own parameters.
    const P: &[ParamSpec] = PARAMS.split_at(3).0;

    #[test]
    fn the_summary_reads_caption_then_readouts() {
        let rows = [
            Readout::new("effective horizon", "1.4 steps"),
            Readout::new("λ", 0.3),
        ];
        assert_eq!(
            summary("Weights on δ", &rows),
            "Weights on δ. effective horizon: 1.4 steps. λ: 0.3"
        );
        assert_eq!(summary("Only a caption", &[]), "Only a caption");
        assert_eq!(summary("", &rows[..1]), ". effective horizon: 1.4 steps");
    }

    #[test]
    fn the_status_line_has_one_decimal() {
        assert_eq!(drawn_in(12.34), "drawn in 12.3 ms");
        assert_eq!(drawn_in(0.0), "drawn in 0.0 ms");
        assert_eq!(drawn_in(12.96), "drawn in 13.0 ms");
    }

    #[test]
    fn an_unknown_widget_is_named_safely() {
        let known = ["lambda-bars", "chain"];
        assert_eq!(
            unknown_widget("nope", &known),
            "There is no widget called \"nope\". Available: lambda-bars, chain."
        );
        assert_eq!(
            unknown_widget("<b>x\u{0}\n</b>", &known),
            "There is no widget called \"<b>x</b>\". Available: lambda-bars, chain."
        );
        let long = "a".repeat(50);
        assert!(unknown_widget(&long, &known).contains(&format!("\"{}…\"", "a".repeat(40))));
    }

    #[test]
    fn an_unknown_key_names_the_parameters_and_the_likely_one() {
        assert_eq!(
            unknown_key("lambda-bars", "lamda", P),
            "lambda-bars has no parameter \"lamda\" (did you mean \"lambda\"?); \
             its parameters are gamma, lambda, bars."
        );
        assert_eq!(
            unknown_key("lambda-bars", "Gamma", P),
            "lambda-bars has no parameter \"Gamma\" (did you mean \"gamma\"?); \
             its parameters are gamma, lambda, bars."
        );
        assert_eq!(
            unknown_key("lambda-bars", "seed", P),
            "lambda-bars has no parameter \"seed\"; its parameters are gamma, lambda, bars."
        );
        assert_eq!(
            unknown_key("lambda-bars", "", P),
            "lambda-bars has no parameter \"\"; its parameters are gamma, lambda, bars."
        );
        let hostile = unknown_key("k-step", "<img src=x onerror=alert(1)>\u{7}", &[]);
        assert_eq!(
            hostile,
            "k-step has no parameter \"<img src=x onerror=alert…\"; it has none."
        );
    }

    #[test]
    fn edit_distance_counts_single_changes() {
        assert_eq!(edits("lambda", "lambda"), 0);
        assert_eq!(edits("lamda", "lambda"), 1);
        assert_eq!(edits("lambdaa", "lambda"), 1);
        assert_eq!(edits("gamma", "gamme"), 1);
        assert_eq!(edits("", "bars"), 4);
        assert_eq!(edits("kitten", "sitting"), 3);
    }
}
