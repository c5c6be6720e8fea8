//! What several integration tests share: one training iteration as the walker page runs it.

use gae_explained::locomotion::session::{AfterEvaluation, IterationStats, Session};
use gae_explained::locomotion::{CourseEnv, PolicyFile};
use gae_explained::rl::fit_order::FitOrder;
use gae_explained::rl::segments::{decode, encode};

/// One iteration of `s` as the walker page runs it with `workers` workers: each collector's
/// order collected by `bodies` in turn (bodies of the session's task), the collectors' parts
/// before the learner's own (arrival order must not matter); the value fit run from its
/// order while the policy step runs here; then the evaluation of the new policy from its
/// policy file's text, as a collector runs it during the next iteration. Segments, fit and
/// evaluation each pass through the encoding their message uses.
pub fn page_iteration(s: &mut Session, workers: usize, bodies: &mut [CourseEnv]) -> IterationStats {
    let orders = s.plan(workers);
    assert_eq!(orders.len(), workers.min(8), "one order per worker");
    for (i, order) in orders[1..].iter().enumerate() {
        let body = &mut bodies[i % bodies.len()];
        s.add(decode(&encode(&order.collect(body))).expect("segments decode"));
    }
    s.collect(&orders[0]);
    let order = s.begin_finish(true).expect("the batch is in");
    s.step_policy().expect("a policy step");
    let fitted = order.map(|order| {
        let fitted = FitOrder::decode(&order).expect("a fit order").run();
        s.read_fit(&fitted.encode()).expect("a fitted value")
    });
    let done = s
        .end_finish_unevaluated(fitted)
        .expect("the iteration ends");
    assert!(done.eval_distance.is_nan() && !done.walked, "{done:?}");
    let file = PolicyFile::from_json(&s.policy_file("test").to_json()).expect("its own file");
    let after = serde_json::to_string(&AfterEvaluation::of_file(&file)).expect("JSON");
    done.evaluated(serde_json::from_str(&after).expect("the evaluation's JSON"))
}
