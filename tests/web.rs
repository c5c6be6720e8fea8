//! Browser tests (headless Chromium via wasm-pack): every widget mounts, draws and reacts.
#![cfg(target_arch = "wasm32")]

use gae_explained::web::{WidgetHandle, mount};
use gae_explained::widgets::CATALOG;
use plotters_canvas::CanvasBackend;
use wasm_bindgen::JsCast;
use wasm_bindgen_test::*;
use web_sys::{CanvasRenderingContext2d, HtmlCanvasElement, HtmlElement};

wasm_bindgen_test_configure!(run_in_browser);

fn host(attrs: &[(&str, &str)]) -> HtmlElement {
    let doc = web_sys::window().unwrap().document().unwrap();
    let el: HtmlElement = doc.create_element("div").unwrap().dyn_into().unwrap();
    el.style().set_property("width", "640px").unwrap();
    for (k, v) in attrs {
        el.set_attribute(k, v).unwrap();
    }
    doc.body().unwrap().append_child(&el).unwrap();
    el
}

fn canvas_of(root: &HtmlElement) -> HtmlCanvasElement {
    root.query_selector("canvas")
        .unwrap()
        .expect("a canvas was created")
        .dyn_into()
        .unwrap()
}

/// The canvas's RGBA bytes.
fn pixels(canvas: &HtmlCanvasElement) -> Vec<u8> {
    let ctx: CanvasRenderingContext2d = canvas
        .get_context("2d")
        .unwrap()
        .unwrap()
        .dyn_into()
        .unwrap();
    let data = ctx
        .get_image_data(0.0, 0.0, canvas.width() as f64, canvas.height() as f64)
        .unwrap();
    data.data().0
}

/// How many pixels are neither white nor transparent.
fn inked(canvas: &HtmlCanvasElement) -> usize {
    pixels(canvas)
        .chunks(4)
        .filter(|p| p[3] > 0 && (p[0] < 250 || p[1] < 250 || p[2] < 250))
        .count()
}

/// Sets a parameter the widget has (an unknown key would be an error).
fn set(h: &WidgetHandle, key: &str, value: &str) {
    assert!(h.set(key, value).is_ok(), "{key} is a parameter");
}

/// The widget's note about corrected input, which must be in view.
fn visible_note(root: &HtmlElement) -> HtmlElement {
    let note: HtmlElement = root
        .query_selector(".gae-note")
        .unwrap()
        .expect("a note element")
        .dyn_into()
        .unwrap();
    assert!(!note.hidden(), "the note is visible");
    note
}

fn mount_plain(root: &HtmlElement, name: &str) -> WidgetHandle {
    mount(root.clone(), name, "", false, "").unwrap_or_else(|_| panic!("{name} mounts"))
}

#[wasm_bindgen_test]
fn lambda_bars_mounts_draws_and_redraws() {
    let root = host(&[("data-gamma", "0.99"), ("data-lambda", "0.9")]);
    let h = mount_plain(&root, "lambda-bars");
    let canvas = canvas_of(&root);
    assert!(canvas.width() >= 240, "canvas width {}", canvas.width());
    let ink = inked(&canvas);
    assert!(ink > 2000, "only {ink} inked pixels");
    assert_eq!(h.get("lambda"), 0.9);
    let before = pixels(&canvas);
    let draws = h.draws();
    set(&h, "lambda", "0.3");
    assert_eq!(h.get("lambda"), 0.3);
    assert!(h.draws() > draws, "no redraw after a change");
    assert_ne!(before, pixels(&canvas), "the chart did not change with λ");
    let text = root.text_content().unwrap_or_default();
    assert!(
        text.contains("effective horizon"),
        "readouts missing: {text}"
    );
    // 1/(1 − 0.99·0.3) = 1.422…
    assert!(text.contains("1.4 steps"), "horizon readout wrong: {text}");
}

#[wasm_bindgen_test]
fn controls_are_labelled_native_inputs() {
    let root = host(&[]);
    let _h = mount_plain(&root, "lambda-bars");
    let inputs = root.query_selector_all("input[type=range]").unwrap();
    assert!(inputs.length() >= 2, "sliders for γ and λ");
    for i in 0..inputs.length() {
        let input: web_sys::Element = inputs.item(i).unwrap().dyn_into().unwrap();
        let id = input.id();
        let label = root.query_selector(&format!("label[for='{id}']")).unwrap();
        assert!(label.is_some(), "input {id} has no label");
    }
}

#[wasm_bindgen_test]
fn bad_parameters_are_clamped_with_a_visible_note() {
    let root = host(&[
        ("data-lambda", "NaN"),
        ("data-gamma", "1e308"),
        ("data-bars", "<script>x</script>"),
    ]);
    let h = mount_plain(&root, "lambda-bars");
    assert_eq!(h.get("lambda"), 0.95);
    assert_eq!(h.get("gamma"), 1.0);
    assert_eq!(h.get("bars"), 60.0);
    let notes = h.notes();
    assert!(
        notes.contains("not a number") && notes.contains("outside"),
        "notes: {notes}"
    );
    visible_note(&root);
    assert!(
        root.query_selector("script").unwrap().is_none(),
        "nothing was injected"
    );
    let text = root.text_content().unwrap_or_default();
    assert!(
        !text.contains("NaN steps") && !text.contains("inf"),
        "bad numbers shown: {text}"
    );
    assert!(inked(&canvas_of(&root)) > 2000);
    // A later good value clears the note.
    set(&h, "lambda", "0.5");
    assert!(h.notes().is_empty());
}

/// A key the widget does not have is an error the caller sees, and a note the reader sees,
/// naming the likely parameter; nothing else changes.
#[wasm_bindgen_test]
fn an_unknown_key_is_refused_with_a_visible_note() {
    let root = host(&[]);
    let h = mount_plain(&root, "lambda-bars");
    let before = (h.get("lambda"), h.draws());
    assert!(h.set("lamda", "0.2").is_err(), "a typo is an error");
    assert_eq!((h.get("lambda"), h.draws()), before);
    let notes = h.notes();
    assert!(
        notes.contains("no parameter \"lamda\"") && notes.contains("did you mean \"lambda\""),
        "notes: {notes}"
    );
    let note = visible_note(&root);
    assert_eq!(note.text_content().unwrap_or_default(), notes);
}

#[wasm_bindgen_test]
fn unknown_widget_is_refused_with_a_message() {
    let root = host(&[]);
    let err = mount(root, "no-such-thing", "", false, "");
    assert!(err.is_err());
}

#[wasm_bindgen_test]
fn every_catalogue_widget_mounts_draws_and_reacts() {
    assert!(!CATALOG.is_empty());
    for entry in CATALOG {
        let root = host(&[]);
        let h = mount_plain(&root, entry.name);
        let canvas = canvas_of(&root);
        assert!(inked(&canvas) > 1000, "{} drew too little", entry.name);
        let probe = gae_explained::widgets::create::<CanvasBackend>(entry.name).unwrap();
        for spec in probe.params() {
            let draws = h.draws();
            set(&h, spec.key, &spec.format(spec.max));
            assert_eq!(h.get(spec.key), spec.max, "{}.{}", entry.name, spec.key);
            assert!(
                h.draws() > draws,
                "{}.{} did not redraw",
                entry.name,
                spec.key
            );
            set(&h, spec.key, &spec.format(spec.default));
        }
        for action in probe.actions() {
            let draws = h.draws();
            h.act(action.id);
            assert!(
                h.draws() > draws,
                "{} action {} did not redraw",
                entry.name,
                action.id
            );
        }
        assert!(
            inked(&canvas) > 1000,
            "{} blank after interaction",
            entry.name
        );
    }
}

#[wasm_bindgen_test]
fn a_button_click_does_what_act_does() {
    let (clicked, called) = (host(&[]), host(&[]));
    let a = mount_plain(&clicked, "td-vs-mc");
    let b = mount_plain(&called, "td-vs-mc");
    let buttons = clicked.query_selector_all("button.gae-button").unwrap();
    let sample100 = (0..buttons.length())
        .filter_map(|i| buttons.item(i))
        .filter_map(|n| n.dyn_into::<HtmlElement>().ok())
        .find(|b| b.text_content().as_deref() == Some("Sample 100"))
        .expect("td-vs-mc has a Sample 100 button");
    let draws = a.draws();
    sample100.click();
    assert!(a.draws() > draws, "the click redrew");
    b.act("sample100");
    assert_eq!(a.readouts(), b.readouts());
    assert!(a.readouts().contains("200"), "{}", a.readouts());
}

/// The SVG the download button saves is the chart as it stands: the trust-ball's trail of steps
/// is in it, it matches the same widget put through the same steps and drawn straight to SVG,
/// and it carries the title and the caption.
#[wasm_bindgen_test]
fn the_svg_download_shows_the_current_state() {
    use gae_explained::charts::Theme;
    use gae_explained::render::svg_document;
    use gae_explained::render::svg_with;
    use plotters::prelude::SVGBackend;
    let root = host(&[]);
    let h = mount_plain(&root, "trust-ball");
    let svg = |h: &WidgetHandle| h.svg().unwrap_or_else(|_| panic!("the SVG is made"));
    let fresh = svg(&h);
    h.act("next");
    h.act("next");
    let stepped = svg(&h);
    assert_ne!(fresh, stepped, "two steps change the SVG");
    assert!(stepped.starts_with("<svg ") && stepped.trim_end().ends_with("</svg>"));
    assert!(stepped.contains("<title>The trust-region ball"), "titled");

    let width = canvas_of(&root).client_width() as f64;
    let aspect = gae_explained::widgets::create::<SVGBackend>("trust-ball")
        .unwrap()
        .aspect();
    let mut caption = String::new();
    let direct = svg_with(width as u32, (width * aspect).round() as u32, |area| {
        let mut twin = gae_explained::widgets::create::<SVGBackend>("trust-ball").unwrap();
        twin.act("next");
        twin.act("next");
        caption = twin.caption();
        twin.draw(area, &Theme::new(1.0))
    })
    .unwrap();
    let body = |s: &str| s[s.find("</desc>").map_or(0, |i| i + 7)..].to_string();
    assert_eq!(body(&stepped), body(&svg_document(&direct, "", "")));
    let opening: String = caption
        .chars()
        .take_while(|c| c.is_alphanumeric() || *c == ' ')
        .collect();
    assert!(stepped.contains(&format!("<desc>{opening}")), "described");
}

/// The Gaussian policy's normal draws give the native bits in wasm: the hash of 200,000
/// ziggurat draws equals the constant the native unit test pins. rand_distr's own sampler
/// calls the platform's `exp`/`ln`, and its rare draws differed between the two.
#[wasm_bindgen_test]
fn normal_draws_match_the_native_bits() {
    use gae_explained::normal::{FINGERPRINT, fingerprint};
    assert_eq!(fingerprint(), FINGERPRINT);
}

/// The hidden layers' tanh in wasm SIMD lanes gives libm's bits, as the AVX2 lanes do natively
/// (so the walker's page and `walker train` stay the same run): random arguments of every
/// scale, the edges of each of libm's branches, and every position in a pair.
#[wasm_bindgen_test]
fn lane_tanh_gives_libms_bits() {
    use gae_explained::rl::tanh::tanh_in_place;
    use rand::RngExt;
    let mut r = gae_explained::rng::seeded(7);
    let mut xs: Vec<f64> = [1e-9, 0.2, 0.26, 0.55, 1.0, 5.0, 19.9, 20.1, 40.0]
        .iter()
        .flat_map(|&s: &f64| [s, -s, s.next_up(), s.next_down()])
        .chain([
            0.0,
            -0.0,
            f64::MIN_POSITIVE,
            5e-324,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ])
        .collect();
    for scale in [1e-3, 0.3, 0.6, 1.0, 3.0, 25.0] {
        xs.extend((0..20_000).map(|_| scale * r.random_range(-1.0..1.0)));
    }
    for shift in 0..2 {
        let mut got = xs[shift..].to_vec();
        tanh_in_place(&mut got);
        for (x, g) in xs[shift..].iter().zip(&got) {
            assert_eq!(g.to_bits(), libm::tanh(*x).to_bits(), "tanh({x:e})");
        }
    }
}
