//! Rendering any widget or chart to SVG text (natively and in the browser) or to a PNG file
//! (natively); [`OrSvg`], one backend type for a widget that draws on a screen and, on demand,
//! to SVG; and [`MeasureOnly`], a backend that lays a chart out without drawing it.

use crate::charts::{DrawError, Theme};
use crate::widget::Widget;
use plotters::prelude::*;
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingErrorKind,
};

#[cfg(not(target_arch = "wasm32"))]
static FONTS: std::sync::Once = std::sync::Once::new();

/// Registers the bundled DejaVu Sans as plotters' "sans-serif" so text can be measured natively.
/// (The browser measures text with its own fonts: there this does nothing.)
pub fn ensure_fonts() {
    #[cfg(not(target_arch = "wasm32"))]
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

/// Renders `draw` onto an SVG of `width`×`height` pixels and returns the SVG text, its text at
/// the sizes it was laid out for (see [`SVG_FONT_SHRINK`]).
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
    Ok(unshrink_fonts(&out))
}

/// Renders `draw` into a PNG file at `path`, `width`×`height` device pixels.
#[cfg(not(target_arch = "wasm32"))]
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

/// A drawing backend that is either the screen backend `B` (the browser's canvas, a bitmap) or
/// an SVG string.
///
/// A widget held as a [`ExportableWidget<B>`] draws on the screen and, when the reader asks, its
/// current state to SVG, with one copy of its drawing code. A widget held for `B` that can also
/// draw for `SVGBackend` has every widget's drawing compiled twice: the widgets module grew from
/// 230 to 269 KB gzipped that way, and to 239 KB this way (2026-12-16, plotters 0.3.7). Each
/// primitive is dispatched by one `match`.
pub enum OrSvg<'a, B> {
    /// Drawing on the screen backend.
    Screen(B),
    /// Writing SVG into a string.
    Svg(SVGBackend<'a>),
}

/// A widget (not a backend) that draws on the screen backend `B` and, for export, to SVG strings
/// of any lifetime: the type every mounted and snapshotted widget is held as.
pub type ExportableWidget<B> = dyn for<'a> Widget<OrSvg<'a, B>>;

/// `widget`'s chart in its current state as SVG text of `width`×`height` pixels, its text at
/// the sizes it was laid out for.
pub fn svg_of<B: DrawingBackend>(
    widget: &ExportableWidget<B>,
    width: u32,
    height: u32,
    theme: &Theme,
) -> Result<String, DrawError> {
    ensure_fonts();
    let mut out = String::new();
    {
        let svg = SVGBackend::with_string(&mut out, (width, height));
        let area = OrSvg::<B>::Svg(svg).into_drawing_area();
        widget.draw(&area, theme)?;
        area.present()?;
    }
    Ok(unshrink_fonts(&out))
}

/// `svg` (from [`svg_of`] or [`svg_with`]) made into a file to hand a reader: `title` and
/// `desc` become the root's first children, so the file says what it shows wherever it is
/// opened.
pub fn svg_document(svg: &str, title: &str, desc: &str) -> String {
    let at = svg
        .find("<svg")
        .and_then(|start| svg[start..].find('>').map(|end| start + end + 1));
    let Some(at) = at else {
        return svg.to_string();
    };
    format!(
        "{}\n<title>{}</title>\n<desc>{}</desc>{}",
        &svg[..at],
        escape_xml(title),
        escape_xml(desc),
        &svg[at..]
    )
}

/// The factor plotters' SVG backend divides every font size by (plotters-svg 0.3).
///
/// plotters lays text out at the font size it is given, and the canvas draws it at that size,
/// but its SVG backend writes `font-size` divided by this: 11 px tick labels would come out at
/// 8.9 px, smaller than on screen and than the room they were laid out in. [`svg_with`] and
/// [`svg_of`] multiply it back.
pub const SVG_FONT_SHRINK: f64 = 1.24;

/// Every `font-size="x"` in `svg` multiplied back by [`SVG_FONT_SHRINK`] (to 0.01 px).
fn unshrink_fonts(svg: &str) -> String {
    const KEY: &str = "font-size=\"";
    let mut out = String::with_capacity(svg.len());
    let mut rest = svg;
    while let Some(i) = rest.find(KEY) {
        let (head, tail) = rest.split_at(i + KEY.len());
        out.push_str(head);
        let end = tail.find('"').unwrap_or(tail.len());
        match tail[..end].parse::<f64>() {
            Ok(size) => {
                let restored = (size * SVG_FONT_SHRINK * 100.0).round() / 100.0;
                out.push_str(&restored.to_string());
            }
            Err(_) => out.push_str(&tail[..end]),
        }
        rest = &tail[end..];
    }
    out.push_str(rest);
    out
}

/// `text` with XML's five special characters escaped, for element content and attributes.
fn escape_xml(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '&' => out.push_str("&amp;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// How many text sizes [`remembered_size`] keeps before it starts afresh (a chapter's widgets
/// measure a few hundred different texts).
const REMEMBERED: usize = 1024;

thread_local! {
    /// Text sizes measured on the screen, each keyed by its text, font family, style and size.
    /// A list, not a hash map: the lookups are few and cheap, and a map keyed by strings cost
    /// the wasm module more bytes.
    static SIZES: std::cell::RefCell<Vec<(String, (u32, u32))>> =
        const { std::cell::RefCell::new(Vec::new()) };
}

/// The size of `text` in `style` as `measure` gives it, measured once per font and text.
///
/// In the browser plotters measures text by laying out a `<span>` in the page and reading its
/// size, which forces a layout of the page every time; a chart measures the same legend entries
/// and tick labels on every redraw (13 times per redraw of the weighted average). A text's size
/// depends on nothing but its font and its characters, so it is measured once.
fn remembered_size<S: BackendTextStyle, E: std::error::Error + Send + Sync>(
    text: &str,
    style: &S,
    measure: impl FnOnce() -> Result<(u32, u32), DrawingErrorKind<E>>,
) -> Result<(u32, u32), DrawingErrorKind<E>> {
    // The text first, so that comparisons of different keys stop early.
    let key = format!(
        "{text}\u{0}{}\u{0}{}\u{0}{}",
        style.family().as_str(),
        style.style().as_str(),
        style.size()
    );
    let known = SIZES.with(|m| m.borrow().iter().find(|(k, _)| *k == key).map(|e| e.1));
    if let Some(size) = known {
        return Ok(size);
    }
    let size = measure()?;
    SIZES.with(|m| {
        let mut m = m.borrow_mut();
        if m.len() >= REMEMBERED {
            m.clear();
        }
        m.push((key, size));
    });
    Ok(size)
}

/// A backend that draws nothing and measures text as the screen does: a chart laid out on it
/// lands where it would on a screen of the same size, so a widget can find where it draws
/// (e.g. to read a press back) from its size and theme alone, without a drawing to remember.
///
/// Every backend here measures text through its font (plotters' default `estimate_text_size`:
/// the bundled font natively, the page's fonts in the browser), and so does this one, through
/// the same memory of sizes as the screen ([`remembered_size`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MeasureOnly {
    size: (u32, u32),
}

impl MeasureOnly {
    /// A backend `width`×`height` device pixels large.
    pub fn new(width: u32, height: u32) -> Self {
        ensure_fonts();
        MeasureOnly {
            size: (width, height),
        }
    }
}

impl DrawingBackend for MeasureOnly {
    type ErrorType = std::convert::Infallible;

    fn get_size(&self) -> (u32, u32) {
        self.size
    }

    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        Ok(())
    }

    fn present(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        Ok(())
    }

    fn draw_pixel(
        &mut self,
        _point: BackendCoord,
        _color: BackendColor,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        Ok(())
    }

    // What would be drawn is dropped whole, not rasterised into pixels that are then dropped.
    fn draw_line<S: BackendStyle>(
        &mut self,
        _from: BackendCoord,
        _to: BackendCoord,
        _style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        Ok(())
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        _upper_left: BackendCoord,
        _bottom_right: BackendCoord,
        _style: &S,
        _fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        Ok(())
    }

    fn draw_text<S: BackendTextStyle>(
        &mut self,
        _text: &str,
        _style: &S,
        _pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        Ok(())
    }

    // plotters' defaults for these rasterise into draw_pixel; for a backend that keeps nothing
    // that is only code: about 18 KB of the widgets module (its polygon fill sorts its edges).
    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        _path: I,
        _style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        Ok(())
    }

    fn draw_circle<S: BackendStyle>(
        &mut self,
        _center: BackendCoord,
        _radius: u32,
        _style: &S,
        _fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        Ok(())
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        _vert: I,
        _style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        Ok(())
    }

    fn blit_bitmap(
        &mut self,
        _pos: BackendCoord,
        _size: (u32, u32),
        _src: &[u8],
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        Ok(())
    }

    fn estimate_text_size<S: BackendTextStyle>(
        &self,
        text: &str,
        style: &S,
    ) -> Result<(u32, u32), DrawingErrorKind<Self::ErrorType>> {
        remembered_size(text, style, || {
            let ((x0, y0), (x1, y1)) = style
                .layout_box(text)
                .map_err(|e| DrawingErrorKind::FontError(Box::new(e)))?;
            Ok(((x1 - x0) as u32, (y1 - y0) as u32))
        })
    }
}

/// The error of either side of an [`OrSvg`], as text.
#[derive(Debug)]
pub struct OrSvgError(String);

impl std::fmt::Display for OrSvgError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for OrSvgError {}

/// One side's error as the adapter's.
fn side<E: std::error::Error + Send + Sync>(
    e: DrawingErrorKind<E>,
) -> DrawingErrorKind<OrSvgError> {
    match e {
        DrawingErrorKind::DrawingError(e) => {
            DrawingErrorKind::DrawingError(OrSvgError(e.to_string()))
        }
        DrawingErrorKind::FontError(e) => DrawingErrorKind::FontError(e),
    }
}

/// Runs the same call on whichever backend `self` is, converting its error.
macro_rules! either {
    ($self:expr, $b:ident => $call:expr) => {
        match $self {
            OrSvg::Screen($b) => $call.map_err(side),
            OrSvg::Svg($b) => $call.map_err(side),
        }
    };
}

impl<B: DrawingBackend> DrawingBackend for OrSvg<'_, B> {
    type ErrorType = OrSvgError;

    fn get_size(&self) -> (u32, u32) {
        match self {
            OrSvg::Screen(b) => b.get_size(),
            OrSvg::Svg(b) => b.get_size(),
        }
    }

    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<OrSvgError>> {
        either!(self, b => b.ensure_prepared())
    }

    fn present(&mut self) -> Result<(), DrawingErrorKind<OrSvgError>> {
        either!(self, b => b.present())
    }

    fn draw_pixel(
        &mut self,
        point: BackendCoord,
        color: BackendColor,
    ) -> Result<(), DrawingErrorKind<OrSvgError>> {
        either!(self, b => b.draw_pixel(point, color))
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<OrSvgError>> {
        either!(self, b => b.draw_line(from, to, style))
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<OrSvgError>> {
        either!(self, b => b.draw_rect(upper_left, bottom_right, style, fill))
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<OrSvgError>> {
        either!(self, b => b.draw_path(path, style))
    }

    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<OrSvgError>> {
        either!(self, b => b.draw_circle(center, radius, style, fill))
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<OrSvgError>> {
        either!(self, b => b.fill_polygon(vert, style))
    }

    fn draw_text<S: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<OrSvgError>> {
        either!(self, b => b.draw_text(text, style, pos))
    }

    /// The screen's measurements are remembered (see [`remembered_size`]); SVG's, made only
    /// when a reader saves a file, are not.
    fn estimate_text_size<S: BackendTextStyle>(
        &self,
        text: &str,
        style: &S,
    ) -> Result<(u32, u32), DrawingErrorKind<OrSvgError>> {
        match self {
            OrSvg::Screen(b) => {
                remembered_size(text, style, || b.estimate_text_size(text, style)).map_err(side)
            }
            OrSvg::Svg(b) => b.estimate_text_size(text, style).map_err(side),
        }
    }

    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        size: (u32, u32),
        src: &[u8],
    ) -> Result<(), DrawingErrorKind<OrSvgError>> {
        either!(self, b => b.blit_bitmap(pos, size, src))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use plotters_backend::DrawingErrorKind;

    #[test]
    fn svg_documents_carry_an_escaped_title_and_description() {
        let chart =
            "<svg width=\"10\" height=\"5\" xmlns=\"http://www.w3.org/2000/svg\">\n<rect/></svg>\n";
        let doc = svg_document(chart, "λ & γ", "a <b> \"c\" 'd'");
        assert_eq!(
            doc,
            "<svg width=\"10\" height=\"5\" xmlns=\"http://www.w3.org/2000/svg\">\n\
             <title>λ &amp; γ</title>\n<desc>a &lt;b&gt; &quot;c&quot; &apos;d&apos;</desc>\n\
             <rect/></svg>\n"
        );
        assert_eq!(svg_document("not svg", "t", "d"), "not svg");
    }

    #[test]
    fn svg_text_has_the_size_it_was_drawn_with() {
        use plotters::style::{IntoFont, TextStyle};
        let svg = svg_with(200, 100, |area| {
            for size in [11.0, 26.0] {
                let style = TextStyle::from(("sans-serif", size).into_font());
                area.draw_text("x", &style, (10, 50))?;
            }
            Ok(())
        })
        .expect("draws");
        assert!(svg.contains("font-size=\"11\""), "{svg}");
        assert!(svg.contains("font-size=\"26\""), "{svg}");
        let odd = "<text font-size=\"odd\">z</text>";
        assert_eq!(unshrink_fonts(odd), odd);
    }

    #[test]
    fn a_text_is_measured_once_per_font() {
        let calls = std::cell::Cell::new(0);
        let measure = |size: (u32, u32)| {
            calls.set(calls.get() + 1);
            Ok::<_, DrawingErrorKind<OrSvgError>>(size)
        };
        let small = ("sans-serif", 11.0).into_font().color(&BLACK);
        let large = ("sans-serif", 22.0).into_font().color(&BLACK);
        let label = "remembered λ";
        assert_eq!(
            remembered_size(label, &small, || measure((40, 13))).unwrap(),
            (40, 13)
        );
        assert_eq!(
            remembered_size(label, &small, || measure((0, 0))).unwrap(),
            (40, 13)
        );
        assert_eq!(calls.get(), 1, "the second call was answered from memory");
        assert_eq!(
            remembered_size(label, &large, || measure((80, 26))).unwrap(),
            (80, 26)
        );
        assert_eq!(
            remembered_size("other", &small, || measure((25, 13))).unwrap(),
            (25, 13)
        );
        assert_eq!(calls.get(), 3, "another size or text is measured");
        let failed = remembered_size("fails", &small, || {
            Err::<(u32, u32), _>(DrawingErrorKind::DrawingError(OrSvgError("no".into())))
        });
        assert!(failed.is_err());
        assert_eq!(
            remembered_size("fails", &small, || measure((9, 9))).unwrap(),
            (9, 9)
        );
    }
}
