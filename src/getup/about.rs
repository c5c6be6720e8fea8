//! The getting-up task in words, for the page's task selector: the body, the reward, the test
//! and what training it measured, the numbers read from the body's tables and the task's
//! settings so that the page's text cannot drift from them.

use super::body::{JOINT_COUNT, total_mass};
use super::env::{GetUpConfig, HOLD_S, STAND_FRACTION};

/// How training went, as measured natively (`walker get-up`, one thread): the iteration of
/// each seed's first passed test, or how far it got without one.
pub const MEASURED: &str = "seed 1 first stood after 1,525 iterations (469 s of CPU); seeds \
     2–5 had not after 2,000";

/// What the getting-up task asks and how it is rewarded.
pub fn describe() -> String {
    let c = GetUpConfig::default();
    format!(
        "The paper's fourth task. The biped's torso and legs with simulated arms (shoulders \
         and elbows: with legs alone no run got further than sitting or kneeling), {JOINT_COUNT} \
         torque-driven joints, {:.0} kg, start lying on the back or the front and have {} s to \
         get up. Each step pays −(head height − {:.2} m)² minus a small cost on the torques, \
         the paper's reward; nothing ends an episode early. It has stood up if its head stays \
         above {:.0} % of standing height ({:.2} m) for the last {} s. Slow to learn: \
         measured natively, {MEASURED}.",
        total_mass(),
        c.time_limit,
        c.target_height,
        100.0 * STAND_FRACTION,
        c.stand_height(),
        HOLD_S
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_words_quote_the_body_the_test_and_the_measured_runs() {
        let t = describe();
        assert!(t.contains("10 torque-driven joints, 70 kg"), "{t}");
        assert!(
            t.contains("have 6 s to get up") && t.contains("1.74 m)²"),
            "{t}"
        );
        assert!(
            t.contains("above 90 % of standing height (1.57 m) for the last 2 s"),
            "{t}"
        );
        assert!(
            t.ends_with("after 1,525 iterations (469 s of CPU); seeds 2–5 had not after 2,000."),
            "{t}"
        );
    }
}
