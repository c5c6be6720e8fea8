//! The page's playback loop in the core: episodes and falls counted, restarts, the task check
//! on loading a policy, gait measures and the smoothed camera.

use gae_explained::locomotion::player::{FOOTPRINTS_KEPT, Footprint, MIN_SWING_S};
use gae_explained::locomotion::{Player, PolicyFile, StepOutcome};
use gae_explained::walker::body::FEET;
use gae_explained::walker::gait::GaitStats;
use gae_explained::walker::{Task, WalkerConfig};

fn untrained(task: Task) -> PolicyFile {
    PolicyFile::untrained(task, 2)
}

#[test]
fn falls_are_counted_and_a_new_episode_starts() {
    let mut p = Player::new(WalkerConfig::default());
    assert!(!p.has_policy());
    let mut outcomes = Vec::new();
    for _ in 0..400 {
        let o = p.step();
        if o != StepOutcome::Running {
            outcomes.push(o);
            assert!(p.env().time() == 0.0, "the next episode starts at t = 0");
        }
    }
    assert!(
        outcomes.len() >= 2,
        "zero torques fall over and over: {outcomes:?}"
    );
    assert!(outcomes.iter().all(|&o| o == StepOutcome::Fell));
    assert_eq!(p.episodes() as usize, outcomes.len());
    assert_eq!(p.falls(), p.episodes());
}

#[test]
fn the_time_limit_counts_an_episode_but_not_a_fall() {
    // The PD task holding its middle pose for a short time limit does not fall.
    let config = WalkerConfig {
        time_limit: 0.5,
        ..WalkerConfig::for_task(Task::PdTarget)
    };
    let mut p = Player::new(config.clone());
    let steps = config.max_steps();
    let outcomes: Vec<StepOutcome> = (0..steps).map(|_| p.step()).collect();
    let last = *outcomes.last().unwrap();
    if last == StepOutcome::TimeUp {
        assert_eq!((p.episodes(), p.falls()), (1, 0));
    } else {
        assert_eq!(p.falls(), p.episodes(), "{outcomes:?}");
    }
}

#[test]
fn a_policy_for_the_other_task_is_refused_with_the_reason() {
    let mut torque = Player::new(WalkerConfig::for_task(Task::Torque));
    let err = torque.load(untrained(Task::PdTarget)).unwrap_err();
    assert!(
        err.contains("pd-target task") && err.contains("torques"),
        "{err}"
    );
    assert!(!torque.has_policy(), "the refused policy was not kept");
    let err = torque.update(untrained(Task::PdTarget)).unwrap_err();
    assert!(err.contains("pd-target"), "{err}");

    let how = torque
        .load(untrained(Task::Torque))
        .expect("same task loads");
    assert!(how.contains("untrained"), "{how}");
    let mut pd = Player::new(WalkerConfig::for_task(Task::PdTarget));
    assert!(pd.load(untrained(Task::Torque)).is_err());
    assert!(pd.load(untrained(Task::PdTarget)).is_ok());
}

#[test]
fn old_files_without_a_task_read_as_pd_target_policies() {
    let f = untrained(Task::PdTarget);
    let mut v: serde_json::Value = serde_json::from_str(&f.to_json()).unwrap();
    v["env"].as_object_mut().unwrap().remove("task");
    let back = PolicyFile::from_json(&v.to_string()).expect("an old file reads");
    assert_eq!(back.course(), Task::PdTarget.into());
}

#[test]
fn the_camera_eases_after_the_torso() {
    let mut p = Player::new(WalkerConfig::default());
    p.env_mut().push([60.0, 0.0]);
    let mut gaps = Vec::new();
    for _ in 0..6 {
        p.step();
        gaps.push(p.env().distance() - p.camera());
    }
    assert!(
        gaps.iter().all(|g| *g > 0.0),
        "the camera trails a torso pushed forward: {gaps:?}"
    );
}

#[test]
fn a_push_moves_the_torso() {
    let run = |impulse: f64| {
        let mut p = Player::new(WalkerConfig::default());
        p.env_mut().push([impulse, 0.0]);
        for _ in 0..3 {
            p.step();
        }
        p.env().distance()
    };
    assert!(run(80.0) > run(0.0) + 0.05, "{} vs {}", run(80.0), run(0.0));
    assert!(run(-80.0) < run(0.0) - 0.05);
}

#[test]
fn gait_alternation_counts_steps_taken_in_turn() {
    let dt = 0.1;
    let mut g = GaitStats::default();
    // L down, R down, L down, R down: three alternations out of three.
    let pattern = [
        [true, false],
        [false, false],
        [false, true],
        [false, false],
        [true, false],
        [false, false],
        [false, true],
    ];
    for (i, c) in pattern.iter().enumerate() {
        g.record(dt, 0.1 * (i + 1) as f64, 0.1, *c, [0.0, 0.0]);
    }
    assert_eq!(g.touchdowns, 4);
    assert_eq!(g.touchdown_alternation, 1.0);
    assert!((g.speed - 1.0).abs() < 1e-12, "{}", g.speed);
    assert!((g.mean_tilt_deg - 0.1f64.to_degrees()).abs() < 1e-9);
    // Hopping on the left foot only: no alternation.
    let mut h = GaitStats::default();
    for i in 0..8 {
        h.record(dt, 0.0, 0.0, [i % 2 == 0, false], [0.0, 0.0]);
    }
    assert_eq!(h.touchdowns, 4);
    assert_eq!(h.touchdown_alternation, 0.0);
}

/// The shipped torque policy, as the page loads it.
fn shipped() -> PolicyFile {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/www/assets/walker-policy.json");
    PolicyFile::from_json(&std::fs::read_to_string(path).expect("the shipped policy"))
        .expect("the shipped policy reads")
}

#[test]
fn footprints_mark_each_touchdown_of_each_foot_and_nothing_else() {
    let mut p = Player::new(WalkerConfig::default());
    p.load(shipped()).expect("the shipped policy loads");
    // A naive reference: every off → on change of a foot's contact after at least MIN_SWING_S
    // off the ground, with the foot's x then.
    let dt = p.env().config().control_dt();
    let mut contacts = p.biped().unwrap().body().foot_contacts();
    let mut off_steps = [0usize; 2];
    let mut expected: Vec<Footprint> = Vec::new();
    let mut per_foot = [0usize; 2];
    // 19 s of the 20 s episode: no restart clears the prints on the way.
    let steps = (19.0 / p.env().config().control_dt()) as usize;
    for _ in 0..steps {
        assert_eq!(
            p.step(),
            StepOutcome::Running,
            "the shipped policy does not fall"
        );
        let now = p.biped().unwrap().body().foot_contacts();
        let poses = p.env().part_poses();
        for k in 0..2 {
            if now[k] && !contacts[k] && off_steps[k] as f64 * dt >= MIN_SWING_S - 1e-9 {
                expected.push(Footprint {
                    foot: k,
                    x: poses[FEET[k]].x,
                    time: p.env().time(),
                });
                per_foot[k] += 1;
            }
        }
        for k in 0..2 {
            off_steps[k] = if now[k] { 0 } else { off_steps[k] + 1 };
        }
        contacts = now;
        let kept: Vec<Footprint> = p.footprints().copied().collect();
        let tail = &expected[expected.len().saturating_sub(FOOTPRINTS_KEPT)..];
        assert_eq!(
            kept, tail,
            "the last {FOOTPRINTS_KEPT} touchdowns, oldest first"
        );
    }
    assert!(
        per_foot.iter().all(|&n| n >= 5),
        "both feet step in 19 s of walking: {per_foot:?}"
    );
    assert!(expected.len() > FOOTPRINTS_KEPT, "the list was bounded");
    // Walking forward, each foot's prints advance along the walk: nearly every one ahead of the
    // same foot's last (a policy may set a foot back a little now and then),
    // and together they cover the distance walked.
    for k in 0..2 {
        let xs: Vec<f64> = expected
            .iter()
            .filter(|f| f.foot == k)
            .map(|f| f.x)
            .collect();
        let ahead = xs.windows(2).filter(|w| w[1] > w[0]).count();
        assert!(
            ahead * 10 >= (xs.len() - 1) * 8,
            "foot {k}: {ahead} of {} prints ahead of the last: {xs:?}",
            xs.len() - 1
        );
        assert!(
            xs[xs.len() - 1] - xs[0] >= 0.8 * p.env().distance(),
            "foot {k}'s prints span the walk: {xs:?}, walked {} m",
            p.env().distance()
        );
    }
    p.restart();
    assert_eq!(
        p.footprints().len(),
        0,
        "a new episode starts with a clean floor"
    );
}

#[test]
fn a_foot_that_stays_down_leaves_no_more_prints() {
    // No policy on the PD task: the servos hold the middle pose and the walker stands.
    let mut p = Player::new(WalkerConfig::for_task(Task::PdTarget));
    let mut down_since = [None::<usize>; 2];
    let mut last = 0;
    for i in 0..60 {
        p.step();
        let c = p.biped().unwrap().body().foot_contacts();
        let n = p.footprints().len();
        for k in 0..2 {
            if !c[k] {
                down_since[k] = None;
            } else if down_since[k].is_none() {
                down_since[k] = Some(i);
            }
        }
        if i > 0 && down_since.iter().all(|d| d.is_some_and(|s| s < i)) {
            assert_eq!(
                n, last,
                "both feet stayed down at step {i}, yet a print was added"
            );
        }
        last = n;
    }
    assert!(
        down_since.iter().all(|d| d.is_some()),
        "the standing walker ends with both feet down: {down_since:?}"
    );
}

/// The page only plays the policies it ships, so their files leave the value network out
/// (`walker eval FILE --page-asset OUT`): nearly half of each file's bytes.
#[test]
fn the_shipped_policies_carry_no_value_network() {
    for name in [
        "walker-policy.json",
        "walker-policy-pd.json",
        "walker-policy-quadruped.json",
    ] {
        let path = format!("{}/www/assets/{name}", env!("CARGO_MANIFEST_DIR"));
        let text = std::fs::read_to_string(&path).expect("a shipped policy");
        let file = PolicyFile::from_json(&text).expect("it reads");
        assert!(file.agent.value.is_none(), "{name} carries a value network");
        assert!(text.len() < 60_000, "{name}: {} bytes", text.len());
    }
}
