//! The quadruped, tested the way the walker's tests test the biped: fixed dt, step N times,
//! assert with a message that prints what was compared.

use gae_explained::envs::Env;
use gae_explained::locomotion::CourseConfig;
use gae_explained::quadruped::body::{
    HIP_X, JOINT_COUNT, JOINTS, PARTS, Quadruped, SHINS, STANDING, TORSO, total_mass,
};
use gae_explained::quadruped::env::trajectory_fingerprint;
use gae_explained::quadruped::train::{train_config, walked};
use gae_explained::quadruped::{ACT_DIM, OBS_DIM, QuadrupedConfig, QuadrupedEnv};
use gae_explained::rl::agent::{IterationReport, Trainer};
use gae_explained::rl::rollout::BatchSize;
use gae_explained::rng;
use gae_explained::walker::walk_test::{EpisodeResult, Evaluation};
use rand::RngExt;

fn random_actions(seed: u64, n: usize) -> Vec<[f64; ACT_DIM]> {
    let mut r = rng::seeded(seed);
    (0..n)
        .map(|_| std::array::from_fn(|_| r.random_range(-1.0..1.0)))
        .collect()
}

fn still() -> QuadrupedConfig {
    QuadrupedConfig {
        init_noise: 0.0,
        ..QuadrupedConfig::default()
    }
}

#[test]
fn body_matches_its_table() {
    let m = total_mass();
    assert!((m - 34.0).abs() < 1e-12, "total mass {m} kg, table says 34");
    assert_eq!(PARTS.len(), 9, "torso and four two-part legs");
    assert_eq!(JOINTS.len(), 8, "the paper's 8 actuated joints");
    let leg = PARTS[1].height + PARTS[2].height;
    assert!((leg - 0.52).abs() < 1e-12, "leg length {leg} m");
    let body = Quadruped::new(0.0, &STANDING, [0.0; 2], 2.0);
    let [_, y, pitch, ..] = body.torso_state();
    assert!((0.58..0.63).contains(&y), "standing torso centre {y} m");
    assert_eq!(pitch, 0.0);
    // Two legs hang from the front of the torso and two from the back.
    let poses = body.poses();
    for (leg, shin) in SHINS.iter().enumerate() {
        let (x, side) = (poses[*shin].x, if leg < 2 { 1.0 } else { -1.0 });
        assert!(
            (x - side * HIP_X).abs() < 0.1,
            "foot {leg} at x = {x:.3}, its hip at {}",
            side * HIP_X
        );
    }
    // Each foot's lowest corner is on the ground line (5 mm above), the torso well clear.
    let lowest = |i: usize| {
        poses[i]
            .corners()
            .iter()
            .map(|c| c.1)
            .fold(f64::INFINITY, f64::min)
    };
    for s in SHINS {
        assert!(
            (lowest(s) - 0.005).abs() < 0.01,
            "foot {s} at {}",
            lowest(s)
        );
    }
    assert!(lowest(TORSO) > 0.4, "torso bottom {}", lowest(TORSO));
}

#[test]
fn with_no_torque_the_body_sags_onto_its_knee_stops_and_stands_there() {
    // Gravity folds every leg until its knee reaches its stop (front 1.5 rad, hind −1.5 rad);
    // the body then stands on the stops, level, at 0.50 m: above the 0.45 m fall line.
    let mut env = QuadrupedEnv::new(still());
    env.reset(0);
    for t in 0..150 {
        let s = env.step(&[0.0; ACT_DIM]);
        assert!(!s.terminated, "zero torque fell at step {t}");
    }
    let [_, y, pitch, ..] = env.body().torso_state();
    println!("after 5 s: torso at {y:.3} m, pitch {pitch:.4} rad");
    assert!((0.47..0.53).contains(&y), "rests at {y} m");
    assert!(pitch.abs() < 0.02, "pitch {pitch}");
    let q = env.body().joint_angles();
    for (j, spec) in JOINTS.iter().enumerate().filter(|(_, s)| s.name == "knee") {
        let stop = if spec.limits[1] > 1.0 {
            spec.limits[1]
        } else {
            spec.limits[0]
        };
        assert!(
            (q[j] - stop).abs() < 0.05,
            "knee {j} at {} rad, stop {stop}",
            q[j]
        );
    }
    // Slightly heavier (a fall line above 0.5 m) it would count as fallen.
    let mut env = QuadrupedEnv::new(QuadrupedConfig {
        fall_height: 0.52,
        ..still()
    });
    env.reset(0);
    let end = (0..90).find(|_| env.step(&[0.0; ACT_DIM]).terminated);
    assert!(
        end.is_some(),
        "sagged past 0.52 m without ending the episode"
    );
}

#[test]
fn the_peak_torques_hold_the_standing_pose() {
    // A PD controller on the standing pose, capped at the table's peaks, keeps the body up for
    // 5 s: the motors are strong enough to stand. (Its torque is held for each 1/30 s control
    // step, so stiffer gains ring: 150 N·m/rad already shakes the body down.)
    let mut env = QuadrupedEnv::new(still());
    env.reset(0);
    for t in 0..150 {
        let (q, w) = (env.body().joint_angles(), env.body().joint_speeds());
        let u: Vec<f64> = (0..JOINT_COUNT)
            .map(|j| (100.0 * (STANDING[j] - q[j]) - 3.0 * w[j]) / JOINTS[j].max_torque)
            .collect();
        let s = env.step(&u);
        assert!(!s.terminated, "fell at step {t}");
    }
    let y = env.body().torso_state()[1];
    assert!(y > 0.55, "held at {y} m");
}

#[test]
fn joint_limits_hold_under_random_actions() {
    let mut env = QuadrupedEnv::new(QuadrupedConfig::default());
    env.reset(5);
    let mut worst: f64 = 0.0;
    for (t, a) in random_actions(9, 600).iter().enumerate() {
        if env.step(a).terminated {
            env.reset(t as u64);
        }
        // Full random torques and hard landings push the stops by up to 0.23 rad (measured;
        // the biped's torque task allows 0.36).
        for (q, spec) in env.body().joint_angles().iter().zip(&JOINTS) {
            let over = (spec.limits[0] - q).max(q - spec.limits[1]);
            worst = worst.max(over);
            assert!(
                over < 0.3,
                "step {t}: {} at {q:.3} rad outside {:?}",
                spec.name,
                spec.limits
            );
        }
    }
    println!("worst limit violation {worst:.4} rad");
}

fn trace(seed: u64, actions: &[[f64; ACT_DIM]]) -> Vec<u64> {
    let mut env = QuadrupedEnv::new(QuadrupedConfig::default());
    let mut trace = env.reset(seed);
    for (t, a) in actions.iter().enumerate() {
        let s = env.step(a);
        trace.extend(&s.observation);
        trace.push(s.reward);
        if s.terminated || s.truncated {
            trace.extend(env.reset(seed + 1 + t as u64));
        }
    }
    trace.iter().map(|v| v.to_bits()).collect()
}

#[test]
fn same_seed_and_actions_give_bit_identical_trajectories() {
    let actions = random_actions(21, 200);
    let a = trace(42, &actions);
    assert_eq!(a, trace(42, &actions), "same seed, different bits");
    assert_ne!(a, trace(43, &actions), "the seed changes nothing");
    let mut env = QuadrupedEnv::new(QuadrupedConfig::default());
    assert_ne!(
        env.reset(1),
        env.reset(2),
        "starts do not depend on the seed"
    );
    // Without noise every seed starts from the same pose.
    let mut env = QuadrupedEnv::new(still());
    assert_eq!(env.reset(1), env.reset(2));
}

#[test]
fn the_fingerprint_is_repeatable_and_depends_on_the_seed() {
    let a = trajectory_fingerprint(7, 40);
    assert_eq!(a.len(), 40);
    assert!(a.iter().all(|h| h.len() == 48), "{:?}", a[0]);
    assert_eq!(a, trajectory_fingerprint(7, 40));
    assert_ne!(a, trajectory_fingerprint(8, 40));
}

#[test]
fn dimensions_match_the_trait() {
    let mut env = QuadrupedEnv::new(QuadrupedConfig::default());
    assert_eq!(
        (env.observation_dim(), env.action_dim()),
        (OBS_DIM, ACT_DIM)
    );
    assert_eq!((OBS_DIM, ACT_DIM), (25, 8));
    assert_eq!(env.reset(3).len(), OBS_DIM);
    assert_eq!(env.step(&[0.0; ACT_DIM]).observation.len(), OBS_DIM);
    // Short, long and non-finite actions count as zeros beyond what is given.
    assert_eq!(env.step(&[0.1]).observation.len(), OBS_DIM);
    assert_eq!(env.step(&[f64::NAN; 12]).observation.len(), OBS_DIM);
}

#[test]
fn the_reward_is_its_four_terms_on_a_recorded_step() {
    let cfg = QuadrupedConfig::default();
    let mut env = QuadrupedEnv::new(cfg.clone());
    env.reset(7);
    let action = [0.9, -0.4, 2.0, 0.3, -0.7, 0.0, 0.5, -3.0];
    let clamped: Vec<f64> = action.iter().map(|a: &f64| a.clamp(-1.0, 1.0)).collect();
    let mut landed = false;
    for t in 0..60 {
        let x0 = env.body().torso_state()[0];
        let s = env.step(&action);
        let terms = env.last_reward_terms().expect("a finite step has terms");
        let body = env.body();
        let weight = total_mass() * 9.81;
        let impact: f64 = body
            .contact_forces()
            .iter()
            .map(|f| (f / weight).powi(2))
            .sum();
        let effort: f64 = clamped.iter().map(|a| a * a).sum();
        let expected = [
            (body.torso_state()[0] - x0) * 30.0,
            -0.01 * effort,
            -0.01 * impact,
            0.5,
        ];
        let got = [terms.forward, terms.control, terms.impact, terms.alive];
        for (g, e) in got.iter().zip(&expected) {
            assert!(
                (g - e).abs() < 1e-9,
                "step {t}: terms {got:?}, formula {expected:?}"
            );
        }
        assert_eq!(s.reward, terms.total(), "step {t}");
        assert!(
            (s.reward - expected.iter().sum::<f64>()).abs() < 1e-9,
            "step {t}: reward {} against {expected:?}",
            s.reward
        );
        // Standing, the feet carry about the body's weight: the impact term is not zero.
        landed |= body.foot_contacts().iter().any(|&c| c) && impact > 0.05;
        if s.terminated {
            break;
        }
    }
    assert!(landed, "the contact forces never registered");
}

#[test]
fn standing_still_the_contact_forces_carry_the_weight() {
    let mut body = Quadruped::new(0.0, &STANDING, [0.0; 2], 2.0);
    body.set_dt(1.0 / 30.0);
    body.set_solver_iterations(12);
    for _ in 0..150 {
        body.step();
    }
    // Folded onto its stops and at rest: the ground holds up all 34 kg.
    let total: f64 = body.contact_forces().iter().sum();
    let weight = total_mass() * 9.81;
    assert!(
        (total - weight).abs() < 0.05 * weight,
        "contact forces {total:.1} N against a weight of {weight:.1} N"
    );
}

#[test]
fn the_fall_conditions_trigger() {
    // Fallen by height: a fall line above the standing torso ends the first step.
    let mut env = QuadrupedEnv::new(QuadrupedConfig {
        fall_height: 0.7,
        ..still()
    });
    env.reset(0);
    let s = env.step(&[0.0; ACT_DIM]);
    assert!(s.terminated && !s.truncated && env.has_fallen());
    // Fallen by pitch: any pitch beyond a tiny limit, from a start pitched by the noise.
    let mut env = QuadrupedEnv::new(QuadrupedConfig {
        fall_tilt: 1e-3,
        ..QuadrupedConfig::default()
    });
    env.reset(3);
    let pitch = env.body().torso_state()[2];
    assert!(pitch.abs() > 1e-3, "start pitch {pitch}");
    assert!(
        env.step(&[0.0; ACT_DIM]).terminated,
        "pitch {pitch} not a fall"
    );
    // Standing under the default limits is not a fall; the time limit truncates.
    let mut env = QuadrupedEnv::new(QuadrupedConfig {
        time_limit: 0.2,
        ..still()
    });
    env.reset(0);
    assert!(!env.has_fallen());
    let ends: Vec<(bool, bool)> = (0..6)
        .map(|_| {
            let s = env.step(&[0.0; ACT_DIM]);
            (s.terminated, s.truncated)
        })
        .collect();
    assert_eq!(ends[5], (false, true), "{ends:?}");
    assert!(ends[..5].iter().all(|e| *e == (false, false)), "{ends:?}");
}

#[test]
fn a_non_finite_step_is_reported_and_counted() {
    let mut env = QuadrupedEnv::new(QuadrupedConfig::default());
    env.inject_fault();
    env.reset(1);
    let s = env.step(&[0.0; ACT_DIM]);
    assert!(s.terminated && s.reward.is_nan() && s.observation[0].is_nan());
    assert_eq!(env.nonfinite_events(), 1);
    assert!(env.last_reward_terms().is_none());
    env.reset(2);
    assert!(env.step(&[0.0; ACT_DIM]).reward.is_finite());
}

fn short_run(threads: usize) -> (Vec<IterationReport>, String) {
    let mut cfg = train_config();
    cfg.batch = BatchSize::Steps(400);
    let env = || QuadrupedEnv::new(QuadrupedConfig::default());
    let mut t = Trainer::new(env(), cfg, 5);
    t.set_collectors((1..threads).map(|_| env()).collect());
    let reports = (0..2).map(|_| t.iterate()).collect();
    (reports, t.agent().to_json())
}

#[test]
fn a_short_training_run_is_bit_reproducible_on_any_thread_count() {
    let one = short_run(1);
    assert_eq!(one, short_run(1), "same seed, different run");
    assert_eq!(
        one,
        short_run(2),
        "a second collecting thread changed the run"
    );
    assert!(one.0.iter().all(|r| r.steps == 400 && r.episodes > 0));
    assert!(one.0.iter().all(|r| r.mean_return.is_finite()));
}

fn episode(distance: f64, fell: bool) -> EpisodeResult {
    EpisodeResult {
        gait: Default::default(),
        seed: 0,
        distance,
        fell,
        time: 20.0,
        total_reward: 0.0,
        head_low: None,
    }
}

#[test]
fn it_walks_with_ten_metres_on_average_and_no_fall() {
    let ev = |eps: Vec<EpisodeResult>| walked(&Evaluation::of(eps));
    assert!(ev(vec![episode(12.0, false), episode(8.0, false)]));
    assert!(
        !ev(vec![episode(12.0, false), episode(7.0, false)]),
        "9.5 m"
    );
    assert!(
        !ev(vec![episode(30.0, false), episode(12.0, true)]),
        "a fall"
    );
    assert!(!ev(vec![]), "no episodes");
    // An untrained policy stands or stumbles, it does not walk.
    let t = Trainer::new(
        QuadrupedEnv::new(QuadrupedConfig::default()),
        train_config(),
        1,
    );
    let e = CourseConfig::Quadruped(QuadrupedConfig::default()).evaluate(t.agent(), 2);
    assert_eq!(e.episodes.len(), 2);
    assert!(
        !walked(&e),
        "untrained: {} m, {} falls",
        e.mean_distance,
        e.falls
    );
}

#[test]
fn the_cli_trains_evaluates_and_saves_an_agent() {
    let out = std::env::temp_dir().join(format!("quadruped-agent-{}.json", std::process::id()));
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_walker"))
        .args([
            "quadruped",
            "--iters",
            "1",
            "--batch",
            "300",
            "--eval-every",
            "1",
        ])
        .arg("--out")
        .arg(&out)
        .output()
        .expect("the walker binary runs");
    let text = String::from_utf8_lossy(&run.stdout);
    assert!(
        run.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(text.contains("quadruped seed 1: 1 iterations"), "{text}");
    assert!(text.contains("does not walk"), "{text}");
    let saved = std::fs::read_to_string(&out).expect("the agent was written");
    let agent = gae_explained::rl::agent::Agent::from_json(&saved).expect("it loads back");
    assert_eq!(agent.policy.obs_dim(), OBS_DIM);
    std::fs::remove_file(&out).ok();
}
