//! The walk test: what "the walker walks" means, stated once. The trainer's CLI, the page's
//! training session, the λ race, the λ study and the book all judge a policy by [`walked`]
//! applied to the results of [`EVAL_EPISODES`] fixed-seed episodes ([`eval_seeds`]): the
//! distance with no fall, and a gait whose legs take turns in front ([`WALK_TEST`]; the
//! measures are [`crate::walker::gait`]'s, pooled over the episodes).

use super::gait::GaitStats;
use serde::{Deserialize, Serialize};

/// Distance of the walking target, m (mean of the evaluation episodes, none falling).
pub const TARGET_M: f64 = 10.0;
/// Evaluation episodes per check.
pub const EVAL_EPISODES: usize = 5;

/// How one evaluation episode went.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct EpisodeResult {
    /// The episode's gait measures (absent from files written before they existed).
    #[serde(default)]
    pub gait: GaitStats,
    /// The episode's seed.
    pub seed: u64,
    /// Torso x at the end minus at the start, m.
    pub distance: f64,
    /// Whether the walker fell (the episode terminated before the time limit).
    pub fell: bool,
    /// Simulated time reached, s.
    pub time: f64,
    /// Undiscounted return.
    pub total_reward: f64,
    /// On the getting-up course, the head's lowest height over the episode's last
    /// [`crate::getup::env::HOLD_S`] seconds, m (absent on the walking courses).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub head_low: Option<f64>,
}

/// The summary of an evaluation: every episode plus the means the target is stated in.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    /// Every episode, in seed order (empty when only the summary below was recorded, as in
    /// the λ study's CSV).
    pub episodes: Vec<EpisodeResult>,
    /// Mean distance, m.
    pub mean_distance: f64,
    /// Episodes that ended in a fall.
    pub falls: usize,
    /// The gait measures of all episodes pooled (absent from files written before they
    /// existed).
    #[serde(default)]
    pub gait: GaitStats,
}

impl Evaluation {
    /// The evaluation made of `episodes`: their mean distance and their falls.
    pub fn of(episodes: Vec<EpisodeResult>) -> Evaluation {
        let n = episodes.len().max(1) as f64;
        let mut gait = GaitStats::default();
        for e in &episodes {
            gait.merge(&e.gait);
        }
        Evaluation {
            gait,
            mean_distance: episodes.iter().map(|e| e.distance).sum::<f64>() / n,
            falls: episodes.iter().filter(|e| e.fell).count(),
            episodes,
        }
    }
}

/// Seeds of the evaluation episodes: fixed, and disjoint from the trainer's episode seeds in
/// practice (those are drawn from a 64-bit stream).
pub fn eval_seeds(episodes: usize) -> Vec<u64> {
    (0..episodes as u64).map(|i| 1_000_000 + i).collect()
}

/// The walk test: whether an evaluation shows a walk (mean distance ≥ [`TARGET_M`], no falls,
/// and the pooled gait within [`WALK_TEST`]'s bounds).
pub fn walked(ev: &Evaluation) -> bool {
    WALK_TEST.passes(ev.mean_distance, ev.falls, &ev.gait)
}

/// The bounds of the walk test that `ev` misses, in words (empty when it walks).
pub fn failures(ev: &Evaluation) -> Vec<String> {
    WALK_TEST.failures(ev.mean_distance, ev.falls, &ev.gait)
}

/// The walk test in words, for the page: `episode_s` is the evaluation episodes' length (the
/// task's time limit), s.
pub fn describe(episode_s: f64) -> String {
    let [lo, hi] = WALK_TEST.front_share;
    format!(
        "{EVAL_EPISODES} × {episode_s} s ≥ {TARGET_M} m, no fall; landing foot ahead ≥ {:.0} % of \
         touchdowns, leading foot changing ≥ {:.0} %, each foot in front {:.0}–{:.0} % of the time",
        100.0 * WALK_TEST.min_ahead,
        100.0 * WALK_TEST.min_lead_change,
        100.0 * lo,
        100.0 * hi
    )
}

/// What "walked" means: the bounds a pooled evaluation must meet (see [`WalkTest::passes`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct WalkTest {
    /// Least mean distance per episode, m (episodes of 20 s, none may fall).
    pub min_distance: f64,
    /// Least fraction of touchdowns with the landing foot ahead.
    pub min_ahead: f64,
    /// Least fraction of front-foot touchdowns at which the leading foot changes.
    pub min_lead_change: f64,
    /// Each foot's share of the time in front must lie in [lo, hi].
    pub front_share: [f64; 2],
}

/// The walk test the trainer, the page, the race and the λ study share.
pub const WALK_TEST: WalkTest = WalkTest {
    min_distance: TARGET_M,
    min_ahead: 0.8,
    min_lead_change: 0.8,
    front_share: [0.35, 0.65],
};

impl WalkTest {
    /// Whether episodes with `mean_distance` (m), `falls` falls and the pooled `gait` walk:
    /// no fall, the distance, and a gait whose legs take turns in front.
    pub fn passes(&self, mean_distance: f64, falls: usize, gait: &GaitStats) -> bool {
        self.failures(mean_distance, falls, gait).is_empty()
    }

    /// Every bound the episodes miss, in words (empty when they walk).
    pub fn failures(&self, mean_distance: f64, falls: usize, gait: &GaitStats) -> Vec<String> {
        let mut why = Vec::new();
        // NaN is below every bound.
        let below = |v: f64, min: f64| v.is_nan() || v < min;
        if falls > 0 {
            why.push(format!("{falls} falls"));
        }
        if below(mean_distance, self.min_distance) {
            why.push(format!(
                "mean distance {mean_distance:.2} m < {} m",
                self.min_distance
            ));
        }
        if below(gait.ahead_fraction, self.min_ahead) {
            why.push(format!(
                "landing foot ahead at {:.0} % of touchdowns < {:.0} %",
                100.0 * gait.ahead_fraction,
                100.0 * self.min_ahead
            ));
        }
        if below(gait.lead_change_fraction, self.min_lead_change) {
            why.push(format!(
                "leading foot changes at {:.0} % of front-foot touchdowns < {:.0} %",
                100.0 * gait.lead_change_fraction,
                100.0 * self.min_lead_change
            ));
        }
        let [lo, hi] = self.front_share;
        for (name, share) in ["left", "right"].iter().zip(gait.front_share) {
            if !(lo..=hi).contains(&share) {
                why.push(format!(
                    "{name} foot in front {:.0} % of the time, outside {:.0}–{:.0} %",
                    100.0 * share,
                    100.0 * lo,
                    100.0 * hi
                ));
            }
        }
        why
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Eight touchdowns, each foot landing 0.3 m ahead of the other: in turn (a walk's) or
    /// always the right foot.
    fn stepping(lead_swaps: bool) -> GaitStats {
        let mut g = GaitStats::default();
        for i in 0..8 {
            let f = if lead_swaps { i % 2 } else { 1 };
            let (mut contacts, mut x) = ([false; 2], [0.0; 2]);
            contacts[f] = true;
            x[f] = 0.3;
            g.record(0.1, 0.0, 0.0, contacts, x);
            g.record(0.1, 0.0, 0.0, [false; 2], x);
        }
        g
    }

    fn episode(distance: f64, fell: bool) -> EpisodeResult {
        EpisodeResult {
            gait: stepping(true),
            seed: 0,
            distance,
            fell,
            time: 20.0,
            total_reward: 0.0,
            head_low: None,
        }
    }

    #[test]
    fn a_walk_is_the_target_distance_on_average_with_no_fall() {
        let ev = |eps: Vec<EpisodeResult>| walked(&Evaluation::of(eps));
        assert!(ev(vec![episode(10.0, false), episode(10.0, false)]));
        // 9 m and 11 m average to the target.
        assert!(ev(vec![episode(9.0, false), episode(11.0, false)]));
        assert!(!ev(vec![episode(9.0, false), episode(10.99, false)]));
        // Far enough, but one fall.
        assert!(!ev(vec![episode(30.0, true), episode(12.0, false)]));
        // Far enough with no fall, but one foot always lands in front.
        let skip = EpisodeResult {
            gait: stepping(false),
            ..episode(12.0, false)
        };
        assert!(!ev(vec![skip, skip]));
        assert!(failures(&Evaluation::of(vec![skip])).len() >= 2);
    }

    #[test]
    fn the_words_quote_the_constants() {
        assert_eq!(
            describe(20.0),
            "5 × 20 s ≥ 10 m, no fall; landing foot ahead ≥ 80 % of touchdowns, leading foot \
             changing ≥ 80 %, each foot in front 35–65 % of the time"
        );
    }
}
