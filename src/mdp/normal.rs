//! Standard normal draws computed with `libm`, so native and wasm runs give the same bits.
//!
//! rand_distr's `StandardNormal` calls `exp`/`ln` through num-traits, which this crate's
//! dependency graph builds with the platform's maths library; that can differ in the last bit
//! between targets and so change an accept/reject decision. Box–Muller with libm cannot.

use crate::rng::Rng;
use rand::RngExt;

/// One draw z ~ N(0, 1) (Box–Muller: √(−2 ln u₁) · cos(2π u₂)).
pub fn standard_normal(rng: &mut Rng) -> f64 {
    // u₁ ∈ (0, 1]: ln(0) would be −∞.
    let u1 = 1.0 - rng.random::<f64>();
    let u2: f64 = rng.random();
    (-2.0 * libm::log(u1)).sqrt() * libm::cos(std::f64::consts::TAU * u2)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moments_match_the_standard_normal() {
        let mut rng = crate::rng::seeded(4);
        let n = 40_000;
        let xs: Vec<f64> = (0..n).map(|_| standard_normal(&mut rng)).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        let m4 = xs.iter().map(|x| (x - mean).powi(4)).sum::<f64>() / n as f64;
        // Standard errors: 1/√n for the mean, √(2/n) for the variance, about √(96/n) for m₄.
        let nf = n as f64;
        assert!(mean.abs() < 4.0 / nf.sqrt(), "mean {mean}");
        assert!(
            (var - 1.0).abs() < 4.0 * (2.0 / nf).sqrt(),
            "variance {var}"
        );
        assert!(
            (m4 - 3.0).abs() < 4.0 * (96.0 / nf).sqrt(),
            "fourth moment {m4}"
        );
        let within_one = xs.iter().filter(|x| x.abs() < 1.0).count() as f64 / nf;
        assert!(
            (within_one - 0.682_689).abs() < 4.0 * (0.2166 / nf).sqrt(),
            "{within_one}"
        );
    }
}
