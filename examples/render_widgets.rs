//! Renders every catalogued widget (or those named on the command line) to PNG files.
//!
//! `cargo run --example render_widgets -- [out_dir] [widths…]`; defaults: /tmp/widgets, 360 720.
//! Widths are CSS pixels; `SCALE=2` renders at devicePixelRatio 2 (twice the pixels).

use gae_explained::charts::Theme;
use gae_explained::render::png_with;
use gae_explained::widgets::{CATALOG, create};
use plotters::prelude::BitMapBackend;

fn main() {
    let mut args = std::env::args().skip(1);
    let dir = std::path::PathBuf::from(args.next().unwrap_or_else(|| "/tmp/widgets".into()));
    let mut widths: Vec<u32> = args.filter_map(|a| a.parse().ok()).collect();
    if widths.is_empty() {
        widths = vec![360, 720];
    }
    std::fs::create_dir_all(&dir).expect("the output folder can be created");
    let scale: f64 = std::env::var("SCALE")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1.0);
    let theme = Theme::new(scale);
    for entry in CATALOG {
        for &w in &widths {
            let widget = create::<BitMapBackend>(entry.name).expect("catalogued");
            let px = (w as f64 * theme.scale).round() as u32;
            let h = (px as f64 * widget.aspect()).round() as u32;
            let path = dir.join(format!("{}-{w}@{}x.png", entry.name, theme.scale));
            png_with(&path, px, h, |area| {
                let widget = create(entry.name).expect("catalogued");
                widget.draw(area, &theme)
            })
            .expect("the widget draws");
            println!("{}", path.display());
        }
    }
}
