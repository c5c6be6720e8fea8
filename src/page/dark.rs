//! Whether the page around a widget is dark, from the classes mdBook puts on `<html>`.

/// mdBook's dark themes, by the class each puts on `<html>`.
pub const DARK_THEMES: [&str; 3] = ["navy", "coal", "ayu"];

/// Whether an `<html>` element whose class list answers `has_class` is in a dark theme.
pub fn is_dark(has_class: impl Fn(&str) -> bool) -> bool {
    DARK_THEMES.iter().any(|c| has_class(c))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn classes(list: &str) -> bool {
        is_dark(|c| list.split_whitespace().any(|have| have == c))
    }

    #[test]
    fn mdbooks_dark_themes_are_dark_and_the_rest_light() {
        for dark in ["navy", "coal", "ayu", "js sidebar-visible coal"] {
            assert!(classes(dark), "{dark}");
        }
        for light in [
            "",
            "light",
            "rust",
            "js light sidebar-visible",
            "navyish",
            "Coal",
        ] {
            assert!(!classes(light), "{light}");
        }
    }
}
