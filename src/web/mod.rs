//! The browser edge: every JS-facing export of the crate lives under this module.
//!
//! JavaScript asks for a widget by name with [`mount`]; Rust builds the controls from the
//! widget's [`ParamSpec`]s, draws with plotters-canvas, and keeps the parameters in the URL.

mod dom;
mod mounted;

use crate::widgets::CATALOG;
use wasm_bindgen::prelude::*;

pub use mounted::WidgetHandle;

/// Installs the panic hook once, so a bug shows a readable message in the console.
#[wasm_bindgen(start)]
pub fn start() {
    #[cfg(feature = "console_error_panic_hook")]
    console_error_panic_hook::set_once();
}

/// The widget catalogue as JSON: `[{"name": "...", "title": "..."}, ...]`.
#[wasm_bindgen]
pub fn catalog() -> String {
    let items: Vec<serde_json::Value> = CATALOG
        .iter()
        .map(|e| serde_json::json!({ "name": e.name, "title": e.title }))
        .collect();
    serde_json::Value::Array(items).to_string()
}

/// Mounts widget `name` inside `root`.
///
/// Parameters come from `root`'s `data-*` attributes, then from the page URL under
/// `url_prefix` + key (e.g. `lambda-bars.gamma`), URL winning. With `sync_url` every change is
/// written back to the URL. `hide` is a comma-separated list among `title`, `controls`,
/// `readouts`, `caption` for embeds that need only part of a widget.
#[wasm_bindgen]
pub fn mount(
    root: web_sys::HtmlElement,
    name: &str,
    url_prefix: &str,
    sync_url: bool,
    hide: &str,
) -> Result<WidgetHandle, JsError> {
    mounted::mount(root, name, url_prefix, sync_url, hide)
}
