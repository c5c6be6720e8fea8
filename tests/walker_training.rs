//! The walker's policy file and evaluation protocol.

use gae_explained::locomotion::{CourseConfig, POLICY_FILE_KIND, PolicyFile, default_train_config};
use gae_explained::rl::agent::Trainer;
use gae_explained::walker::walk_test::{eval_seeds, walked};
use gae_explained::walker::{Task, WalkerConfig};

fn untrained_file() -> PolicyFile {
    PolicyFile::untrained(Task::Torque, 3)
}

#[test]
fn policy_file_round_trips_exactly() {
    let f = untrained_file();
    let back = PolicyFile::from_json(&f.to_json()).expect("a written file reads back");
    assert_eq!(back, f);
}

#[test]
fn corrupt_truncated_and_wrong_files_are_refused_with_a_reason() {
    let text = untrained_file().to_json();
    let truncated = &text[..text.len() / 2];
    let err = PolicyFile::from_json(truncated).unwrap_err();
    assert!(err.contains("not a walker policy file"), "{err}");

    let wrong_kind = text.replacen(POLICY_FILE_KIND, "something-else", 1);
    let err = PolicyFile::from_json(&wrong_kind).unwrap_err();
    assert!(err.contains("kind"), "{err}");

    let mut f = untrained_file();
    f.format = 99;
    let err = PolicyFile::from_json(&f.to_json()).unwrap_err();
    assert!(err.contains("format 99"), "{err}");

    let mut f = untrained_file();
    f.agent.policy.mean.params.pop();
    let err = PolicyFile::from_json(&f.to_json()).unwrap_err();
    assert!(err.contains("do not match"), "{err}");

    let mut f = untrained_file();
    f.agent.policy.log_std[0] = f64::INFINITY;
    // JSON has no infinity: serde writes null, which must not parse as a number.
    assert!(PolicyFile::from_json(&f.to_json()).is_err());

    let other = {
        let mut t = default_train_config();
        t.policy_hidden = vec![4];
        t.symmetric_policy = None; // the walker's mirror map does not fit cart-pole
        let env = gae_explained::envs::cartpole::CartPole::new(10);
        Trainer::new(env, t, 1).agent().clone()
    };
    let mut f = untrained_file();
    f.agent = other;
    let err = PolicyFile::from_json(&f.to_json()).unwrap_err();
    assert!(err.contains("the walker needs"), "{err}");

    // A mirror map that is not a swap of the policy's inputs would index past them.
    let mut f = untrained_file();
    f.agent.policy.symmetry = Some(gae_explained::rl::mirror::Mirror {
        obs: vec![(40, 1.0)],
        act: vec![(0, 1.0)],
    });
    let err = PolicyFile::from_json(&f.to_json()).unwrap_err();
    assert!(err.contains("mirror map"), "{err}");
}

#[test]
fn evaluation_runs_the_real_env_on_fixed_seeds() {
    let f = untrained_file();
    let config = WalkerConfig {
        time_limit: 1.0,
        ..WalkerConfig::default()
    };
    let course = CourseConfig::Biped(config);
    let a = course.evaluate(&f.agent, 2);
    let b = course.evaluate(&f.agent, 2);
    assert_eq!(a, b, "evaluation is deterministic");
    assert_eq!(a.episodes.len(), 2);
    assert_eq!(
        a.episodes.iter().map(|e| e.seed).collect::<Vec<_>>(),
        eval_seeds(2)
    );
    for e in &a.episodes {
        assert!(
            e.time <= 1.0 + 1e-9,
            "episode ran past the limit: {}",
            e.time
        );
        if !e.fell {
            assert!(
                (e.time - 1.0).abs() < 1e-9,
                "no fall but ended at {} s",
                e.time
            );
        }
    }
    let mean = a.episodes.iter().map(|e| e.distance).sum::<f64>() / 2.0;
    assert_eq!(a.mean_distance, mean);
    assert!(!walked(&a), "an untrained policy does not walk 10 m in 1 s");
}
