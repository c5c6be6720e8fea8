//! The one place a canvas becomes a plotters drawing area, for the widgets and the walker alike.

use crate::charts::{DrawError, DrawResult};
use plotters::coord::Shift;
use plotters::prelude::{DrawingArea, IntoDrawingArea};
use plotters_canvas::CanvasBackend;
use web_sys::HtmlCanvasElement;

/// Runs `draw` on `canvas` through plotters-canvas and presents the result.
///
/// The one place a canvas becomes a drawing area. A caller returning `Result<_, JsError>`
/// turns the [`DrawError`] into a JS error with `?` (wasm-bindgen's `From` for every
/// `std::error::Error`), so the message reads "drawing failed: …" everywhere.
pub fn draw_on(
    canvas: &HtmlCanvasElement,
    draw: impl FnOnce(&DrawingArea<CanvasBackend, Shift>) -> DrawResult,
) -> DrawResult {
    let backend = CanvasBackend::with_canvas_object(canvas.clone())
        .ok_or_else(|| DrawError("the canvas has no 2D context".into()))?;
    let area = backend.into_drawing_area();
    draw(&area)?;
    area.present()?;
    Ok(())
}
