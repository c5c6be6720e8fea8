//! Line marks in the explainer's look: dashed curves and vertical marker lines.

use super::Theme;
use plotters::prelude::*;

impl Theme {
    /// A dashed line through `points`, `width` CSS pixels wide in `colour`: dashes of 6 px
    /// (5 px for lines thinner than 2 px) with 4 px gaps.
    pub fn dashed<I>(
        &self,
        points: I,
        colour: RGBColor,
        width: f64,
    ) -> DashedLineSeries<I::IntoIter, u32>
    where
        I: IntoIterator,
        I::IntoIter: Clone,
    {
        let dash = if width < 2.0 { 5.0 } else { 6.0 };
        DashedLineSeries::new(
            points,
            self.px(dash),
            self.px(4.0),
            colour.stroke_width(self.px(width)),
        )
    }

    /// A dashed vertical marker at `x` from `lo` to `hi` (e.g. "current k", "best λ").
    pub fn marker(
        &self,
        x: f64,
        (lo, hi): (f64, f64),
        colour: RGBColor,
    ) -> DashedLineSeries<std::array::IntoIter<(f64, f64), 2>, u32> {
        self.dashed([(x, lo), (x, hi)], colour, 2.0)
    }
}
