//! One frame of the walker drawn with plotters: ground with a mark every metre, a camera that
//! follows the torso, and each part as a filled polygon.

use super::body::{FEET, PartPose, TORSO};
use crate::charts::DrawResult;
use crate::charts::Theme;
use crate::charts::theme::{GRID, INK, PALETTE, PAPER};
use plotters::coord::Shift;
use plotters::prelude::*;

/// What one frame shows: the parts' poses plus the numbers printed in the corner.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Every part's pose, in [`super::body::PARTS`] order.
    pub parts: Vec<PartPose>,
    /// Whether each foot touches the ground (left, right).
    pub contacts: [bool; 2],
    /// Simulated time, s.
    pub time: f64,
}

impl Frame {
    /// The current frame of a walker environment.
    pub fn of(env: &super::WalkerEnv) -> Self {
        Frame {
            parts: env.part_poses(),
            contacts: env.body().foot_contacts(),
            time: env.time(),
        }
    }

    /// The torso's x, m (where the camera looks).
    pub fn torso_x(&self) -> f64 {
        self.parts.get(TORSO).map_or(0.0, |p| p.x)
    }
}

/// Metres of world shown from the bottom to the top of the frame.
const VIEW_HEIGHT: f64 = 2.4;
/// Height of the ground line above the frame's bottom edge, m.
const GROUND_MARGIN: f64 = 0.35;

/// Draws `frame` filling `area`, the camera centred on the torso.
pub fn draw_frame<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    frame: &Frame,
    theme: &Theme,
) -> DrawResult {
    let (w, h) = area.dim_in_pixel();
    let (w, h) = (w as f64, h as f64);
    let scale = h / VIEW_HEIGHT;
    let cx = frame.torso_x();
    let to_px = |x: f64, y: f64| -> (i32, i32) {
        (
            (w / 2.0 + (x - cx) * scale).round() as i32,
            (h - (y + GROUND_MARGIN) * scale).round() as i32,
        )
    };
    area.fill(&PAPER)?;
    let ground_y = to_px(0.0, 0.0).1;
    area.draw(&Rectangle::new(
        [(0, ground_y), (w as i32, h as i32)],
        GRID.filled(),
    ))?;
    area.draw(&PathElement::new(
        vec![(0, ground_y), (w as i32, ground_y)],
        INK.stroke_width(theme.px(1.5)),
    ))?;
    let half_span = w / 2.0 / scale;
    let first = (cx - half_span).floor() as i64;
    let last = (cx + half_span).ceil() as i64;
    for m in first..=last {
        let (x, _) = to_px(m as f64, 0.0);
        let tick = theme.ipx(8.0);
        area.draw(&PathElement::new(
            vec![(x, ground_y), (x, ground_y + tick)],
            INK.stroke_width(theme.px(1.0)),
        ))?;
        area.draw(&Text::new(
            format!("{m} m"),
            (x + theme.ipx(3.0), ground_y + tick),
            theme.tick(),
        ))?;
    }
    // Far leg first, then the torso, then the near leg, so the near leg is on top.
    let far: RGBColor = PALETTE[5];
    let near: RGBColor = PALETTE[0];
    let torso: RGBColor = RGBColor(90, 90, 90);
    let order: [(usize, RGBColor); 7] = [
        (4, far),
        (5, far),
        (6, far),
        (TORSO, torso),
        (1, near),
        (2, near),
        (3, near),
    ];
    for (i, colour) in order {
        let Some(part) = frame.parts.get(i) else {
            continue;
        };
        let pts: Vec<(i32, i32)> = part.corners().iter().map(|&(x, y)| to_px(x, y)).collect();
        area.draw(&Polygon::new(pts.clone(), colour.filled()))?;
        let mut outline = pts;
        outline.push(outline[0]);
        area.draw(&PathElement::new(outline, INK.stroke_width(theme.px(1.0))))?;
    }
    for (k, &foot) in FEET.iter().enumerate() {
        if let (true, Some(p)) = (frame.contacts[k], frame.parts.get(foot)) {
            let (x, y) = to_px(p.x, 0.0);
            area.draw(&Circle::new((x, y), theme.px(3.0), PALETTE[1].filled()))?;
        }
    }
    area.draw(&Text::new(
        format!("t = {:.1} s    distance = {:.2} m", frame.time, cx),
        (theme.ipx(10.0), theme.ipx(10.0)),
        theme.font(15.0).color(&INK),
    ))?;
    Ok(())
}
