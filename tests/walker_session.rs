//! The page's training session: clamped settings, settings changes that keep the weights,
//! discarding a batch with a NaN, and the curves chart.
// Native only: `wasm-pack test` compiles every test target for wasm32, where `render` is absent.
#![cfg(not(target_arch = "wasm32"))]

use gae_explained::charts::walker::curves::draw_curves;
use gae_explained::locomotion::session::{RANGES, Session, Settings, page_schema};

fn small() -> Settings {
    Settings {
        batch: 1000,
        ..Settings::default()
    }
}

fn params(s: &Session) -> Vec<f64> {
    s.policy_file("test").agent.policy.params()
}

#[test]
fn out_of_range_settings_are_clamped_with_a_note() {
    let (s, notes) = Settings {
        gamma: 1.5,
        lambda: f64::NAN,
        max_kl: 0.0,
        batch: 10,
        seed: 4,
        task: Settings::default().task,
    }
    .clamped();
    let d = Settings::default();
    assert_eq!(s.gamma, 0.999);
    assert_eq!(s.lambda, d.lambda, "NaN takes the default");
    assert_eq!(s.max_kl, 0.001);
    assert_eq!(s.batch, 1000);
    assert_eq!(notes.len(), 4, "{notes:?}");
    let (same, none) = d.clamped();
    assert_eq!(same, d);
    assert!(none.is_empty());
}

#[test]
fn changing_settings_mid_run_keeps_the_weights() {
    let mut s = Session::new(small());
    s.iterate();
    let before = params(&s);
    let notes = s.set_settings(Settings {
        gamma: 0.98,
        lambda: 0.9,
        ..s.settings()
    });
    assert!(notes.is_empty());
    assert_eq!(s.settings().gamma, 0.98);
    assert_eq!(params(&s), before, "weights changed with the settings");
}

#[test]
fn a_batch_with_a_nan_is_discarded_and_the_parameters_restored() {
    let mut s = Session::new(small());
    s.iterate();
    let before = s.policy_file("test").agent;
    s.inject_fault();
    let stats = s.iterate();
    assert_eq!(stats.discarded, 1, "the poisoned batch was not counted");
    assert!(!stats.accepted);
    assert_eq!(
        s.policy_file("test").agent,
        before,
        "parameters not restored"
    );
    let next = s.iterate();
    assert_eq!(next.discarded, 1);
    assert!(next.mean_return.is_finite(), "training goes on");
    assert!(params(&s).iter().all(|v| v.is_finite()));
}

#[test]
fn the_curves_draw_three_labelled_panels() {
    let mut s = Session::new(small());
    let history = vec![s.iterate(), s.iterate()];
    let svg = gae_explained::render::svg_with(900, 250, |area| {
        draw_curves(area, &history, &gae_explained::charts::Theme::default())
    })
    .expect("the curves draw");
    for label in [
        "mean return",
        "episode length",
        "evaluation distance",
        "iteration",
    ] {
        assert!(svg.contains(label), "missing {label}");
    }
    assert!(svg.matches("<polyline").count() >= 3, "three curves");
}

#[test]
fn a_history_with_a_discarded_iteration_still_reads_back() {
    let mut s = Session::new(small());
    s.iterate();
    s.inject_fault();
    let history = vec![s.iterate()];
    let json = serde_json::to_string(&history).unwrap();
    let back: Vec<gae_explained::locomotion::session::IterationStats> =
        serde_json::from_str(&json).expect("nulls read as NaN");
    assert_eq!(back.len(), 1);
    assert_eq!(back[0].discarded, 1);
}

#[test]
fn the_page_schema_carries_every_fact_the_page_shows() {
    let s = page_schema();
    assert_eq!(s["default_task"], "torque");
    for task in ["torque", "pd-target"] {
        assert_eq!(
            s["walk_test"][task],
            "5 × 20 s ≥ 10 m, no fall; landing foot ahead ≥ 80 % of touchdowns, leading foot \
             changing ≥ 80 %, each foot in front 35–65 % of the time"
        );
        let about = s["about"][task].as_str().expect("a description per task");
        assert!(
            about.contains("skipping") || about.contains("skip"),
            "{about}"
        );
        assert_eq!(s["tasks"][task]["task"], task);
    }
    assert_eq!(s["tasks"]["torque"]["lambda"], 0.96);
    assert_eq!(s["ranges"].as_array().map(Vec::len), Some(RANGES.len()));
    // The race's pair is offered in the λ field, so it must lie in λ's range.
    let lambda = RANGES
        .iter()
        .find(|r| r.key == "lambda")
        .expect("a λ range");
    let pair: Vec<f64> = serde_json::from_value(s["race_lambdas"].clone()).expect("two numbers");
    assert_eq!(pair, vec![0.96, 1.0]);
    assert!(pair.iter().all(|l| (lambda.min..=lambda.max).contains(l)));
}

#[test]
fn a_fresh_session_reports_what_its_clamp_changed() {
    let (s, notes) = Session::start(Settings {
        lambda: 1.5,
        ..small()
    });
    assert_eq!(s.settings().lambda, 1.0);
    assert_eq!(notes.len(), 1, "{notes:?}");
    assert!(notes[0].contains("λ 1.5 is outside [0, 1]"), "{notes:?}");
    assert!(Session::start(small()).1.is_empty());
}
