//! The value panel: eq. 30's step for a critic linear in two features, drawn in its (φ₁, φ₂)
//! plane — error contours, the exact trust-region ellipse, both CG iterates and the step the
//! project's own rule (`crate::rl::value::fit_trust_region_recorded`) takes.

use super::batch::ChainBatch;
use super::geometry::{Grid, Mat2, Pt, ellipse, ellipse_extent};
use crate::rl::cg::{CgResult, conjugate_gradient};
use crate::rl::mlp::Trace;
use crate::rl::value::{
    TrustRegionRecord, ValueConfig, ValueDiagnostics, ValueFunction, fit_trust_region_recorded,
    gauss_newton_product, squared_error_gradient,
};
use crate::rng::seeded;

/// Grid points per side of the error contours.
const GRID_N: usize = 41;

/// A linear critic V_φ(s) = φ₁·x(s) + φ₂ as the project's value network: one input, no hidden
/// layer, one output, so its parameters are exactly (weight, bias).
pub fn linear_critic(phi: Pt) -> ValueFunction {
    let mut vf = ValueFunction::new(1, &[], &mut seeded(0));
    vf.net.params = vec![phi[0], phi[1]];
    vf
}

/// Everything the value panel shows for one batch and one ε.
#[derive(Clone, Debug)]
pub struct ValueStep {
    /// φ_old, where the step starts.
    pub phi_old: Pt,
    /// φ after the project's eq.-30 step (φ_old when it was rejected).
    pub phi_new: Pt,
    /// The batch's least-squares minimiser (the unconstrained fit).
    pub minimiser: Pt,
    /// σ² = mean squared error of V_old on the batch, in reward².
    pub sigma2: f64,
    /// The Gauss–Newton matrix H = (1/N) Σ j jᵀ (no damping), from the project's product.
    pub h: Mat2,
    /// ε of the constraint.
    pub epsilon: f64,
    /// The fit's record: gradient, CG iterates, direction, back-off trials.
    pub record: TrustRegionRecord,
    /// The fit's diagnostics (constraint reached, α, CG residuals …).
    pub diag: ValueDiagnostics,
    /// The undamped CG solve that gives the minimiser (two iterations).
    pub free_cg: CgResult,
    /// Mean squared error as φᵀSφ − 2bᵀφ + c: S (= H), b and c.
    pub error_terms: (Mat2, Pt, f64),
}

impl ValueStep {
    /// Runs eq. 30 from `phi_old` on `batch` with bound `epsilon` (other settings: the
    /// project's defaults), and the unconstrained solve for comparison.
    pub fn new(batch: &ChainBatch, phi_old: Pt, epsilon: f64) -> Self {
        let cfg = ValueConfig {
            epsilon,
            ..ValueConfig::default()
        };
        let mut vf = linear_critic(phi_old);
        let x = batch.features();
        let n = batch.len();
        let trace = vf.net.forward_trace(&x, n);
        let h = matrix_of(|v| gauss_newton_product(&vf.net, &trace, v, 0.0));
        let mut record = TrustRegionRecord::default();
        let diag =
            fit_trust_region_recorded(&mut vf, &trace, &batch.returns, &cfg, Some(&mut record));
        let phi_new = [vf.net.params[0], vf.net.params[1]];
        let old = linear_critic(phi_old);
        let free_cg = unconstrained_solve(&old, &trace, &batch.returns);
        let minimiser = [
            phi_old[0] - 0.5 * free_cg.x[0],
            phi_old[1] - 0.5 * free_cg.x[1],
        ];
        let n_f = n.max(1) as f64;
        let b = [
            x.iter()
                .zip(&batch.returns)
                .map(|(f, y)| f * y)
                .sum::<f64>()
                / n_f,
            batch.returns.iter().sum::<f64>() / n_f,
        ];
        let c = batch.returns.iter().map(|y| y * y).sum::<f64>() / n_f;
        ValueStep {
            phi_old,
            phi_new,
            minimiser,
            sigma2: diag.loss_before,
            h,
            epsilon,
            record,
            diag,
            free_cg,
            error_terms: (h, b, c),
        }
    }

    /// The batch's mean squared error (1/N)Σ(V_φ − V̂)² at φ, from its quadratic form.
    pub fn error_at(&self, phi: Pt) -> f64 {
        let (s, b, c) = &self.error_terms;
        let sp = super::geometry::mul(s, phi);
        phi[0] * sp[0] + phi[1] * sp[1] - 2.0 * (b[0] * phi[0] + b[1] * phi[1]) + c
    }

    /// The constraint's matrix in ½ΔᵀMΔ form: M = H/σ² (so ½ΔᵀMΔ = (1/N)ΣΔV²/(2σ²)).
    pub fn constraint_matrix(&self) -> Mat2 {
        let k = 1.0 / self.sigma2;
        [
            [self.h[0][0] * k, self.h[0][1] * k],
            [self.h[1][0] * k, self.h[1][1] * k],
        ]
    }

    /// The exact boundary of eq. 30's region around φ_old (V is linear, so the Gauss–Newton
    /// quadratic is the constraint itself).
    pub fn boundary(&self, points: usize) -> Vec<Pt> {
        ellipse(
            &self.constraint_matrix(),
            self.epsilon,
            self.phi_old,
            points,
        )
    }

    /// The CG iterates as points of the plane: φ_old − x_k/2 (the loss's Gauss–Newton Hessian
    /// is 2H).
    pub fn cg_points(&self) -> Vec<Pt> {
        self.record
            .cg_iterates
            .iter()
            .map(|x| [self.phi_old[0] - 0.5 * x[0], self.phi_old[1] - 0.5 * x[1]])
            .collect()
    }

    /// The back-off trials as points φ_old + α s, with whether each was accepted.
    pub fn trial_points(&self) -> Vec<(Pt, bool)> {
        let s = &self.record.direction;
        self.record
            .trials
            .iter()
            .map(|t| {
                let p = [
                    self.phi_old[0] + t.alpha * s[0],
                    self.phi_old[1] + t.alpha * s[1],
                ];
                (p, t.accepted)
            })
            .collect()
    }

    /// α before any back-off: √(2εσ²/sᵀHs), capped at 1 (the first trial's α).
    pub fn first_alpha(&self) -> Option<f64> {
        self.record.trials.first().map(|t| t.alpha)
    }

    /// The plane's view: φ_old, the step, the minimiser, the ellipse and `extra` points, padded.
    pub fn view(&self, extra: &[Pt]) -> ((f64, f64), (f64, f64)) {
        let e = ellipse_extent(&self.constraint_matrix(), self.epsilon);
        let mut pts = vec![
            [self.phi_old[0] - e[0], self.phi_old[1] - e[1]],
            [self.phi_old[0] + e[0], self.phi_old[1] + e[1]],
            self.minimiser,
        ];
        pts.extend_from_slice(extra);
        padded_box(&pts, 0.12)
    }

    /// The error surface on the view's grid (cheap: a quadratic form per node).
    pub fn error_grid(&self, view: ((f64, f64), (f64, f64))) -> Grid {
        Grid::sample(view.0, view.1, GRID_N, |p| self.error_at(p))
    }
}

/// The matrix of a 2-D linear map given as a product v ↦ A v.
pub fn matrix_of(mut apply: impl FnMut(&[f64]) -> Vec<f64>) -> Mat2 {
    let c0 = apply(&[1.0, 0.0]);
    let c1 = apply(&[0.0, 1.0]);
    [[c0[0], c1[0]], [c0[1], c1[1]]]
}

/// The unconstrained minimiser of the batch's error from `old`: CG on H x = g with no damping;
/// two iterations solve the 2-D system (x is twice the step, as in eq. 30's code).
pub fn unconstrained_solve(old: &ValueFunction, trace: &Trace, targets: &[f64]) -> CgResult {
    let g = squared_error_gradient(&old.net, trace, targets);
    conjugate_gradient(
        |v| gauss_newton_product(&old.net, trace, v, 0.0),
        &g,
        2,
        0.0,
    )
}

/// The bounding box of `pts` with `pad` of its size added on each side (never degenerate).
pub fn padded_box(pts: &[Pt], pad: f64) -> ((f64, f64), (f64, f64)) {
    let fin = pts.iter().filter(|p| p[0].is_finite() && p[1].is_finite());
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for p in fin {
        x0 = x0.min(p[0]);
        x1 = x1.max(p[0]);
        y0 = y0.min(p[1]);
        y1 = y1.max(p[1]);
    }
    if x0 > x1 {
        return ((-1.0, 1.0), (-1.0, 1.0));
    }
    let (wx, wy) = ((x1 - x0).max(1e-6), (y1 - y0).max(1e-6));
    (
        (x0 - pad * wx, x1 + pad * wx),
        (y0 - pad * wy, y1 + pad * wy),
    )
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)] // index loops read like the formulas they check
mod tests {
    use super::super::batch::{collect, the_chain};
    use super::*;
    use crate::rl::value::constraint_value;

    fn step(phi: Pt, eps: f64) -> (ChainBatch, ValueStep) {
        let b = collect(&the_chain(), [0.2, 0.0], phi, 3, 1);
        let s = ValueStep::new(&b, phi, eps);
        (b, s)
    }

    #[test]
    fn points_on_the_drawn_ellipse_meet_the_constraint_exactly() {
        for eps in [0.002, 0.01, 0.3] {
            let (b, s) = step([0.0, 0.0], eps);
            let x = b.features();
            let old = linear_critic(s.phi_old).predict(&x, b.len());
            for p in s.boundary(48) {
                let new = linear_critic(p).predict(&x, b.len());
                let c = constraint_value(&new, &old, s.sigma2);
                assert!(
                    (c - eps).abs() < 1e-9,
                    "ε = {eps}: constraint {c} on the ellipse"
                );
            }
        }
    }

    #[test]
    fn two_cg_iterations_solve_the_two_dimensional_system() {
        let (b, s) = step([1.0, -2.0], 0.01);
        // The normal equations, solved directly: S φ* = b.
        let (m, rhs, _) = s.error_terms;
        let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
        let direct = [
            (rhs[0] * m[1][1] - rhs[1] * m[0][1]) / det,
            (rhs[1] * m[0][0] - rhs[0] * m[1][0]) / det,
        ];
        assert_eq!(s.free_cg.residual_norms.len(), 2);
        for k in 0..2 {
            assert!(
                (s.minimiser[k] - direct[k]).abs() < 1e-9 * (1.0 + direct[k].abs()),
                "φ*[{k}]: CG {} vs direct {}",
                s.minimiser[k],
                direct[k]
            );
        }
        assert!(
            s.free_cg.residual_norms[1] < 1e-9,
            "{:?}",
            s.free_cg.residual_norms
        );
        // The fit's own CG (damped by 1e-3) also converges in two iterations.
        let cg = &s.record.cg_iterates;
        assert!(
            cg.len() <= 2 || s.diag.cg_residuals[1] < 1e-9,
            "{:?}",
            s.diag.cg_residuals
        );
        let _ = b;
    }

    #[test]
    fn the_accepted_step_meets_the_true_constraint_and_lies_in_the_ellipse() {
        for (phi, eps) in [([0.0, 0.0], 0.01), ([5.0, 3.0], 0.1), ([0.0, 0.0], 0.5)] {
            let (b, s) = step(phi, eps);
            assert!(s.diag.accepted, "{:?}", s.diag.rejection);
            let x = b.features();
            let old = linear_critic(s.phi_old).predict(&x, b.len());
            let new = linear_critic(s.phi_new).predict(&x, b.len());
            let c = constraint_value(&new, &old, s.sigma2);
            assert!(c <= eps, "constraint {c} > ε {eps}");
            assert!((c - s.diag.constraint).abs() < 1e-12);
            let d = [s.phi_new[0] - phi[0], s.phi_new[1] - phi[1]];
            let q = super::super::geometry::half_quadratic(&s.constraint_matrix(), d);
            assert!(
                (q - c).abs() < 1e-9 * (1.0 + c),
                "quadratic {q} vs constraint {c}"
            );
            // α = min(1, √(2εσ²/sᵀ(H+λI)s)): on the boundary unless the full step fits inside.
            let a0 = s.first_alpha().unwrap();
            let want = (2.0 * eps * s.sigma2 / s.record.shs).sqrt().min(1.0);
            assert_eq!(a0, want);
            if a0 < 1.0 && s.diag.backoffs == 0 {
                // On the boundary of the damped model: ε · sᵀHs / sᵀ(H + 10⁻³I)s, a hair inside.
                let dir = [s.record.direction[0], s.record.direction[1]];
                let shs = 2.0 * super::super::geometry::half_quadratic(&s.h, dir);
                let want = eps * shs / s.record.shs;
                assert!((c - want).abs() < 1e-9 * eps, "constraint {c} vs {want}");
                assert!(c > 0.9 * eps, "constraint {c} well inside ε {eps}");
            }
        }
    }

    #[test]
    fn the_error_surface_matches_the_batch() {
        let (b, s) = step([0.5, 1.0], 0.01);
        let x = b.features();
        for p in [[0.0, 0.0], [3.0, -1.0], s.phi_new] {
            let v = linear_critic(p).predict(&x, b.len());
            let mse = v
                .iter()
                .zip(&b.returns)
                .map(|(a, y)| (a - y) * (a - y))
                .sum::<f64>()
                / b.len() as f64;
            assert!((s.error_at(p) - mse).abs() < 1e-9 * (1.0 + mse));
        }
        assert!((s.error_at(s.phi_old) - s.sigma2).abs() < 1e-9 * s.sigma2);
    }
}
