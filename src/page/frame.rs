//! How much of a widget's background work runs in one animation frame.

/// Milliseconds of background work per animation frame: leaves room to draw at 60 fps.
pub const TICK_BUDGET_MS: f64 = 10.0;

/// Runs one frame's share of background work and says whether more remains: the first `tick`
/// always; then, unless the work is `paced` (one tick per displayed frame, an animation), more
/// ticks while they report more work and `elapsed_ms` stays under [`TICK_BUDGET_MS`].
pub fn run_frame(
    mut tick: impl FnMut() -> bool,
    paced: bool,
    mut elapsed_ms: impl FnMut() -> f64,
) -> bool {
    let mut more = tick();
    while more && !paced && elapsed_ms() < TICK_BUDGET_MS {
        more = tick();
    }
    more
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::cell::Cell;

    /// Work of `left` ticks, each taking `ms` on a fake clock; returns (more, ticks done).
    fn frame(left: usize, ms: f64, paced: bool) -> (bool, usize) {
        let (done, clock) = (Cell::new(0), Cell::new(0.0));
        let more = run_frame(
            || {
                done.set(done.get() + 1);
                clock.set(clock.get() + ms);
                done.get() < left
            },
            paced,
            || clock.get(),
        );
        (more, done.get())
    }

    #[test]
    fn ticks_run_until_the_budget_or_the_work_is_used_up() {
        // 3 ms ticks: 4 fit before the clock reads 10 ms or more (3, 6, 9, then 12).
        assert_eq!(frame(100, 3.0, false), (true, 4));
        assert_eq!(frame(2, 3.0, false), (false, 2));
        // A tick longer than the budget still runs once a frame.
        assert_eq!(frame(100, 50.0, false), (true, 1));
        assert_eq!(frame(1, 0.0, false), (false, 1));
    }

    #[test]
    fn paced_work_takes_one_tick_a_frame() {
        assert_eq!(frame(100, 0.0, true), (true, 1));
        assert_eq!(frame(1, 0.0, true), (false, 1));
    }
}
