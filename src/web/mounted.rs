//! A widget mounted in the page: its DOM, its event handlers, and its URL state.

use super::dom::{self, attr, child, js_err, typed_child};
use crate::charts::Theme;
use crate::widget::{Control, ParamSpec, Widget, apply_raw};
use crate::widgets::{CATALOG, create};
use plotters_canvas::CanvasBackend;
use std::cell::RefCell;
use std::rc::Rc;
use wasm_bindgen::prelude::*;
use web_sys::{
    Element, Event, HtmlCanvasElement, HtmlElement, HtmlInputElement, HtmlSelectElement,
};

/// Milliseconds of background work per animation frame: leaves room to draw at 60 fps.
const TICK_BUDGET_MS: f64 = 10.0;

/// Narrowest and widest chart, in CSS pixels: readable on a 360 px phone, not sprawling on a desk.
const MIN_WIDTH: f64 = 240.0;
const MAX_WIDTH: f64 = 760.0;
/// How long the URL write waits for the reader to stop moving a control, ms.
const URL_DEBOUNCE_MS: i32 = 200;

/// What the widget's DOM and state are; shared by its event handlers.
struct Mounted {
    widget: Box<dyn Widget<CanvasBackend>>,
    root: HtmlElement,
    dom: Dom,
    prefix: String,
    sync_url: bool,
    /// The URL parameters waiting for the debounced write (see `write_url`).
    url_pending: PendingUrl,
    /// Notes about input that had to be corrected; shown until the reader changes something.
    notes: Vec<String>,
    /// Time the last redraw took, in milliseconds.
    last_draw_ms: f64,
    draws: u32,
    /// Background work is scheduled on animation frames.
    pumping: bool,
}

impl Mounted {
    /// Sizes the canvas backing store to CSS width × devicePixelRatio and draws the chart.
    fn redraw(&mut self) {
        let start = dom::now_ms();
        let dpr = web_sys::window().map_or(1.0, |w| w.device_pixel_ratio());
        let theme = Theme::new(dpr);
        let avail = f64::from(self.root.client_width()).max(MIN_WIDTH);
        let css_w = avail.min(MAX_WIDTH).floor();
        let css_h = (css_w * self.widget.aspect()).round();
        let (w, h) = (
            (css_w * theme.scale).round() as u32,
            (css_h * theme.scale).round() as u32,
        );
        if self.dom.canvas.width() != w || self.dom.canvas.height() != h {
            self.dom.canvas.set_width(w);
            self.dom.canvas.set_height(h);
        }
        let style = self.dom.canvas.style();
        let _ = style.set_property("width", &format!("{css_w}px"));
        let _ = style.set_property("height", &format!("{css_h}px"));

        let widget = &self.widget;
        let result = dom::draw_on(&self.dom.canvas, |area| widget.draw(area, &theme));
        self.last_draw_ms = dom::now_ms() - start;
        self.draws += 1;
        match result {
            Ok(()) => self
                .dom
                .status
                .set_text_content(Some(&format!("drawn in {:.1} ms", self.last_draw_ms))),
            Err(e) => self.notes.push(e.to_string()),
        }
        self.refresh_text();
    }

    /// Updates the value labels, readouts, caption and notes from the widget's state.
    fn refresh_text(&mut self) {
        for (spec, input, output) in &self.dom.controls {
            let v = self.widget.get(spec.key);
            set_text_if_changed(output, &spec.display(v));
            set_input_value(input, spec, v);
        }
        let caption = self.widget.caption();
        if self.dom.caption.text_content().as_deref() != Some(caption.as_str()) {
            self.dom.caption.set_text_content(Some(&caption));
            let _ = self.dom.canvas.set_attribute("aria-label", &caption);
        }
        // Rows are reused and only changed text is written: rebuilding them on every redraw
        // dirtied the layout that the next redraw's text measurement then had to redo.
        let readouts = self.widget.readouts();
        let rows = self.dom.readouts.children();
        if rows.length() as usize != readouts.len() {
            self.dom.readouts.set_text_content(None);
            for _ in &readouts {
                if let Ok(row) = child(&self.dom.readouts, "div", "gae-readout") {
                    let _ = (child(&row, "dt", ""), child(&row, "dd", ""));
                }
            }
        }
        for (i, r) in readouts.iter().enumerate() {
            let Some(row) = rows.item(i as u32) else {
                continue;
            };
            for (cell, text) in [
                (row.first_element_child(), &r.label),
                (row.last_element_child(), &r.value),
            ] {
                if let Some(cell) = cell {
                    set_text_if_changed(&cell, text);
                }
            }
        }
        let text = self.notes.join(" ");
        self.dom.note.set_text_content(Some(&text));
        dom::set_hidden(&self.dom.note, text.is_empty());
    }

    /// Writes every parameter into the page URL under this widget's prefix, once the reader
    /// pauses: a dragged slider then updates the URL once, not once per input event (each
    /// `replaceState` cost about 1 ms here, and Chrome throttles floods of them).
    fn write_url(&self) {
        if !self.sync_url {
            return;
        }
        let pairs: Vec<(String, String)> = self
            .widget
            .params()
            .iter()
            .map(|spec| {
                let key = format!("{}{}", self.prefix, spec.key);
                (key, spec.format(self.widget.get(spec.key)))
            })
            .collect();
        let scheduled = self.url_pending.borrow_mut().replace(pairs).is_some();
        if scheduled {
            return;
        }
        let pending = Rc::clone(&self.url_pending);
        let write = Closure::once_into_js(move || {
            if let Some(pairs) = pending.borrow_mut().take() {
                let params = dom::url_params();
                for (k, v) in &pairs {
                    params.set(k, v);
                }
                dom::replace_query(&params);
            }
        });
        if let Some(w) = web_sys::window() {
            let _ = w.set_timeout_with_callback_and_timeout_and_arguments_0(
                write.unchecked_ref(),
                URL_DEBOUNCE_MS,
            );
        }
    }

    /// Applies a value typed or dragged by the reader.
    fn set_from_control(&mut self, key: &str, raw: &str) {
        let Some(spec) = self.widget.params().iter().find(|s| s.key == key).copied() else {
            return;
        };
        let (v, note) = spec.parse(raw);
        self.notes.clear();
        self.notes.extend(note);
        self.widget.set(key, v);
        self.redraw();
        self.write_url();
    }
}

/// An event handler: dropping it would leave the listener calling freed code, so it lives as
/// long as the widget (the handle keeps it).
type Listener = Closure<dyn FnMut(Event)>;

/// URL parameters (key, value) waiting to be written, shared with the timer that writes them.
type PendingUrl = Rc<RefCell<Option<Vec<(String, String)>>>>;

/// The animation-frame callback, held where the callback itself can re-schedule or drop it.
type FrameSlot = Rc<RefCell<Option<Closure<dyn FnMut()>>>>;

/// Runs the widget's background work a frame at a time, redrawing after each frame's share.
fn pump(state: &Rc<RefCell<Mounted>>) {
    let Ok(mut m) = state.try_borrow_mut() else {
        return;
    };
    if m.pumping || !m.widget.pending() {
        return;
    }
    m.pumping = true;
    drop(m);
    let slot: FrameSlot = Rc::new(RefCell::new(None));
    let again = Rc::clone(&slot);
    let st = Rc::clone(state);
    *slot.borrow_mut() = Some(Closure::new(move || {
        let more = {
            let mut m = st.borrow_mut();
            let start = dom::now_ms();
            let mut more = m.widget.tick();
            let paced = m.widget.one_tick_per_frame();
            while more && !paced && dom::now_ms() - start < TICK_BUDGET_MS {
                more = m.widget.tick();
            }
            m.redraw();
            m.pumping = more;
            more
        };
        if more {
            request_frame(again.borrow().as_ref());
        } else {
            // Dropping the closure from inside itself is deferred to after it returns.
            again.borrow_mut().take();
        }
    }));
    request_frame(slot.borrow().as_ref());
}

fn request_frame(cb: Option<&Closure<dyn FnMut()>>) {
    if let (Some(w), Some(cb)) = (web_sys::window(), cb) {
        let _ = w.request_animation_frame(cb.as_ref().unchecked_ref());
    }
}

/// Writes `text` only when it differs: an unchanged DOM leaves the page's layout clean.
fn set_text_if_changed(el: &Element, text: &str) {
    if el.text_content().as_deref() != Some(text) {
        el.set_text_content(Some(text));
    }
}

fn set_input_value(input: &Element, spec: &ParamSpec, v: f64) {
    if let Some(i) = input.dyn_ref::<HtmlInputElement>() {
        let text = spec.format(v);
        if i.value() != text {
            i.set_value(&text);
        }
    } else if let Some(s) = input.dyn_ref::<HtmlSelectElement>() {
        s.set_selected_index(v as i32);
    }
}

/// The handle JavaScript keeps for a mounted widget; it also keeps the event handlers alive.
#[wasm_bindgen]
pub struct WidgetHandle {
    state: Rc<RefCell<Mounted>>,
    _listeners: Vec<Listener>,
}

#[wasm_bindgen]
impl WidgetHandle {
    /// Sets parameter `key` from text as a control would (clamped, with a note if needed) and
    /// redraws. Returns the milliseconds the redraw took.
    pub fn set(&self, key: &str, value: &str) -> f64 {
        set_param(&self.state, key, value);
        self.state.borrow().last_draw_ms
    }

    /// Runs the button `id` and redraws; returns the milliseconds that took, model and drawing.
    pub fn act(&self, id: &str) -> f64 {
        let start = dom::now_ms();
        act(&self.state, id);
        dom::now_ms() - start
    }

    /// Runs all pending background work now (tests and benchmarks); returns the ticks taken.
    pub fn finish(&self) -> u32 {
        let mut m = self.state.borrow_mut();
        let mut ticks = 0;
        while m.widget.pending() && m.widget.tick() {
            ticks += 1;
        }
        m.redraw();
        ticks
    }

    /// Whether background work is still scheduled.
    pub fn busy(&self) -> bool {
        self.state.borrow().pumping
    }

    /// Redraws at the current size (after a resize or a device-pixel-ratio change).
    pub fn redraw(&self) {
        self.state.borrow_mut().redraw();
    }

    /// The current value of parameter `key` (NaN if the widget has none by that name).
    pub fn get(&self, key: &str) -> f64 {
        self.state.borrow().widget.get(key)
    }

    /// How many times the chart has been drawn.
    pub fn draws(&self) -> u32 {
        self.state.borrow().draws
    }

    /// The notes currently shown about corrected input.
    pub fn notes(&self) -> String {
        self.state.borrow().notes.join(" ")
    }

    /// The readouts as JSON `[[label, value], ...]`.
    pub fn readouts(&self) -> String {
        let rows: Vec<(String, String)> = self
            .state
            .borrow()
            .widget
            .readouts()
            .into_iter()
            .map(|r| (r.label, r.value))
            .collect();
        serde_json::to_string(&rows).unwrap_or_default()
    }
}

static NEXT_ID: std::sync::atomic::AtomicU32 = std::sync::atomic::AtomicU32::new(0);

fn title_of(name: &str) -> &'static str {
    CATALOG
        .iter()
        .find(|e| e.name == name)
        .map_or("", |e| e.title)
}

/// What a reader's change of a control does (and what [`WidgetHandle::set`] does): apply the
/// value, redraw, write the URL, then run any background work it started.
fn set_param(state: &Rc<RefCell<Mounted>>, key: &str, raw: &str) {
    state.borrow_mut().set_from_control(key, raw);
    pump(state);
}

/// What a button click does (and what [`WidgetHandle::act`] does): run the action, clear the
/// notes about earlier input, redraw, then run any background work it started.
fn act(state: &Rc<RefCell<Mounted>>, id: &str) {
    {
        let mut m = state.borrow_mut();
        m.widget.act(id);
        m.notes.clear();
        m.redraw();
    }
    pump(state);
}

/// The elements of a mounted widget that its code updates later.
struct Dom {
    canvas: HtmlCanvasElement,
    /// Each parameter's input and the `<output>` that shows its value.
    controls: Vec<(ParamSpec, Element, Element)>,
    /// Each action's id and its button.
    buttons: Vec<(&'static str, Element)>,
    readouts: Element,
    caption: Element,
    note: Element,
    status: Element,
}

pub(super) fn mount(
    root: HtmlElement,
    name: &str,
    prefix: &str,
    sync_url: bool,
    hide: &str,
) -> Result<WidgetHandle, JsError> {
    let Some(mut widget) = create::<CanvasBackend>(name) else {
        let known: Vec<&str> = CATALOG.iter().map(|e| e.name).collect();
        return Err(JsError::new(&format!(
            "There is no widget called \"{}\". Available: {}.",
            name.chars()
                .filter(|c| !c.is_control())
                .take(40)
                .collect::<String>(),
            known.join(", ")
        )));
    };

    // Attributes first, then the URL: a shared link must reproduce what its author saw.
    let mut notes = apply_raw(widget.as_mut(), |k| {
        root.get_attribute(&format!("data-{k}"))
    });
    let url = dom::url_params();
    notes.extend(apply_raw(widget.as_mut(), |k| {
        url.get(&format!("{prefix}{k}"))
    }));

    let dom = build_dom(&root, widget.as_ref(), title_of(name), hide)?;
    let state = Rc::new(RefCell::new(Mounted {
        widget,
        root,
        dom,
        prefix: prefix.to_string(),
        sync_url,
        url_pending: Rc::new(RefCell::new(None)),
        notes,
        last_draw_ms: 0.0,
        draws: 0,
        pumping: false,
    }));
    let listeners = attach_listeners(&state)?;
    {
        let mut m = state.borrow_mut();
        m.redraw();
        m.write_url();
    }
    pump(&state);
    Ok(WidgetHandle {
        state,
        _listeners: listeners,
    })
}

/// Replaces `root`'s content with the widget's figure, controls, readouts and notes.
///
/// `hide` is the comma-separated list of parts left hidden (see [`super::mount`]).
fn build_dom(
    root: &HtmlElement,
    widget: &dyn Widget<CanvasBackend>,
    title_text: &str,
    hide: &str,
) -> Result<Dom, JsError> {
    let hidden = |part: &str| hide.split(',').any(|h| h.trim() == part);
    root.set_text_content(None);
    root.class_list().add_1("gae-mounted").map_err(js_err)?;
    let uid = NEXT_ID.fetch_add(1, std::sync::atomic::Ordering::Relaxed);

    let figure = child(root, "figure", "gae-figure")?;
    let title = child(&figure, "div", "gae-title")?;
    title.set_text_content(Some(title_text));
    dom::set_hidden(&title, hidden("title"));
    let canvas: HtmlCanvasElement = typed_child(&figure, "canvas", "gae-canvas")?;
    attr(&canvas, "role", "img")?;
    let caption = child(&figure, "figcaption", "gae-caption")?;
    dom::set_hidden(&caption, hidden("caption"));

    let panel = child(root, "div", "gae-controls")?;
    dom::set_hidden(&panel, hidden("controls"));
    let mut controls = Vec::new();
    for spec in widget.params() {
        let row = child(&panel, "div", "gae-control")?;
        let id = format!("gae-{uid}-{}", spec.key);
        let label = child(&row, "label", "")?;
        attr(&label, "for", &id)?;
        label.set_text_content(Some(spec.label));
        let input = build_input(&row, spec)?;
        attr(&input, "id", &id)?;
        attr(&input, "data-key", spec.key)?;
        let output = child(&row, "output", "gae-value")?;
        attr(&output, "for", &id)?;
        controls.push((*spec, input, output));
    }
    let actions = child(&panel, "div", "gae-actions")?;
    let mut buttons = Vec::new();
    for a in widget.actions() {
        let b = child(&actions, "button", "gae-button")?;
        attr(&b, "type", "button")?;
        b.set_text_content(Some(a.label));
        buttons.push((a.id, b));
    }
    dom::set_hidden(&actions, buttons.is_empty());

    let readouts = child(root, "dl", "gae-readouts")?;
    dom::set_hidden(&readouts, hidden("readouts"));
    let note = child(root, "p", "gae-note")?;
    attr(&note, "role", "status")?;
    attr(&note, "aria-live", "polite")?;
    let status = child(root, "p", "gae-status")?;
    Ok(Dom {
        canvas,
        controls,
        buttons,
        readouts,
        caption,
        note,
        status,
    })
}

/// Listens to every control, button and window resize; the returned closures must be kept
/// alive as long as the widget is (the handle holds them).
fn attach_listeners(state: &Rc<RefCell<Mounted>>) -> Result<Vec<Listener>, JsError> {
    let (controls, buttons) = {
        let m = state.borrow();
        (m.dom.controls.clone(), m.dom.buttons.clone())
    };
    let mut listeners = Vec::new();
    let mut listen = |target: &web_sys::EventTarget, event: &str, cb: Listener| {
        target
            .add_event_listener_with_callback(event, cb.as_ref().unchecked_ref())
            .map_err(js_err)?;
        listeners.push(cb);
        Ok::<(), JsError>(())
    };
    for (spec, input, _) in controls {
        let event = if spec.control == Control::Slider {
            "input"
        } else {
            "change"
        };
        let st = Rc::clone(state);
        let el = input.clone();
        let cb = Listener::new(move |_e: Event| {
            set_param(&st, spec.key, &input_text(&el));
        });
        listen(&input, event, cb)?;
    }
    for (id, button) in buttons {
        let st = Rc::clone(state);
        let cb = Listener::new(move |_e: Event| act(&st, id));
        listen(&button, "click", cb)?;
    }
    if let Some(window) = web_sys::window() {
        let st = Rc::clone(state);
        let cb = Listener::new(move |_e: Event| {
            // A resize can arrive while another handler holds the state; skip it then.
            if let Ok(mut m) = st.try_borrow_mut() {
                m.redraw();
            }
        });
        listen(&window, "resize", cb)?;
    }
    Ok(listeners)
}

fn build_input(row: &Element, spec: &ParamSpec) -> Result<Element, JsError> {
    match spec.control {
        Control::Choice(labels) => {
            let select: HtmlSelectElement = typed_child(row, "select", "gae-select")?;
            for (i, l) in labels.iter().enumerate() {
                let opt = child(&select, "option", "")?;
                attr(&opt, "value", &i.to_string())?;
                opt.set_text_content(Some(l));
            }
            Ok(select.into())
        }
        Control::Slider | Control::Integer => {
            let input: HtmlInputElement = typed_child(row, "input", "gae-input")?;
            let kind = if spec.control == Control::Slider {
                "range"
            } else {
                "number"
            };
            input.set_type(kind);
            attr(&input, "min", &spec.format(spec.min))?;
            attr(&input, "max", &spec.format(spec.max))?;
            attr(&input, "step", &spec.format(spec.step))?;
            Ok(input.into())
        }
    }
}

fn input_text(el: &Element) -> String {
    if let Some(i) = el.dyn_ref::<HtmlInputElement>() {
        i.value()
    } else if let Some(s) = el.dyn_ref::<HtmlSelectElement>() {
        s.value()
    } else {
        String::new()
    }
}
