//! The live training curves: mean return, episode length and evaluation distance per
//! iteration (on the getting-up course the head's lowest height over an evaluation episode's
//! last 2 s), as three panels side by side (or, for a racer, two stacked), with a mark at the
//! first iteration whose policy passed its course's test.

use crate::charts::DrawResult;
use crate::charts::Theme;
use crate::charts::frame as chart;
use crate::charts::theme::PALETTE;
use crate::locomotion::Course;
use crate::locomotion::session::IterationStats;
use plotters::coord::Shift;
use plotters::prelude::*;

/// One panel: a title, a y-axis label, and the value to plot from each iteration.
struct Panel {
    title: &'static str,
    y_label: &'static str,
    value: fn(&IterationStats) -> f64,
    colour: RGBColor,
    /// A level the test asks for, m: drawn dashed and labelled, and always inside the range,
    /// so a learner sees how far the curve has to go.
    goal: Option<(f64, &'static str)>,
}

const PANELS: [Panel; 3] = [
    Panel {
        title: "mean return",
        y_label: "return",
        value: |s| s.mean_return,
        colour: PALETTE[0],
        goal: None,
    },
    Panel {
        title: "episode length",
        y_label: "seconds",
        value: |s| s.mean_length_s,
        colour: PALETTE[1],
        goal: None,
    },
    Panel {
        title: "evaluation distance",
        y_label: "metres",
        value: |s| s.eval_distance,
        colour: PALETTE[2],
        goal: None,
    },
];

/// The third panel on the getting-up course (the λ race's second).
const HEAD_PANEL: Panel = Panel {
    title: "head: lowest of the last 2 s",
    y_label: "metres",
    value: |s| s.eval_distance,
    colour: PALETTE[2],
    goal: Some((
        crate::getup::env::STAND_FRACTION * crate::getup::env::STANDING_HEAD_M,
        "standing line",
    )),
};

/// The panels shown for `course`: return, episode length and its evaluation measure.
fn panels(course: Course) -> [&'static Panel; 3] {
    let last = if course == Course::GetUp {
        &HEAD_PANEL
    } else {
        &PANELS[2]
    };
    [&PANELS[0], &PANELS[1], last]
}

fn range(values: &[f64]) -> (f64, f64) {
    let finite = values.iter().copied().filter(|v| v.is_finite());
    let lo = finite.clone().fold(f64::INFINITY, f64::min);
    let hi = finite.fold(f64::NEG_INFINITY, f64::max);
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let lo = lo.min(0.0);
    let pad = ((hi - lo) * 0.05).max(1e-6);
    (lo, hi + pad)
}

fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    history: &[IterationStats],
    p: &Panel,
    passed: &'static str,
    theme: &Theme,
) -> DrawResult {
    let ys: Vec<f64> = history.iter().map(p.value).collect();
    // The goal, when there is one, stays in view with a little room above it.
    let goal = p.goal.map(|(level, _)| level * 1.05);
    let (lo, hi) = range(&[ys.as_slice(), goal.as_slice()].concat());
    let n = history.len().max(2) as f64;
    let frame = chart::Frame::new(6.0, 30.0, 44.0).titled(p.title, 13.0);
    let mut chart = chart::chart_on(area, frame, theme, 1.0..n, lo..hi)?;
    chart
        .configure_mesh()
        .light_line_style(theme.grid)
        .bold_line_style(theme.grid)
        .axis_style(theme.ink)
        .x_labels(4)
        .y_labels(4)
        .x_label_formatter(&|x| {
            // Iterations are whole numbers: a tick between two of them gets no label.
            if (x - x.round()).abs() < 1e-9 {
                format!("{x:.0}")
            } else {
                String::new()
            }
        })
        .label_style(theme.tick())
        .axis_desc_style(theme.tick())
        .x_desc("iteration")
        .y_desc(p.y_label)
        .draw()?;
    let pts = history
        .iter()
        .zip(&ys)
        .filter(|(_, y)| y.is_finite())
        .map(|(s, &y)| (s.iteration as f64, y));
    chart.draw_series(LineSeries::new(pts, p.colour.stroke_width(theme.px(2.0))))?;
    if let Some((level, label)) = p.goal {
        chart.draw_series(theme.dashed([(1.0, level), (n, level)], theme.ink, 1.0))?;
        chart.draw_series(std::iter::once(Text::new(
            format!("{label} {level:.2} m"),
            // A step in from the y axis, so the label does not touch it.
            (1.0 + 0.02 * (n - 1.0), level),
            theme.tick().pos(plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Left,
                plotters::style::text_anchor::VPos::Bottom,
            )),
        )))?;
    }
    if let Some(w) = history.iter().find(|s| s.walked) {
        let x = w.iteration as f64;
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(x, lo), (x, hi)],
            theme.ink.mix(0.55).stroke_width(theme.px(1.0)),
        )))?;
        chart.draw_series(std::iter::once(Text::new(
            passed,
            (x, hi),
            theme.tick().pos(plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Right,
                plotters::style::text_anchor::VPos::Top,
            )),
        )))?;
    }
    Ok(())
}

/// Draws the three curves of `history` on `course` side by side filling `area`.
pub fn draw_curves<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    history: &[IterationStats],
    course: Course,
    theme: &Theme,
) -> DrawResult {
    area.fill(&theme.paper)?;
    let cells = area.split_evenly((1, 3));
    for (cell, p) in cells.iter().zip(panels(course)) {
        panel(cell, history, p, course.words().mark, theme)?;
    }
    Ok(())
}

/// Draws a racer's mean return and evaluation measure on `course`, one above the other,
/// filling `area`.
pub fn draw_race_curves<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    history: &[IterationStats],
    course: Course,
    theme: &Theme,
) -> DrawResult {
    area.fill(&theme.paper)?;
    let cells = area.split_evenly((2, 1));
    let [ret, _, last] = panels(course);
    for (cell, p) in cells.iter().zip([ret, last]) {
        panel(cell, history, p, course.words().mark, theme)?;
    }
    Ok(())
}
