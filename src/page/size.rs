//! How big a widget's chart is drawn: its CSS size from the room it has, its pixels at a scale.

/// Narrowest chart, in CSS pixels: readable on a 360 px phone.
pub const MIN_WIDTH: f64 = 240.0;
/// Widest chart on the page, in CSS pixels: not sprawling on a desk.
pub const MAX_WIDTH: f64 = 760.0;

/// A chart's size in CSS pixels and in the pixels it is drawn in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChartSize {
    /// Width, CSS pixels.
    pub css_w: f64,
    /// Height, CSS pixels.
    pub css_h: f64,
    /// Width, device pixels (CSS × scale).
    pub px_w: u32,
    /// Height, device pixels (CSS × scale).
    pub px_h: u32,
}

impl ChartSize {
    fn at(css_w: f64, aspect: f64, scale: f64) -> Self {
        let css_h = (css_w * aspect).round();
        ChartSize {
            css_w,
            css_h,
            px_w: (css_w * scale).round() as u32,
            px_h: (css_h * scale).round() as u32,
        }
    }

    /// The chart on the page: as wide as the `room` (CSS px) allows within [`MIN_WIDTH`] and
    /// [`MAX_WIDTH`], whole CSS pixels, `aspect` (height / width) tall, at `scale` device
    /// pixels per CSS pixel.
    pub fn on_page(room: f64, aspect: f64, scale: f64) -> Self {
        // No room measured (NaN) is the narrowest chart, not a NaN-wide one.
        let room = if room.is_nan() { MIN_WIDTH } else { room };
        let css_w = room.clamp(MIN_WIDTH, MAX_WIDTH).floor();
        Self::at(css_w, aspect, scale)
    }

    /// An exported chart (PNG, SVG): the canvas's shown width `css_w`, at least [`MIN_WIDTH`].
    pub fn exported(css_w: f64, aspect: f64, scale: f64) -> Self {
        Self::at(css_w.max(MIN_WIDTH), aspect, scale)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A row: `(input width, aspect, scale)` and the expected `(css_w, css_h, px_w, px_h)`.
    type Row = ((f64, f64, f64), (f64, f64, u32, u32));

    /// Checks `make(input, aspect, scale)` against each row.
    fn check(make: fn(f64, f64, f64) -> ChartSize, rows: &[Row]) {
        for &((input, aspect, scale), (css_w, css_h, px_w, px_h)) in rows {
            let want = ChartSize {
                css_w,
                css_h,
                px_w,
                px_h,
            };
            assert_eq!(make(input, aspect, scale), want, "{input} {aspect} {scale}");
        }
    }

    #[test]
    fn the_page_chart_fits_its_room_between_the_limits() {
        check(
            ChartSize::on_page,
            &[
                ((640.0, 0.5, 1.0), (640.0, 320.0, 640, 320)),
                ((640.7, 0.5, 2.0), (640.0, 320.0, 1280, 640)),
                ((100.0, 0.5, 1.0), (240.0, 120.0, 240, 120)),
                ((0.0, 0.5, 1.0), (240.0, 120.0, 240, 120)),
                ((2000.0, 0.6, 1.5), (760.0, 456.0, 1140, 684)),
                // A fractional ratio rounds the backing store, not the CSS size.
                ((333.0, 0.55, 1.25), (333.0, 183.0, 416, 229)),
            ],
        );
        assert_eq!(ChartSize::on_page(f64::NAN, 0.5, 1.0).css_w, MIN_WIDTH);
    }

    #[test]
    fn an_export_keeps_the_shown_width() {
        check(
            ChartSize::exported,
            &[
                ((900.0, 0.5, 2.0), (900.0, 450.0, 1800, 900)),
                ((10.0, 0.5, 1.0), (240.0, 120.0, 240, 120)),
            ],
        );
    }
}
