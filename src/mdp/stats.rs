//! Sample statistics of an estimator against the true value, with their standard errors.

/// Mean, variance, bias and MSE of samples x_1 … x_n of an estimator of `truth`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Summary {
    /// n, the number of samples.
    pub n: usize,
    /// The true value the estimator aims at.
    pub truth: f64,
    /// x̄, the sample mean.
    pub mean: f64,
    /// s², the unbiased sample variance (NaN for n < 2).
    pub variance: f64,
    /// x̄ − truth, the measured bias.
    pub bias: f64,
    /// (1/n) Σ (x_i − truth)², the measured mean squared error.
    pub mse: f64,
    /// Standard error of x̄ (and so of the bias): s / √n.
    pub se_bias: f64,
    /// Standard error of s²: √((m₄ − s⁴ (n−3)/(n−1)) / n), m₄ the fourth central moment.
    pub se_variance: f64,
    /// Standard error of the MSE: the standard deviation of (x_i − truth)² over √n.
    pub se_mse: f64,
}

impl Summary {
    /// The statistics of `xs` against `truth`. With no samples every field but n is NaN.
    pub fn of(xs: &[f64], truth: f64) -> Self {
        let n = xs.len();
        let nf = n as f64;
        let mean = xs.iter().sum::<f64>() / nf;
        let (m2, m4) = xs.iter().fold((0.0, 0.0), |(m2, m4), x| {
            let d2 = (x - mean) * (x - mean);
            (m2 + d2, m4 + d2 * d2)
        });
        let variance = if n >= 2 { m2 / (nf - 1.0) } else { f64::NAN };
        let m4 = m4 / nf;
        let var_of_var = (m4 - variance * variance * (nf - 3.0) / (nf - 1.0)) / nf;
        let sq: Vec<f64> = xs.iter().map(|x| (x - truth) * (x - truth)).collect();
        let mse = sq.iter().sum::<f64>() / nf;
        let sq_var = sq.iter().map(|e| (e - mse) * (e - mse)).sum::<f64>() / (nf - 1.0);
        Summary {
            n,
            truth,
            mean,
            variance,
            bias: mean - truth,
            mse,
            se_bias: (variance / nf).sqrt(),
            se_variance: var_of_var.max(0.0).sqrt(),
            se_mse: (sq_var / nf).sqrt(),
        }
    }

    /// The squared measured bias (x̄ − truth)². It overstates bias² by about s²/n on average.
    pub fn bias_sq(&self) -> f64 {
        self.bias * self.bias
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_small_sample() {
        let s = Summary::of(&[1.0, 2.0, 3.0, 6.0], 2.0);
        assert_eq!(s.mean, 3.0);
        assert!((s.variance - 14.0 / 3.0).abs() < 1e-15);
        assert_eq!(s.bias, 1.0);
        assert!((s.mse - (1.0 + 0.0 + 1.0 + 16.0) / 4.0).abs() < 1e-15);
        assert!((s.se_bias - (14.0 / 12.0f64).sqrt()).abs() < 1e-15);
        // MSE = bias² + (n−1)/n · s².
        assert!((s.mse - (s.bias_sq() + 0.75 * s.variance)).abs() < 1e-12);
    }

    #[test]
    fn standard_error_of_the_variance_matches_the_normal_case() {
        // For normal data Var(s²) ≈ 2σ⁴/(n−1).
        let mut rng = crate::rng::seeded(2);
        let xs: Vec<f64> = (0..20_000)
            .map(|_| {
                let z = crate::normal::box_muller(&mut rng);
                3.0 * z
            })
            .collect();
        let s = Summary::of(&xs, 0.0);
        let expect = (2.0 * 81.0 / 19_999.0f64).sqrt();
        assert!(
            (s.se_variance / expect - 1.0).abs() < 0.05,
            "{} vs {expect}",
            s.se_variance
        );
        assert!((s.variance - 9.0).abs() < 4.0 * s.se_variance);
    }
}
