//! One frame of the walker drawn with plotters: ground with a mark every metre, a camera that
//! follows the torso, and the ragdoll drawn as a figure (head, trunk, arms, shaded limbs,
//! joints), optionally with a faint ghost of another policy beside it.
//!
//! The physics torso is one box (trunk, head and arms lumped, see [`crate::walker::body`]); the figure
//! draws that box as a trunk with a neck, a head and two arms hanging from the shoulders. The
//! arms are decoration: they swing opposite to the thighs, as people's do, and are not simulated.
//!
//! A played episode leaves footprints: a mark on the ground at every touchdown, blue for the
//! left foot and orange for the right (the Okabe–Ito pair, told apart in every common form of
//! colour blindness, and named in a legend), so the reader sees whether the feet take turns.
//!
//! The quadruped ([`crate::quadruped`]) is drawn from its boxes: the torso as a bar with a
//! small head at its front end (to show which way it faces), each leg as a thigh and a shin,
//! the far legs paler, with a camera that frames its smaller height ([`QUADRUPED_VIEW_HEIGHT`]).

use crate::charts::DrawResult;
use crate::charts::Theme;
use crate::charts::theme::INK;
use crate::getup::body::HUMANOID_PARTS;
use crate::getup::env::Standing;
use crate::locomotion::CourseEnv;
use crate::locomotion::player::{Footprint, Player};
use crate::quadruped::QuadrupedEnv;
use crate::quadruped::body as quad;
use crate::walker::body::{FEET, JOINTS, PARTS, PartPose, TORSO};
use plotters::coord::Shift;
use plotters::prelude::*;

/// What one frame shows: the parts' poses plus the numbers printed in the corner.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Every part's pose, in the body's part order ([`crate::walker::body::PARTS`] for the
    /// biped, [`crate::quadruped::body::PARTS`] for the quadruped).
    pub parts: Vec<PartPose>,
    /// Every joint's angle, rad, in the body's joint order.
    pub joint_angles: Vec<f64>,
    /// Where each foot touching the ground touches it: x, m.
    pub contacts: Vec<f64>,
    /// Metres of world shown from the bottom to the top of the frame (the body's framing).
    pub view_height: f64,
    /// Simulated time, s.
    pub time: f64,
    /// Where the camera looks, m (the torso's x unless a smoothed camera is given).
    pub camera_x: f64,
    /// The episode's last touchdowns, oldest first, with their legend; `None` (a bare
    /// environment) draws neither.
    pub footprints: Option<Vec<Footprint>>,
    /// On the getting-up course, the head against the standing line (drawn as a dashed line,
    /// green while the head is above it, with how long it has stayed there).
    pub standing: Option<Standing>,
}

impl Frame {
    /// The current frame of a walker environment, the camera on its torso.
    pub fn of(env: &crate::walker::WalkerEnv) -> Self {
        Frame::of_ragdoll(env.body(), env.time())
    }

    /// The current frame of the biped `body` at simulated time `time` (s), the camera on its
    /// torso.
    pub fn of_ragdoll(body: &crate::walker::body::Ragdoll, time: f64) -> Self {
        Frame::of_two_feet(
            body.poses(),
            body.joint_angles().to_vec(),
            body.foot_contacts(),
            time,
        )
    }

    /// A frame of a two-footed body: its parts' `poses` (feet at [`FEET`]), its joint `angles`,
    /// which feet are `down`, at simulated time `time` (s), the camera on its torso.
    fn of_two_feet(parts: Vec<PartPose>, angles: Vec<f64>, down: [bool; 2], time: f64) -> Self {
        let camera_x = parts.get(TORSO).map_or(0.0, |p| p.x);
        let contacts = FEET
            .iter()
            .zip(down)
            .filter(|(_, d)| *d)
            .filter_map(|(&f, _)| parts.get(f).map(|p| p.x))
            .collect();
        Frame {
            joint_angles: angles,
            parts,
            contacts,
            view_height: VIEW_HEIGHT,
            time,
            camera_x,
            footprints: None,
            standing: None,
        }
    }

    /// The current frame of the getting-up humanoid, its head against the standing line.
    pub fn of_getup(env: &crate::getup::GetUpEnv) -> Self {
        let body = env.body();
        Frame {
            standing: Some(Standing {
                head_m: env.head_height(),
                line_m: env.config().stand_height(),
                // A bare environment does not know how long the head has been up.
                up_s: f64::NAN,
                hold_s: crate::getup::env::HOLD_S,
            }),
            ..Frame::of_two_feet(
                body.poses(),
                body.joint_angles(),
                env.foot_contacts(),
                env.time(),
            )
        }
    }

    /// The current frame of the quadruped, the camera on its torso.
    pub fn of_quadruped(env: &QuadrupedEnv) -> Self {
        let parts = env.part_poses();
        let camera_x = parts.first().map_or(0.0, |p| p.x);
        let down = env.body().foot_contacts();
        let contacts = quad::SHINS
            .iter()
            .zip(down)
            .filter(|(_, d)| *d)
            .filter_map(|(&s, _)| parts.get(s).map(|p| local(p, (0.0, -p.height / 2.0)).0))
            .collect();
        Frame {
            joint_angles: env.body().joint_angles().to_vec(),
            parts,
            contacts,
            view_height: QUADRUPED_VIEW_HEIGHT,
            time: env.time(),
            camera_x,
            footprints: None,
            standing: None,
        }
    }

    /// The current frame of either body.
    pub fn of_course(env: &CourseEnv) -> Self {
        match env {
            CourseEnv::Biped(e) => Frame::of(e),
            CourseEnv::Quadruped(e) => Frame::of_quadruped(e),
            CourseEnv::GetUp(e) => Frame::of_getup(e),
        }
    }

    /// The current frame of a player: its smoothed camera and, for the biped, its episode's
    /// footprints.
    pub fn of_player(player: &Player) -> Self {
        Frame {
            camera_x: player.camera(),
            footprints: player
                .biped()
                .map(|_| player.footprints().copied().collect()),
            standing: player.head_up(),
            ..Frame::of_course(player.env())
        }
    }

    /// The torso's x, m.
    pub fn torso_x(&self) -> f64 {
        self.parts.get(TORSO).map_or(0.0, |p| p.x)
    }
}

/// Metres of world shown from the bottom to the top of the frame, for the biped.
pub const VIEW_HEIGHT: f64 = 2.4;
/// The same for the quadruped (0.7 m tall where the biped is 1.8 m).
pub const QUADRUPED_VIEW_HEIGHT: f64 = 1.5;
/// Height of the ground line above the frame's bottom edge, m.
const GROUND_MARGIN: f64 = 0.35;

/// The mapping from world metres to the pixels of a `width × height` frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View {
    /// Pixel column of the camera's x.
    pub centre_px: f64,
    /// Pixel row of the ground (y = 0).
    pub ground_px: f64,
    /// Pixels per metre.
    pub scale: f64,
    /// World x at the frame's centre, m.
    pub camera_x: f64,
}

impl View {
    /// The view of a `width × height` pixel frame looking at world x = `camera_x`, showing
    /// `view_height` m from bottom to top.
    pub fn new(width: f64, height: f64, camera_x: f64, view_height: f64) -> Self {
        let scale = height / view_height;
        View {
            centre_px: width / 2.0,
            ground_px: height - GROUND_MARGIN * scale,
            scale,
            camera_x: if camera_x.is_finite() { camera_x } else { 0.0 },
        }
    }

    /// The pixel of world point (x, y), m.
    pub fn px(&self, x: f64, y: f64) -> (i32, i32) {
        (
            (self.centre_px + (x - self.camera_x) * self.scale).round() as i32,
            (self.ground_px - y * self.scale).round() as i32,
        )
    }
}

/// Colours of one figure: the far side, the near side and the trunk, each as (fill, shade).
struct Palette {
    far: (RGBColor, RGBColor),
    near: (RGBColor, RGBColor),
    trunk: (RGBColor, RGBColor),
    skin: RGBColor,
    alpha: f64,
}

const SOLID: Palette = Palette {
    far: (RGBColor(120, 160, 196), RGBColor(78, 112, 146)),
    near: (RGBColor(40, 110, 170), RGBColor(22, 72, 118)),
    trunk: (RGBColor(214, 100, 46), RGBColor(150, 62, 24)),
    skin: RGBColor(236, 196, 160),
    alpha: 1.0,
};

const GHOST: Palette = Palette {
    far: (RGBColor(150, 150, 150), RGBColor(150, 150, 150)),
    near: (RGBColor(120, 120, 120), RGBColor(120, 120, 120)),
    trunk: (RGBColor(130, 130, 130), RGBColor(130, 130, 130)),
    skin: RGBColor(160, 160, 160),
    alpha: 0.22,
};

/// A point `v` (in a part's local frame, m) in world metres.
fn local(p: &PartPose, v: (f64, f64)) -> (f64, f64) {
    let (s, c) = (libm::sin(p.angle), libm::cos(p.angle));
    (p.x + c * v.0 - s * v.1, p.y + s * v.0 + c * v.1)
}

/// Draws a limb from `a` to `b` (world m) as a rounded bar `width` m thick, shaded: a darker
/// rim, a lighter body and a highlight along its upper edge.
fn limb<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    view: &View,
    a: (f64, f64),
    b: (f64, f64),
    width: f64,
    colours: (RGBColor, RGBColor),
    alpha: f64,
) -> DrawResult {
    let (pa, pb) = (view.px(a.0, a.1), view.px(b.0, b.1));
    let w = (width * view.scale).max(2.0);
    let rim = ShapeStyle::from(&colours.1.mix(alpha)).stroke_width(w.round() as u32);
    area.draw(&PathElement::new(vec![pa, pb], rim))?;
    for p in [pa, pb] {
        area.draw(&Circle::new(
            p,
            (w / 2.0) as i32,
            colours.1.mix(alpha).filled(),
        ))?;
    }
    let body = ShapeStyle::from(&colours.0.mix(alpha)).stroke_width((w * 0.62).round() as u32);
    area.draw(&PathElement::new(vec![pa, pb], body))?;
    if alpha >= 1.0 {
        let off = (w * 0.16).round() as i32;
        let hl = ShapeStyle::from(&WHITE.mix(0.35)).stroke_width((w * 0.14).max(1.0) as u32);
        area.draw(&PathElement::new(
            vec![(pa.0 - off, pa.1 - off), (pb.0 - off, pb.1 - off)],
            hl,
        ))?;
    }
    Ok(())
}

/// Palette index of each foot's footprints (left, right): blue and orange.
const FOOT_COLOUR: [usize; 2] = [0, 4];
/// A footprint's length along the ground, m (about the foot's sole).
const PRINT_M: f64 = 0.18;

/// Draws `prints` lying on the ground line, older ones fainter, those out of view skipped.
fn footprints<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    view: &View,
    prints: &[Footprint],
    theme: &Theme,
    width: f64,
) -> DrawResult {
    let ground_y = view.ground_px.round() as i32;
    let half_h = theme.ipx(3.0);
    let n = prints.len();
    for (i, p) in prints.iter().enumerate() {
        let (a, _) = view.px(p.x - PRINT_M / 2.0, 0.0);
        let (b, _) = view.px(p.x + PRINT_M / 2.0, 0.0);
        if b < 0 || f64::from(a) > width || !p.x.is_finite() {
            continue;
        }
        // The newest prints are solid; the oldest fade to a third.
        let alpha = 1.0 - 0.65 * (n - 1 - i) as f64 / n.max(2) as f64;
        let colour = theme.colour(FOOT_COLOUR[p.foot.min(1)]).mix(alpha);
        area.draw(&Rectangle::new(
            [(a, ground_y - half_h), (b.max(a + 2), ground_y + half_h)],
            colour.filled(),
        ))?;
    }
    Ok(())
}

/// The footprints' legend at (`x`, `y`) px: a swatch and a name per foot.
fn footprint_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    theme: &Theme,
    (mut x, y): (i32, i32),
) -> DrawResult {
    let font = theme.font(12.0).color(&theme.ink);
    // Widths from a per-character estimate, not the backend's text measurement: in the browser
    // that is a canvas measureText per call, and this legend is drawn every frame.
    let width = |text: &str| theme.ipx(6.6 * text.chars().count() as f64);
    let label = "footprints:";
    area.draw(&Text::new(label, (x, y), font.clone()))?;
    x += width(label) + theme.ipx(8.0);
    for (k, name) in [(0, "left foot"), (1, "right foot")] {
        let sw = theme.ipx(14.0);
        area.draw(&Rectangle::new(
            [(x, y + theme.ipx(4.0)), (x + sw, y + theme.ipx(10.0))],
            theme.colour(FOOT_COLOUR[k]).filled(),
        ))?;
        x += sw + theme.ipx(5.0);
        area.draw(&Text::new(name, (x, y), font.clone()))?;
        x += width(name) + theme.ipx(12.0);
    }
    Ok(())
}

/// Draws the standing line across the frame: dashed grey while the head is below it, solid
/// green (the palette's) while it is above, labelled with how long the head has stayed up.
fn standing_line<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    view: &View,
    st: &Standing,
    theme: &Theme,
    width: f64,
) -> DrawResult {
    let (_, y) = view.px(0.0, st.line_m);
    let up = st.head_m >= st.line_m;
    let colour = if up {
        theme.colour(2).mix(1.0)
    } else {
        theme.ink.mix(0.45)
    };
    let style = colour.stroke_width(theme.px(if up { 2.0 } else { 1.0 }));
    let dash = theme.ipx(8.0).max(2);
    let mut x = 0;
    while f64::from(x) < width {
        let end = if up { width as i32 } else { x + dash };
        area.draw(&PathElement::new(vec![(x, y), (end, y)], style))?;
        x = end + dash;
    }
    let label = if !up {
        format!("standing line: head above {:.2} m", st.line_m)
    } else if st.up_s.is_nan() {
        "head above the standing line".to_string()
    } else if st.up_s >= st.hold_s {
        format!("standing: head up for {:.1} s", st.up_s)
    } else {
        format!(
            "head up for {:.1} s (counts at {:.0} s)",
            st.up_s, st.hold_s
        )
    };
    area.draw(&Text::new(
        label,
        (width as i32 - theme.ipx(260.0), y - theme.ipx(16.0)),
        theme.font(12.0).color(&theme.ink),
    ))?;
    Ok(())
}

/// The hinge point of joint `j` in world metres.
fn joint_point(parts: &[PartPose], j: usize) -> (f64, f64) {
    let s = &JOINTS[j];
    local(&parts[s.parent], (s.anchor_parent[0], s.anchor_parent[1]))
}

/// Draws one figure.
fn figure<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    view: &View,
    frame: &Frame,
    pal: &Palette,
) -> DrawResult {
    let parts = &frame.parts;
    if parts.len() == quad::PARTS.len() {
        return quadruped(area, view, parts, pal);
    }
    let simulated_arms = parts.len() == HUMANOID_PARTS.len();
    if parts.len() != PARTS.len() && !simulated_arms {
        return Ok(());
    }
    let torso = &parts[TORSO];
    let half = PARTS[TORSO].height / 2.0;
    let hip = local(torso, (0.0, -half));
    let shoulder = local(torso, (0.0, half - 0.30));
    let neck = local(torso, (0.0, half - 0.20));
    let head = local(torso, (0.02, half - 0.09));
    // One leg: hip → knee → ankle, then the foot from heel to toe.
    let leg = |first: usize, pal_side: (RGBColor, RGBColor)| -> DrawResult {
        let ji = (first - 1) / 3 * 3; // JOINTS index of this leg's hip
        let knee = joint_point(parts, ji + 1);
        let ankle = joint_point(parts, ji + 2);
        limb(area, view, hip, knee, 0.13, pal_side, pal.alpha)?;
        limb(area, view, knee, ankle, 0.10, pal_side, pal.alpha)?;
        let foot = &parts[first + 2];
        let fw = PARTS[first + 2].width / 2.0;
        let heel = local(foot, (-fw + 0.03, 0.0));
        let toe = local(foot, (fw - 0.02, 0.0));
        limb(area, view, heel, toe, 0.06, pal_side, pal.alpha)?;
        for p in [knee, ankle] {
            let q = view.px(p.0, p.1);
            let r = (0.03 * view.scale).max(2.0) as i32;
            area.draw(&Circle::new(q, r, pal_side.1.mix(pal.alpha).filled()))?;
        }
        Ok(())
    };
    // An arm hangs from the shoulder and swings opposite to the thigh on its side; the
    // getting-up body's arms are simulated and drawn where they are.
    let arm = |hip_joint: usize, side: (RGBColor, RGBColor)| -> DrawResult {
        let (shoulder, elbow, hand) = if simulated_arms {
            let upper = if hip_joint == 0 { 7 } else { 9 };
            let (u, f) = (&parts[upper], &parts[upper + 1]);
            (
                local(u, (0.0, u.height / 2.0)),
                local(u, (0.0, -u.height / 2.0)),
                local(f, (0.0, -f.height / 2.0 + 0.04)),
            )
        } else {
            let swing = -0.6 * frame.joint_angles[hip_joint];
            let down = torso.angle + swing;
            let dir = |a: f64, len: f64, from: (f64, f64)| {
                (from.0 + len * libm::sin(a), from.1 - len * libm::cos(a))
            };
            let elbow = dir(down, 0.28, shoulder);
            (
                shoulder,
                elbow,
                dir(down - 0.35 * swing.abs() - 0.15, 0.26, elbow),
            )
        };
        limb(area, view, shoulder, elbow, 0.085, side, pal.alpha)?;
        limb(area, view, elbow, hand, 0.07, side, pal.alpha)?;
        let q = view.px(hand.0, hand.1);
        area.draw(&Circle::new(
            q,
            (0.045 * view.scale) as i32,
            pal.skin.mix(pal.alpha).filled(),
        ))?;
        Ok(())
    };
    // Far arm and leg, trunk and head, near leg and arm: the near side is drawn on top.
    arm(3, pal.far)?;
    leg(4, pal.far)?;
    limb(area, view, hip, shoulder, 0.30, pal.trunk, pal.alpha)?;
    limb(
        area,
        view,
        shoulder,
        neck,
        0.09,
        (pal.skin, pal.trunk.1),
        pal.alpha,
    )?;
    let eye = local(torso, (0.07, half - 0.07));
    draw_head(area, view, pal, head, 0.115, (0.86, pal.skin), eye)?;
    leg(1, pal.near)?;
    let hp = view.px(hip.0, hip.1);
    area.draw(&Circle::new(
        hp,
        (0.035 * view.scale).max(2.0) as i32,
        pal.near.1.mix(pal.alpha).filled(),
    ))?;
    arm(0, pal.near)?;
    Ok(())
}

/// Draws a head of `radius` m at `centre` (world m): a rim of the trunk's shade, a face of
/// `face.1` covering `face.0` of the radius and, on a solid figure, an eye at `eye` that shows
/// which way the figure faces.
fn draw_head<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    view: &View,
    pal: &Palette,
    centre: (f64, f64),
    radius: f64,
    face: (f64, RGBColor),
    eye: (f64, f64),
) -> DrawResult {
    let hc = view.px(centre.0, centre.1);
    let hr = (radius * view.scale) as i32;
    area.draw(&Circle::new(hc, hr, pal.trunk.1.mix(pal.alpha).filled()))?;
    area.draw(&Circle::new(
        hc,
        (hr as f64 * face.0) as i32,
        face.1.mix(pal.alpha).filled(),
    ))?;
    if pal.alpha >= 1.0 {
        let e = view.px(eye.0, eye.1);
        area.draw(&Circle::new(
            e,
            (0.012 * view.scale).max(1.5) as i32,
            INK.filled(),
        ))?;
    }
    Ok(())
}

/// The hinge point of the quadruped's joint `j` in world metres.
fn quad_joint(parts: &[PartPose], j: usize) -> (f64, f64) {
    let s = &quad::JOINTS[j];
    local(&parts[s.parent], (s.anchor_parent[0], s.anchor_parent[1]))
}

/// Draws the quadruped: far legs (the right pair), torso and head, near legs (the left pair).
fn quadruped<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    view: &View,
    parts: &[PartPose],
    pal: &Palette,
) -> DrawResult {
    // Leg k's hip is joint 2k; its thigh is part 2k + 1 and its shin part 2k + 2.
    let leg = |k: usize, side: (RGBColor, RGBColor)| -> DrawResult {
        let hip = quad_joint(parts, 2 * k);
        let knee = quad_joint(parts, 2 * k + 1);
        let shin = &parts[2 * k + 2];
        let foot = local(shin, (0.0, -shin.height / 2.0 + 0.03));
        limb(
            area,
            view,
            hip,
            knee,
            quad::PARTS[2 * k + 1].width,
            side,
            pal.alpha,
        )?;
        limb(
            area,
            view,
            knee,
            foot,
            quad::PARTS[2 * k + 2].width,
            side,
            pal.alpha,
        )?;
        let r = (0.025 * view.scale).max(2.0) as i32;
        let q = view.px(knee.0, knee.1);
        area.draw(&Circle::new(q, r, side.1.mix(pal.alpha).filled()))?;
        Ok(())
    };
    // Legs: 0 front left, 1 front right, 2 hind left, 3 hind right.
    leg(1, pal.far)?;
    leg(3, pal.far)?;
    let torso = &parts[quad::TORSO];
    let (hw, hh) = (torso.width / 2.0, torso.height / 2.0);
    let back = local(torso, (-hw + hh, 0.0));
    let front = local(torso, (hw - hh, 0.0));
    limb(area, view, back, front, torso.height, pal.trunk, pal.alpha)?;
    let head = local(torso, (hw + 0.04, hh * 0.9));
    let eye = local(torso, (hw + 0.07, hh * 1.1));
    draw_head(area, view, pal, head, 0.09, (0.84, pal.trunk.0), eye)?;
    leg(0, pal.near)?;
    leg(2, pal.near)?;
    Ok(())
}

/// Draws `frame` filling `area` with the camera at `frame.camera_x`, and `ghost` (another
/// policy's walker) faintly behind it.
pub fn draw_frame<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    frame: &Frame,
    ghost: Option<&Frame>,
    theme: &Theme,
) -> DrawResult {
    let (w, h) = area.dim_in_pixel();
    let (w, h) = (w as f64, h as f64);
    let view = View::new(w, h, frame.camera_x, frame.view_height);
    area.fill(&theme.paper)?;
    let ground_y = view.ground_px.round() as i32;
    area.draw(&Rectangle::new(
        [(0, ground_y), (w as i32, h as i32)],
        theme.grid.filled(),
    ))?;
    area.draw(&PathElement::new(
        vec![(0, ground_y), (w as i32, ground_y)],
        theme.ink.stroke_width(theme.px(1.5)),
    ))?;
    let half_span = w / 2.0 / view.scale;
    let first = (view.camera_x - half_span).floor() as i64;
    let last = (view.camera_x + half_span).ceil() as i64;
    for m in first..=last {
        let (x, _) = view.px(m as f64, 0.0);
        let tick = theme.ipx(8.0);
        area.draw(&PathElement::new(
            vec![(x, ground_y), (x, ground_y + tick)],
            theme.ink.stroke_width(theme.px(1.0)),
        ))?;
        // A label that would start left of the frame is skipped (plotters would pull it in
        // and overlap its neighbour).
        if x >= 0 {
            area.draw(&Text::new(
                format!("{m} m"),
                (x + theme.ipx(3.0), ground_y + tick),
                theme.tick(),
            ))?;
        }
    }
    if let Some(prints) = &frame.footprints {
        footprints(area, &view, prints, theme, w)?;
    }
    if let Some(st) = &frame.standing {
        standing_line(area, &view, st, theme, w)?;
    }
    if let Some(g) = ghost {
        figure(area, &view, g, &GHOST)?;
    }
    figure(area, &view, frame, &SOLID)?;
    for &x in &frame.contacts {
        let (x, y) = view.px(x, 0.0);
        area.draw(&Circle::new(
            (x, y),
            theme.px(3.0),
            theme.colour(1).filled(),
        ))?;
    }
    let readout = match &frame.standing {
        Some(st) => format!("t = {:.1} s    head = {:.2} m", frame.time, st.head_m),
        None => format!(
            "t = {:.1} s    distance = {:.2} m",
            frame.time,
            frame.torso_x()
        ),
    };
    area.draw(&Text::new(
        readout,
        (theme.ipx(10.0), theme.ipx(10.0)),
        theme.font(15.0).color(&theme.ink),
    ))?;
    let mut line = theme.ipx(30.0);
    if frame.footprints.is_some() {
        footprint_legend(area, theme, (theme.ipx(10.0), line))?;
        line += theme.ipx(18.0);
    }
    if ghost.is_some() {
        area.draw(&Text::new(
            "grey: an older policy",
            (theme.ipx(10.0), line),
            theme.font(12.0).color(&RGBColor(120, 120, 120)),
        ))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::walker::{WalkerConfig, WalkerEnv};

    /// The SVG of `frame` at 600 × 300 px.
    fn svg(frame: &Frame) -> String {
        let mut out = String::new();
        {
            let area = SVGBackend::with_string(&mut out, (600, 300)).into_drawing_area();
            draw_frame(&area, frame, None, &Theme::default()).unwrap();
            area.present().unwrap();
        }
        out
    }

    /// Filled rectangles of `colour` in an SVG, as their (x, width) in px.
    fn rects(svg: &str, colour: RGBColor) -> Vec<(f64, f64)> {
        let fill = format!("fill=\"#{:02X}{:02X}{:02X}\"", colour.0, colour.1, colour.2);
        let attr = |tag: &str, name: &str| -> f64 {
            let at = tag.find(&format!(" {name}=\"")).unwrap() + name.len() + 3;
            tag[at..].split('"').next().unwrap().parse().unwrap()
        };
        svg.split("<rect")
            .skip(1)
            .map(|t| &t[..t.find("/>").unwrap()])
            .filter(|t| t.contains(&fill) && !t.contains("opacity=\"0\""))
            .map(|t| (attr(t, "x"), attr(t, "width")))
            .collect()
    }

    #[test]
    fn footprints_are_drawn_per_foot_where_the_feet_landed_with_a_legend() {
        let env = WalkerEnv::new(WalkerConfig::default());
        let mut frame = Frame::of(&env);
        let (blue, orange) = (PALETTE_OF[0], PALETTE_OF[1]);
        // A bare environment: no prints and no legend.
        let bare = svg(&frame);
        assert!(rects(&bare, blue).is_empty() && rects(&bare, orange).is_empty());
        assert!(!bare.contains("footprints:"));
        let print = |foot, x| Footprint { foot, x, time: 0.0 };
        // Left at 0.5 m, right at 1 m, and a left print far behind, out of view.
        frame.footprints = Some(vec![print(0, -9.0), print(0, 0.5), print(1, 1.0)]);
        let drawn = svg(&frame);
        assert!(drawn.contains("footprints:") && drawn.contains("left foot"));
        let view = View::new(600.0, 300.0, frame.camera_x, frame.view_height);
        let centre = |x: f64| view.px(x, 0.0).0 as f64;
        // Each colour: one legend swatch, plus its prints in view, centred where they landed.
        let (l, r) = (rects(&drawn, blue), rects(&drawn, orange));
        assert_eq!((l.len(), r.len()), (2, 2), "{l:?} {r:?}");
        let centred = |v: &[(f64, f64)], x: f64| {
            v.iter()
                .any(|&(a, w)| (a + w / 2.0 - centre(x)).abs() <= 1.0)
        };
        assert!(centred(&l, 0.5) && centred(&r, 1.0), "{l:?} {r:?}");
        assert!(!centred(&l, 1.0) && !centred(&r, 0.5));
    }

    #[test]
    fn the_quadruped_is_drawn_from_its_parts_framed_for_its_height() {
        use crate::envs::Env;
        use crate::quadruped::{QuadrupedConfig, QuadrupedEnv};
        let mut env = QuadrupedEnv::new(QuadrupedConfig::default());
        for _ in 0..5 {
            env.step(&[0.0; 8]);
        }
        let frame = Frame::of_quadruped(&env);
        assert_eq!(frame.parts.len(), 9);
        assert_eq!(frame.contacts.len(), 4, "standing on four feet");
        assert_eq!(frame.view_height, QUADRUPED_VIEW_HEIGHT);
        let drawn = svg(&frame);
        let empty = svg(&Frame {
            parts: Vec::new(),
            contacts: Vec::new(),
            ..frame.clone()
        });
        // Eight leg segments and the torso, each a rim and a body stroke (plus highlights).
        let strokes = |s: &str| s.matches("<polyline").count();
        assert!(
            strokes(&drawn) >= strokes(&empty) + 18,
            "{} strokes, {} without the body",
            strokes(&drawn),
            strokes(&empty)
        );
        // Every foot on the ground gets its contact marker, under the shin's lower end.
        let view = View::new(600.0, 300.0, frame.camera_x, frame.view_height);
        for &x in &frame.contacts {
            let (px, _) = view.px(x, 0.0);
            assert!(
                drawn.contains(&format!("cx=\"{px}\"")),
                "no marker at {px} px"
            );
        }
    }

    /// The two feet's colours in the default theme.
    const PALETTE_OF: [RGBColor; 2] = [
        crate::charts::theme::PALETTE[FOOT_COLOUR[0]],
        crate::charts::theme::PALETTE[FOOT_COLOUR[1]],
    ];
}
