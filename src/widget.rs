//! The pure side of an interactive widget: parameters, actions, readouts and drawing.
//!
//! A widget is plain Rust. The browser edge ([`crate::web`]) builds its controls from
//! [`ParamSpec`]s, feeds it clamped values, and hands [`Widget::draw`] a canvas; tests and the
//! native figure renderer hand the same method an SVG or bitmap drawing area.
//!
//! Each widget declares every parameter once, with [`params!`]: its key, label, range, step,
//! default and help, and the getter and setter of the state it drives. That one declaration
//! gives the module's `pub const PARAMS` (the table the page's catalogue reads without building
//! the widget) and, through [`param_methods!`], the widget's [`Widget::params`],
//! [`Widget::get`] and [`Widget::set`]. [`find_param`] tells a known key from an unknown one.

use crate::charts::Theme;
pub use crate::charts::{DrawError, DrawResult};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::fmt;

/// What kind of control a parameter gets.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Control {
    /// A range slider from `min` to `max` in increments of `step`.
    Slider,
    /// A drop-down; the value is the index into these labels.
    Choice(&'static [&'static str]),
    /// A whole-number field (seeds, sample counts).
    Integer,
}

/// One adjustable parameter of a widget.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParamSpec {
    /// Key in URLs and `data-` attributes, e.g. `"lambda"`.
    pub key: &'static str,
    /// Label shown beside the control, e.g. `"λ"`.
    pub label: &'static str,
    /// Smallest allowed value.
    pub min: f64,
    /// Largest allowed value.
    pub max: f64,
    /// Granularity; values are rounded to a multiple of it (counted from `min`).
    pub step: f64,
    /// Value used when none (or an unusable one) is given.
    pub default: f64,
    /// Kind of control.
    pub control: Control,
    /// What the parameter means, in one sentence (the gallery's parameter tables).
    pub help: &'static str,
}

impl ParamSpec {
    /// A slider parameter.
    pub const fn slider(
        key: &'static str,
        label: &'static str,
        min: f64,
        max: f64,
        step: f64,
        default: f64,
    ) -> Self {
        ParamSpec {
            key,
            label,
            min,
            max,
            step,
            default,
            control: Control::Slider,
            help: "",
        }
    }

    /// A whole-number parameter from `min` to `max`.
    pub const fn integer(
        key: &'static str,
        label: &'static str,
        min: f64,
        max: f64,
        default: f64,
    ) -> Self {
        ParamSpec {
            key,
            label,
            min,
            max,
            step: 1.0,
            default,
            control: Control::Integer,
            help: "",
        }
    }

    /// A drop-down parameter whose value is an index into `labels`.
    pub const fn choice(
        key: &'static str,
        label: &'static str,
        labels: &'static [&'static str],
        default: usize,
    ) -> Self {
        ParamSpec {
            key,
            label,
            min: 0.0,
            max: (labels.len() - 1) as f64,
            step: 1.0,
            default: default as f64,
            control: Control::Choice(labels),
            help: "",
        }
    }

    /// This parameter with its one-sentence meaning.
    pub const fn with_help(self, help: &'static str) -> Self {
        ParamSpec { help, ..self }
    }

    /// Decimal places needed to show a multiple of `step` exactly.
    pub fn decimals(&self) -> usize {
        let mut d = 0;
        let mut s = self.step;
        while d < 6 && (s - s.round()).abs() > 1e-9 {
            s *= 10.0;
            d += 1;
        }
        d
    }

    /// Clamps `v` into range and onto the step grid. Non-finite input gives the default.
    pub fn clamp(&self, v: f64) -> f64 {
        if !v.is_finite() {
            return self.default;
        }
        let v = v.clamp(self.min, self.max);
        let snapped = self.min + ((v - self.min) / self.step).round() * self.step;
        // Round away the float noise of the snap so URLs and readouts stay short.
        let scale = 10f64.powi(self.decimals() as i32);
        ((snapped * scale).round() / scale).clamp(self.min, self.max)
    }

    /// The value as text with as many decimals as the step needs.
    pub fn format(&self, v: f64) -> String {
        format!("{:.*}", self.decimals(), v)
    }

    /// The value as a reader sees it: the choice's label, or the formatted number.
    pub fn display(&self, v: f64) -> String {
        match self.control {
            Control::Choice(labels) => labels.get(v as usize).copied().unwrap_or("?").to_string(),
            _ => self.format(v),
        }
    }

    /// Reads a raw text value (from a URL or an attribute).
    ///
    /// Returns the usable value and, when the text had to be changed, a note for the reader.
    /// Choice parameters accept the label as well as the index.
    pub fn parse(&self, raw: &str) -> (f64, Option<String>) {
        let text = raw.trim();
        if let Control::Choice(labels) = self.control {
            if let Some(i) = labels.iter().position(|l| l.eq_ignore_ascii_case(text)) {
                return (i as f64, None);
            }
        }
        let shown = sanitize_for_note(text);
        match text.parse::<f64>() {
            Ok(v) if v.is_finite() => {
                let c = self.clamp(v);
                let outside = v < self.min || v > self.max;
                let note = outside.then(|| {
                    format!(
                        "{} = {} is outside [{}, {}]; using {}.",
                        self.key,
                        shown,
                        self.format(self.min),
                        self.format(self.max),
                        self.display(c)
                    )
                });
                (c, note)
            }
            _ => (
                self.default,
                Some(format!(
                    "{} = \"{}\" is not a number; using the default {}.",
                    self.key,
                    shown,
                    self.display(self.default)
                )),
            ),
        }
    }
}

/// Keeps a note about bad input short and printable; it is set as text, never as HTML.
fn sanitize_for_note(raw: &str) -> String {
    let clean: String = raw.chars().filter(|c| !c.is_control()).take(24).collect();
    if raw.chars().count() > 24 {
        format!("{clean}…")
    } else {
        clean
    }
}

/// The spec of parameter `key` among `params`, or `None` for a key the widget does not have
/// (the page refuses such a key with a message instead of ignoring it).
pub fn find_param<'a>(params: &'a [ParamSpec], key: &str) -> Option<&'a ParamSpec> {
    params.iter().find(|p| p.key == key)
}

/// One parameter of widget `W` bound to the state it drives: its key and how to read and set
/// that state. Written by [`params!`], never by hand.
pub struct Binding<W> {
    /// The parameter's key (its [`ParamSpec::key`]).
    pub key: &'static str,
    /// Reads the current value from the widget.
    pub get: fn(&W) -> f64,
    /// Stores an already-clamped value and recomputes what depends on it.
    pub set: fn(&mut W, f64),
}

/// The value of `key` through `bindings`; NaN for a key not among them.
pub fn get_bound<W>(bindings: &[Binding<W>], widget: &W, key: &str) -> f64 {
    bindings
        .iter()
        .find(|b| b.key == key)
        .map_or(f64::NAN, |b| (b.get)(widget))
}

/// Sets `key` through `bindings`; a key not among them changes nothing (the page checks keys
/// with [`find_param`] before it calls [`Widget::set`]).
pub fn set_bound<W>(bindings: &[Binding<W>], widget: &mut W, key: &str, value: f64) {
    if let Some(b) = bindings.iter().find(|b| b.key == key) {
        (b.set)(widget, value);
    }
}

/// Declares a widget's parameters, once each: the spec (key, label, range, step, default), its
/// one-sentence help, and the state it drives, as a getter and a setter.
///
/// ```ignore
/// params! { LambdaBars;
///     GAMMA = ParamSpec::slider("gamma", "γ (discount)", 0.0, 1.0, 0.001, 0.99),
///         help param_help::GAMMA, get |w| w.gamma, set |w, v| w.gamma = v;
///     BARS = ParamSpec::integer("bars", "residuals shown", 5.0, 200.0, 60.0),
///         help param_help::BARS, get |w| w.bars as f64, set |w, v| w.bars = v as usize;
/// }
/// ```
///
/// defines, in the widget's module:
/// - a `const` per parameter (`GAMMA`, `BARS`), for the widget's `Default` and for clamping
///   by name (never by position);
/// - `pub const PARAMS: &[ParamSpec]`, the specs in the order their controls appear, readable
///   without building the widget (the page's catalogue reads these tables);
/// - `LambdaBars::PARAMS`, the same table for code that names the type;
/// - `const BINDINGS: &[Binding<LambdaBars>]`, the getters and setters in the same order.
///
/// Inside the widget's `impl Widget`, [`param_methods!`] then writes `params`, `get` and `set`
/// from these two tables. A setter receives a value [`ParamSpec::clamp`] has already passed.
macro_rules! params {
    ($w:ty; $( $name:ident = $spec:expr, help $help:expr, get $get:expr, set $set:expr; )+) => {
        $( const $name: $crate::widget::ParamSpec = $spec.with_help($help); )+
        /// This widget's parameters in the order their controls appear (readable without
        /// building the widget).
        pub const PARAMS: &[$crate::widget::ParamSpec] = &[$($name),+];
        impl $w {
            /// This widget's parameters (its module's `PARAMS`), for code that names the type.
            pub const PARAMS: &'static [$crate::widget::ParamSpec] = PARAMS;
        }
        /// How each of [`PARAMS`] reads and sets the widget's state.
        const BINDINGS: &[$crate::widget::Binding<$w>] = &[
            $( $crate::widget::Binding { key: $name.key, get: $get, set: $set } ),+
        ];
    };
}

/// `params`, `get` and `set` of [`Widget`] from the `PARAMS` and `BINDINGS` that [`params!`]
/// declared in the same module; invoked inside the widget's `impl Widget` block.
macro_rules! param_methods {
    () => {
        fn params(&self) -> &'static [$crate::widget::ParamSpec] {
            PARAMS
        }

        fn get(&self, key: &str) -> f64 {
            $crate::widget::get_bound(BINDINGS, self, key)
        }

        fn set(&mut self, key: &str, value: f64) {
            $crate::widget::set_bound(BINDINGS, self, key, value)
        }
    };
}

pub(crate) use {param_methods, params};

/// A button a widget offers, e.g. "Sample 100".
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Action {
    /// Identifier passed back to [`Widget::act`].
    pub id: &'static str,
    /// Button text.
    pub label: &'static str,
}

/// A labelled number shown under the chart.
#[derive(Clone, Debug, PartialEq)]
pub struct Readout {
    /// What the number is, e.g. "effective horizon 1/(1−γλ)".
    pub label: String,
    /// The number as text, with units where it has any.
    pub value: String,
}

impl Readout {
    /// A readout from anything printable.
    pub fn new(label: impl Into<String>, value: impl fmt::Display) -> Self {
        Readout {
            label: label.into(),
            value: value.to_string(),
        }
    }
}

/// What a pointer (mouse, pen or finger) does on a chart.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pointer {
    /// Pressed at a point.
    Press,
    /// Moved while pressed.
    Drag,
    /// Let go (or the browser took the pointer away).
    Release,
}

/// An interactive, self-contained simulation or chart.
///
/// The framework owns the controls and guarantees that `set` only receives values that passed
/// [`ParamSpec::clamp`]. `DB` is the plotters backend (canvas in the browser, SVG in tests).
pub trait Widget<DB: DrawingBackend> {
    /// The parameters, in the order their controls appear.
    fn params(&self) -> &'static [ParamSpec];
    /// The current value of parameter `key`.
    fn get(&self, key: &str) -> f64;
    /// Sets parameter `key` to an already-clamped value and recomputes what depends on it.
    fn set(&mut self, key: &str, value: f64);
    /// Buttons, in order.
    fn actions(&self) -> &'static [Action] {
        &[]
    }
    /// Runs the button `id` (e.g. draws more samples).
    fn act(&mut self, _id: &str) {}
    /// Does one small unit of pending work (e.g. one training iteration) and says whether more
    /// remains. The page calls it between frames, so long computations never freeze it.
    fn tick(&mut self) -> bool {
        false
    }
    /// Whether background work is waiting for [`Widget::tick`].
    fn pending(&self) -> bool {
        false
    }
    /// Whether [`Widget::tick`] is an animation frame rather than a slice of computation: the
    /// page then calls it once per displayed frame instead of as often as its time budget allows.
    fn one_tick_per_frame(&self) -> bool {
        false
    }
    /// Whether a frame's share of background work changes the picture (a training curve that
    /// grows, an animation): the page then redraws after each one. When not (samples drawn for
    /// one measurement at the end), it redraws once the work is done, and leaves the frames
    /// between to the work.
    fn draws_progress(&self) -> bool {
        true
    }
    /// Numbers shown beside the chart.
    fn readouts(&self) -> Vec<Readout>;
    /// One line saying what is computed, and on how many samples.
    fn caption(&self) -> String;
    /// Chart height as a fraction of its width.
    fn aspect(&self) -> f64 {
        0.5
    }
    /// Answers a press, drag or release at (`x`, `y`), in device pixels of the chart as drawn
    /// on an area `size` device pixels large with `theme` (the screen's, whatever was drawn
    /// since: a widget finds where it draws from these alone, never from its last drawing),
    /// and says whether the state changed (the page then redraws). Whatever pointing does, the
    /// controls must do too, for the keyboard. Default: pointing is ignored.
    fn point(
        &mut self,
        _phase: Pointer,
        _x: f64,
        _y: f64,
        _size: (u32, u32),
        _theme: &Theme,
    ) -> bool {
        false
    }
    /// One line under the chart telling the reader what dragging on it does (empty when
    /// [`Widget::point`] ignores pointing).
    fn point_hint(&self) -> &'static str {
        ""
    }
    /// Draws the chart onto `area`, sized in device pixels; `theme` scales fonts and lines.
    fn draw(&self, area: &DrawingArea<DB, Shift>, theme: &Theme) -> DrawResult;
}

/// Applies raw `(key, text)` pairs to a widget, clamping each; returns the notes for the reader.
///
/// Unknown keys are ignored: a page may carry parameters meant for other widgets.
pub fn apply_raw<DB: DrawingBackend>(
    widget: &mut dyn Widget<DB>,
    lookup: impl Fn(&str) -> Option<String>,
) -> Vec<String> {
    let mut notes = Vec::new();
    for spec in widget.params() {
        if let Some(raw) = lookup(spec.key) {
            let (v, note) = spec.parse(&raw);
            notes.extend(note);
            widget.set(spec.key, v);
        }
    }
    notes
}

#[cfg(test)]
mod tests {
    use super::*;

    const LAMBDA: ParamSpec = ParamSpec::slider("lambda", "λ", 0.0, 1.0, 0.01, 0.95);

    #[test]
    fn clamp_snaps_and_bounds() {
        assert_eq!(LAMBDA.clamp(0.123), 0.12);
        assert_eq!(LAMBDA.clamp(-3.0), 0.0);
        assert_eq!(LAMBDA.clamp(1e308), 1.0);
        assert_eq!(LAMBDA.clamp(f64::NAN), 0.95);
        assert_eq!(LAMBDA.format(0.5), "0.50");
    }

    #[test]
    fn parse_reports_bad_input() {
        assert_eq!(LAMBDA.parse("0.9"), (0.9, None));
        let (v, note) = LAMBDA.parse("NaN");
        assert_eq!(v, 0.95);
        assert!(note.unwrap().contains("not a number"));
        let (v, note) = LAMBDA.parse("1e308");
        assert_eq!(v, 1.0);
        assert!(note.unwrap().contains("outside"));
        let (v, note) = LAMBDA.parse("<script>alert(1)</script>");
        assert_eq!(v, 0.95);
        assert!(note.unwrap().contains("<script>alert(1)</script…"));
        let (v, _) = LAMBDA.parse("");
        assert_eq!(v, 0.95);
    }

    #[test]
    fn choices_accept_labels() {
        const KIND: ParamSpec = ParamSpec::choice("kind", "error", &["noise", "offset"], 0);
        assert_eq!(KIND.parse("offset"), (1.0, None));
        assert_eq!(KIND.parse("1").0, 1.0);
        assert_eq!(KIND.display(1.0), "offset");
        assert_eq!(KIND.parse("7").0, 1.0);
    }
}
