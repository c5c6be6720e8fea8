//! The walker page's replay: the walker's [`Player`] and, optionally, a faint ghost of an older
//! policy walking beside it, whose episodes restart with the walker's.

use super::course::CourseConfig;
use super::player::{Player, StepOutcome};
use super::policy_file::PolicyFile;

/// A player and its optional ghost.
pub struct Replay {
    player: Player,
    ghost: Option<Player>,
}

impl Replay {
    /// A replay of the task `config` (a biped's [`crate::walker::WalkerConfig`] or any
    /// [`CourseConfig`]) with no policy and no ghost (the body falls).
    pub fn new(config: impl Into<CourseConfig>) -> Self {
        Replay {
            player: Player::new(config),
            ghost: None,
        }
    }

    /// Loads a policy file into the walker ([`Player::load`]) and removes the ghost, which
    /// belonged to the run the old policy came from. On error both stay as they were.
    pub fn load(&mut self, file: PolicyFile) -> Result<String, String> {
        let how = self.player.load(file)?;
        self.ghost = None;
        Ok(how)
    }

    /// Replaces only the walker's agent, keeping its episode and the ghost ([`Player::update`]).
    pub fn update(&mut self, file: PolicyFile) -> Result<(), String> {
        self.player.update(file)
    }

    /// Sets the ghost to an older policy of the walker's task (`None` removes it); the ghost's
    /// episode starts afresh. A file for another task is refused and the ghost kept.
    pub fn set_ghost(&mut self, file: Option<PolicyFile>) -> Result<(), String> {
        let Some(file) = file else {
            self.ghost = None;
            return Ok(());
        };
        let mut g = Player::new(self.player.env().config());
        g.load(file)?;
        self.ghost = Some(g);
        Ok(())
    }

    /// Starts a new episode for the walker and the ghost.
    pub fn restart(&mut self) {
        self.player.restart();
        if let Some(g) = self.ghost.as_mut() {
            g.restart();
        }
    }

    /// Advances one control step. While the walker's episode runs the ghost steps too (its
    /// own falls restart only the ghost); when the walker's episode ends, the ghost's restarts
    /// with it, so the two always set off together.
    pub fn step(&mut self) -> StepOutcome {
        let out = self.player.step();
        if let Some(g) = self.ghost.as_mut() {
            if out == StepOutcome::Running {
                g.step();
            } else {
                g.restart();
            }
        }
        out
    }

    /// The walker.
    pub fn player(&self) -> &Player {
        &self.player
    }

    /// The walker, for pushing it.
    pub fn player_mut(&mut self) -> &mut Player {
        &mut self.player
    }

    /// The ghost, if one is set.
    pub fn ghost(&self) -> Option<&Player> {
        self.ghost.as_ref()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::walker::{Task, WalkerConfig};

    fn torque() -> Replay {
        Replay::new(WalkerConfig::for_task(Task::Torque))
    }

    #[test]
    fn the_ghost_sets_off_again_whenever_the_walker_does() {
        let mut r = torque();
        r.set_ghost(Some(PolicyFile::untrained(Task::Torque, 3)))
            .expect("a ghost of the same task");
        let mut ended = 0;
        for _ in 0..300 {
            let walker_t = r.player().env().time();
            let out = r.step();
            let ghost = r.ghost().expect("the ghost stays");
            let (w, g) = (r.player().env().time(), ghost.env().time());
            if out == StepOutcome::Running {
                // One step further than before, or back at the start after its own fall.
                assert!(w > walker_t);
                assert!(g <= w, "ghost at {g} s, walker at {w} s");
            } else {
                ended += 1;
                assert_eq!((w, g), (0.0, 0.0), "both start again together");
            }
        }
        assert!(ended >= 2, "an untrained walker falls again and again");
        assert_eq!(r.player().episodes(), ended);
    }

    #[test]
    fn loading_a_policy_removes_the_ghost_and_a_wrong_task_keeps_it() {
        let mut r = torque();
        r.set_ghost(Some(PolicyFile::untrained(Task::Torque, 1)))
            .expect("same task");
        let err = r
            .set_ghost(Some(PolicyFile::untrained(Task::PdTarget, 1)))
            .expect_err("a ghost of the other task");
        assert!(err.contains("pd-target"), "{err}");
        assert!(r.ghost().is_some(), "a refused ghost keeps the old one");
        assert!(r.load(PolicyFile::untrained(Task::PdTarget, 2)).is_err());
        assert!(r.ghost().is_some(), "a refused policy changes nothing");
        r.load(PolicyFile::untrained(Task::Torque, 2))
            .expect("same task");
        assert!(r.ghost().is_none(), "a new policy's run has no ghost yet");
        r.set_ghost(Some(PolicyFile::untrained(Task::Torque, 1)))
            .expect("same task");
        r.set_ghost(None).expect("removing always works");
        assert!(r.ghost().is_none());
    }

    #[test]
    fn a_restart_restarts_both() {
        let mut r = torque();
        r.set_ghost(Some(PolicyFile::untrained(Task::Torque, 1)))
            .expect("same task");
        for _ in 0..5 {
            r.step();
        }
        r.restart();
        let ghost = r.ghost().expect("kept");
        assert_eq!((r.player().env().time(), ghost.env().time()), (0.0, 0.0));
    }
}
