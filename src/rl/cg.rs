//! Conjugate gradient for A x = b with A symmetric positive definite, given only x ↦ A x.

use serde::{Deserialize, Serialize};

/// The solution and how the solve went.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CgResult {
    /// The approximate solution x.
    pub x: Vec<f64>,
    /// ‖b − A x_k‖ after each iteration k = 1, 2, … (the recursively updated residual).
    pub residual_norms: Vec<f64>,
}

/// The dot product Σ aᵢbᵢ.
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Runs at most `iterations` CG steps from x = 0, stopping early once ‖r‖² < `residual_tol`
/// (the convention of the TRPO reference code, which compares the squared norm).
pub fn conjugate_gradient(
    apply: impl FnMut(&[f64]) -> Vec<f64>,
    b: &[f64],
    iterations: usize,
    residual_tol: f64,
) -> CgResult {
    conjugate_gradient_observed(apply, b, iterations, residual_tol, |_| {})
}

/// [`conjugate_gradient`], calling `on_iterate(x_k)` after each iteration k = 1, 2, … with the
/// current iterate, so a chart can draw the path CG takes. The arithmetic is the same: the
/// observer only reads.
pub fn conjugate_gradient_observed(
    mut apply: impl FnMut(&[f64]) -> Vec<f64>,
    b: &[f64],
    iterations: usize,
    residual_tol: f64,
    mut on_iterate: impl FnMut(&[f64]),
) -> CgResult {
    let mut cg = CgState::new(b, iterations);
    while cg.step(&mut apply, residual_tol) {
        on_iterate(&cg.x);
    }
    cg.finish()
}

/// A conjugate-gradient solve in progress, one iteration per [`CgState::step`], for callers
/// that spread a solve over several animation frames. Running it to the end is
/// [`conjugate_gradient_observed`], bit for bit (that function is this loop).
#[derive(Clone, Debug)]
pub struct CgState {
    x: Vec<f64>,
    r: Vec<f64>,
    p: Vec<f64>,
    rr: f64,
    left: usize,
    residual_norms: Vec<f64>,
}

impl CgState {
    /// A solve of A x = `b` from x = 0 that stops after at most `iterations` steps.
    pub fn new(b: &[f64], iterations: usize) -> Self {
        CgState {
            x: vec![0.0; b.len()],
            r: b.to_vec(),
            p: b.to_vec(),
            rr: dot(b, b),
            left: iterations,
            residual_norms: Vec::with_capacity(iterations),
        }
    }

    /// Runs one iteration (one product `apply(p)`) and says whether it ran: false once the
    /// iterations are used up, ‖r‖² is below `residual_tol`, or A is not positive definite
    /// along p (or the numbers broke), after which the solve is over.
    pub fn step(&mut self, apply: &mut impl FnMut(&[f64]) -> Vec<f64>, residual_tol: f64) -> bool {
        if self.left == 0 || self.rr < residual_tol {
            self.left = 0;
            return false;
        }
        let ap = apply(&self.p);
        let pap = dot(&self.p, &ap);
        if pap <= 0.0 || !pap.is_finite() {
            // Not positive definite along p (or broken numbers): stop with what we have.
            self.left = 0;
            return false;
        }
        self.left -= 1;
        let alpha = self.rr / pap;
        self.x
            .iter_mut()
            .zip(&self.p)
            .for_each(|(xi, pi)| *xi += alpha * pi);
        self.r
            .iter_mut()
            .zip(&ap)
            .for_each(|(ri, api)| *ri -= alpha * api);
        let rr_new = dot(&self.r, &self.r);
        self.residual_norms.push(rr_new.sqrt());
        let beta = rr_new / self.rr;
        self.p
            .iter_mut()
            .zip(&self.r)
            .for_each(|(pi, ri)| *pi = ri + beta * *pi);
        self.rr = rr_new;
        true
    }

    /// The current iterate x_k.
    pub fn x(&self) -> &[f64] {
        &self.x
    }

    /// The solution so far and the residuals of the iterations run.
    pub fn finish(self) -> CgResult {
        CgResult {
            x: self.x,
            residual_norms: self.residual_norms,
        }
    }
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)] // index loops read like the formulas they check
mod tests {
    use super::*;
    use crate::rng::seeded;
    use rand::RngExt;

    /// Gaussian elimination with partial pivoting: the direct reference solve.
    fn direct_solve(a: &[Vec<f64>], b: &[f64]) -> Vec<f64> {
        let n = b.len();
        let mut m: Vec<Vec<f64>> = a
            .iter()
            .zip(b)
            .map(|(r, bi)| {
                let mut row = r.clone();
                row.push(*bi);
                row
            })
            .collect();
        for c in 0..n {
            let piv = (c..n)
                .max_by(|&i, &j| m[i][c].abs().total_cmp(&m[j][c].abs()))
                .unwrap();
            m.swap(c, piv);
            for r in c + 1..n {
                let f = m[r][c] / m[c][c];
                for k in c..=n {
                    m[r][k] -= f * m[c][k];
                }
            }
        }
        let mut x = vec![0.0; n];
        for r in (0..n).rev() {
            let s: f64 = (r + 1..n).map(|k| m[r][k] * x[k]).sum();
            x[r] = (m[r][n] - s) / m[r][r];
        }
        x
    }

    fn random_spd(n: usize, seed: u64) -> Vec<Vec<f64>> {
        let mut r = seeded(seed);
        let b: Vec<Vec<f64>> = (0..n)
            .map(|_| (0..n).map(|_| r.random_range(-1.0..1.0)).collect())
            .collect();
        // BᵀB + 0.5 I is symmetric positive definite.
        (0..n)
            .map(|i| {
                (0..n)
                    .map(|j| {
                        (0..n).map(|k| b[k][i] * b[k][j]).sum::<f64>()
                            + if i == j { 0.5 } else { 0.0 }
                    })
                    .collect()
            })
            .collect()
    }

    #[test]
    fn matches_a_direct_solve_on_small_spd_systems() {
        for (n, seed) in [(1, 1), (3, 2), (6, 3), (10, 4)] {
            let a = random_spd(n, seed);
            let mut r = seeded(seed + 100);
            let b: Vec<f64> = (0..n).map(|_| r.random_range(-2.0..2.0)).collect();
            let apply = |v: &[f64]| a.iter().map(|row| dot(row, v)).collect::<Vec<f64>>();
            // In exact arithmetic CG solves an n×n system in n steps; allow a few more.
            let cg = conjugate_gradient(apply, &b, 3 * n, 1e-24);
            let want = direct_solve(&a, &b);
            for i in 0..n {
                assert!(
                    (cg.x[i] - want[i]).abs() < 1e-8 * (1.0 + want[i].abs()),
                    "n={n} x[{i}]: cg {} vs direct {}",
                    cg.x[i],
                    want[i]
                );
            }
            assert!(!cg.residual_norms.is_empty() && cg.residual_norms.len() <= 3 * n);
        }
    }

    #[test]
    fn records_one_residual_per_iteration_and_stops_at_tolerance() {
        let a = random_spd(8, 9);
        let b = vec![1.0; 8];
        let apply = |v: &[f64]| a.iter().map(|row| dot(row, v)).collect::<Vec<f64>>();
        let few = conjugate_gradient(apply, &b, 3, 0.0);
        assert_eq!(few.residual_norms.len(), 3);
        let loose = conjugate_gradient(apply, &b, 50, 1e300);
        assert!(loose.residual_norms.is_empty() && loose.x.iter().all(|&v| v == 0.0));
    }
}
