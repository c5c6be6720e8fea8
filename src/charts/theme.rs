//! The chart theme: sizes in CSS pixels scaled by the device pixel ratio, and the palette.

use plotters::style::{FontDesc, IntoFont, RGBColor, TextStyle};

/// Series colours, chosen to stay distinguishable for common colour-vision deficiencies.
pub const PALETTE: [RGBColor; 6] = [
    RGBColor(0, 114, 178),   // blue
    RGBColor(213, 94, 0),    // vermillion
    RGBColor(0, 158, 115),   // bluish green
    RGBColor(204, 121, 167), // reddish purple
    RGBColor(230, 159, 0),   // orange
    RGBColor(86, 180, 233),  // sky blue
];

/// Text and axis colour.
pub const INK: RGBColor = RGBColor(34, 34, 34);
/// Grid line colour.
pub const GRID: RGBColor = RGBColor(225, 225, 225);
/// Chart background.
pub const PAPER: RGBColor = RGBColor(255, 255, 255);

/// Sizes for one rendering: everything is given in CSS pixels and multiplied by `scale`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Theme {
    /// Device pixels per CSS pixel (the browser's devicePixelRatio; 1 for SVG).
    pub scale: f64,
}

impl Default for Theme {
    fn default() -> Self {
        Theme { scale: 1.0 }
    }
}

impl Theme {
    /// A theme for `scale` device pixels per CSS pixel, kept within [1, 4].
    pub fn new(scale: f64) -> Self {
        let scale = if scale.is_finite() {
            scale.clamp(1.0, 4.0)
        } else {
            1.0
        };
        Theme { scale }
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
        self.font(13.0).color(&INK)
    }

    /// Tick label style.
    pub fn tick(&self) -> TextStyle<'static> {
        self.font(11.0).color(&INK)
    }

    /// Legend text style.
    pub fn legend(&self) -> TextStyle<'static> {
        self.font(12.0).color(&INK)
    }
}

/// Draws the series labels of `chart` as the explainer's legends look: at `position`, on a
/// translucent white box with a grid-coloured border.
pub fn legend<'a, DB, CT>(
    chart: &mut plotters::chart::ChartContext<'a, DB, CT>,
    position: plotters::chart::SeriesLabelPosition,
    t: &Theme,
) -> Result<(), plotters::drawing::DrawingAreaErrorKind<DB::ErrorType>>
where
    DB: plotters::prelude::DrawingBackend + 'a,
    CT: plotters::coord::CoordTranslate,
{
    use plotters::prelude::{Color, WHITE};
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.85))
        .border_style(GRID)
        .label_font(t.legend())
        .draw()
}
