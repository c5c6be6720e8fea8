//! A value typed, dragged or set by a page script, checked against the widget's parameters
//! before the widget sees it.

use super::summary::unknown_key;
use crate::widget::ParamSpec;

/// The value `raw` gives parameter `key` of widget `name` (clamped, or the default for text that
/// is not a number), with a note for the reader when the text had to change; or, for a key the
/// widget does not have, the note that says so (see [`unknown_key`]).
pub fn parse_for(
    name: &str,
    params: &[ParamSpec],
    key: &str,
    raw: &str,
) -> Result<(f64, Option<String>), String> {
    params
        .iter()
        .find(|s| s.key == key)
        .map(|spec| spec.parse(raw))
        .ok_or_else(|| unknown_key(name, key, params))
}

/// Adds `note` to the notes shown, once: a typo repeated by a script is not shown twice.
pub fn note_once(notes: &mut Vec<String>, note: &str) {
    if !notes.iter().any(|n| n == note) {
        notes.push(note.to_string());
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::page::fixture::PARAMS;

    #[test]
    fn a_known_key_is_parsed_by_its_own_spec() {
        assert_eq!(parse_for("w", PARAMS, "lambda", "0.5"), Ok((0.5, None)));
        assert_eq!(parse_for("w", PARAMS, "kind", "offset"), Ok((1.0, None)));
        let (v, note) = parse_for("w", PARAMS, "bars", "500").expect("a key of the widget");
        assert_eq!(v, 60.0);
        assert_eq!(
            note.as_deref(),
            Some("bars = 500 is outside [5, 60]; using 60.")
        );
        let (v, note) = parse_for("w", PARAMS, "gamma", "x").expect("a key of the widget");
        assert_eq!(v, 0.99);
        assert!(note.is_some_and(|n| n.contains("not a number")));
    }

    #[test]
    fn an_unknown_key_is_refused_with_its_note() {
        assert_eq!(
            parse_for("lambda-bars", PARAMS, "lamda", "0.5"),
            Err(
                "lambda-bars has no parameter \"lamda\" (did you mean \"lambda\"?); \
                 its parameters are gamma, lambda, bars, kind."
                    .to_string()
            )
        );
        assert!(parse_for("w", &[], "lambda", "0.5").is_err());
    }

    #[test]
    fn a_note_is_shown_once() {
        let mut notes = vec!["a".to_string()];
        note_once(&mut notes, "b");
        note_once(&mut notes, "a");
        note_once(&mut notes, "b");
        assert_eq!(notes, ["a", "b"]);
    }
}
