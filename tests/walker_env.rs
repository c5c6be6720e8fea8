//! The walker environment, tested the way rapier tests its own scenes: fixed dt, step N times,
//! assert with a message.
// Native only: `wasm-pack test` compiles every test target for wasm32, where `render` is absent;
// the browser run of the same physics is compared in tests/walker_page.mjs.
#![cfg(not(target_arch = "wasm32"))]

use gae_explained::charts::walker::{Frame, draw_frame};
use gae_explained::envs::Env;
use gae_explained::rng;
use gae_explained::walker::body::{JOINTS, PARTS, total_mass};
use gae_explained::walker::env::action_to_target;
use gae_explained::walker::{ACT_DIM, OBS_DIM, Task, WalkerConfig, WalkerEnv};
use rand::RngExt;

fn random_actions(seed: u64, n: usize) -> Vec<[f64; ACT_DIM]> {
    let mut r = rng::seeded(seed);
    (0..n)
        .map(|_| std::array::from_fn(|_| r.random_range(-1.0..1.0)))
        .collect()
}

#[test]
fn body_is_human_scale() {
    let m = total_mass();
    assert!((60.0..=80.0).contains(&m), "total mass {m} kg");
    let leg: f64 = PARTS[1..4].iter().map(|p| p.height).sum();
    assert!((0.85..=0.98).contains(&leg), "leg length {leg} m");
    let env = WalkerEnv::new(WalkerConfig::default());
    let top = env
        .part_poses()
        .iter()
        .flat_map(|p| p.corners())
        .map(|c| c.1)
        .fold(f64::MIN, f64::max);
    assert!((1.6..=1.8).contains(&top), "standing height {top} m");
}

#[test]
fn dimensions_match_the_trait() {
    // Both tasks carry the gait clock's two numbers after the body's 19.
    let mut env = WalkerEnv::new(WalkerConfig::default());
    assert_eq!(env.observation_dim(), OBS_DIM + 2);
    assert_eq!(env.action_dim(), ACT_DIM);
    assert_eq!(env.reset(3).len(), OBS_DIM + 2);
    let s = env.step(&[0.0; ACT_DIM]);
    assert_eq!(s.observation.len(), OBS_DIM + 2, "step observation length");
    let pd = WalkerEnv::new(WalkerConfig::for_task(
        gae_explained::walker::Task::PdTarget,
    ));
    assert_eq!(pd.observation_dim(), OBS_DIM + 2);
    // Without the gait clock (sin φ, cos φ) the body's 19 alone.
    let plain = WalkerEnv::new(WalkerConfig {
        clock_period: 0.0,
        ..WalkerConfig::default()
    });
    assert_eq!(plain.observation_dim(), OBS_DIM);
}

#[test]
fn zero_action_falls_and_terminates() {
    let mut env = WalkerEnv::new(WalkerConfig::default());
    env.reset(11);
    let limit = 90; // 3 s at 30 Hz
    let end = (0..limit).find(|_| env.step(&[0.0; ACT_DIM]).terminated);
    let t = end.unwrap_or_else(|| panic!("zero action still standing after {limit} steps"));
    assert!(
        env.has_fallen(),
        "terminated at step {t} without having fallen"
    );
}

#[test]
fn joint_limits_hold_under_random_actions() {
    // Random full-scale torques make the body flail and crash onto its 1.5 kg feet, whose stops
    // then carry a 46 kg torso's impact: with 12 solver iterations the ankle limit gives up to
    // about 0.33 rad there (measured, with the ±0.15 rad starting poses; 0.26 with ±0.05,
    // which crash less hard), far more than under the servos, which hold the body up and never
    // push past a target inside the range (0.064 rad, from the same wider poses).
    for (task, tolerance) in [(Task::PdTarget, 0.08), (Task::Torque, 0.36)] {
        limits_hold(task, tolerance);
    }
}

fn limits_hold(task: Task, tolerance: f64) {
    let mut env = WalkerEnv::new(WalkerConfig::for_task(task));
    env.reset(5);
    let mut worst: f64 = 0.0;
    for (t, a) in random_actions(9, 300).iter().enumerate() {
        if env.step(a).terminated {
            env.reset(t as u64);
        }
        for (q, spec) in env.body().joint_angles().iter().zip(&JOINTS) {
            let over = (spec.limits[0] - q).max(q - spec.limits[1]);
            worst = worst.max(over);
            assert!(
                over < tolerance,
                "{task:?} step {t}: {} at {q:.3} rad outside {:?}",
                spec.name,
                spec.limits
            );
        }
    }
    println!("{task:?}: worst limit violation {worst:.4} rad");
}

#[test]
fn same_seed_and_actions_give_bit_identical_trajectories() {
    let actions = random_actions(21, 120);
    let run = || {
        let mut env = WalkerEnv::new(WalkerConfig::default());
        let mut trace = env.reset(42);
        for a in &actions {
            let s = env.step(a);
            trace.extend(&s.observation);
            trace.push(s.reward);
            if s.terminated {
                trace.extend(env.reset(43));
            }
        }
        trace.iter().map(|v| v.to_bits()).collect::<Vec<u64>>()
    };
    assert_eq!(
        run(),
        run(),
        "two runs with the same seed and actions differ"
    );
}

#[test]
fn different_seeds_start_differently() {
    let mut env = WalkerEnv::new(WalkerConfig::default());
    let a = env.reset(1);
    let b = env.reset(2);
    assert_ne!(a, b, "the initial perturbation does not depend on the seed");
}

#[test]
fn time_limit_truncates_without_terminating() {
    let config = WalkerConfig {
        time_limit: 0.2,
        ..WalkerConfig::for_task(Task::PdTarget)
    };
    let steps = config.max_steps();
    assert_eq!(steps, 6, "0.2 s at 30 Hz");
    let stand: [f64; ACT_DIM] = std::array::from_fn(|j| {
        let [lo, hi] = JOINTS[j].limits;
        2.0 * (0.0 - lo) / (hi - lo) - 1.0
    });
    let mut env = WalkerEnv::new(config);
    env.reset(0);
    for t in 1..=steps {
        let s = env.step(&stand);
        assert!(
            !s.terminated,
            "fell at step {t} while holding the standing pose"
        );
        assert_eq!(s.truncated, t == steps, "truncation flag at step {t}");
    }
}

#[test]
fn actions_map_onto_the_joint_ranges() {
    for (j, spec) in JOINTS.iter().enumerate() {
        assert_eq!(action_to_target(j, -1.0), spec.limits[0]);
        assert_eq!(action_to_target(j, 1.0), spec.limits[1]);
        assert_eq!(action_to_target(j, 7.0), spec.limits[1], "clamped");
        let mid = (spec.limits[0] + spec.limits[1]) / 2.0;
        assert!((action_to_target(j, 0.0) - mid).abs() < 1e-12);
        assert_eq!(action_to_target(j, f64::NAN), mid, "NaN holds the middle");
    }
}

#[test]
fn reward_is_forward_speed_minus_effort_plus_alive_minus_tilt() {
    for task in [Task::Torque, Task::PdTarget] {
        // The step reward has its own test (tests/walker_gait.rs).
        let config = WalkerConfig {
            step_reward: 0.0,
            ..WalkerConfig::for_task(task)
        };
        let mut env = WalkerEnv::new(config.clone());
        env.reset(4);
        // 7.0 is clamped to 1: the cost is on the applied (clamped) action.
        let a = [0.5, 0.5, 0.5, 0.5, 0.5, 7.0];
        let x0 = env.distance();
        let s = env.step(&a);
        let v = (env.distance() - x0) / config.control_dt();
        let tilt = env.body().torso_state()[2];
        let want = v - config.ctrl_cost * (5.0 * 0.25 + 1.0) + config.alive_bonus
            - config.upright_cost * tilt * tilt;

        assert!(
            (s.reward - want).abs() < 1e-12,
            "{task:?}: reward {} vs {want}",
            s.reward
        );
    }
}

#[test]
fn a_torque_turns_the_joint_it_is_applied_to() {
    // Lying still is not needed: compare a knee torque of either sign over a short time.
    let run = |sign: f64| {
        let mut env = WalkerEnv::new(WalkerConfig::default());
        env.reset(0);
        let mut a = [0.0; ACT_DIM];
        a[1] = sign; // left knee
        for _ in 0..4 {
            env.step(&a);
        }
        env.body().joint_angles()[1]
    };
    let (bend, straighten) = (run(-1.0), run(1.0));
    assert!(
        bend < straighten - 0.05,
        "knee after −τ {bend:.3} rad, after +τ {straighten:.3} rad"
    );
}

#[test]
fn the_pd_task_holds_a_pose_the_torque_task_does_not() {
    // The same action: a target angle for the servos, a torque for the torque task.
    let stand: [f64; ACT_DIM] = std::array::from_fn(|j| {
        let [lo, hi] = JOINTS[j].limits;
        2.0 * (0.0 - lo) / (hi - lo) - 1.0
    });
    let fell_within = |task: Task| {
        let mut env = WalkerEnv::new(WalkerConfig::for_task(task));
        env.reset(0);
        (1..=60).find(|_| env.step(&stand).terminated)
    };
    assert_eq!(
        fell_within(Task::PdTarget),
        None,
        "the servos hold the pose"
    );
    assert!(
        fell_within(Task::Torque).is_some(),
        "constant torques do not balance the body"
    );
}

#[test]
fn observations_are_finite_and_contacts_binary() {
    let mut env = WalkerEnv::new(WalkerConfig::default());
    env.reset(8);
    for a in random_actions(2, 200) {
        let s = env.step(&a);
        assert!(
            s.observation.iter().all(|v| v.is_finite()),
            "{:?}",
            s.observation
        );
        assert!(s.observation[17..19].iter().all(|&c| c == 0.0 || c == 1.0));
        if s.terminated {
            env.reset(1);
        }
    }
    assert_eq!(env.nonfinite_events(), 0);
}

#[test]
fn a_frame_renders_ground_marks_and_every_part() {
    let mut env = WalkerEnv::new(WalkerConfig::default());
    env.reset(0);
    for a in random_actions(3, 10) {
        env.step(&a);
    }
    let frame = Frame::of(&env);
    let ghost = frame.clone();
    let svg = gae_explained::render::svg_with(600, 300, |area| {
        draw_frame(area, &frame, None, &gae_explained::charts::Theme::default())
    })
    .expect("the frame draws");
    // Every limb is a shaded bar (rim and body), plus the trunk and neck: 2 × (4 leg + 2 foot
    // + 4 arm segments + 2) bars, and a head.
    let bars = svg.matches("<polyline").count();
    assert!(bars >= 2 * 12, "{bars} limb strokes");
    assert!(svg.matches("<circle").count() >= 10, "joints and head");
    let with_ghost = gae_explained::render::svg_with(600, 300, |area| {
        draw_frame(
            area,
            &frame,
            Some(&ghost),
            &gae_explained::charts::Theme::default(),
        )
    })
    .expect("the frame draws with a ghost");
    assert!(
        with_ghost.matches("<polyline").count() > bars,
        "the ghost is drawn"
    );
    assert!(with_ghost.contains("older policy"), "the ghost is labelled");
    assert!(
        svg.contains("0 m") && svg.contains("1 m"),
        "metre marks missing"
    );
    assert!(svg.contains("distance"), "caption missing");
}

#[test]
fn a_blown_up_state_is_reported_not_hidden() {
    let mut env = WalkerEnv::new(WalkerConfig::default());
    env.reset(6);
    env.step(&[0.0; ACT_DIM]);
    env.inject_fault();
    let s = env.step(&[0.0; ACT_DIM]);
    assert!(s.terminated, "a non-finite state must end the episode");
    assert!(
        s.observation.iter().any(|v| !v.is_finite()),
        "the observation must carry the non-finite value to the trainer"
    );
    assert_eq!(env.nonfinite_events(), 1);
    let o = env.reset(6);
    assert!(o.iter().all(|v| v.is_finite()), "a reset recovers");
}

#[test]
fn fingerprint_is_repeatable_and_written_for_the_browser_check() {
    let a = gae_explained::walker::env::trajectory_fingerprint(7, 60);
    assert_eq!(a, gae_explained::walker::env::trajectory_fingerprint(7, 60));
    assert_eq!(a.len(), 60);
    // The page test compares the browser's fingerprint with this file.
    std::fs::write("target/walker-fingerprint-native.txt", a.join(" "))
        .expect("target/ is writable");
}

#[test]
fn throughput_probe_counts_the_steps_it_ran() {
    // A fake clock that advances 1 ms per reading: the rates are then exactly steps / elapsed.
    let clock = std::cell::Cell::new(0.0);
    let now = || {
        clock.set(clock.get() + 1e-3);
        clock.get()
    };
    let t = gae_explained::locomotion::throughput::throughput(
        WalkerConfig::default(),
        &gae_explained::locomotion::default_train_config(),
        200,
        now,
    );
    assert!((t.env_steps_per_s - 200.0 / 1e-3).abs() < 1e-3, "{t:?}");
    let repeat = WalkerConfig::default().action_repeat as f64;
    assert!((t.physics_steps_per_s - repeat * t.env_steps_per_s).abs() < 1e-3);
    assert!((t.policy_steps_per_s - 200.0 / 1e-3).abs() < 1e-3);
}
