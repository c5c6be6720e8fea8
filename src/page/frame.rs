//! How much of a widget's background work runs in one animation frame.

/// Milliseconds of a pump frame's work, its redraw included. A 60 Hz frame is 16.7 ms; the rest
/// is left for the canvas's raster (4–5 ms for a chart at DPR 2, measured by `make bench-web`)
/// and the browser's own work of the frame. (A fixed 10 ms of ticks plus a 5–8 ms redraw made
/// the value trust region's "Run 20 batches" frames 18–29 ms; 12 ms of work, 17–18 ms.)
pub const FRAME_WORK_MS: f64 = 10.0;

/// Milliseconds of ticks a frame may take when its redraw takes `draw_ms` (the last redraw's
/// time, the best guess of the next one's): what is left of [`FRAME_WORK_MS`], never below 0.
pub fn tick_budget(draw_ms: f64) -> f64 {
    if draw_ms.is_finite() {
        (FRAME_WORK_MS - draw_ms).max(0.0)
    } else {
        0.0
    }
}

/// Runs one frame's share of background work and says whether more remains: the first `tick`
/// always; then, unless the work is `paced` (one tick per displayed frame, an animation), more
/// ticks while they report more work and one more, as long as the longest so far, still ends
/// within `budget_ms` of `elapsed_ms` (see [`tick_budget`]): a tick started just under the
/// budget would overrun it by its whole length.
pub fn run_frame(
    mut tick: impl FnMut() -> bool,
    paced: bool,
    mut elapsed_ms: impl FnMut() -> f64,
    budget_ms: f64,
) -> bool {
    let mut more = tick();
    let mut done = elapsed_ms();
    let mut longest = done;
    while more && !paced && done + longest <= budget_ms {
        more = tick();
        let now = elapsed_ms();
        longest = longest.max(now - done);
        done = now;
    }
    more
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::cell::Cell;

    /// Work of `left` ticks, each taking `ms` on a fake clock, in a frame with a 10 ms budget
    /// of ticks; returns (more, ticks done).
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
            10.0,
        );
        (more, done.get())
    }

    #[test]
    fn ticks_run_until_the_budget_or_the_work_is_used_up() {
        // 3 ms ticks in a 10 ms budget: 3 fit (3, 6, 9); a fourth would end at 12.
        assert_eq!(frame(100, 3.0, false), (true, 3));
        assert_eq!(frame(100, 2.5, false), (true, 4));
        assert_eq!(frame(2, 3.0, false), (false, 2));
        // A tick longer than the budget still runs once a frame.
        assert_eq!(frame(100, 50.0, false), (true, 1));
        assert_eq!(frame(1, 0.0, false), (false, 1));
    }

    #[test]
    fn the_redraw_comes_out_of_the_frame() {
        assert_eq!(tick_budget(2.0), FRAME_WORK_MS - 2.0);
        assert_eq!(tick_budget(7.5), FRAME_WORK_MS - 7.5);
        // A redraw that fills the frame alone leaves one tick per frame (the first always runs).
        assert_eq!(tick_budget(20.0), 0.0);
        assert_eq!(tick_budget(f64::NAN), 0.0);
        let (done, clock) = (Cell::new(0), Cell::new(0.0));
        let tick = || {
            done.set(done.get() + 1);
            clock.set(clock.get() + 3.0);
            true
        };
        assert!(run_frame(tick, false, || clock.get(), 5.0));
        // 3 ms ticks under a 5 ms budget: a second would end at 6, so one runs.
        assert_eq!(done.get(), 1);
        // Uneven ticks: the longest one seen decides whether another fits.
        let (lengths, at, clock) = ([1.0, 4.0, 1.0, 1.0], Cell::new(0), Cell::new(0.0));
        let uneven = || {
            clock.set(clock.get() + lengths[at.get()]);
            at.set(at.get() + 1);
            at.get() < lengths.len()
        };
        assert!(run_frame(uneven, false, || clock.get(), 9.0));
        // 1, then 4 (ends at 5); another 4 would end at 9, which fits; then 6 + 4 > 9.
        assert_eq!((at.get(), clock.get()), (3, 6.0));
    }

    #[test]
    fn paced_work_takes_one_tick_a_frame() {
        assert_eq!(frame(100, 0.0, true), (true, 1));
        assert_eq!(frame(1, 0.0, true), (false, 1));
    }
}
