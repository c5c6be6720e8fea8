//! The chart theme: sizes in CSS pixels scaled by the device pixel ratio, and the colours.
//!
//! Every chart takes its colours from a [`Theme`]: [`Theme::new`] is the light look (dark ink
//! on white), [`Theme::dark`] the same sizes on a dark page (light ink on navy), so a chart
//! never shows a white canvas on a dark book theme.

use plotters::style::{FontDesc, IntoFont, RGBColor, TextStyle};

/// Series colours of the light theme (Okabe–Ito), chosen to stay distinguishable for common
/// colour-vision deficiencies. Index meaning is kept in [`DARK_PALETTE`].
pub const PALETTE: [RGBColor; 6] = [
    RGBColor(0, 114, 178),   // blue
    RGBColor(213, 94, 0),    // vermillion
    RGBColor(0, 158, 115),   // bluish green
    RGBColor(204, 121, 167), // reddish purple
    RGBColor(230, 159, 0),   // orange
    RGBColor(86, 180, 233),  // sky blue
];

/// The same six hues lightened to keep their contrast on a dark background.
pub const DARK_PALETTE: [RGBColor; 6] = [
    RGBColor(86, 170, 235),  // blue
    RGBColor(240, 128, 60),  // vermillion
    RGBColor(40, 200, 150),  // bluish green
    RGBColor(225, 150, 195), // reddish purple
    RGBColor(240, 185, 50),  // orange
    RGBColor(150, 215, 245), // sky blue
];

/// Text and axis colour of the light theme.
pub const INK: RGBColor = RGBColor(34, 34, 34);
/// Grid line colour of the light theme.
pub const GRID: RGBColor = RGBColor(225, 225, 225);
/// Chart background of the light theme.
pub const PAPER: RGBColor = RGBColor(255, 255, 255);
/// Secondary marks (reference lines, noise levels, baselines) of the light theme.
pub const MUTED: RGBColor = RGBColor(130, 130, 130);

/// Sizes and colours for one rendering: sizes are given in CSS pixels and multiplied by `scale`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Theme {
    /// Device pixels per CSS pixel (the browser's devicePixelRatio; 1 for SVG).
    pub scale: f64,
    /// Text, axes and neutral marks.
    pub ink: RGBColor,
    /// Grid lines and legend borders.
    pub grid: RGBColor,
    /// The chart's background.
    pub paper: RGBColor,
    /// Secondary marks: reference lines, sampling-noise levels, baselines.
    pub muted: RGBColor,
    /// Series colours; index i means the same hue in every theme.
    pub palette: [RGBColor; 6],
}

impl Default for Theme {
    fn default() -> Self {
        Theme::new(1.0)
    }
}

impl Theme {
    /// The light theme for `scale` device pixels per CSS pixel, kept within [1, 4].
    pub fn new(scale: f64) -> Self {
        let scale = if scale.is_finite() {
            scale.clamp(1.0, 4.0)
        } else {
            1.0
        };
        Theme {
            scale,
            ink: INK,
            grid: GRID,
            paper: PAPER,
            muted: MUTED,
            palette: PALETTE,
        }
    }

    /// The same sizes in the dark look: light ink and lightened hues on a navy background
    /// (close to mdBook's "navy" and "coal" themes).
    pub fn dark(self) -> Self {
        Theme {
            ink: RGBColor(225, 228, 235),
            grid: RGBColor(58, 64, 80),
            paper: RGBColor(28, 32, 44),
            muted: RGBColor(150, 155, 165),
            palette: DARK_PALETTE,
            ..self
        }
    }

    /// Whether this is a dark theme (its background is darker than its ink).
    pub fn is_dark(&self) -> bool {
        let lum = |c: RGBColor| u32::from(c.0) + u32::from(c.1) + u32::from(c.2);
        lum(self.paper) < lum(self.ink)
    }

    /// Series colour `i` of the palette (wrapping past its end).
    pub fn colour(&self, i: usize) -> RGBColor {
        self.palette[i % self.palette.len()]
    }

    /// `css` CSS pixels in device pixels, as plotters' integer sizes want them.
    pub fn px(&self, css: f64) -> u32 {
        (css * self.scale).round().max(1.0) as u32
    }

    /// `css` CSS pixels in device pixels, signed (for offsets).
    pub fn ipx(&self, css: f64) -> i32 {
        (css * self.scale).round() as i32
    }

    /// The sans-serif font at `css` CSS pixels.
    pub fn font(&self, css: f64) -> FontDesc<'static> {
        ("sans-serif", css * self.scale).into_font()
    }

    /// Axis label style.
    pub fn label(&self) -> TextStyle<'static> {
        self.font(13.0).color(&self.ink)
    }

    /// Tick label style.
    pub fn tick(&self) -> TextStyle<'static> {
        self.font(11.0).color(&self.ink)
    }

    /// Legend text style.
    pub fn legend(&self) -> TextStyle<'static> {
        self.font(12.0).color(&self.ink)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dark_keeps_sizes_and_swaps_colours() {
        let light = Theme::new(2.0);
        let dark = light.dark();
        assert_eq!(dark.scale, 2.0);
        assert_eq!(dark.px(10.0), light.px(10.0));
        assert!(!light.is_dark() && dark.is_dark());
        assert_ne!(dark.paper, light.paper);
        assert_eq!(Theme::default(), Theme::new(1.0));
        assert_eq!(Theme::new(f64::NAN).scale, 1.0);
    }
}
