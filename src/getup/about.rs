//! The getting-up task in words, for the page's task selector.

use super::env::{GetUpConfig, HOLD_S, STAND_FRACTION};

/// What the getting-up task asks and how it is rewarded.
pub fn describe() -> String {
    let c = GetUpConfig::default();
    format!(
        "The biped starts lying on its back or its front and has {} s to get up. Each step pays \
         −(head height − {:.2} m)² minus a small cost on the torques, the paper's reward; it \
         has stood up if its head stays above {:.0} % of standing height ({:.2} m) for the last \
         {} s.",
        c.time_limit,
        c.target_height,
        100.0 * STAND_FRACTION,
        c.stand_height(),
        HOLD_S
    )
}
