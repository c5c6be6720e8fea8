//! The browser edge: every JS-facing export of the crate lives under this module.
//!
//! JavaScript asks for a widget by name with [`mount`]; Rust builds the controls from the
//! widget's [`ParamSpec`]s, draws with plotters-canvas, and keeps the parameters in the URL.

mod canvas;
#[cfg(feature = "widgets")]
mod dom;
#[cfg(feature = "widgets")]
mod mounted;
#[cfg(feature = "walker")]
pub mod walker;

#[cfg(feature = "widgets")]
use crate::widgets::CATALOG;
use wasm_bindgen::prelude::*;

#[cfg(feature = "widgets")]
pub use mounted::WidgetHandle;

/// Installs the panic hook once, so a bug shows a readable message in the console.
#[wasm_bindgen(start)]
pub fn start() {
    #[cfg(feature = "console_error_panic_hook")]
    console_error_panic_hook::set_once();
}

/// The widget catalogue as JSON, for the loader and the gallery:
/// `[{"name", "title", "params": [{"key", "label", "min", "max", "step", "default",
/// "choices" (labels, or null), "text" (the default as a URL value), "meaning"}], "actions"}]`.
#[cfg(feature = "widgets")]
#[wasm_bindgen]
pub fn catalog() -> String {
    use crate::widget::Control;
    let items: Vec<serde_json::Value> = CATALOG
        .iter()
        .map(|e| {
            // The mounted widgets' constructor: another backend would compile their drawing again.
            let w = mounted::create(e.name);
            let params: Vec<serde_json::Value> = w
                .as_ref()
                .map(|w| w.params())
                .unwrap_or_default()
                .iter()
                .map(|p| {
                    let choices = match p.control {
                        Control::Choice(labels) => serde_json::json!(labels),
                        _ => serde_json::Value::Null,
                    };
                    serde_json::json!({
                        "key": p.key, "label": p.label, "min": p.min, "max": p.max,
                        "step": p.step, "default": p.default, "choices": choices,
                        "text": p.format(p.default),
                        "meaning": crate::param_help::meaning(e.name, p.key).unwrap_or(""),
                    })
                })
                .collect();
            let actions: Vec<&str> = w
                .as_ref()
                .map(|w| w.actions().iter().map(|a| a.label).collect())
                .unwrap_or_default();
            serde_json::json!({
                "name": e.name, "title": e.title, "params": params, "actions": actions,
            })
        })
        .collect();
    serde_json::Value::Array(items).to_string()
}

/// Mounts widget `name` inside `root`.
///
/// Parameters come from `root`'s `data-*` attributes, then from the page URL under
/// `url_prefix` + key (e.g. `lambda-bars.gamma`), URL winning. With `sync_url` every change is
/// written back to the URL. `hide` is a comma-separated list among `title`, `controls`,
/// `readouts`, `caption` for embeds that need only part of a widget.
#[cfg(feature = "widgets")]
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
