//! The λ study's figure: mean return and evaluation distance (mean ± s.e. over seeds) per λ,
//! and the iteration at which each seed first walked.

use crate::charts::frame as chart;
use crate::charts::theme::PALETTE;
use crate::charts::{DrawResult, Theme};
use crate::locomotion::study::{Plan, Run, distance_stats, return_stats, runs_of};
use crate::rl::experiment::CurveStats;
use crate::walker::walk_test::EVAL_EPISODES;
use plotters::coord::Shift;
use plotters::prelude::*;

fn colour(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    t: &Theme,
    title: &str,
    y_desc: &str,
    x_max: f64,
    series: &[(f64, Vec<f64>, CurveStats)],
) -> DrawResult {
    let (lo, hi) = series
        .iter()
        .flat_map(|(_, _, s)| {
            s.mean
                .iter()
                .zip(&s.stderr)
                .flat_map(|(m, e)| [m - e, m + e])
        })
        .filter(|v| v.is_finite())
        .fold((0.0f64, 1.0f64), |(a, b), v| (a.min(v), b.max(v)));
    let frame = chart::Frame::new(10.0, 34.0, 50.0).titled(title, 13.0);
    let mut chart = chart::chart_on(area, frame, t, 0f64..x_max, lo..hi * 1.05)?;
    let y_decimals = if hi - lo > 20.0 { 0 } else { 1 };
    t.mesh(&mut chart)
        .x_label_formatter(&|x| format!("{x:.0}"))
        .y_label_formatter(&|y| format!("{y:.*}", y_decimals))
        .x_desc("iteration")
        .y_desc(y_desc)
        .draw()?;
    for (i, (lambda, xs, s)) in series.iter().enumerate() {
        let c = colour(i);
        let mut band: Vec<(f64, f64)> = xs
            .iter()
            .zip(&s.mean)
            .zip(&s.stderr)
            .map(|((x, m), e)| (*x, m + e))
            .collect();
        band.extend(
            xs.iter()
                .zip(&s.mean)
                .zip(&s.stderr)
                .rev()
                .map(|((x, m), e)| (*x, m - e)),
        );
        chart.draw_series(std::iter::once(Polygon::new(band, c.mix(0.18).filled())))?;
        chart
            .draw_series(LineSeries::new(
                xs.iter().zip(&s.mean).map(|(x, m)| (*x, *m)),
                c.stroke_width(t.px(2.0)),
            ))?
            .label(format!("λ = {lambda}"))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], c.stroke_width(3)));
    }
    crate::charts::legend_box(&mut chart, SeriesLabelPosition::UpperLeft, t)?;
    Ok(())
}

/// The study's figure: mean return and evaluation distance (mean ± s.e. over seeds) per λ,
/// and each seed's iteration of first walking per λ.
pub fn draw<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    plan: &Plan,
    runs: &[Run],
    t: &Theme,
) -> DrawResult {
    area.fill(&WHITE)?;
    let words = plan.env.course().words();
    let (top, bottom) = area.split_vertically(area.dim_in_pixel().1 * 55 / 100);
    let (left, right) = top.split_horizontally(top.dim_in_pixel().0 / 2);
    let x_max = plan.iterations as f64;
    let ret: Vec<_> = plan
        .lambdas
        .iter()
        .map(|&l| {
            let s = return_stats(runs, l);
            let xs = (1..=s.mean.len()).map(|i| i as f64).collect();
            (l, xs, s)
        })
        .collect();
    panel(
        &left,
        t,
        "mean batch return",
        "return per episode",
        x_max,
        &ret,
    )?;
    let dist: Vec<_> = plan
        .lambdas
        .iter()
        .map(|&l| {
            let (its, s) = distance_stats(runs, l);
            (l, its.iter().map(|&i| i as f64).collect(), s)
        })
        .collect();
    panel(
        &right,
        t,
        &format!(
            "{} ({EVAL_EPISODES} × {} s)",
            words.measure,
            plan.env.time_limit()
        ),
        "metres",
        x_max,
        &dist,
    )?;

    // Time to walk: one dot per seed; runs that never walked sit on the "not within budget" line.
    let never = x_max * 1.08;
    let n = plan.lambdas.len();
    let title = format!(
        "iteration at which each seed first passed the {}",
        words.test
    );
    let frame = chart::Frame::new(10.0, 34.0, 80.0).titled(&title, 13.0);
    let mut chart = chart::chart_on(
        &bottom,
        frame,
        t,
        0f64..never * 1.04,
        -0.5f64..n as f64 - 0.5,
    )?;
    t.mesh(&mut chart)
        .y_labels(n)
        .y_label_formatter(&|y| {
            let i = y.round() as usize;
            plan.lambdas
                .get(i)
                .map_or(String::new(), |l| format!("λ = {l}"))
        })
        .x_label_formatter(&|x| {
            if *x > x_max {
                String::new()
            } else {
                format!("{x:.0}")
            }
        })
        .x_desc(format!(
            "iteration (right edge: did not {} within the budget)",
            words.verb
        ))
        .draw()?;
    chart.draw_series(std::iter::once(PathElement::new(
        vec![(never, -0.5), (never, n as f64 - 0.5)],
        t.ink.mix(0.4).stroke_width(t.px(1.0)),
    )))?;
    for (i, &l) in plan.lambdas.iter().enumerate() {
        let rs = runs_of(runs, l);
        let k = rs.len().max(1) as f64;
        for (j, r) in rs.iter().enumerate() {
            let y = i as f64 + (j as f64 - (k - 1.0) / 2.0) * 0.12;
            let x = r.walked_at.map_or(never, |w| w as f64);
            chart.draw_series(std::iter::once(Circle::new(
                (x, y),
                t.px(4.0),
                colour(i).filled(),
            )))?;
        }
    }
    Ok(())
}
