//! The gait measures on touchdown sequences with known answers, and the walk test: a walk
//! passes, a skip fails, and the two policies shipped before the test existed (both skips,
//! kept in tests/fixtures/) fail it although they cover the distance without falling.

use gae_explained::envs::Env;
use gae_explained::locomotion::PolicyFile;
use gae_explained::walker::WalkerEnv;
use gae_explained::walker::gait::GaitStats;
use gae_explained::walker::walk_test::WALK_TEST;
use gae_explained::walker::walk_test::{Evaluation, eval_seeds, failures, walked};

/// Feeds `(contacts, feet_x)` steps of 0.1 s, the torso moving 0.1 m a step.
fn gait_of(steps: &[([bool; 2], [f64; 2])]) -> GaitStats {
    let mut g = GaitStats::default();
    for (i, (c, x)) in steps.iter().enumerate() {
        g.record(0.1, 0.1 * (i + 1) as f64, 0.0, *c, *x);
    }
    g
}

const T: bool = true;
const F: bool = false;

/// Left lands in front, then right lands in front, twice: the legs pass at every step.
const WALK: [([bool; 2], [f64; 2]); 8] = [
    ([T, F], [0.3, 0.0]), // left lands ahead
    ([T, F], [0.3, 0.1]),
    ([T, T], [0.3, 0.6]), // right lands ahead: the lead changes
    ([F, T], [0.4, 0.6]),
    ([T, T], [0.9, 0.6]), // left lands ahead: changes
    ([T, F], [0.9, 0.7]),
    ([T, T], [0.9, 1.2]), // right lands ahead: changes
    ([F, T], [1.0, 1.2]),
];

fn walk() -> GaitStats {
    gait_of(&WALK)
}

/// The right leg always in front: it lands ahead, the left lands behind it.
const SKIP: [([bool; 2], [f64; 2]); 8] = [
    ([F, T], [0.0, 0.4]), // right lands ahead
    ([T, T], [0.1, 0.4]), // left lands behind
    ([T, F], [0.3, 0.6]),
    ([T, T], [0.3, 0.8]), // right lands ahead: same leading foot
    ([F, T], [0.4, 0.8]),
    ([T, T], [0.5, 0.8]), // left lands behind
    ([T, F], [0.6, 1.0]),
    ([T, T], [0.6, 1.2]), // right lands ahead: same leading foot
];

fn skip() -> GaitStats {
    gait_of(&SKIP)
}

#[test]
fn a_walk_lands_the_front_foot_and_changes_the_lead_at_every_step() {
    let g = walk();
    assert_eq!(g.touchdowns, 4);
    assert_eq!(g.front_touchdowns, 4);
    assert_eq!((g.lead_changes, g.lead_pairs), (3, 3));
    assert_eq!(g.ahead_fraction, 1.0);
    assert_eq!(g.lead_change_fraction, 1.0);
    assert_eq!(g.steps_in_front, [4, 4]);
    assert_eq!(g.front_share, [0.5, 0.5]);
    assert_eq!(g.touchdown_alternation, 1.0);
    assert!((g.speed - 1.0).abs() < 1e-12, "{}", g.speed);
}

#[test]
fn a_skip_alternates_its_touchdowns_but_keeps_one_foot_in_front() {
    let g = skip();
    assert_eq!(g.touchdowns, 5);
    assert_eq!(g.front_touchdowns, 3);
    assert_eq!((g.lead_changes, g.lead_pairs), (0, 2));
    assert_eq!(g.ahead_fraction, 0.6);
    assert_eq!(g.lead_change_fraction, 0.0);
    assert_eq!(g.front_share, [0.0, 1.0]);
    // The old touchdown-order measure cannot tell it from the walk: both alternate fully.
    assert_eq!(g.touchdown_alternation, walk().touchdown_alternation);
    assert_eq!(g.touchdown_alternation, 1.0);
}

#[test]
fn merged_episodes_pool_their_counts_and_no_pair_spans_two_episodes() {
    let mut g = walk();
    g.merge(&skip());
    assert_eq!(g.touchdowns, 9);
    assert_eq!(g.front_touchdowns, 7);
    assert_eq!((g.lead_changes, g.lead_pairs), (3, 5));
    assert_eq!(g.ahead_fraction, 7.0 / 9.0);
    assert_eq!(g.lead_change_fraction, 3.0 / 5.0);
    assert_eq!(g.front_share, [4.0 / 16.0, 12.0 / 16.0]);
    // The walk ends with the right foot's touchdown, the skip starts with one: pooled, that is
    // still not a repeat of the lead (it would make 6 pairs).
    let mut two_skips = skip();
    two_skips.merge(&skip());
    assert_eq!((two_skips.lead_changes, two_skips.lead_pairs), (0, 4));
}

#[test]
fn the_walk_test_passes_a_walk_and_fails_a_skip_a_fall_or_a_short_walk() {
    let w = walk();
    assert!(WALK_TEST.passes(10.0, 0, &w));
    assert!(!WALK_TEST.passes(9.99, 0, &w), "too short");
    assert!(!WALK_TEST.passes(20.0, 1, &w), "a fall");
    let why = WALK_TEST.failures(20.0, 0, &skip());
    assert_eq!(why.len(), 4, "{why:?}");
    assert!(why[0].contains("landing foot ahead at 60 %"), "{why:?}");
    assert!(why[1].contains("leading foot changes at 0 %"), "{why:?}");
    // Each foot's share of the front: 35 % and 65 % are in, just outside is out.
    let share = |left: usize| {
        let mut g = w;
        g.steps = 100;
        g.steps_in_front = [left, 100 - left];
        g.merge(&GaitStats::default());
        WALK_TEST.passes(10.0, 0, &g)
    };
    assert!(share(35) && share(65) && share(50));
    assert!(!share(34) && !share(66));
}

/// A policy file of the repository, by its path from the crate's root.
fn policy_file(path: &str) -> PolicyFile {
    let path = format!("{}/{path}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    PolicyFile::from_json(&text).unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn fixture(name: &str) -> PolicyFile {
    policy_file(&format!("tests/fixtures/{name}"))
}

/// What an old shipped policy's five evaluation episodes counted: touchdowns, those with the
/// landing foot ahead, (lead changes, front-foot touchdowns after an episode's first), and the
/// control steps with the left and the right foot in front.
struct SkipCounts {
    touchdowns: usize,
    ahead: usize,
    leads: (usize, usize),
    in_front: [usize; 2],
}

/// The fixture covers the distance without a fall, and the old walk test passed it, but it
/// skips: the counts are exactly `want`, and the walk test now fails it.
fn skips_and_fails_the_walk_test(name: &str, want: SkipCounts) {
    let f = fixture(name);
    let ev = f.env.evaluate(&f.agent, 5);
    let g = &ev.gait;
    assert_eq!(ev.falls, 0);
    assert!(ev.mean_distance >= 10.0, "{}", ev.mean_distance);
    assert_eq!(g.touchdowns, want.touchdowns, "{g:?}");
    assert_eq!(g.front_touchdowns, want.ahead, "{g:?}");
    assert_eq!((g.lead_changes, g.lead_pairs), want.leads, "{g:?}");
    assert_eq!(g.steps_in_front, want.in_front, "{g:?}");
    assert!(!walked(&ev), "{:?}", failures(&ev));
}

/// The torque policy shipped until the walk test: 347 touchdowns, 172 with the landing foot
/// ahead (49.6 %); of the 167 front-foot touchdowns after an episode's first, 3 by the other
/// foot (1.8 %); the left foot in front for 3 of 3,000 control steps.
#[test]
fn the_old_shipped_torque_policy_skips_and_fails_the_walk_test() {
    skips_and_fails_the_walk_test(
        "walker-policy-torque-skip.json",
        SkipCounts {
            touchdowns: 347,
            ahead: 172,
            leads: (3, 167),
            in_front: [3, 2997],
        },
    );
}

/// The PD-target policy shipped until the walk test, the same skip: 388 touchdowns, 168 with
/// the landing foot ahead (43.3 %), the leading foot never changes, and the right foot is in
/// front at every control step.
#[test]
fn the_old_shipped_pd_policy_skips_and_fails_the_walk_test() {
    skips_and_fails_the_walk_test(
        "walker-policy-pd-skip.json",
        SkipCounts {
            touchdowns: 388,
            ahead: 168,
            leads: (0, 163),
            in_front: [0, 3000],
        },
    );
}

/// The gait clock's two observations are sin φ and cos φ of φ = 2π t / period, and the mirror
/// map swaps the legs and moves the clock half a period on.
#[test]
fn the_clock_reads_its_phase_and_the_mirror_swaps_the_legs() {
    use gae_explained::envs::Env;
    use gae_explained::walker::env::mirror_map;
    use gae_explained::walker::{ACT_DIM, OBS_DIM, WalkerConfig, WalkerEnv};
    let config = WalkerConfig {
        clock_period: 0.8,
        ..WalkerConfig::default()
    };
    let mut env = WalkerEnv::new(config.clone());
    let first = env.reset(5);
    assert_eq!(&first[OBS_DIM..], &[0.0, 1.0]);
    let mut obs = first.clone();
    for _ in 0..7 {
        obs = env.step(&[0.1; ACT_DIM]).observation;
    }
    let phase = 2.0 * std::f64::consts::PI * (7.0 * config.control_dt() / config.clock_period);
    assert!((obs[OBS_DIM] - phase.sin()).abs() < 1e-12);
    assert!((obs[OBS_DIM + 1] - phase.cos()).abs() < 1e-12);

    let m = mirror_map(&config);
    assert!(m.is_involution(OBS_DIM + 2, ACT_DIM));
    let mirrored = m.observations(&obs);
    assert_eq!(
        &mirrored[..5],
        &obs[..5],
        "the torso is its own mirror image"
    );
    assert_eq!(
        &mirrored[5..8],
        &obs[8..11],
        "left joint angles from the right's"
    );
    assert_eq!(
        &mirrored[14..17],
        &obs[11..14],
        "right joint speeds from the left's"
    );
    assert_eq!([mirrored[17], mirrored[18]], [obs[18], obs[17]], "contacts");
    assert_eq!(
        [mirrored[OBS_DIM], mirrored[OBS_DIM + 1]],
        [-obs[OBS_DIM], -obs[OBS_DIM + 1]],
        "half a period on"
    );
    assert_eq!(
        m.actions(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]),
        vec![4.0, 5.0, 6.0, 1.0, 2.0, 3.0]
    );
    assert!(mirror_map(&WalkerConfig::default()).is_involution(OBS_DIM + 2, ACT_DIM));
    let plain = WalkerConfig {
        clock_period: 0.0,
        ..WalkerConfig::default()
    };
    assert!(mirror_map(&plain).is_involution(OBS_DIM, ACT_DIM));
}

/// The step reward's counter on the two sequences above: every front-foot touchdown of the
/// walk is a step (4); the skip makes one (its first), then only repeats its lead and lands
/// its rear foot behind.
#[test]
fn a_walk_takes_a_step_at_every_touchdown_and_a_skip_only_once() {
    use gae_explained::walker::gait::StepCounter;
    let count = |steps: &[([bool; 2], [f64; 2])]| {
        let mut c = StepCounter::new([false, false]);
        steps
            .iter()
            .map(|(k, x)| c.update(*k, *x))
            .collect::<Vec<_>>()
    };
    assert_eq!(count(&WALK), vec![1, 0, 1, 0, 1, 0, 1, 0]);
    // The skip's rear foot lands behind twice: −1 each.
    assert_eq!(count(&SKIP), vec![1, -1, 0, 0, 0, -1, 0, 0]);
    // Feet already down at the start are not touchdowns.
    let mut c = StepCounter::new([true, true]);
    assert_eq!(c.update([true, true], [0.3, 0.0]), 0);
}

/// In the real environment the step reward is paid (or taken) exactly as the counter counts.
#[test]
fn the_environment_pays_the_step_reward_at_each_step() {
    use gae_explained::envs::Env;
    use gae_explained::walker::env::STEP_REWARD;
    use gae_explained::walker::gait::StepCounter;
    use gae_explained::walker::{WalkerConfig, WalkerEnv};
    let with = WalkerConfig::default();
    assert_eq!(with.step_reward, STEP_REWARD, "the torque task's default");
    let without = WalkerConfig {
        step_reward: 0.0,
        ..with.clone()
    };
    let (mut a, mut b) = (WalkerEnv::new(with.clone()), WalkerEnv::new(without));
    a.reset(2);
    b.reset(2);
    let mut counter = StepCounter::new(a.body().foot_contacts());
    let mut gait = GaitStats::default();
    for t in 0..120 {
        // Legs swinging in opposite phase, as in a walk.
        let s = if (t / 9) % 2 == 0 { 0.7 } else { -0.7 };
        let act = [s, -0.3, 0.0, -s, -0.3, 0.0];
        let (ra, rb) = (a.step(&act), b.step(&act));
        let steps = counter.update(a.body().foot_contacts(), a.body().feet_x());
        assert_eq!(
            ra.reward,
            rb.reward + with.step_reward * steps as f64,
            "step {t}"
        );
        let body = a.body();
        gait.record(0.0, 0.0, 0.0, body.foot_contacts(), body.feet_x());
        if ra.terminated {
            break;
        }
    }
    assert!(
        gait.touchdowns >= 2,
        "the feet landed {} times",
        gait.touchdowns
    );
}

/// The best screened candidate (seed 1, 200 iterations with `--step-reward 15`, kept as a
/// fixture, not shipped): its legs take turns in front, far from the skip, but it limps, with
/// the left foot in front 72 % of the time, so it still fails the walk test's 35–65 % bound on
/// that one measure.
#[test]
fn the_step_reward_candidate_takes_turns_but_limps() {
    let f = fixture("walker-policy-torque-step-reward.json");
    let ev = f.env.evaluate(&f.agent, 5);
    let g = &ev.gait;
    assert_eq!(ev.falls, 0);
    assert!(ev.mean_distance >= 15.0, "{}", ev.mean_distance);
    assert!(g.ahead_fraction >= 0.9, "{g:?}");
    assert!(g.lead_change_fraction >= 0.9, "{g:?}");
    assert!(g.mean_tilt_deg <= 15.0, "{g:?}");
    assert_eq!(g.touchdowns, 310, "{g:?}");
    assert!((g.front_share[0] - 0.721).abs() < 0.001, "{g:?}");
    let why = failures(&ev);
    assert_eq!(why.len(), 2, "{why:?}");
    assert!(why[0].starts_with("left foot in front 72 %"), "{why:?}");
}

/// A shipped policy's evaluation, after checking the targets set for shipped policies: a
/// symmetric policy that passes the walk test with no fall, ≥ 15 m, the landing foot ahead and
/// the leading foot changing at ≥ 90 %, each foot in front 40–60 % of the time, tilt ≤ 15°.
fn meets_the_shipped_targets(f: &PolicyFile) -> Evaluation {
    assert!(f.agent.policy.symmetry.is_some(), "a symmetric policy");
    let ev = f.env.evaluate(&f.agent, 5);
    assert!(walked(&ev), "{:?}", failures(&ev));
    let g = &ev.gait;
    assert_eq!(ev.falls, 0);
    assert!(ev.mean_distance >= 15.0, "{}", ev.mean_distance);
    assert!(g.ahead_fraction >= 0.9, "{g:?}");
    assert!(g.lead_change_fraction >= 0.9, "{g:?}");
    assert!((0.4..=0.6).contains(&g.front_share[0]), "{g:?}");
    assert!(g.mean_tilt_deg <= 15.0, "{g:?}");
    ev
}

/// The shipped torque policy (seed 5, 520 iterations of the torque task's defaults: the
/// symmetric policy, the gait clock, the step reward and the wider starting poses) walks, and
/// meets the shipped policy's targets: its legs take turns in front.
#[test]
fn the_shipped_torque_policy_walks_with_its_legs_taking_turns() {
    let f = policy_file("www/assets/walker-policy.json");
    assert_eq!((f.training.seed, f.training.iterations), (5, 520));
    let ev = meets_the_shipped_targets(&f);
    let g = &ev.gait;
    // 420 touchdowns, the landing foot ahead at 409 (97.4 %); of the 404 front-foot pairs, 369
    // (91.3 %) by the other foot than the previous one.
    assert_eq!(
        (
            g.touchdowns,
            g.front_touchdowns,
            g.lead_pairs,
            g.lead_changes
        ),
        (420, 409, 404, 369),
        "{g:?}"
    );
    // The file's own record of its evaluation is the one measured here.
    let saved = f
        .training
        .evaluation
        .as_ref()
        .map(|e| e.gait)
        .expect("a recorded evaluation");
    assert_eq!(
        (
            saved.touchdowns,
            saved.lead_changes,
            saved.steps_in_front,
            saved.mean_tilt_deg
        ),
        (
            g.touchdowns,
            g.lead_changes,
            g.steps_in_front,
            g.mean_tilt_deg
        )
    );
}

/// The shipped PD-target policy (seed 1, 200 iterations of the PD task's defaults, which make
/// the same three changes and start from the same wider poses as the torque task) walks, and
/// meets the shipped policy's targets.
#[test]
fn the_shipped_pd_policy_walks_with_its_legs_taking_turns() {
    let f = policy_file("www/assets/walker-policy-pd.json");
    assert_eq!(
        f.walker().unwrap().task,
        gae_explained::walker::Task::PdTarget
    );
    assert_eq!((f.training.seed, f.training.iterations), (1, 200));
    let g = meets_the_shipped_targets(&f).gait;
    assert_eq!((g.touchdowns, g.front_touchdowns), (571, 564), "{g:?}");
}

/// Every front-foot touchdown of the shipped torque policy that repeats the previous leading
/// foot is a rebound: the foot was off the ground for at most two control steps (67 ms) after
/// landing. Counting only touchdowns after a swing of at least 0.1 s (as the replay's
/// footprints do), its leading foot changes at every step, while the skip's never does.
#[test]
fn the_shipped_policy_misses_a_lead_change_only_when_a_foot_rebounds() {
    fn leads(f: &PolicyFile) -> (usize, usize, usize, usize) {
        let (mut repeats, mut rebounds, mut pairs, mut changes) = (0, 0, 0, 0);
        for seed in eval_seeds(5) {
            let mut env = WalkerEnv::new(f.walker().unwrap().clone());
            let mut obs = env.reset(seed);
            let mut last = env.body().foot_contacts();
            let mut air = [0usize; 2];
            let (mut front, mut swung_front) = (None, None);
            loop {
                let s = env.step(&f.agent.act(&obs));
                let (c, x) = (env.body().foot_contacts(), env.body().feet_x());
                for k in 0..2 {
                    if c[k] && !last[k] && x[k] > x[1 - k] {
                        if front == Some(k) {
                            repeats += 1;
                            rebounds += usize::from(air[k] <= 2);
                        }
                        front = Some(k);
                        if air[k] as f64 * f.env.control_dt() >= 0.1 - 1e-9 {
                            if let Some(p) = swung_front {
                                pairs += 1;
                                changes += usize::from(p != k);
                            }
                            swung_front = Some(k);
                        }
                    }
                    air[k] = if c[k] { 0 } else { air[k] + 1 };
                }
                last = c;
                if s.terminated || s.truncated {
                    break;
                }
                obs = s.observation;
            }
        }
        (repeats, rebounds, pairs, changes)
    }
    let (repeats, rebounds, pairs, changes) = leads(&policy_file("www/assets/walker-policy.json"));
    assert_eq!((repeats, rebounds), (35, 35));
    assert_eq!((pairs, changes), (362, 362));
    let (_, _, pairs, changes) = leads(&fixture("walker-policy-torque-skip.json"));
    assert_eq!((pairs, changes), (115, 0));
}
