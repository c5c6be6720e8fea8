//! Each task in words for the page, its numbers (peak torques, servo stiffness, reward
//! weights) read from the body and the task's settings, so the text cannot drift from them.

use super::body::JOINTS;
use super::env::{Task, WalkerConfig};

/// How training went, as measured (book/src/measured.md, "Wider starting poses"): for the torque
/// task, seeds 1–5 natively with the task's defaults (batches in segments); for the PD task,
/// the paper's reward.
fn measured_iterations(task: Task) -> &'static str {
    match task {
        Task::Torque => {
            "5 of 5 seeds walked within 400 iterations, after 270, 290, 300, 340 and 360"
        }
        Task::PdTarget => "about 40",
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
             makes this task much easier (with the paper's reward, {} iterations to cover \
             10 m, skipping). Reward per step: forward speed − {}‖a‖² + {}.",
            c.gains.stiffness,
            measured_iterations(Task::PdTarget),
            c.ctrl_cost,
            c.alive_bonus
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
        assert!(p.ends_with("− 0.01‖a‖² + 0.3."), "{p}");
        assert!(
            p.contains("about 40 iterations to cover 10 m, skipping"),
            "{p}"
        );
    }
}
