//! The page's training session: clamped settings, settings changes that keep the weights,
//! discarding a batch with a NaN, and the curves chart.
// Native only: `wasm-pack test` compiles every test target for wasm32, where `render` is absent.
#![cfg(not(target_arch = "wasm32"))]

mod common;

use gae_explained::charts::walker::curves::draw_curves;
use gae_explained::locomotion::PolicyFile;
use gae_explained::locomotion::session::{AfterEvaluation, RANGES, Session, Settings, page_schema};
use gae_explained::rl::fit_order::FitOrder;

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
        draw_curves(
            area,
            &history,
            gae_explained::locomotion::Course::Biped(gae_explained::walker::Task::Torque),
            &gae_explained::charts::Theme::default(),
        )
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

/// Runs `iterations` iterations of a session whose batches `workers` workers collect, as the
/// page does: the learner collects its own order, each collector its order in a body of its own,
/// the numbers going through the message encoding. A fault is injected before iteration 2.
fn shared_run(workers: usize, iterations: usize) -> (Vec<String>, Vec<f64>) {
    use gae_explained::locomotion::{CourseConfig, CourseEnv};
    let mut s = Session::new(small());
    let mut bodies: Vec<CourseEnv> = (1..workers)
        .map(|_| CourseConfig::for_course(s.settings().task).env())
        .collect();
    let mut stats = Vec::new();
    for i in 0..iterations {
        if i == 1 {
            s.inject_fault();
        }
        let done = if workers == 1 {
            let orders = s.plan(1);
            s.collect(&orders[0]);
            s.finish().unwrap()
        } else {
            common::page_iteration(&mut s, workers, &mut bodies)
        };
        stats.push(serde_json::to_string(&done).unwrap());
    }
    (stats, params(&s))
}

#[test]
fn the_steps_of_a_finish_are_refused_out_of_order_and_a_failed_fit_is_done_here() {
    let mut s = Session::new(small());
    assert!(s.step_policy().is_err(), "nothing to step on");
    assert!(s.end_finish(None).is_err());
    let orders = s.plan(1);
    s.collect(&orders[0]);
    let order = s.begin_finish(true).unwrap().expect("an order");
    let err = s.end_finish(None).unwrap_err();
    assert!(err.contains("policy step"), "{err}");
    s.step_policy().unwrap();
    // A network of another shape is refused, and the iteration can still end.
    let mut wrong = FitOrder::decode(&order).unwrap().run();
    wrong.value.net.sizes[1] += 1;
    assert!(s.end_finish(Some(wrong)).unwrap_err().contains("shape"));
    // The collector running the order failed: the learner fits V itself, to the same bits.
    let here = s.end_finish(None).unwrap();
    let mut t = Session::new(small());
    assert_eq!(
        serde_json::to_string(&here).unwrap(),
        serde_json::to_string(&t.iterate()).unwrap()
    );
    assert_eq!(params(&s), params(&t));
}

#[test]
fn a_run_is_the_same_bits_for_one_two_or_three_collecting_workers() {
    let one = shared_run(1, 3);
    // Session::iterate, the native path, is the one-worker run too.
    let mut s = Session::new(small());
    let native: Vec<String> = (0..3)
        .map(|i| {
            if i == 1 {
                s.inject_fault();
            }
            serde_json::to_string(&s.iterate()).unwrap()
        })
        .collect();
    assert_eq!(one.0, native);
    assert!(
        one.0[1].contains("\"discarded\":1"),
        "the injected fault was discarded"
    );
    assert_eq!(shared_run(2, 3), one);
    assert_eq!(shared_run(3, 3), one);
}

#[test]
fn a_batch_missing_a_segment_is_refused_and_can_be_planned_again() {
    let mut s = Session::new(small());
    let orders = s.plan(2);
    s.collect(&orders[0]);
    let err = s.finish().unwrap_err();
    assert!(err.contains("segments arrived"), "{err}");
    // Nothing was learnt: the next iteration runs from the same weights.
    let before = params(&s);
    let stats = s.iterate();
    assert_eq!(stats.iteration, 1);
    assert_ne!(params(&s), before);
}

#[test]
fn the_evaluation_after_a_step_reuses_its_episode_as_the_walk_tests_first() {
    use gae_explained::walker::walk_test::{EVAL_EPISODES, eval_seeds};
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/www/assets/walker-policy.json");
    let f = PolicyFile::from_json(&std::fs::read_to_string(path).unwrap()).unwrap();
    // The shipped policy walks, so the full walk test runs after its one episode.
    let after = AfterEvaluation::of_file(&f);
    assert!(after.walked && !after.eval_fell, "{after:?}");
    let first = f.env.run_episode(&f.agent, eval_seeds(1)[0]);
    assert_eq!(first.distance.to_bits(), after.eval_distance.to_bits());
    let reused = AfterEvaluation::walk_test_after(&f.env, &f.agent, first);
    assert_eq!(reused, f.env.evaluate(&f.agent, EVAL_EPISODES));
    // Given another first episode, the test is not the one the five seeds give.
    let wrong = f.env.run_episode(&f.agent, 7);
    assert_ne!(
        AfterEvaluation::walk_test_after(&f.env, &f.agent, wrong),
        f.env.evaluate(&f.agent, EVAL_EPISODES)
    );
    // An untrained policy falls at once: no walk, and its distance is its episode's.
    let fresh = PolicyFile::untrained(gae_explained::walker::Task::Torque, 4);
    let after = AfterEvaluation::of_file(&fresh);
    assert!(!after.walked && after.eval_fell, "{after:?}");
}
