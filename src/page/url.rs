//! A widget's state as URL query pairs: what the address carries, what a mount must correct,
//! what differs from the defaults, and the link that reproduces it.

use crate::widget::ParamSpec;

/// Every parameter as the URL carries it: (`prefix` + key, the value `get` gives, formatted
/// with as many decimals as the step needs).
pub fn url_pairs(
    prefix: &str,
    params: &[ParamSpec],
    get: impl Fn(&str) -> f64,
) -> Vec<(String, String)> {
    params
        .iter()
        .map(|spec| (format!("{prefix}{}", spec.key), spec.format(get(spec.key))))
        .collect()
}

/// Of `pairs` (from [`url_pairs`]), those whose key the page's URL already names (`given`)
/// with another text: a clamped or normalised value the address must show as the one in use.
/// Keys the URL does not name are left out, so a page opened without them keeps its address.
pub fn corrections(
    pairs: Vec<(String, String)>,
    given: impl Fn(&str) -> Option<String>,
) -> Vec<(String, String)> {
    pairs
        .into_iter()
        .filter(|(key, used)| given(key).is_some_and(|g| g != *used))
        .collect()
}

/// The parameters whose value, as the URL would carry it, differs from their default's:
/// (key, text), in order. A snippet that reproduces the state needs only these.
pub fn changed(params: &[ParamSpec], get: impl Fn(&str) -> f64) -> Vec<(&'static str, String)> {
    params
        .iter()
        .filter_map(|spec| {
            let text = spec.format(get(spec.key));
            (text != spec.format(spec.default)).then_some((spec.key, text))
        })
        .collect()
}

/// A path with its query (`a=1&b=2`, left out when empty) and `hash` (`""` or `"#id"`).
pub fn with_query(path: &str, query: &str, hash: &str) -> String {
    if query.is_empty() {
        format!("{path}{hash}")
    } else {
        format!("{path}?{query}{hash}")
    }
}

/// The fragment that scrolls to element `id` (`""` for none).
pub fn fragment(id: &str) -> String {
    if id.is_empty() {
        String::new()
    } else {
        format!("#{id}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::page::fixture::PARAMS as P;

    fn values(key: &str) -> f64 {
        match key {
            "gamma" => 0.9,
            "lambda" => 0.5,
            "bars" => 60.0,
            "kind" => 1.0,
            _ => f64::NAN,
        }
    }

    fn owned(pairs: &[(&str, &str)]) -> Vec<(String, String)> {
        pairs
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect()
    }

    #[test]
    fn pairs_carry_the_prefix_and_the_steps_decimals() {
        assert_eq!(
            url_pairs("lambda-bars.", P, values),
            owned(&[
                ("lambda-bars.gamma", "0.90"),
                ("lambda-bars.lambda", "0.50"),
                ("lambda-bars.bars", "60"),
                ("lambda-bars.kind", "1"),
            ])
        );
        // An embed uses no prefix; a <gae-widget> a prefix no real key starts with.
        assert_eq!(url_pairs("", &P[..1], values), owned(&[("gamma", "0.90")]));
        assert_eq!(
            url_pairs("\u{0}", &P[2..3], values),
            owned(&[("\u{0}bars", "60")])
        );
        assert_eq!(url_pairs("x.", &[], values), vec![]);
    }

    #[test]
    fn only_named_values_that_changed_are_corrected() {
        let pairs = url_pairs("w.", P, values);
        // The URL named λ as 5 (clamped to…, here 0.50 in use), γ as the value in use, and
        // keys of other widgets and unknown keys: only λ is rewritten.
        let url = |k: &str| match k {
            "w.lambda" => Some("5".to_string()),
            "w.gamma" => Some("0.90".to_string()),
            "other.lambda" | "w.lamda" => Some("0.1".to_string()),
            _ => None,
        };
        assert_eq!(
            corrections(pairs.clone(), url),
            owned(&[("w.lambda", "0.50")])
        );
        // A value that means the same but is written otherwise is normalised too.
        let odd = |k: &str| (k == "w.gamma").then(|| " 0.9".to_string());
        assert_eq!(
            corrections(pairs.clone(), odd),
            owned(&[("w.gamma", "0.90")])
        );
        let hostile = |k: &str| (k == "w.kind").then(|| "<script>".to_string());
        assert_eq!(
            corrections(pairs.clone(), hostile),
            owned(&[("w.kind", "1")])
        );
        assert_eq!(corrections(pairs, |_| None), vec![]);
    }

    #[test]
    fn changed_lists_what_differs_from_the_defaults() {
        assert_eq!(
            changed(P, values),
            vec![
                ("gamma", "0.90".to_string()),
                ("lambda", "0.50".to_string()),
                ("kind", "1".to_string())
            ]
        );
        let defaults = |k: &str| {
            P.iter()
                .find(|p| p.key == k)
                .map_or(f64::NAN, |p| p.default)
        };
        assert_eq!(changed(P, defaults), vec![]);
        // Float noise below the step's decimals is no change.
        let noisy = |k: &str| defaults(k) + if k == "gamma" { 1e-12 } else { 0.0 };
        assert_eq!(changed(P, noisy), vec![]);
    }

    #[test]
    fn addresses_join_path_query_and_fragment() {
        assert_eq!(
            with_query("/ch01.html", "a=1&b=2", ""),
            "/ch01.html?a=1&b=2"
        );
        assert_eq!(with_query("/ch01.html", "", "#w"), "/ch01.html#w");
        assert_eq!(with_query("/", "a=1", "#w"), "/?a=1#w");
        assert_eq!(fragment(""), "");
        assert_eq!(fragment("lambda-demo"), "#lambda-demo");
    }
}
