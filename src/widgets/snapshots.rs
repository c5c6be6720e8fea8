//! Fingerprints of every widget's SVG at its defaults and after a few settings (and the trust
//! ball after a press and a drag), recorded from the code before a refactor so that a change
//! of shape that is meant to leave every picture alone can prove it did.
//!
//! When a change is meant to alter a picture, run
//! `cargo test --lib widgets::snapshots -- --nocapture`, check the new SVGs by eye, and paste
//! the printed table over [`RECORDED`].

use super::{CATALOG, with_widget};
use crate::charts::Theme;
use crate::render::{ExportableWidget, svg_of};
use crate::widget::Pointer;
use plotters::prelude::BitMapBackend;

/// A widget as the page holds it: for a screen, and to SVG on demand.
type W = Box<ExportableWidget<BitMapBackend<'static>>>;

fn create(name: &str) -> Option<W> {
    with_widget!(name, X => Box::new(X::default()) as W)
}

/// FNV-1a, 64 bits: a hash whose value no library version can change.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(*b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// The widget's SVG `width` pixels wide at its aspect ratio, with `theme`.
fn svg(w: &W, width: u32, theme: &Theme) -> String {
    let height = (f64::from(width) * w.aspect()).round() as u32;
    svg_of(w.as_ref(), width, height, theme).expect("draws")
}

/// A few settings away from the defaults: the first two parameters at a third and two
/// thirds of their range (lambda-learning's run count and length kept small).
fn moved(w: &mut W) {
    let specs = w.params();
    for (spec, at) in specs.iter().zip([0.37, 0.71]) {
        w.set(spec.key, spec.clamp(spec.min + at * (spec.max - spec.min)));
    }
    if let Some(seed) = specs.iter().find(|s| s.key == "seed") {
        w.set(seed.key, seed.clamp(seed.default + 3.0));
    }
    // Work a change leaves for the page's pump (γ vs λ's episodes) runs to its end, as it does
    // on the page a few frames later: the picture is the settled state.
    while w.pending() && w.tick() {}
}

/// Every state fingerprinted, as (widget, state, its SVG).
fn states() -> Vec<(&'static str, &'static str, String)> {
    let light = Theme::default();
    let dark = Theme::new(2.0).dark();
    let mut out = Vec::new();
    for e in CATALOG {
        let mut w: W = create(e.name).expect("in the catalogue");
        out.push((e.name, "defaults", svg(&w, 600, &light)));
        out.push((e.name, "defaults, dark 2x", svg(&w, 900, &dark)));
        moved(&mut w);
        out.push((e.name, "moved", svg(&w, 600, &light)));
    }
    let mut ball: W = create("trust-ball").expect("in the catalogue");
    // Drawn at 600 px first, as the page does: until the layout was a function of the size, a
    // press read where the last drawing put the planes; now it reads the size it is given.
    let _ = svg(&ball, 600, &light);
    let size = (600, (600.0 * ball.aspect()).round() as u32);
    ball.point(Pointer::Press, 170.0, 200.0, size, &light);
    ball.point(Pointer::Drag, 220.0, 160.0, size, &light);
    out.push(("trust-ball", "pressed, dragged", svg(&ball, 600, &light)));
    out
}

/// (widget, state, FNV-1a of its SVG), recorded from the code before the parameter tables,
/// the chart helper and the trust ball's layout function.
const RECORDED: &[(&str, &str, u64)] = &[
    ("lambda-bars", "defaults", 0x07a3d664ea0023a5),
    ("lambda-bars", "defaults, dark 2x", 0x04c5932b1c4bbd45),
    ("lambda-bars", "moved", 0xa25802dbc25533e6),
    ("chain", "defaults", 0x8461ee8fb44ad11d),
    ("chain", "defaults, dark 2x", 0x9e37a546708ae199),
    ("chain", "moved", 0x9013247b69d75cad),
    ("weighted-average", "defaults", 0x2cd7ba76381dfce8),
    ("weighted-average", "defaults, dark 2x", 0x58b73aa83a6c6df4),
    ("weighted-average", "moved", 0x1e3a60eef70c64f9),
    ("psi-choices", "defaults", 0x5b39766100ac5037),
    ("psi-choices", "defaults, dark 2x", 0x3ba072e24200d2d7),
    ("psi-choices", "moved", 0x747f5e2d55160a63),
    ("td-vs-mc", "defaults", 0x24172b3636769444),
    ("td-vs-mc", "defaults, dark 2x", 0x6209fdc18ae7260e),
    ("td-vs-mc", "moved", 0x9eecdd5b4f9af3b3),
    ("k-step", "defaults", 0x4d55258b658f7dd8),
    ("k-step", "defaults, dark 2x", 0x633a8e5f2a1ac6c7),
    ("k-step", "moved", 0x78556bdf4b0bf76a),
    ("k-triangle", "defaults", 0x0bcc99ff3f4168b4),
    ("k-triangle", "defaults, dark 2x", 0x776377e9ea95c218),
    ("k-triangle", "moved", 0x8249a9d3fa9f6c12),
    ("lambda-sweep", "defaults", 0x3798f4c5c41ef49e),
    ("lambda-sweep", "defaults, dark 2x", 0xa3081a7e44cde989),
    ("lambda-sweep", "moved", 0x923355a90a7a2b71),
    ("gamma-vs-lambda", "defaults", 0x75fae29e01ac3eb3),
    ("gamma-vs-lambda", "defaults, dark 2x", 0x31605a8cb1681721),
    ("gamma-vs-lambda", "moved", 0x9a6efc73f7298281),
    ("value-trust-region", "defaults", 0xf7707f89616becb7),
    (
        "value-trust-region",
        "defaults, dark 2x",
        0x54fd02885c50715d,
    ),
    ("value-trust-region", "moved", 0xfb668f414e849443),
    ("trust-ball", "defaults", 0x21798263ff0c9267),
    ("trust-ball", "defaults, dark 2x", 0x4593a58bac427a72),
    ("trust-ball", "moved", 0x31ba257d8ec8deb8),
    ("lambda-learning", "defaults", 0xbb939d9cdca52681),
    ("lambda-learning", "defaults, dark 2x", 0x6063d5cf16cc610a),
    ("lambda-learning", "moved", 0x959e1b813112867c),
    ("trust-ball", "pressed, dragged", 0xd5b7e39126b146d7),
];

#[test]
fn every_widget_draws_as_it_did() {
    let now: Vec<(&str, &str, u64)> = states()
        .into_iter()
        .map(|(name, state, svg)| (name, state, fnv1a(svg.as_bytes())))
        .collect();
    for (name, state, hash) in &now {
        println!("    (\"{name}\", \"{state}\", 0x{hash:016x}),");
    }
    assert_eq!(now.len(), RECORDED.len(), "one fingerprint per state");
    for (got, want) in now.iter().zip(RECORDED) {
        assert_eq!(got, want, "{} ({}) draws differently", got.0, got.1);
    }
}

#[test]
fn the_fingerprint_is_fnv1a() {
    assert_eq!(fnv1a(b""), 0xcbf2_9ce4_8422_2325);
    assert_eq!(fnv1a(b"a"), 0xaf63_dc4c_8601_ec8c);
}
