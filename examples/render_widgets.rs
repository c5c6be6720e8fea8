//! Renders every catalogued widget (or those named on the command line) to PNG files.
//!
//! `cargo run --example render_widgets -- [out_dir] [widths…]`; defaults: /tmp/widgets, 360 720.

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
    for entry in CATALOG {
        for &w in &widths {
            let widget = create::<BitMapBackend>(entry.name).expect("catalogued");
            let h = (w as f64 * widget.aspect()).round() as u32;
            let path = dir.join(format!("{}-{w}.png", entry.name));
            png_with(&path, w, h, |area| {
                let widget = create(entry.name).expect("catalogued");
                widget.draw(area, &Theme::default())
            })
            .expect("the widget draws");
            println!("{}", path.display());
        }
    }
}
