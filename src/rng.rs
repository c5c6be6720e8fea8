//! Seeded random numbers: one generator type, the same stream natively and in wasm.

use rand::SeedableRng;

/// The project's random generator (ChaCha12 behind rand's `StdRng`): portable and seedable.
pub type Rng = rand::rngs::StdRng;

/// A generator started from `seed`; the same seed gives the same stream on every target.
pub fn seeded(seed: u64) -> Rng {
    Rng::seed_from_u64(seed)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::RngExt;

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
}
