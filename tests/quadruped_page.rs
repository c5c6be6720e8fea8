//! The quadruped on the walker page's path: its session trains to the native record's bits,
//! its policy file names its body and is refused by the biped's tasks (and theirs by it) with
//! the reason, the shipped policy walks, the player replays it, and the trajectory
//! fingerprint is written for the page test's native = browser check.
// Native only: `wasm-pack test` compiles every test target for wasm32.
#![cfg(not(target_arch = "wasm32"))]

mod common;

use gae_explained::locomotion::session::{Session, Settings, page_schema};
use gae_explained::locomotion::train_log::read_column;
use gae_explained::locomotion::{Course, CourseConfig, Player, PolicyFile, StepOutcome};
use gae_explained::walker::{Task, WalkerConfig};

const SHIPPED: &str = "www/assets/walker-policy-quadruped.json";
const RECORD: &str = "www/assets/walker-train-quadruped-seed1.csv";

#[test]
fn the_fingerprint_is_written_for_the_browser_check() {
    let a = gae_explained::quadruped::env::trajectory_fingerprint(7, 60);
    assert_eq!(a.len(), 60);
    // The page test compares the browser's fingerprint with this file.
    std::fs::write("target/quadruped-fingerprint-native.txt", a.join(" "))
        .expect("target/ is writable");
}

#[test]
fn the_pages_session_reproduces_the_cli_record_with_shared_batches() {
    let log = std::fs::read_to_string(RECORD).expect("the record is kept");
    let native = read_column(&log, "mean_return", 2).expect("a training log");
    let mut s = Session::new(Settings::for_task(Course::Quadruped));
    let mut collector = CourseConfig::for_course(Course::Quadruped).env();
    for (i, want) in native.iter().enumerate() {
        // Two workers, as the page's default on two cores: the learner and one collector.
        let got =
            common::page_iteration(&mut s, 2, std::slice::from_mut(&mut collector)).mean_return;
        assert_eq!(
            got.to_bits(),
            want.to_bits(),
            "iteration {}: {got} vs {want}",
            i + 1
        );
    }
    let f = s.policy_file("test");
    assert_eq!(
        (f.body.as_str(), f.course()),
        ("quadruped", Course::Quadruped)
    );
    let back = PolicyFile::from_json(&f.to_json()).expect("reads back");
    assert_eq!(back, f);
}

#[test]
fn a_policy_of_another_body_is_refused_with_the_reason() {
    let quad = PolicyFile::untrained(Course::Quadruped, 1);
    let mut biped = Player::new(WalkerConfig::for_task(Task::Torque));
    let err = biped
        .load(quad.clone())
        .expect_err("a quadruped policy on the biped");
    assert!(
        err.contains("trained on the quadruped") && err.contains("different body"),
        "{err}"
    );
    let mut q = Player::new(CourseConfig::for_course(Course::Quadruped));
    for task in [Task::Torque, Task::PdTarget] {
        let err = q
            .load(PolicyFile::untrained(task, 1))
            .expect_err("a biped policy on the quadruped");
        assert!(
            err.contains(&format!("the biped's {} task", task.name())),
            "{err}"
        );
    }
    q.load(quad).expect("its own body's");
    // A file claiming the other body for its settings is refused as it is read.
    let text = PolicyFile::untrained(Course::Quadruped, 2)
        .to_json()
        .replace("\"body\":\"quadruped\"", "\"body\":\"biped\"");
    let err = PolicyFile::from_json(&text).expect_err("body and settings disagree");
    assert!(
        err.contains("a biped policy file holds its settings under \"env\""),
        "{err}"
    );
}

#[test]
fn the_shipped_policy_walks_by_the_quadruped_walk_test_and_replays() {
    let text = std::fs::read_to_string(SHIPPED).expect("shipped");
    let f = PolicyFile::from_json(&text).expect("a valid file");
    assert_eq!(f.course(), Course::Quadruped);
    assert_eq!(f.to_json(), text, "the file is what this code writes");
    let ev = f.training.evaluation.clone().expect("evaluated when saved");
    assert!(ev.falls == 0 && ev.mean_distance >= 10.0, "{ev:?}");
    // Its recorded evaluation is what evaluating it again gives (same bits).
    assert_eq!(f.env.evaluate(&f.agent, ev.episodes.len()), ev);
    let mut p = Player::new(CourseConfig::for_course(Course::Quadruped));
    p.load(f).expect("its own task");
    let mut outcome = StepOutcome::Running;
    for _ in 0..300 {
        outcome = p.step();
        if outcome != StepOutcome::Running {
            break;
        }
    }
    assert_eq!(outcome, StepOutcome::Running, "no fall in 10 s");
    assert!(p.env().distance() > 5.0, "{} m in 10 s", p.env().distance());
    assert!(p.biped().is_none() && p.footprints().len() == 0);
}

#[test]
fn the_page_schema_offers_the_quadruped_with_its_own_words() {
    let s = page_schema();
    assert_eq!(s["default_task"], "torque");
    assert_eq!(s["tasks"]["quadruped"]["task"], "quadruped");
    let about = s["about"]["quadruped"].as_str().unwrap();
    assert!(about.contains("second locomotion task"), "{about}");
}

#[test]
fn the_quadrupeds_settings_read_back_and_bad_ones_are_refused() {
    use gae_explained::quadruped::QuadrupedConfig;
    let c = QuadrupedConfig {
        init_noise: 0.07,
        action_repeat: 2,
        ..QuadrupedConfig::default()
    };
    let json = serde_json::to_string(&c).unwrap();
    assert!(
        json.contains("\"action_repeat\":2,\"solver_iterations\":12,"),
        "{json}"
    );
    assert_eq!(serde_json::from_str::<QuadrupedConfig>(&json).unwrap(), c);
    let bad = |from: &str, to: &str| {
        serde_json::from_str::<QuadrupedConfig>(&json.replace(from, to))
            .unwrap_err()
            .to_string()
    };
    assert!(bad("{", "{\"speed\":1,").contains("unknown field `speed`"));
    assert!(bad("\"action_repeat\":2", "\"action_repeat\":2.5").contains("not a count"));
    assert!(bad(",\"torque_scale\":1.0", "").contains("missing field `torque_scale`"));
}
