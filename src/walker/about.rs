//! Each task in words for the page, its numbers (peak torques, servo stiffness, reward
//! weights) read from the body and the task's settings, so the text cannot drift from them.

use super::body::JOINTS;
use super::env::{Task, WalkerConfig};

/// How training went, as measured (book/src/measured.md, "Wider starting poses"): seeds 1–5
/// natively with the task's defaults (batches in segments).
fn measured_iterations(task: Task) -> &'static str {
    match task {
        Task::Torque => {
            "5 of 5 seeds walked within 400 iterations, after 270, 290, 300, 340 and 360"
        }
        Task::PdTarget => "5 of 5 seeds walked, after 60, 70, 80, 80 and 90 iterations",
    }
}

/// The peak torques of one leg's hip, knee and ankle, N·m, as "225, 225, 120".
fn peak_torques(config: &WalkerConfig) -> String {
    JOINTS[..3]
        .iter()
        .map(|j| format!("{}", j.max_torque * config.gains.torque_scale))
        .collect::<Vec<_>>()
        .join(", ")
}

/// What `task` asks of the policy and how it is rewarded, for the page's task selector.
pub fn describe(task: Task) -> String {
    let c = WalkerConfig::for_task(task);
    let torques = peak_torques(&c);
    match task {
        Task::Torque => format!(
            "Each action is a torque at a hip, knee or ankle (a fraction of that joint's peak \
             torque: {torques} N·m), as in the paper. Nothing holds the body up but what the \
             policy learns: at first it collapses within half a second, and it must discover \
             balance before it can discover walking. With the paper's reward and network alone \
             it learns to skip, one leg always in front, so this task departs from the paper \
             in three ways that together make it walk (chapter 8 has the ablation): the \
             policy is mirror-symmetric (one network drives both legs, each seen from its own \
             side), it sees a {} s gait \
             clock, and each step in which the legs pass each other earns {} while a touchdown \
             behind the other foot costs as much. Reward per step besides: forward speed of the \
             torso − {}‖u‖² (u: the torques as fractions of their peaks) + {} for staying up − \
             {} tilt² (torso tilt in rad: a term we added so the gait stays upright). Each \
             episode starts from a pose jittered by up to ±{} rad per joint, which makes the \
             learnt gait robust enough to pass the walk test with every seed. Measured: {}.",
            c.clock_period,
            c.step_reward,
            c.ctrl_cost,
            c.alive_bonus,
            c.upright_cost,
            c.init_noise,
            measured_iterations(Task::Torque),
        ),
        Task::PdTarget => format!(
            "Each action is a target angle for a stiff PD servo in each joint ({} N·m/rad, \
             capped at the same peak torques). The servos hold any posture the policy asks for, \
             so the body stands from the first iteration and even a random policy moves through \
             sensible postures: no balance or gravity compensation has to be learned, which \
             makes this task much easier. It departs from the paper as the torque task does: a \
             mirror-symmetric policy, a {} s gait clock, {} per step in which the legs pass \
             each other, and starting poses jittered by up to ±{} rad (with the paper's reward \
             alone it covers 10 m after about 40 iterations, skipping). Reward per step \
             besides: forward speed − {}‖a‖² + {}. Measured: {}.",
            c.gains.stiffness,
            c.clock_period,
            c.step_reward,
            c.init_noise,
            c.ctrl_cost,
            c.alive_bonus,
            measured_iterations(Task::PdTarget),
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_words_quote_the_settings_in_use() {
        let t = describe(Task::Torque);
        assert!(t.contains("225, 225, 120 N·m"), "{t}");
        assert!(t.contains("− 0.01‖u‖²") && t.contains("+ 1 for") && t.contains("− 0.5 tilt²"));
        assert!(
            t.contains("a 0.8 s gait clock") && t.contains("earns 15"),
            "{t}"
        );
        assert!(t.contains("±0.15 rad per joint"), "{t}");
        assert!(t.ends_with("after 270, 290, 300, 340 and 360."), "{t}");
        let p = describe(Task::PdTarget);
        assert!(p.contains("1500 N·m/rad"), "{p}");
        assert!(p.contains("− 0.01‖a‖² + 0.3."), "{p}");
        assert!(
            p.contains("a 0.8 s gait clock, 15 per step") && p.contains("±0.15 rad"),
            "{p}"
        );
        assert!(
            p.ends_with("after 60, 70, 80, 80 and 90 iterations."),
            "{p}"
        );
    }
}
