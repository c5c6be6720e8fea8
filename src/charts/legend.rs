//! Legends: a strip of entries above a chart (wrapping onto more rows when narrow), and
//! plotters' own series-label box in the explainer's look.
//!
//! plotters' legend is a box inside the plot; on a 360 px screen it hides the data. A strip
//! above the plot keeps every point visible at any width, so most charts use the strip.

use super::{DrawError, Theme};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// How an entry's sample mark looks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Swatch {
    /// A filled dot (scatter points).
    Dot(RGBColor),
    /// A solid line (curves, reference lines).
    Line(RGBColor),
    /// A dashed line.
    Dashed(RGBColor),
    /// A filled box (bars, shaded regions).
    Block(RGBColor),
}

/// Room for the mark of one entry, in CSS pixels.
const SWATCH_W: f64 = 18.0;
/// Gap between the mark and its text, and after the text, in CSS pixels.
const GAP: f64 = 5.0;
const AFTER: f64 = 14.0;
/// Height of one row of entries, in CSS pixels.
const ROW_H: f64 = 18.0;

/// Lays `entries` out left to right over `area`'s width and draws them in a band on top.
///
/// Returns the rest of the area, below the band, for the chart itself.
pub fn legend_strip<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[(&str, Swatch)],
    t: &Theme,
) -> Result<DrawingArea<DB, Shift>, DrawError> {
    let (width, _) = area.dim_in_pixel();
    let style = t.legend();
    let margin = t.ipx(8.0);
    let mut placed = Vec::with_capacity(entries.len());
    let (mut x, mut row) = (margin, 0);
    for (label, swatch) in entries {
        let (text_w, _) = area
            .estimate_text_size(label, &style)
            .map_err(|e| DrawError(e.to_string()))?;
        let w = t.ipx(SWATCH_W + GAP) + text_w as i32 + t.ipx(AFTER);
        if x > margin && x + w > width as i32 - margin {
            row += 1;
            x = margin;
        }
        placed.push((x, row, *label, *swatch));
        x += w;
    }
    let rows = if entries.is_empty() { 0 } else { row + 1 };
    let band = t.ipx(ROW_H) * rows + t.ipx(6.0);
    let (top, rest) = area.split_vertically(band);
    let text = style.pos(Pos::new(HPos::Left, VPos::Center));
    for (x, row, label, swatch) in placed {
        let y = t.ipx(4.0) + row * t.ipx(ROW_H) + t.ipx(ROW_H / 2.0);
        draw_swatch(&top, swatch, (x, y), t)?;
        top.draw_text(label, &text, (x + t.ipx(SWATCH_W + GAP), y))?;
    }
    Ok(rest)
}

fn draw_swatch<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    swatch: Swatch,
    (x, y): (i32, i32),
    t: &Theme,
) -> Result<(), DrawError> {
    let w = t.ipx(SWATCH_W);
    let stroke = t.px(2.0);
    match swatch {
        Swatch::Dot(c) => area.draw(&Circle::new((x + w / 2, y), t.px(4.0), c.filled()))?,
        Swatch::Line(c) => area.draw(&PathElement::new(
            vec![(x, y), (x + w, y)],
            c.stroke_width(stroke),
        ))?,
        Swatch::Dashed(c) => {
            let dash = w / 3;
            for i in [0, 2] {
                area.draw(&PathElement::new(
                    vec![(x + i * dash, y), (x + (i + 1) * dash, y)],
                    c.stroke_width(stroke),
                ))?;
            }
        }
        Swatch::Block(c) => area.draw(&Rectangle::new(
            [(x + 2, y - t.ipx(5.0)), (x + w - 2, y + t.ipx(5.0))],
            c.filled(),
        ))?,
    }
    Ok(())
}

/// Draws the series labels of `chart` as the explainer's legend boxes look: at `position`, on
/// a translucent box of the theme's paper with a grid-coloured border.
pub fn legend_box<'a, DB, CT>(
    chart: &mut plotters::chart::ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
    t: &Theme,
) -> Result<(), DrawError>
where
    DB: DrawingBackend + 'a,
    CT: plotters::coord::CoordTranslate,
{
    chart
        .configure_series_labels()
        .position(position)
        .background_style(t.paper.mix(0.85))
        .border_style(t.grid)
        .label_font(t.legend())
        .draw()?;
    Ok(())
}
