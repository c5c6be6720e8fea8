//! The quadruped in words for the walker page: its body, reward, episode end and what
//! training it measured, the numbers read from the body's tables and the task's settings so
//! that the page's text cannot drift from them.

use super::body::{JOINTS, PARTS, total_mass};
use super::env::{ACT_DIM, QuadrupedConfig};

/// How training went, as measured natively (seeds 1–5, [`super::train`]'s docs): the
/// iterations to the first passed walk test, and the range of the CPU seconds they took.
const MEASURED: &str =
    "seeds 1–5 walked after 70, 50, 50, 55 and 50 iterations (11.4–16.9 s of CPU)";

/// The quadruped task in words, for the page's task selector.
pub fn describe() -> String {
    let c = QuadrupedConfig::default();
    format!(
        "The paper's second locomotion task, planar like the biped: a {} m torso on four legs \
         (thigh and shin each), {} torque-driven joints (hips {} N·m, knees {} N·m peak), {} kg \
         in all. Each action is a torque at a hip or knee, a fraction of its peak. Reward per \
         step, in the paper's shape: forward speed − {}‖u‖² − {}‖f‖² (f: the parts' contact \
         forces in body weights) + {} for staying up. The episode ends in a fall when the \
         torso's centre drops below {} m (standing: 0.6 m) or it pitches beyond {} rad. The \
         policy is the biped torque task's set-up without the mirror symmetry. Its walk test \
         is distance and no fall only: the biped's gait measures are for two feet. Measured \
         natively: {MEASURED}.",
        PARTS[0].width,
        ACT_DIM,
        JOINTS[0].max_torque,
        JOINTS[1].max_torque,
        total_mass(),
        c.ctrl_cost,
        c.impact_cost,
        c.alive_bonus,
        c.fall_height,
        c.fall_tilt,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_words_quote_the_body_and_the_settings_in_use() {
        let t = describe();
        assert!(
            t.contains("a 0.9 m torso") && t.contains("8 torque-driven"),
            "{t}"
        );
        assert!(
            t.contains("hips 60 N·m, knees 50 N·m") && t.contains("34 kg"),
            "{t}"
        );
        assert!(
            t.contains("− 0.01‖u‖² − 0.01‖f‖²") && t.contains("+ 0.5 for"),
            "{t}"
        );
        assert!(
            t.contains("below 0.45 m") && t.contains("beyond 1 rad"),
            "{t}"
        );
        assert!(
            t.ends_with("after 70, 50, 50, 55 and 50 iterations (11.4–16.9 s of CPU)."),
            "{t}"
        );
        assert!(
            t.contains("(thigh and shin each)") && t.contains("0.6 m"),
            "{t}"
        );
    }
}
