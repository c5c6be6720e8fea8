//! Native rendering of any widget or chart to SVG text or a PNG file (tests, figures, print).

use crate::charts::{DrawError, Theme};
use crate::widget::Widget;
use plotters::prelude::*;
use std::sync::Once;

static FONTS: Once = Once::new();

/// Registers the bundled DejaVu Sans as plotters' "sans-serif" so text can be measured natively.
pub fn ensure_fonts() {
    FONTS.call_once(|| {
        let bytes: &'static [u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");
        for style in [
            FontStyle::Normal,
            FontStyle::Bold,
            FontStyle::Italic,
            FontStyle::Oblique,
        ] {
            plotters::style::register_font("sans-serif", style, bytes)
                .unwrap_or_else(|_| panic!("the bundled font is a valid TrueType file"));
        }
    });
}

/// Renders `draw` onto an SVG of `width`×`height` pixels and returns the SVG text.
pub fn svg_with(
    width: u32,
    height: u32,
    draw: impl FnOnce(&DrawingArea<SVGBackend<'_>, plotters::coord::Shift>) -> Result<(), DrawError>,
) -> Result<String, DrawError> {
    ensure_fonts();
    let mut out = String::new();
    {
        let area = SVGBackend::with_string(&mut out, (width, height)).into_drawing_area();
        draw(&area)?;
        area.present()?;
    }
    Ok(out)
}

/// Renders `draw` into a PNG file at `path`, `width`×`height` device pixels.
pub fn png_with(
    path: &std::path::Path,
    width: u32,
    height: u32,
    draw: impl FnOnce(&DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>) -> Result<(), DrawError>,
) -> Result<(), DrawError> {
    ensure_fonts();
    let area = BitMapBackend::new(path, (width, height)).into_drawing_area();
    draw(&area)?;
    area.present()?;
    Ok(())
}

/// A widget's chart as SVG text, `width` pixels wide at the widget's aspect ratio.
pub fn widget_svg<W>(widget: &W, width: u32) -> Result<String, DrawError>
where
    W: for<'a> Widget<SVGBackend<'a>> + ?Sized,
{
    let height = (width as f64 * widget.aspect()).round() as u32;
    svg_with(width, height, |area| widget.draw(area, &Theme::default()))
}
