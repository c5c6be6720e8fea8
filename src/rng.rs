//! Seeded random numbers: one named generator, the same stream natively and in wasm.

use rand::SeedableRng;

/// The project's random generator: ChaCha with 12 rounds, from the `chacha20` crate (pinned).
///
/// Named explicitly rather than through rand's `StdRng`, whose algorithm rand does not promise
/// to keep: every seeded figure, CSV and the shipped walker policy depend on this exact stream.
pub type Rng = chacha20::ChaCha12Rng;

/// A generator started from `seed`; the same seed gives the same stream on every target.
pub fn seeded(seed: u64) -> Rng {
    Rng::seed_from_u64(seed)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::RngExt;
    use rand_distr::{Distribution, StandardNormal};

    #[test]
    fn same_seed_same_stream() {
        let a: Vec<f64> = (0..5)
            .map({
                let mut r = seeded(7);
                move |_| r.random::<f64>()
            })
            .collect();
        let b: Vec<f64> = (0..5)
            .map({
                let mut r = seeded(7);
                move |_| r.random::<f64>()
            })
            .collect();
        assert_eq!(a, b);
        let mut r = seeded(8);
        assert_ne!(a[0], r.random::<f64>());
    }

    /// The stream itself, pinned: if a dependency update changes these numbers, every shipped
    /// result that depends on the stream must be regenerated, and this test says so first.
    #[test]
    fn stream_is_pinned() {
        let mut r = seeded(1);
        let words: Vec<u64> = (0..3).map(|_| r.random::<u64>()).collect();
        let normal: f64 = StandardNormal.sample(&mut r);
        let uniform: f64 = r.random();
        assert_eq!(
            words, GOLDEN_WORDS,
            "ChaCha12 stream changed: regenerate seeded data"
        );
        assert_eq!(
            normal.to_bits(),
            GOLDEN_NORMAL_BITS,
            "normal sampler changed"
        );
        assert_eq!(
            uniform.to_bits(),
            GOLDEN_UNIFORM_BITS,
            "uniform sampler changed"
        );
    }

    // Recorded from rand 0.10.5's StdRng before the switch: the named generator kept its stream,
    // so nothing seeded had to be regenerated.
    const GOLDEN_WORDS: [u64; 3] = [
        17971643333364160609,
        12751046405260142922,
        7894741264938617306,
    ];
    const GOLDEN_NORMAL_BITS: u64 = 13827070294813503012;
    const GOLDEN_UNIFORM_BITS: u64 = 4598257216790810460;
}
