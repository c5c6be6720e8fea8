//! The getting-up course: its starts, its reward (the paper's), its episode length, its
//! success test, its muscle-like torque limit, its mirror map, and its place among the courses
//! (policy files, evaluation, dispatch).

use gae_explained::envs::Env;
use gae_explained::getup::body::{HUMANOID_PARTS, total_mass};
use gae_explained::getup::env::{ACT_DIM, OBS_DIM, STANDING_HEAD_M, mirror_map};
use gae_explained::getup::train::stood;
use gae_explained::getup::{GetUpConfig, GetUpEnv};
use gae_explained::locomotion::{Course, CourseConfig, PolicyFile};
use gae_explained::walker::walk_test::EVAL_EPISODES;
use rand::RngExt;

#[test]
fn every_start_lies_on_the_back_or_the_front_with_both_sides_drawn() {
    let mut env = GetUpEnv::new(GetUpConfig::default());
    let (mut back, mut front) = (0, 0);
    for seed in 0..40 {
        let obs = env.reset(seed);
        assert_eq!(obs.len(), OBS_DIM);
        let angle = env.body().torso_state()[2];
        assert!(
            env.head_height() < 0.5,
            "seed {seed}: head {}",
            env.head_height()
        );
        let quarter = std::f64::consts::FRAC_PI_2;
        if env.started_supine() {
            back += 1;
            assert!(
                (angle - quarter).abs() < 0.2,
                "seed {seed}: on its back at {angle}"
            );
        } else {
            front += 1;
            assert!(
                (angle + quarter).abs() < 0.2,
                "seed {seed}: on its front at {angle}"
            );
        }
    }
    assert!(
        back >= 10 && front >= 10,
        "{back} on the back, {front} on the front"
    );
}

#[test]
fn the_reward_is_minus_the_squared_head_miss_and_the_control_cost() {
    let config = GetUpConfig::default();
    let mut env = GetUpEnv::new(config.clone());
    env.reset(3);
    for t in 0..40 {
        let a: Vec<f64> = (0..ACT_DIM)
            .map(|j| if (t / 5 + j) % 2 == 0 { 0.7 } else { -1.5 })
            .collect();
        let s = env.step(&a);
        let effort: f64 = a.iter().map(|v| v.clamp(-1.0, 1.0).powi(2)).sum();
        let miss = env.head_height() - config.target_height;
        assert_eq!(
            s.reward,
            -miss * miss - config.ctrl_cost * effort,
            "step {t}"
        );
        assert_eq!(config.target_height, STANDING_HEAD_M);
    }
}

#[test]
fn only_the_time_limit_ends_an_episode() {
    let config = GetUpConfig::default();
    let mut env = GetUpEnv::new(config.clone());
    env.reset(1);
    let n = config.max_steps();
    assert_eq!(n, 180, "6 s at 30 Hz");
    for t in 1..=n {
        let s = env.step(&[0.0; ACT_DIM]);
        assert!(!s.terminated, "step {t}");
        assert_eq!(s.truncated, t == n, "step {t}");
    }
}

#[test]
fn standing_up_means_the_head_above_the_line_for_the_last_two_seconds() {
    let c = GetUpConfig::default();
    let (n, hold) = (c.max_steps(), c.hold_steps());
    assert_eq!(hold, 60);
    let line = c.stand_height();
    assert!((line - 0.9 * 1.74).abs() < 1e-12);
    let mut heads = vec![0.2; n - hold];
    heads.extend(vec![line; hold]);
    assert!(c.stood(&heads));
    // One step below the line within the last two seconds, and it did not.
    let mut dip = heads.clone();
    dip[n - hold / 2] = line - 1e-3;
    assert!(!c.stood(&dip));
    // Up early but down at the end.
    let mut early = vec![1.7; n];
    early[n - 1] = 1.0;
    assert!(!c.stood(&early));
    // An episode cut short has not stood.
    assert!(!c.stood(&heads[..n - 1]));
}

/// The largest torso centre height over `episodes` of random full-torque bang-bang actions.
fn highest_torso(config: GetUpConfig, episodes: u64) -> f64 {
    let mut env = GetUpEnv::new(config);
    let mut rng = gae_explained::rng::seeded(7);
    let mut top = 0.0f64;
    for ep in 0..episodes {
        env.reset(ep);
        let mut a = vec![0.0; ACT_DIM];
        for t in 0..180 {
            if t % 4 == 0 {
                a = (0..ACT_DIM)
                    .map(|_| if rng.random_bool(0.5) { 1.0 } else { -1.0 })
                    .collect();
            }
            env.step(&a);
            top = top.max(env.body().torso_state()[1]);
        }
    }
    top
}

/// With constant-torque joints the light limbs whip fast enough to throw the lying body into
/// the air; with the torque falling with joint speed, as a muscle's does, they do not.
#[test]
fn random_torques_do_not_throw_the_body_into_the_air() {
    let limited = highest_torso(GetUpConfig::default(), 100);
    let unlimited = highest_torso(
        GetUpConfig {
            max_joint_speed: 0.0,
            ..GetUpConfig::default()
        },
        100,
    );
    // Standing straight, the torso's centre is 1.34 m up: flailing never lifts it that high.
    assert!(limited < 1.34, "torso centre up to {limited} m");
    assert!(unlimited > 1.5, "without the limit: {unlimited} m");
}

#[test]
fn the_body_is_the_walkers_mass_with_its_arms_simulated() {
    assert!((total_mass() - 70.0).abs() < 1e-9, "{}", total_mass());
    assert_eq!(HUMANOID_PARTS.len(), 11);
    assert_eq!(ACT_DIM, 10);
}

#[test]
fn the_mirror_map_swaps_the_limbs_and_undoes_itself() {
    let m = mirror_map();
    assert_eq!(m.obs.len(), OBS_DIM);
    assert_eq!(m.act.len(), ACT_DIM);
    let twice =
        |map: &[(usize, f64)]| -> Vec<usize> { (0..map.len()).map(|i| map[map[i].0].0).collect() };
    assert_eq!(twice(&m.obs), (0..OBS_DIM).collect::<Vec<_>>());
    assert_eq!(twice(&m.act), (0..ACT_DIM).collect::<Vec<_>>());
    // Left hip ↔ right hip, left shoulder ↔ right shoulder, left elbow ↔ right elbow.
    assert_eq!([m.act[0].0, m.act[6].0, m.act[7].0], [3, 8, 9]);
    // The torso's entries and the head stay.
    assert!((0..7).all(|i| m.obs[i] == (i, 1.0)));
}

#[test]
fn a_get_up_policy_file_round_trips_and_is_refused_elsewhere() {
    let f = PolicyFile::untrained(Course::GetUp, 2);
    assert_eq!(f.body, "humanoid");
    let json = f.to_json();
    assert!(json.contains("\"get_up\""), "settings under their own key");
    let back = PolicyFile::from_json(&json).expect("reads back");
    assert_eq!(back, f);
    assert_eq!(back.course(), Course::GetUp);
    let err = back.check_task(Course::Quadruped).unwrap_err();
    assert!(err.contains("getting-up"), "{err}");
    let walking = PolicyFile::untrained(gae_explained::walker::Task::Torque, 2);
    let err = walking.check_task(Course::GetUp).unwrap_err();
    assert!(
        err.contains("getting-up") && err.contains("torque"),
        "{err}"
    );
}

#[test]
fn an_untrained_policy_does_not_stand_and_its_head_is_measured() {
    let f = PolicyFile::untrained(Course::GetUp, 1);
    let CourseConfig::GetUp(c) = &f.env else {
        panic!("a getting-up file");
    };
    let ev = f.env.evaluate(&f.agent, EVAL_EPISODES);
    assert_eq!(ev.episodes.len(), EVAL_EPISODES);
    assert!(!stood(c, &ev) && !f.env.walked(&ev));
    for e in &ev.episodes {
        let h = e.head_low.expect("the head is measured");
        assert!(h < c.stand_height(), "seed {}: {h}", e.seed);
        assert_eq!(e.time, c.time_limit);
    }
}

#[test]
fn the_dispatching_env_steps_as_the_course_itself_does() {
    let mut direct = GetUpEnv::new(GetUpConfig::default());
    let mut via = CourseConfig::for_course(Course::GetUp).env();
    assert_eq!(via.reset(5), direct.reset(5));
    for t in 0..30 {
        let a = vec![if t % 3 == 0 { 0.8 } else { -0.4 }; ACT_DIM];
        assert_eq!(via.step(&a), direct.step(&a), "step {t}");
    }
    assert_eq!(via.part_poses().len(), 11);
    assert_eq!(via.head_height(), Some(direct.head_height()));
}

/// Seed 1 as `walker get-up --seed 1` leaves it, at its first pass of the success test
/// (iteration 1,525; value network left out): it stands in every evaluation episode (in 14 of
/// the first 20 evaluation starts), and the page's player times the head above the line.
#[test]
fn the_recorded_seed_1_policy_stands_up() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/getup-policy-seed1.json"
    );
    let f = PolicyFile::from_json(&std::fs::read_to_string(path).expect("the fixture"))
        .expect("it reads");
    assert_eq!((f.training.seed, f.training.iterations), (1, 1525));
    let CourseConfig::GetUp(c) = &f.env else {
        panic!("a getting-up file");
    };
    let ev = f.env.evaluate(&f.agent, EVAL_EPISODES);
    assert!(stood(c, &ev), "{:?}", ev.episodes);
    assert_eq!(
        Some(&ev),
        f.training.evaluation.as_ref(),
        "the recorded evaluation"
    );
    // The page's player times the head's stay above the line: a naive reference from the same
    // episode (the player's first is seed 0) run directly.
    let mut p = gae_explained::locomotion::Player::new(f.env.clone());
    p.load(f.clone()).expect("it loads");
    let mut env = GetUpEnv::new(c.clone());
    let mut obs = env.reset(0);
    let mut run = 0usize;
    for t in 0..c.max_steps() - 1 {
        p.step();
        obs = env.step(&f.agent.act(&obs)).observation;
        run = if env.head_height() >= c.stand_height() {
            run + 1
        } else {
            0
        };
        let up = p.head_up().expect("the course's head");
        assert_eq!(up.head_m, env.head_height(), "step {t}");
        assert!(
            (up.up_s - run as f64 * c.control_dt()).abs() < 1e-9,
            "step {t}"
        );
    }
}
