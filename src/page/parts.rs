//! Which parts of a mounted widget show: the `hide` list, the `data-show` fold, the share buttons.

use crate::widget::ParamSpec;

/// A part of a mounted widget that an embed can leave hidden (in [`Part::ALL`]'s order).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Part {
    /// The title above the chart.
    Title,
    /// The controls and buttons.
    Controls,
    /// The numbers under the chart.
    Readouts,
    /// The line under the chart saying what it computes.
    Caption,
    /// The copy-link, PNG and SVG buttons.
    Share,
}

impl Part {
    /// Every part, in the order the `hide` documentation lists them.
    pub const ALL: [Part; 5] = [
        Part::Title,
        Part::Controls,
        Part::Readouts,
        Part::Caption,
        Part::Share,
    ];

    /// The part's name in a `hide` list.
    pub fn name(self) -> &'static str {
        match self {
            Part::Title => "title",
            Part::Controls => "controls",
            Part::Readouts => "readouts",
            Part::Caption => "caption",
            Part::Share => "share",
        }
    }
}

/// The parts a `hide` list names.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Hidden([bool; 5]);

impl Hidden {
    /// Reads a comma-separated list such as `"title, share"`: names are trimmed and matched
    /// without regard to case; a name that is no part is ignored (the rest still apply).
    pub fn parse(list: &str) -> Self {
        let mut hidden = [false; 5];
        for name in list.split(',').map(str::trim) {
            if let Some(i) = Part::ALL
                .iter()
                .position(|p| p.name().eq_ignore_ascii_case(name))
            {
                hidden[i] = true;
            }
        }
        Hidden(hidden)
    }

    /// Whether `part` is hidden.
    pub fn hides(&self, part: Part) -> bool {
        self.0[part as usize]
    }
}

/// For each parameter in order, whether its control folds behind "More controls".
///
/// `show` is the `data-show` list of keys that stay in view. An empty list, or one that names
/// every parameter, folds nothing; keys the widget does not have are ignored.
pub fn folded(show: &str, params: &[ParamSpec]) -> Vec<bool> {
    let shown: Vec<&str> = show
        .split(',')
        .map(str::trim)
        .filter(|k| !k.is_empty())
        .collect();
    let fold = !shown.is_empty() && !params.iter().all(|p| shown.contains(&p.key));
    params
        .iter()
        .map(|p| fold && !shown.contains(&p.key))
        .collect()
}

/// A sharing button every mounted widget has.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Share {
    /// Copies a link that reproduces the widget's current state.
    Link,
    /// Saves the chart as a PNG.
    Png,
    /// Saves the chart as an SVG.
    Svg,
}

impl Share {
    /// The buttons, in the order they appear.
    pub const ALL: [Share; 3] = [Share::Link, Share::Png, Share::Svg];

    /// The button's text.
    pub fn label(self) -> &'static str {
        match self {
            Share::Link => "Copy link to this state",
            Share::Png => "Download PNG",
            Share::Svg => "Download SVG",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::page::fixture::PARAMS;

    /// γ, λ and an integer (bars).
    const P: &[ParamSpec] = PARAMS.split_at(3).0;

    #[test]
    fn a_hide_list_names_parts_share_included() {
        let h = Hidden::parse("title, share");
        assert!(h.hides(Part::Title) && h.hides(Part::Share));
        assert!(!h.hides(Part::Controls) && !h.hides(Part::Readouts) && !h.hides(Part::Caption));
        let all = Hidden::parse("title,controls,readouts,caption,share");
        assert!(Part::ALL.iter().all(|p| all.hides(*p)));
        assert_eq!(Hidden::parse(""), Hidden::default());
        assert_eq!(Hidden::parse(" , ,"), Hidden::default());
        // Case and spaces do not matter; unknown names and near misses hide nothing.
        assert!(Hidden::parse(" READOUTS ").hides(Part::Readouts));
        assert_eq!(Hidden::parse("sharing,titles,<b>"), Hidden::default());
        assert!(Hidden::parse("nope,caption").hides(Part::Caption));
        assert_eq!(
            Part::ALL.map(Part::name),
            ["title", "controls", "readouts", "caption", "share"]
        );
    }

    #[test]
    fn data_show_folds_the_other_controls() {
        assert_eq!(folded("", P), [false, false, false]);
        assert_eq!(folded("lambda", P), [true, false, true]);
        assert_eq!(folded(" lambda , bars ", P), [true, false, false]);
        // Naming every parameter, or only unknown keys around them, folds nothing extra.
        assert_eq!(folded("bars,gamma,lambda", P), [false, false, false]);
        assert_eq!(folded(",,", P), [false, false, false]);
        assert_eq!(folded("nope", P), [true, true, true]);
        assert_eq!(folded("lambda,nope", P), [true, false, true]);
        assert_eq!(folded("lambda", &[]), Vec::<bool>::new());
    }

    #[test]
    fn share_buttons_in_order() {
        assert_eq!(
            Share::ALL.map(Share::label),
            ["Copy link to this state", "Download PNG", "Download SVG"]
        );
    }
}
