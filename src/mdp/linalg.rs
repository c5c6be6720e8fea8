//! Dense linear solves by Gaussian elimination with partial pivoting (small systems only).

/// Why a linear system could not be solved.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SolveError {
    /// The matrix is (numerically) singular: no pivot larger than this was found in a column.
    Singular {
        /// The column whose best pivot was too small.
        column: usize,
    },
}

impl std::fmt::Display for SolveError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SolveError::Singular { column } => write!(f, "singular matrix (column {column})"),
        }
    }
}

impl std::error::Error for SolveError {}

/// Pivots smaller than this (relative to the matrix's largest entry) count as zero.
const PIVOT_TOLERANCE: f64 = 1e-12;

/// Solves `a · x = b` for x, where `a` is n×n in row-major order and `b` has n entries.
///
/// Both inputs are consumed as scratch space; the solution is returned. Partial pivoting (the
/// largest remaining entry of each column becomes the pivot) keeps the elimination stable for
/// the diagonally dominant systems the Bellman equations give.
pub fn solve(mut a: Vec<f64>, mut b: Vec<f64>) -> Result<Vec<f64>, SolveError> {
    let n = b.len();
    assert_eq!(
        a.len(),
        n * n,
        "the matrix is n×n for n right-hand-side entries"
    );
    let scale = a.iter().fold(0.0f64, |m, x| m.max(x.abs())).max(1e-300);
    for col in 0..n {
        let pivot_row = (col..n)
            .max_by(|&i, &j| a[i * n + col].abs().total_cmp(&a[j * n + col].abs()))
            .expect("the column range is not empty");
        if a[pivot_row * n + col].abs() <= PIVOT_TOLERANCE * scale {
            return Err(SolveError::Singular { column: col });
        }
        if pivot_row != col {
            for k in 0..n {
                a.swap(col * n + k, pivot_row * n + k);
            }
            b.swap(col, pivot_row);
        }
        eliminate_below(&mut a, &mut b, n, col);
    }
    Ok(back_substitute(&a, &b, n))
}

/// Subtracts multiples of row `col` from the rows below it so column `col` is zero there.
fn eliminate_below(a: &mut [f64], b: &mut [f64], n: usize, col: usize) {
    let pivot = a[col * n + col];
    for row in col + 1..n {
        let factor = a[row * n + col] / pivot;
        if factor == 0.0 {
            continue;
        }
        for k in col..n {
            a[row * n + k] -= factor * a[col * n + k];
        }
        b[row] -= factor * b[col];
    }
}

/// Solves the upper-triangular system left after elimination.
fn back_substitute(a: &[f64], b: &[f64], n: usize) -> Vec<f64> {
    let mut x = vec![0.0; n];
    for row in (0..n).rev() {
        let tail: f64 = (row + 1..n).map(|k| a[row * n + k] * x[k]).sum();
        x[row] = (b[row] - tail) / a[row * n + row];
    }
    x
}

/// The product `a · x` of an n×n row-major matrix and a vector (for residual checks).
pub fn mat_vec(a: &[f64], x: &[f64]) -> Vec<f64> {
    let n = x.len();
    assert_eq!(a.len(), n * n, "the matrix is n×n");
    (0..n)
        .map(|i| (0..n).map(|k| a[i * n + k] * x[k]).sum())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_system_that_needs_pivoting() {
        // The first pivot is zero: without row exchanges the elimination would divide by 0.
        let a = vec![0.0, 2.0, 1.0, 1.0, 1.0, 1.0, 2.0, 1.0, 3.0];
        let x_true = [1.0, -2.0, 3.0];
        let b = mat_vec(&a, &x_true);
        let x = solve(a, b).expect("regular");
        for (xi, ti) in x.iter().zip(x_true) {
            assert!((xi - ti).abs() < 1e-12, "{x:?} vs {x_true:?}");
        }
    }

    #[test]
    fn random_systems_have_tiny_residuals() {
        use rand::RngExt;
        let mut rng = crate::rng::seeded(3);
        for n in [1, 2, 5, 12] {
            let a: Vec<f64> = (0..n * n).map(|_| rng.random_range(-1.0..1.0)).collect();
            let b: Vec<f64> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
            let x = solve(a.clone(), b.clone()).expect("random matrices are regular");
            let ax = mat_vec(&a, &x);
            let worst = ax
                .iter()
                .zip(&b)
                .map(|(p, q)| (p - q).abs())
                .fold(0.0, f64::max);
            assert!(worst < 1e-10, "n={n}: residual {worst}");
        }
    }

    #[test]
    fn singular_matrix_is_reported() {
        let a = vec![1.0, 2.0, 2.0, 4.0];
        assert_eq!(
            solve(a, vec![1.0, 2.0]),
            Err(SolveError::Singular { column: 1 })
        );
    }
}
