//! A widget mounted in the page: its state, its redraws, its URL writes and its background work.
//!
//! What to show is decided natively in [`crate::page`]; this module moves it into the DOM.

use super::controls::{self, Dom};
use super::dom::{self, child};
use crate::charts::Theme;
use crate::page::size::ChartSize;
use crate::page::{catalog, frame, input, summary, url};
use crate::render::ExportableWidget;
use crate::widget::{Pointer, apply_raw};
use crate::widgets::with_widget;
use plotters_canvas::CanvasBackend;
use std::cell::RefCell;
use std::rc::Rc;
use wasm_bindgen::prelude::*;
use web_sys::{HtmlElement, HtmlInputElement};

/// The URL is written at most once per this many milliseconds while a control moves: the
/// first change starts the timer and the write carries the latest state (a throttle).
const URL_THROTTLE_MS: i32 = 200;

/// A mounted widget: drawn on its canvas, and to SVG when the reader asks for the file.
pub(super) type Held = ExportableWidget<CanvasBackend>;

/// A fresh widget called `name` held for the canvas and SVG ([`crate::widgets::create`]'s
/// table; one backend type, so the wasm module carries each widget's drawing code once).
fn create(name: &str) -> Option<Box<Held>> {
    with_widget!(name, W => Box::new(W::default()) as Box<Held>)
}

/// URL parameters (key, value) waiting to be written, shared with the timer that writes them.
type PendingUrl = Rc<RefCell<Option<Vec<(String, String)>>>>;

/// What the widget's DOM and state are; shared by its event handlers.
pub(super) struct Mounted {
    /// The catalogue name, e.g. `"lambda-bars"` (file names of downloads).
    pub(super) name: &'static str,
    pub(super) widget: Box<Held>,
    pub(super) root: HtmlElement,
    pub(super) dom: Dom,
    prefix: String,
    sync_url: bool,
    /// The URL parameters waiting for the throttled write (see `write_url`).
    url_pending: PendingUrl,
    /// Notes about input that had to be corrected; shown until the reader changes something.
    pub(super) notes: Vec<String>,
    /// Time the last redraw took, in milliseconds.
    pub(super) last_draw_ms: f64,
    pub(super) draws: u32,
    /// Background work is scheduled on animation frames.
    pub(super) pumping: bool,
    /// The handle was freed: background work stops at the next frame.
    pub(super) detached: bool,
}

impl Mounted {
    /// Sizes the canvas backing store to CSS width × devicePixelRatio and draws the chart.
    pub(super) fn redraw(&mut self) {
        let start = dom::now_ms();
        let dpr = web_sys::window().map_or(1.0, |w| w.device_pixel_ratio());
        let theme = page_theme(dpr);
        let room = f64::from(self.root.client_width());
        let size = ChartSize::on_page(room, self.widget.aspect(), theme.scale);
        let canvas = &self.dom.canvas;
        if canvas.width() != size.px_w || canvas.height() != size.px_h {
            canvas.set_width(size.px_w);
            canvas.set_height(size.px_h);
        }
        let style = canvas.style();
        let _ = style.set_property("width", &format!("{}px", size.css_w));
        let _ = style.set_property("height", &format!("{}px", size.css_h));

        let widget = &self.widget;
        let result = dom::draw_widget_on(canvas, |area| widget.draw(area, &theme));
        self.last_draw_ms = dom::now_ms() - start;
        self.draws += 1;
        match result {
            Ok(()) => set_text_if_changed(&self.dom.status, &summary::drawn_in(self.last_draw_ms)),
            Err(e) => self.notes.push(e.to_string()),
        }
        self.refresh_text();
    }

    /// The chart's caption and readouts as one text (see [`summary::summary`]).
    pub(super) fn summary(&self) -> String {
        summary::summary(&self.widget.caption(), &self.widget.readouts())
    }

    /// Updates the value labels, readouts, caption and notes from the widget's state.
    pub(super) fn refresh_text(&mut self) {
        for (spec, input, output) in &self.dom.controls {
            let v = self.widget.get(spec.key);
            let shown = spec.display(v);
            set_text_if_changed(output, &shown);
            controls::set_input_value(input, spec, v);
            // aria-valuetext belongs to range and number inputs; a <select> announces its option.
            let ranged = input.dyn_ref::<HtmlInputElement>().is_some();
            if ranged && input.get_attribute("aria-valuetext").as_deref() != Some(shown.as_str()) {
                let _ = input.set_attribute("aria-valuetext", &shown);
            }
        }
        let caption = self.widget.caption();
        set_text_if_changed(&self.dom.caption, &caption);
        // Rows are reused and only changed text is written: rebuilding them on every redraw
        // dirtied the layout that the next redraw's text measurement then had to redo.
        let readouts = self.widget.readouts();
        let text = summary::summary(&caption, &readouts);
        if self.dom.canvas.get_attribute("aria-label").as_deref() != Some(text.as_str()) {
            let _ = self.dom.canvas.set_attribute("aria-label", &text);
        }
        let rows = self.dom.readouts.children();
        if rows.length() as usize != readouts.len() {
            self.dom.readouts.set_text_content(None);
            for _ in &readouts {
                if let Ok(row) = child(&self.dom.readouts, "div", "gae-readout") {
                    let _ = child(&row, "dt", "");
                    if let Ok(dd) = child(&row, "dd", "") {
                        let _ = child(&dd, "output", "");
                    }
                }
            }
        }
        for (i, r) in readouts.iter().enumerate() {
            let Some(row) = rows.item(i as u32) else {
                continue;
            };
            let value = row
                .last_element_child()
                .and_then(|dd| dd.first_element_child());
            for (cell, text) in [(row.first_element_child(), &r.label), (value, &r.value)] {
                if let Some(cell) = cell {
                    set_text_if_changed(&cell, text);
                }
            }
        }
        let text = self.notes.join(" ");
        self.dom.note.set_text_content(Some(&text));
        dom::set_hidden(&self.dom.note, text.is_empty());
    }

    /// Every parameter as the URL carries it (see [`url::url_pairs`]).
    pub(super) fn url_pairs(&self) -> Vec<(String, String)> {
        url::url_pairs(&self.prefix, self.widget.params(), |k| self.widget.get(k))
    }

    /// Writes every parameter into the page URL under this widget's prefix, at most once per
    /// [`URL_THROTTLE_MS`]: a dragged slider then updates the URL a few times a second, not
    /// once per input event (each `replaceState` cost about 1 ms here, and Chrome throttles
    /// floods of them).
    pub(super) fn write_url(&self) {
        if !self.sync_url {
            return;
        }
        let scheduled = self
            .url_pending
            .borrow_mut()
            .replace(self.url_pairs())
            .is_some();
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
                URL_THROTTLE_MS,
            );
        }
    }

    /// On mount: rewrites only those parameters the URL already names whose value was clamped
    /// or normalised, so the address shows what the widget uses. A page opened without them
    /// keeps its URL as it was: writing every parameter on every load cost a `replaceState`
    /// per widget, and made Chromium fetch the favicon again from hosts that send no cache
    /// headers.
    fn correct_url(&self) {
        if !self.sync_url {
            return;
        }
        let params = dom::url_params();
        let fixes = url::corrections(self.url_pairs(), |k| params.get(k));
        for (key, used) in &fixes {
            params.set(key, used);
        }
        if !fixes.is_empty() {
            dom::replace_query(&params);
        }
    }

    /// Applies a value typed or dragged by the reader, or set by a page script. A key the
    /// widget does not have changes nothing: its note joins the others and is returned.
    fn set_from_control(&mut self, key: &str, raw: &str) -> Result<(), String> {
        let (v, note) = match input::parse_for(self.name, self.widget.params(), key, raw) {
            Ok(parsed) => parsed,
            Err(note) => {
                input::note_once(&mut self.notes, &note);
                self.refresh_text();
                return Err(note);
            }
        };
        self.notes.clear();
        self.notes.extend(note);
        self.widget.set(key, v);
        self.redraw();
        self.write_url();
        Ok(())
    }
}

/// Whether the page is in one of mdBook's dark themes (a class on `<html>`).
fn page_is_dark() -> bool {
    let Some(html) = web_sys::window()
        .and_then(|w| w.document())
        .and_then(|d| d.document_element())
    else {
        return false;
    };
    let classes = html.class_list();
    crate::page::dark::is_dark(|c| classes.contains(c))
}

/// The chart theme for the page at `dpr` device pixels per CSS pixel.
pub(super) fn page_theme(dpr: f64) -> Theme {
    let theme = Theme::new(dpr);
    if page_is_dark() { theme.dark() } else { theme }
}

/// Writes `text` only when it differs: an unchanged DOM leaves the page's layout clean.
fn set_text_if_changed(el: &web_sys::Element, text: &str) {
    if el.text_content().as_deref() != Some(text) {
        el.set_text_content(Some(text));
    }
}

/// Builds widget `name` in `root` from its `data-*` attributes and the URL (see
/// [`super::mount`]), draws it, and returns its shared state.
pub(super) fn mount(
    root: HtmlElement,
    name: &str,
    prefix: &str,
    sync_url: bool,
    hide: &str,
) -> Result<Rc<RefCell<Mounted>>, JsError> {
    let made = catalog::listing(name).and_then(|l| Some((l, create(l.name)?)));
    let Some((listing, mut widget)) = made else {
        return Err(JsError::new(&summary::unknown_widget(
            name,
            &catalog::names(),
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

    let dom = controls::build(&root, widget.as_ref(), listing.title, hide)?;
    let state = Rc::new(RefCell::new(Mounted {
        name: listing.name,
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
        detached: false,
    }));
    {
        let mut m = state.borrow_mut();
        m.redraw();
        m.correct_url();
    }
    warm_up(listing.name);
    Ok(state)
}

/// Runs each of widget `name`'s controls once on a scratch copy, one control per idle moment
/// after mounting, so that the reader's first press of each does not pay for compiling it.
/// The engine compiles a wasm function when it first runs: the value trust region's first "Next
/// batch" compiled 51 functions, and took 20–30 ms where later presses took 7.
fn warm_up(name: &'static str) {
    let Some(scratch) = create(name) else {
        return;
    };
    let (params, actions) = (scratch.params(), scratch.actions());
    let cell = RefCell::new((scratch, 0usize));
    let steps = params.len() + actions.len();
    let slot: FrameSlot = Rc::new(RefCell::new(None));
    let again = Rc::clone(&slot);
    *slot.borrow_mut() = Some(Closure::new(move || {
        let done = {
            let (w, i) = &mut *cell.borrow_mut();
            if let Some(spec) = params.get(*i) {
                // A value away from the default, so the setter recomputes what depends on it.
                let mid = spec.clamp(spec.min + 0.5 * (spec.max - spec.min));
                let v = if mid == spec.default { spec.min } else { mid };
                w.set(spec.key, v);
            } else if let Some(a) = actions.get(*i - params.len()) {
                w.act(a.id);
            }
            // Slices of any work the step queued, for up to 8 ms of this idle moment: their code
            // is compiled too (λ learning's first iteration takes about 15 slices, each with
            // code of its own: collection, V, the policy step, the fit's CG and trials).
            let start = dom::now_ms();
            while w.pending() {
                w.tick();
                if dom::now_ms() - start > 8.0 {
                    break;
                }
            }
            *i += 1;
            *i >= steps
        };
        if done {
            again.borrow_mut().take();
        } else {
            when_idle(again.borrow().as_ref());
        }
    }));
    when_idle(slot.borrow().as_ref());
}

/// Schedules `cb` for when the page is idle (after a short timeout where the browser has no
/// `requestIdleCallback`).
fn when_idle(cb: Option<&Closure<dyn FnMut()>>) {
    if let (Some(w), Some(cb)) = (web_sys::window(), cb) {
        let f = cb.as_ref().unchecked_ref();
        if w.request_idle_callback(f).is_err() {
            let _ = w.set_timeout_with_callback_and_timeout_and_arguments_0(f, 50);
        }
    }
}

/// What a reader's change of a control does (and what [`super::WidgetHandle::set`] does):
/// apply the value, redraw, write the URL, then run any background work it started. An
/// unknown key is an error (its note is shown).
pub(super) fn set_param(state: &Rc<RefCell<Mounted>>, key: &str, raw: &str) -> Result<(), String> {
    let outcome = state.borrow_mut().set_from_control(key, raw);
    pump(state);
    outcome
}

/// What a button click does (and what [`super::WidgetHandle::act`] does): run the action,
/// clear the notes about earlier input, redraw, then run any background work it started.
pub(super) fn act(state: &Rc<RefCell<Mounted>>, id: &str) {
    {
        let mut m = state.borrow_mut();
        m.widget.act(id);
        m.notes.clear();
        m.redraw();
    }
    pump(state);
}

/// A press, drag or release on the chart at `offset` CSS pixels: mapped to the canvas's device
/// pixels (the ones the widget drew in); a change redraws and updates the URL.
pub(super) fn point(state: &Rc<RefCell<Mounted>>, phase: Pointer, offset: (f64, f64)) {
    let Ok(mut m) = state.try_borrow_mut() else {
        return;
    };
    let c = &m.dom.canvas;
    let backing = (c.width(), c.height());
    let css = (c.client_width(), c.client_height());
    let (x, y) = crate::page::pointer::to_device(offset, backing, css);
    // The widget lays its chart out from the canvas's size and theme, as it did to draw it.
    let dpr = web_sys::window().map_or(1.0, |w| w.device_pixel_ratio());
    if m.widget.point(phase, x, y, backing, &page_theme(dpr)) {
        m.notes.clear();
        m.redraw();
        m.write_url();
    }
}

/// The animation-frame callback, held where the callback itself can re-schedule or drop it.
type FrameSlot = Rc<RefCell<Option<Closure<dyn FnMut()>>>>;

/// Runs the widget's background work a frame at a time, redrawing after each frame's share.
pub(super) fn pump(state: &Rc<RefCell<Mounted>>) {
    let Ok(mut m) = state.try_borrow_mut() else {
        return;
    };
    if m.pumping || m.detached || !m.widget.pending() {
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
            let paced = m.widget.one_tick_per_frame();
            // The frame's redraw is paid out of the same frame: the last one says how much.
            let budget = frame::tick_budget(m.last_draw_ms);
            let more = !m.detached
                && frame::run_frame(|| m.widget.tick(), paced, || dom::now_ms() - start, budget);
            if !m.detached && (!more || m.widget.draws_progress()) {
                m.redraw();
            }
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
