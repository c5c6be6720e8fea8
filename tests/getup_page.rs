//! Getting up on the walker page's path: its session trains to the native record's bits with
//! shared batches, the page's schema offers it with its own words and test, its policy file
//! names the humanoid, the shipped policy is the recorded seed-1 policy and the player replays
//! it with the head against the standing line.
// Native only: `wasm-pack test` compiles every test target for wasm32.
#![cfg(not(target_arch = "wasm32"))]

mod common;

use gae_explained::locomotion::session::{Session, Settings, page_schema};
use gae_explained::locomotion::train_log::read_column;
use gae_explained::locomotion::{Course, CourseConfig, Player, PolicyFile};

const SHIPPED: &str = "www/assets/walker-policy-get-up.json";
const RECORDED: &str = "tests/fixtures/getup-policy-seed1.json";
/// `walker get-up --seed 1 --iters 8 --csv`: the page test compares the browser's run with it.
const RECORD: &str = "tests/fixtures/getup-train-seed1.csv";

#[test]
fn the_pages_session_reproduces_the_cli_record_with_shared_batches() {
    let log = std::fs::read_to_string(RECORD).expect("the record is kept");
    let native = read_column(&log, "mean_return", 2).expect("a training log");
    let mut s = Session::new(Settings::for_task(Course::GetUp));
    let mut collector = CourseConfig::for_course(Course::GetUp).env();
    for (i, want) in native.iter().enumerate() {
        // Three workers: the learner and two collectors.
        let got = common::page_iteration(&mut s, 3, std::slice::from_mut(&mut collector));
        assert_eq!(
            got.mean_return.to_bits(),
            want.to_bits(),
            "iteration {}: {} vs {want}",
            i + 1,
            got.mean_return
        );
        // The curve's third number is the head's lowest height over the episode's last 2 s.
        assert!(
            got.eval_distance > 0.0 && got.eval_distance < 1.0,
            "{got:?}"
        );
        assert!(!got.walked && !got.eval_fell);
    }
    let f = s.policy_file("test");
    assert_eq!((f.body.as_str(), f.course()), ("humanoid", Course::GetUp));
}

#[test]
fn the_page_schema_offers_getting_up_with_its_own_words_and_test() {
    let s = page_schema();
    assert_eq!(s["default_task"], "torque");
    assert_eq!(s["tasks"]["get-up"]["task"], "get-up");
    assert_eq!(s["tasks"]["get-up"]["batch"], 5000);
    let about = s["about"]["get-up"].as_str().unwrap();
    assert!(
        about.contains("fourth task") && about.contains("1,525"),
        "{about}"
    );
    assert_eq!(
        s["walk_test"]["get-up"],
        "5 × 6 s, each ending with the head above 90 % of standing height (1.57 m) for its last 2 s"
    );
}

#[test]
fn the_shipped_policy_is_the_recorded_one_and_replays_standing_up() {
    let text = std::fs::read_to_string(SHIPPED).expect("shipped");
    assert_eq!(
        text,
        std::fs::read_to_string(RECORDED).unwrap(),
        "the page ships the policy tests/getup.rs checks stands"
    );
    let f = PolicyFile::from_json(&text).expect("a valid file");
    assert!(f.agent.value.is_none(), "shipped without its value network");
    let mut p = Player::new(CourseConfig::for_course(Course::GetUp));
    p.load(f).expect("its own task");
    // The player's episodes (each 180 steps from its own start): in most the head ends up
    // above the line and stays for the last 2 s, as in 14 of the 20 evaluation starts.
    let mut stood = Vec::new();
    for _ in 0..5 {
        let mut up = Vec::new();
        for _ in 0..180 {
            p.step();
            up.push(p.head_up().expect("the getting-up course reports the head"));
        }
        assert!(up[0].head_m < 0.5, "it starts lying down: {:?}", up[0]);
        let last = up[up.len() - 2];
        stood.push(last.head_m > last.line_m && last.up_s >= last.hold_s);
    }
    assert!(stood.iter().filter(|s| **s).count() >= 3, "{stood:?}");
}

#[test]
fn the_curves_show_the_head_against_the_standing_line() {
    use gae_explained::charts::walker::curves::{draw_curves, draw_race_curves};
    use gae_explained::locomotion::session::IterationStats;
    // A head that stays low: the panel still reaches up to the line the test asks for.
    let history: Vec<IterationStats> = (1..=3)
        .map(|i| IterationStats {
            iteration: i,
            mean_return: -450.0,
            mean_length_s: 6.0,
            eval_distance: 0.15,
            ..IterationStats::default()
        })
        .collect();
    let theme = gae_explained::charts::Theme::default();
    let svg = gae_explained::render::svg_with(900, 250, |a| {
        draw_curves(a, &history, Course::GetUp, &theme)
    })
    .expect("the curves draw");
    assert!(svg.contains("head: lowest of the last 2 s"), "{svg}");
    assert!(svg.contains("standing line 1.57 m"), "no goal line");
    assert!(!svg.contains("evaluation distance"));
    let race = gae_explained::render::svg_with(400, 300, |a| {
        draw_race_curves(a, &history, Course::GetUp, &theme)
    })
    .expect("the race curves draw");
    assert!(race.contains("standing line 1.57 m"));
    // The biped's distance panel has no such line.
    let biped = gae_explained::render::svg_with(900, 250, |a| {
        draw_curves(
            a,
            &history,
            Course::Biped(gae_explained::walker::Task::Torque),
            &theme,
        )
    })
    .unwrap();
    assert!(!biped.contains("standing line"));
}
