//! Plane geometry for the trust-region ball: exact quadratic ellipses, level sets found along
//! rays, and marching-squares contours of a gridded function.

/// A point of a parameter plane.
pub type Pt = [f64; 2];

/// A symmetric 2×2 matrix, row-major.
pub type Mat2 = [[f64; 2]; 2];

/// M v.
pub fn mul(m: &Mat2, v: Pt) -> Pt {
    [
        m[0][0] * v[0] + m[0][1] * v[1],
        m[1][0] * v[0] + m[1][1] * v[1],
    ]
}

/// ½ vᵀ M v.
pub fn half_quadratic(m: &Mat2, v: Pt) -> f64 {
    let mv = mul(m, v);
    0.5 * (v[0] * mv[0] + v[1] * mv[1])
}

/// `points` points c + Δ with ½ ΔᵀMΔ = `level` exactly (up to rounding), M symmetric positive
/// definite, evenly spaced in the angle of the whitened coordinates; the first point is repeated
/// at the end so the path closes. Empty when M is not positive definite or level ≤ 0.
pub fn ellipse(m: &Mat2, level: f64, center: Pt, points: usize) -> Vec<Pt> {
    // M = L Lᵀ (Cholesky); Δ = √(2·level) L⁻ᵀ u for unit u gives ΔᵀMΔ = 2·level.
    let l11 = m[0][0].sqrt();
    let l21 = m[1][0] / l11;
    let l22 = (m[1][1] - l21 * l21).sqrt();
    if !(l11 > 0.0 && l22 > 0.0 && level > 0.0 && l11.is_finite() && l22.is_finite()) {
        return Vec::new();
    }
    let r = (2.0 * level).sqrt();
    (0..=points)
        .map(|k| {
            let t = std::f64::consts::TAU * (k % points.max(1)) as f64 / points.max(1) as f64;
            let (u0, u1) = (libm::cos(t), libm::sin(t));
            // L⁻ᵀ = [[1/l11, −l21/(l11·l22)], [0, 1/l22]].
            let d0 = u0 / l11 - u1 * l21 / (l11 * l22);
            let d1 = u1 / l22;
            [center[0] + r * d0, center[1] + r * d1]
        })
        .collect()
}

/// The axis-aligned half-extents of the ellipse ½ ΔᵀMΔ = level: √(2·level·(M⁻¹)ᵢᵢ).
pub fn ellipse_extent(m: &Mat2, level: f64) -> Pt {
    let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    if det.is_nan() || det <= 0.0 || level <= 0.0 {
        return [0.0, 0.0];
    }
    [
        (2.0 * level * m[1][1] / det).sqrt(),
        (2.0 * level * m[0][0] / det).sqrt(),
    ]
}

/// The level set f = `level` of a function with f(center) = 0, found along `rays` rays from
/// `center` (direction k: (scale₀ cos t_k, scale₁ sin t_k)) by bracketing outward and bisecting
/// to the last bit. The first crossing of each ray is returned; rays that never reach `level`
/// within 2⁴⁰ scale lengths are skipped. Closed like [`ellipse`].
pub fn level_along_rays(
    f: impl Fn(Pt) -> f64,
    center: Pt,
    level: f64,
    scale: Pt,
    rays: usize,
) -> Vec<Pt> {
    let at = |d: Pt, r: f64| [center[0] + r * d[0], center[1] + r * d[1]];
    let mut out: Vec<Pt> = (0..rays)
        .filter_map(|k| {
            let t = std::f64::consts::TAU * k as f64 / rays as f64;
            let d = [scale[0] * libm::cos(t), scale[1] * libm::sin(t)];
            let (mut lo, mut hi) = (0.0, 1.0 / 64.0);
            while f(at(d, hi)) < level {
                lo = hi;
                hi *= 2.0;
                if hi > 1e12 {
                    return None;
                }
            }
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if mid <= lo || mid >= hi {
                    break;
                }
                if f(at(d, mid)) < level {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            // Of the two bracketing points, the one whose value is nearer the level.
            let (plo, phi) = (at(d, lo), at(d, hi));
            Some(if (f(plo) - level).abs() < (f(phi) - level).abs() {
                plo
            } else {
                phi
            })
        })
        .collect();
    if let Some(&first) = out.first() {
        out.push(first);
    }
    out
}

/// A function sampled on a regular grid over [x0, x1] × [y0, y1].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Grid {
    /// Horizontal range.
    pub x: (f64, f64),
    /// Vertical range.
    pub y: (f64, f64),
    /// Samples per row (and per column): `n × n` values, row-major from (x0, y0).
    pub n: usize,
    /// The samples.
    pub values: Vec<f64>,
}

impl Grid {
    /// Samples `f` on an `n × n` grid.
    pub fn sample(x: (f64, f64), y: (f64, f64), n: usize, mut f: impl FnMut(Pt) -> f64) -> Self {
        let mut values = Vec::with_capacity(n * n);
        for j in 0..n {
            for i in 0..n {
                values.push(f(Grid::node(x, y, n, i, j)));
            }
        }
        Grid { x, y, n, values }
    }

    fn node(x: (f64, f64), y: (f64, f64), n: usize, i: usize, j: usize) -> Pt {
        let step = |(a, b): (f64, f64), k: usize| a + (b - a) * k as f64 / (n - 1).max(1) as f64;
        [step(x, i), step(y, j)]
    }

    /// Smallest and largest finite sample.
    pub fn range(&self) -> (f64, f64) {
        self.values
            .iter()
            .filter(|v| v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
                (lo.min(v), hi.max(v))
            })
    }

    /// Line segments of the contour f = `level` (marching squares, linear interpolation on
    /// the cell edges).
    pub fn contour(&self, level: f64) -> Vec<[Pt; 2]> {
        let n = self.n;
        let mut segs = Vec::new();
        if n < 2 {
            return segs;
        }
        let v = |i: usize, j: usize| self.values[j * n + i];
        let p = |i, j| Grid::node(self.x, self.y, n, i, j);
        let cross = |a: Pt, fa: f64, b: Pt, fb: f64| {
            let t = (level - fa) / (fb - fa);
            [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
        };
        for j in 0..n - 1 {
            for i in 0..n - 1 {
                let corners = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)];
                let f = corners.map(|(a, b)| v(a, b));
                let below = f.map(|x| x < level);
                if below.iter().all(|&b| b == below[0]) || f.iter().any(|x| !x.is_finite()) {
                    continue; // no crossing in this cell (the common case: no allocation)
                }
                let mut pts = [[0.0; 2]; 4];
                let mut m = 0;
                for e in 0..4 {
                    let (a, b) = (e, (e + 1) % 4);
                    if below[a] != below[b] {
                        let (ca, cb) = (corners[a], corners[b]);
                        pts[m] = cross(p(ca.0, ca.1), f[a], p(cb.0, cb.1), f[b]);
                        m += 1;
                    }
                }
                // Two crossings: one segment; four (a saddle): pair them around the cell.
                // A level through a node gives zero-length pieces there: drop them.
                for pair in pts[..m].chunks_exact(2).filter(|p| p[0] != p[1]) {
                    segs.push([pair[0], pair[1]]);
                }
            }
        }
        segs
    }
}

/// Joins segments that share end points (up to `tol`) into polylines, so a contour is drawn as
/// a few paths rather than hundreds of two-point ones.
pub fn chain(segs: &[[Pt; 2]], tol: f64) -> Vec<Vec<Pt>> {
    use std::collections::HashMap;
    let key = |p: Pt| ((p[0] / tol).round() as i64, (p[1] / tol).round() as i64);
    let mut at: HashMap<(i64, i64), Vec<usize>> = HashMap::new();
    for (i, s) in segs.iter().enumerate() {
        at.entry(key(s[0])).or_default().push(i);
        at.entry(key(s[1])).or_default().push(i);
    }
    let mut used = vec![false; segs.len()];
    let mut lines = Vec::new();
    for start in 0..segs.len() {
        if used[start] {
            continue;
        }
        used[start] = true;
        let mut line = vec![segs[start][0], segs[start][1]];
        // Grow forwards from the last point, then backwards from the first.
        for _ in 0..2 {
            loop {
                let end = *line.last().expect("a line has points");
                let next = at
                    .get(&key(end))
                    .and_then(|c| c.iter().find(|&&i| !used[i]));
                let Some(&i) = next else { break };
                used[i] = true;
                let s = segs[i];
                line.push(if key(s[0]) == key(end) { s[1] } else { s[0] });
            }
            line.reverse();
        }
        lines.push(line);
    }
    lines
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ellipse_points_sit_on_the_quadratic_level() {
        let m = [[3.0, 1.2], [1.2, 0.8]];
        for p in ellipse(&m, 0.07, [1.0, -2.0], 64) {
            let d = [p[0] - 1.0, p[1] + 2.0];
            let q = half_quadratic(&m, d);
            assert!((q - 0.07).abs() < 1e-14, "½ΔᵀMΔ = {q}");
        }
        let e = ellipse_extent(&m, 0.07);
        let pts = ellipse(&m, 0.07, [0.0, 0.0], 4000);
        let max0 = pts.iter().map(|p| p[0].abs()).fold(0.0, f64::max);
        assert!((max0 - e[0]).abs() < 1e-5 * e[0], "{max0} vs {}", e[0]);
    }

    #[test]
    fn rays_find_the_level_of_a_known_function() {
        let f = |p: Pt| p[0] * p[0] + 4.0 * p[1] * p[1];
        for p in level_along_rays(f, [0.0, 0.0], 0.5, [1.0, 1.0], 36) {
            assert!((f(p) - 0.5).abs() < 1e-12, "{}", f(p));
        }
    }

    #[test]
    fn chained_contours_keep_every_segment() {
        let g = Grid::sample((-1.0, 1.0), (-1.0, 1.0), 41, |p| p[0] * p[0] + p[1] * p[1]);
        // 0.26 passes through no grid node: the circle comes out as one closed line.
        let segs = g.contour(0.26);
        let lines = chain(&segs, 1e-9);
        assert_eq!(lines.len(), 1, "one closed circle");
        assert_eq!(lines[0].len(), segs.len() + 1);
        // 0.25 passes through nodes such as (0.3, 0.4); lines may break there, none is lost.
        let segs = g.contour(0.25);
        let lines = chain(&segs, 1e-9);
        assert_eq!(lines.iter().map(|l| l.len() - 1).sum::<usize>(), segs.len());
    }

    #[test]
    fn contours_of_a_paraboloid_lie_on_circles() {
        let g = Grid::sample((-1.0, 1.0), (-1.0, 1.0), 41, |p| p[0] * p[0] + p[1] * p[1]);
        let segs = g.contour(0.25);
        assert!(segs.len() > 20);
        for s in segs {
            for p in s {
                let r = (p[0] * p[0] + p[1] * p[1]).sqrt();
                assert!((r - 0.5).abs() < 0.01, "r = {r}");
            }
        }
    }
}
