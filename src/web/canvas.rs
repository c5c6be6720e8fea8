//! The one place a canvas becomes a plotters drawing area, for the widgets and the walker alike.

use crate::charts::{DrawError, DrawResult};
#[cfg(feature = "widgets")]
use crate::render::OrSvg;
use plotters::coord::Shift;
use plotters::prelude::{DrawingArea, DrawingBackend, IntoDrawingArea};
use plotters_canvas::CanvasBackend;
use web_sys::HtmlCanvasElement;

/// Runs `draw` on `canvas` through plotters-canvas and presents the result.
///
/// The one place a canvas becomes a drawing area. A caller returning `Result<_, JsError>`
/// turns the [`DrawError`] into a JS error with `?` (wasm-bindgen's `From` for every
/// `std::error::Error`), so the message reads "drawing failed: …" everywhere.
#[cfg(feature = "walker")]
pub fn draw_on(
    canvas: &HtmlCanvasElement,
    draw: impl FnOnce(&DrawingArea<CanvasBackend, Shift>) -> DrawResult,
) -> DrawResult {
    present(backend(canvas)?, draw)
}

/// Runs `draw` on `canvas` as [`draw_on`] does, for a widget: widgets are held for the canvas
/// and SVG at once ([`OrSvg`]).
#[cfg(feature = "widgets")]
pub fn draw_widget_on(
    canvas: &HtmlCanvasElement,
    draw: impl FnOnce(&DrawingArea<OrSvg<'static, CanvasBackend>, Shift>) -> DrawResult,
) -> DrawResult {
    present(OrSvg::Screen(backend(canvas)?), draw)
}

fn backend(canvas: &HtmlCanvasElement) -> Result<CanvasBackend, DrawError> {
    CanvasBackend::with_canvas_object(canvas.clone())
        .ok_or_else(|| DrawError("the canvas has no 2D context".into()))
}

fn present<DB: DrawingBackend>(
    backend: DB,
    draw: impl FnOnce(&DrawingArea<DB, Shift>) -> DrawResult,
) -> DrawResult {
    let area = backend.into_drawing_area();
    draw(&area)?;
    area.present()?;
    Ok(())
}
