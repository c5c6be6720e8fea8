//! A small multilayer perceptron (tanh hidden layers, linear output) with hand-written
//! reverse-mode gradients and forward-mode Jacobian-vector products over a whole batch.
//!
//! All parameters live in one flat `Vec<f64>` so trust-region code can treat them as a vector.
//! Layout, layer by layer: the weight matrix `W` (outputs × inputs, row-major), then the bias.
//! Batches are row-major too: sample `i`'s features are `x[i*dim .. (i+1)*dim]`.

use crate::rng::Rng;
use serde::{Deserialize, Serialize};

#[cfg(test)]
#[path = "mlp_reference.rs"]
mod reference;

/// A fully connected network: `sizes[0]` inputs, tanh hidden layers, `sizes.last()` outputs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Mlp {
    /// Widths of every layer, inputs first, outputs last. `[n_in, n_out]` is a linear map.
    pub sizes: Vec<usize>,
    /// All weights and biases, in the layout described in the module docs.
    pub params: Vec<f64>,
}

/// The activations of one forward pass, kept for the backward pass and for JVPs.
#[derive(Clone, Debug)]
pub struct Trace {
    /// Number of samples in the batch.
    pub n: usize,
    /// `acts[0]` is the input batch, `acts[l]` the output of layer `l` (after tanh for hidden
    /// layers); the last entry is the network's output, `n × sizes.last()`.
    pub acts: Vec<Vec<f64>>,
}

impl Trace {
    /// The network's output for the batch, row-major `n × n_out`.
    pub fn output(&self) -> &[f64] {
        self.acts.last().expect("a trace has at least the input")
    }
}

/// `w` (rows × cols, row-major) transposed to cols × rows.
fn transpose(w: &[f64], rows: usize, cols: usize) -> Vec<f64> {
    let mut t = vec![0.0; w.len()];
    for r in 0..rows {
        for c in 0..cols {
            t[c * rows + r] = w[r * cols + c];
        }
    }
    t
}

/// Whether a block's weight gradient is first summed from zero in a scratch array and then
/// added to the gradient (true), or added to the gradient row by row (false). The two round
/// differently, and the choice depends on the block's row count `n`, so it is part of the
/// result: it was first made for speed, and every record since was computed with it.
fn outputs_innermost(n: usize, n_in: usize, n_out: usize) -> bool {
    n >= 4 && (n_out > n_in || n_out >= 16)
}

// The kernels below keep their running sums in fixed-size local arrays (registers) rather than
// in the output arrays, and sum in exactly the order of the plain loops they replaced (kept in
// `mlp_reference.rs`, which the tests compare with bit for bit): every sum starts from its
// bias (or +0.0) and adds its terms in ascending index order, rows in ascending order.

/// Layers at least this wide run their dense products with a tile of outputs per row (over the
/// transposed weights); narrower ones run a group of rows per output, so the short sums of
/// different rows overlap instead of waiting on one another.
const OUTPUT_TILES_FROM: usize = 4;

/// Rows per group in the narrow-layer kernel.
const ROW_GROUP: usize = 8;

/// Runs `body` once for each tile of consecutive indices covering `0..len`, with `start` the
/// tile's first index and the const `w` its width: widths 16, 8, 4, 2, 1 (none above `max`), as
/// they fit, so the kernels are compiled for a handful of fixed widths.
macro_rules! for_tiles {
    ($len:expr, $max:literal, |$start:ident, $w:ident| $body:expr) => {{
        let len = $len;
        let mut $start = 0;
        for_tiles!(@step 16, $max, len, $start, $w, $body);
        for_tiles!(@step 8, $max, len, $start, $w, $body);
        for_tiles!(@step 4, $max, len, $start, $w, $body);
        for_tiles!(@step 2, $max, len, $start, $w, $body);
        for_tiles!(@step 1, $max, len, $start, $w, $body);
    }};
    (@step $t:literal, $max:literal, $len:ident, $start:ident, $w:ident, $body:expr) => {
        if $t <= $max {
            while $len - $start >= $t {
                {
                    const $w: usize = $t;
                    $body;
                }
                $start += $t;
            }
        }
    };
}

/// `out[i][j] = b[j] + Σ_k x[i][k] w[j][k]` (x·Wᵀ + b) for every row of `x`; without a bias the
/// sums start from +0.0. `wt` is Wᵀ (n_in × n_out) for layers of at least
/// [`OUTPUT_TILES_FROM`] outputs, and may be empty for narrower ones.
#[inline(always)]
fn dense_into(
    out: &mut [f64],
    x: &[f64],
    w: &[f64],
    wt: &[f64],
    b: Option<&[f64]>,
    n_in: usize,
    n_out: usize,
) {
    let n = x.len() / n_in;
    debug_assert_eq!(out.len(), n * n_out);
    if n_out >= OUTPUT_TILES_FROM {
        for (xi, oi) in x.chunks_exact(n_in).zip(out.chunks_exact_mut(n_out)) {
            for_tiles!(n_out, 8, |j0, T| dense_tile::<T>(xi, wt, b, n_out, j0, oi));
        }
        return;
    }
    for (j, wj) in w.chunks_exact(n_in).enumerate() {
        let bj = b.map_or(0.0, |b| b[j]);
        let mut groups = x.chunks_exact(ROW_GROUP * n_in);
        let mut i = 0;
        for xg in &mut groups {
            let mut acc = [bj; ROW_GROUP];
            for (k, c) in wj.iter().enumerate() {
                for (r, s) in acc.iter_mut().enumerate() {
                    *s += xg[r * n_in + k] * c;
                }
            }
            for (r, s) in acc.into_iter().enumerate() {
                out[(i + r) * n_out + j] = s;
            }
            i += ROW_GROUP;
        }
        for xi in groups.remainder().chunks_exact(n_in) {
            let mut s = bj;
            for (a, c) in xi.iter().zip(wj) {
                s += a * c;
            }
            out[i * n_out + j] = s;
            i += 1;
        }
    }
}

/// Outputs `j0 .. j0 + T` of one row of [`dense_into`].
#[inline(always)]
fn dense_tile<const T: usize>(
    xi: &[f64],
    wt: &[f64],
    b: Option<&[f64]>,
    n_out: usize,
    j0: usize,
    oi: &mut [f64],
) {
    let mut acc = [0.0; T];
    if let Some(b) = b {
        acc.copy_from_slice(&b[j0..j0 + T]);
    }
    for (k, a) in xi.iter().enumerate() {
        let wk = &wt[k * n_out + j0..k * n_out + j0 + T];
        for (s, c) in acc.iter_mut().zip(wk) {
            *s += a * c;
        }
    }
    oi[j0..j0 + T].copy_from_slice(&acc);
}

/// Adds a block's parameter gradient Σ_i δ_i x_iᵀ to `gw` (n_out × n_in) and the column sums
/// of δ to `gb`, each in row order (see [`outputs_innermost`] for the two ways `gw` is summed).
#[inline(always)]
fn accumulate_outer(
    gw: &mut [f64],
    gb: &mut [f64],
    x: &[f64],
    delta: &[f64],
    n_in: usize,
    n_out: usize,
) {
    let n = x.len() / n_in;
    for_tiles!(n_out, 16, |j0, T| column_sums::<T>(gb, delta, n_out, j0));
    if outputs_innermost(n, n_in, n_out) {
        for k in 0..n_in {
            for_tiles!(n_out, 16, |j0, T| {
                let acc = outer_from_zero::<T>(x, delta, n_in, n_out, k, j0);
                for (t, s) in acc.into_iter().enumerate() {
                    gw[(j0 + t) * n_in + k] += s;
                }
            });
        }
        return;
    }
    for j in 0..n_out {
        for_tiles!(n_in, 16, |k0, T| outer_in_place::<T>(
            gw, x, delta, n_in, n_out, j, k0
        ));
    }
}

/// `gb[j0 .. j0 + T] += δ_i[j0 .. j0 + T]` for every row i, in row order.
#[inline(always)]
fn column_sums<const T: usize>(gb: &mut [f64], delta: &[f64], n_out: usize, j0: usize) {
    let mut acc = [0.0; T];
    acc.copy_from_slice(&gb[j0..j0 + T]);
    for di in delta.chunks_exact(n_out) {
        for (s, d) in acc.iter_mut().zip(&di[j0..j0 + T]) {
            *s += d;
        }
    }
    gb[j0..j0 + T].copy_from_slice(&acc);
}

/// Σ_i x_i[k] δ_i[j0 .. j0 + T] from +0.0, in row order.
#[inline(always)]
fn outer_from_zero<const T: usize>(
    x: &[f64],
    delta: &[f64],
    n_in: usize,
    n_out: usize,
    k: usize,
    j0: usize,
) -> [f64; T] {
    let mut acc = [0.0; T];
    for (xi, di) in x.chunks_exact(n_in).zip(delta.chunks_exact(n_out)) {
        let a = xi[k];
        for (s, d) in acc.iter_mut().zip(&di[j0..j0 + T]) {
            *s += a * d;
        }
    }
    acc
}

/// `gw[j][k0 .. k0 + T] += δ_i[j] x_i[k0 .. k0 + T]` for every row i, in row order.
#[inline(always)]
fn outer_in_place<const T: usize>(
    gw: &mut [f64],
    x: &[f64],
    delta: &[f64],
    n_in: usize,
    n_out: usize,
    j: usize,
    k0: usize,
) {
    let g = &mut gw[j * n_in + k0..j * n_in + k0 + T];
    let mut acc = [0.0; T];
    acc.copy_from_slice(g);
    for (xi, di) in x.chunks_exact(n_in).zip(delta.chunks_exact(n_out)) {
        let d = di[j];
        for (s, a) in acc.iter_mut().zip(&xi[k0..k0 + T]) {
            *s += d * a;
        }
    }
    g.copy_from_slice(&acc);
}

/// The cotangent of a hidden layer's input: `dx_i[k] = (Σ_j δ_i[j] w[j][k]) · (1 − h_i[k]²)`,
/// the sum from +0.0 in ascending j, with `h` the layer's input (a tanh output).
#[inline(always)]
fn backprop_rows(dx: &mut [f64], delta: &[f64], w: &[f64], h: &[f64], n_in: usize, n_out: usize) {
    for ((dxi, di), hi) in dx
        .chunks_exact_mut(n_in)
        .zip(delta.chunks_exact(n_out))
        .zip(h.chunks_exact(n_in))
    {
        for_tiles!(n_in, 8, |k0, T| {
            let mut acc = [0.0; T];
            for (wj, dij) in w.chunks_exact(n_in).zip(di) {
                for (s, c) in acc.iter_mut().zip(&wj[k0..k0 + T]) {
                    *s += dij * c;
                }
            }
            for ((d, s), h) in dxi[k0..k0 + T].iter_mut().zip(acc).zip(&hi[k0..k0 + T]) {
                *d = s * (1.0 - h * h);
            }
        });
    }
}

/// tanh(x), bit for bit the same as `libm::tanh` (musl's, via its `expm1`), written so that
/// every case is computed and the right one selected instead of branched to, which lets the
/// compiler run several lanes at once: the hidden units' inputs fall on all sides of libm's
/// thresholds, its branches mispredicted often, and tanh was a third of the cart-pole sweep's
/// time. Each case is libm's own sequence of operations (its k = ±1 reduction is the general
/// one at k = ±1, which rounds the same), so the results agree for every input; a test
/// compares them on millions of values around each threshold.
#[inline(always)]
pub fn tanh(x: f64) -> f64 {
    // The thresholds on the high word of |x|, as |x| ≥ the first double above them.
    const LARGE: f64 = f64::from_bits(0x3fe193eb << 32); // ln(3)/2
    const MIDDLE: f64 = f64::from_bits(0x3fd058af << 32); // ln(5/3)/2
    const HUGE: f64 = f64::from_bits(0x40340001 << 32); // 20
    const NORMAL: f64 = f64::from_bits(0x00100000 << 32);
    let a = x.abs();
    let large = a >= LARGE;
    let middle = a >= MIDDLE;
    // expm1's argument: 2|x| in the upper cases, −2|x| below. Clamped so that the cases not
    // taken (|x| > 20, NaN) stay in range; the taken ones have |y| ≤ 40.
    let y = select(middle, 2.0 * a, -2.0 * a).clamp(-41.0, 41.0);
    let em1 = expm1_within_41(y);
    let den = em1 + 2.0;
    let num = select(large, 2.0, select(middle, em1, -em1));
    let q = num / den;
    let t = select(
        a >= HUGE || a.is_nan(), // |x| > 20 or NaN
        1.0 - 0.0 / a,
        select(
            large,
            1.0 - q,
            select(a >= NORMAL, q, a), // |x| subnormal or zero: x itself
        ),
    );
    select(x.is_sign_negative(), -t, t)
}

/// `if c { a } else { b }` on values already computed, which the compiler keeps a select.
#[inline(always)]
fn select(c: bool, a: f64, b: f64) -> f64 {
    if c { a } else { b }
}

// libm's expm1 constants, by their bits (its source gives them in decimal and hex).
const LN2_HI: f64 = f64::from_bits(0x3fe62e42fee00000);
const LN2_LO: f64 = f64::from_bits(0x3dea39ef35793c76);
const INVLN2: f64 = f64::from_bits(0x3ff71547652b82fe);
const Q1: f64 = f64::from_bits(0xbfa11111111110f4);
const Q2: f64 = f64::from_bits(0x3f5a01a019fe5585);
const Q3: f64 = f64::from_bits(0xbf14ce199eaadbb7);
const Q4: f64 = f64::from_bits(0x3ed0cfca86e65239);
const Q5: f64 = f64::from_bits(0xbe8afdb76e09c32d);

/// libm's `expm1(y)` for |y| ≤ 41 (not NaN), its branches turned into selects.
#[inline(always)]
fn expm1_within_41(y: f64) -> f64 {
    // libm's thresholds on the high word of |y|, as |y| against the doubles they bound.
    const REDUCE: f64 = f64::from_bits(0x3fd62e43 << 32); // > 0.5 ln2
    const NEAR: f64 = f64::from_bits(0x3ff0a2b2 << 32); // < 1.5 ln2
    const TINY: f64 = f64::from_bits(0x3c900000 << 32); // < 2^-54
    let ay = y.abs();
    let negative = y < 0.0;
    // Argument reduction y = k ln2 + r: libm's k = ±1 case (0.5 ln2 < |y| < 1.5 ln2) is the
    // general formula at t = ±1 (1·LN2_HI and 1·LN2_LO are exact), and at k = 0 the formula
    // gives r = y, c = 0, as libm's k = 0 case does.
    let general = (INVLN2 * y + select(negative, -0.5, 0.5)) as i32 as f64;
    let tk = select(
        ay >= REDUCE,
        select(ay < NEAR, select(negative, -1.0, 1.0), general),
        0.0,
    );
    let hi = y - tk * LN2_HI;
    let lo = tk * LN2_LO;
    let x = hi - lo;
    let c = (hi - x) - lo;
    let hfx = 0.5 * x;
    let hxs = x * hfx;
    let r1 = 1.0 + hxs * (Q1 + hxs * (Q2 + hxs * (Q3 + hxs * (Q4 + hxs * Q5))));
    let t = 3.0 - r1 * hfx;
    let e0 = hxs * ((r1 - t) / (6.0 - x * t));
    let at_k0 = x - (x * e0 - hxs);
    let e = x * (e0 - c) - c - hxs;
    let at_km1 = 0.5 * (x - e) - 0.5;
    let at_k1 = select(x < -0.25, -2.0 * (e - (x + 0.5)), 1.0 + 2.0 * (x - e));
    let k = tk as i64;
    let twopk = f64::from_bits(((0x3ff + k) as u64) << 52);
    let uf = f64::from_bits(((0x3ff - k) as u64) << 52);
    let outside = (x - e + 1.0) * twopk - 1.0;
    let below_20 = (x - e + (1.0 - uf)) * twopk;
    let from_20 = (x - (e + uf) + 1.0) * twopk;
    let scaled = select(
        !(0.0..=56.0).contains(&tk),
        outside,
        select(tk < 20.0, below_20, from_20),
    );
    let by_k = select(
        tk == 0.0,
        at_k0,
        select(tk == -1.0, at_km1, select(tk == 1.0, at_k1, scaled)),
    );
    select(ay < TINY, y, by_k)
}

/// [`tanh`] of every element, in place; on x86-64 two at a time in SSE2 lanes (the same
/// operations in the same order), elsewhere one at a time.
#[inline(always)]
pub fn tanh_in_place(z: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    let z = {
        let mut pairs = z.chunks_exact_mut(2);
        for p in &mut pairs {
            let r = sse2::tanh2([p[0], p[1]]);
            p.copy_from_slice(&r);
        }
        pairs.into_remainder()
    };
    z.iter_mut().for_each(|v| *v = tanh(*v));
}

/// [`tanh`] in two SSE2 lanes (part of every x86-64 processor), line for line.
#[cfg(target_arch = "x86_64")]
#[allow(unused_unsafe)] // the intrinsics are safe to call from Rust 1.87 on; the MSRV is 1.86
pub(crate) mod sse2 {
    use super::{INVLN2, LN2_HI, LN2_LO, Q1, Q2, Q3, Q4, Q5};
    use core::arch::x86_64::*;

    /// `if m { a } else { b }` per lane (m all ones or all zeros).
    #[inline(always)]
    fn sel(m: __m128d, a: __m128d, b: __m128d) -> __m128d {
        unsafe { _mm_or_pd(_mm_and_pd(m, a), _mm_andnot_pd(m, b)) }
    }

    #[inline(always)]
    fn splat(v: f64) -> __m128d {
        unsafe { _mm_set1_pd(v) }
    }

    #[inline(always)]
    fn bits(b: u64) -> __m128d {
        splat(f64::from_bits(b))
    }

    /// Two lanes of [`super::tanh`].
    #[inline(always)]
    pub fn tanh2(xs: [f64; 2]) -> [f64; 2] {
        unsafe {
            let x = _mm_loadu_pd(xs.as_ptr());
            let sign = bits(1 << 63);
            let a = _mm_andnot_pd(sign, x);
            let large = _mm_cmpge_pd(a, bits(0x3fe193eb << 32));
            let middle = _mm_cmpge_pd(a, bits(0x3fd058af << 32));
            let y = sel(
                middle,
                _mm_mul_pd(splat(2.0), a),
                _mm_mul_pd(splat(-2.0), a),
            );
            // Clamping as `f64::clamp` does for every number; a NaN lane becomes −41 here,
            // which only the |x| > 20 case, which ignores y, can see.
            let y = _mm_min_pd(_mm_max_pd(y, splat(-41.0)), splat(41.0));
            let em1 = expm1_within_41(y);
            let den = _mm_add_pd(em1, splat(2.0));
            let num = sel(large, splat(2.0), sel(middle, em1, _mm_xor_pd(em1, sign)));
            let q = _mm_div_pd(num, den);
            let huge = _mm_cmpnlt_pd(a, bits(0x40340001 << 32)); // |x| > 20 or NaN
            let normal = _mm_cmpge_pd(a, bits(0x00100000 << 32));
            let t = sel(
                huge,
                _mm_sub_pd(splat(1.0), _mm_div_pd(splat(0.0), a)),
                sel(large, _mm_sub_pd(splat(1.0), q), sel(normal, q, a)),
            );
            let r = _mm_xor_pd(t, _mm_and_pd(x, sign));
            let mut out = [0.0; 2];
            _mm_storeu_pd(out.as_mut_ptr(), r);
            out
        }
    }

    /// Two lanes of [`super::expm1_within_41`].
    #[inline(always)]
    fn expm1_within_41(y: __m128d) -> __m128d {
        unsafe {
            let (add, sub, mul) = (_mm_add_pd, _mm_sub_pd, _mm_mul_pd);
            let ay = _mm_andnot_pd(bits(1 << 63), y);
            let negative = _mm_cmplt_pd(y, splat(0.0));
            let half = sel(negative, splat(-0.5), splat(0.5));
            let general = _mm_cvtepi32_pd(_mm_cvttpd_epi32(add(mul(splat(INVLN2), y), half)));
            let one = sel(negative, splat(-1.0), splat(1.0));
            let reduce = _mm_cmpge_pd(ay, bits(0x3fd62e43 << 32));
            let near = _mm_cmplt_pd(ay, bits(0x3ff0a2b2 << 32));
            let tk = sel(reduce, sel(near, one, general), splat(0.0));
            let hi = sub(y, mul(tk, splat(LN2_HI)));
            let lo = mul(tk, splat(LN2_LO));
            let x = sub(hi, lo);
            let c = sub(sub(hi, x), lo);
            let hfx = mul(splat(0.5), x);
            let hxs = mul(x, hfx);
            let mut p = add(splat(Q4), mul(hxs, splat(Q5)));
            p = add(splat(Q3), mul(hxs, p));
            p = add(splat(Q2), mul(hxs, p));
            p = add(splat(Q1), mul(hxs, p));
            let r1 = add(splat(1.0), mul(hxs, p));
            let t = sub(splat(3.0), mul(r1, hfx));
            let e0 = mul(hxs, _mm_div_pd(sub(r1, t), sub(splat(6.0), mul(x, t))));
            let at_k0 = sub(x, sub(mul(x, e0), hxs));
            let e = sub(sub(mul(x, sub(e0, c)), c), hxs);
            let at_km1 = sub(mul(splat(0.5), sub(x, e)), splat(0.5));
            let at_k1 = sel(
                _mm_cmplt_pd(x, splat(-0.25)),
                mul(splat(-2.0), sub(e, add(x, splat(0.5)))),
                add(splat(1.0), mul(splat(2.0), sub(x, e))),
            );
            // 2^k and 2^-k from k in the exponent field.
            let k32 = _mm_cvttpd_epi32(tk);
            let k64 = _mm_unpacklo_epi32(k32, _mm_srai_epi32(k32, 31));
            let bias = _mm_set1_epi64x(0x3ff);
            let twopk = _mm_castsi128_pd(_mm_slli_epi64(_mm_add_epi64(bias, k64), 52));
            let uf = _mm_castsi128_pd(_mm_slli_epi64(_mm_sub_epi64(bias, k64), 52));
            let outside = sub(mul(add(sub(x, e), splat(1.0)), twopk), splat(1.0));
            let below_20 = mul(add(sub(x, e), sub(splat(1.0), uf)), twopk);
            let from_20 = mul(add(sub(x, add(e, uf)), splat(1.0)), twopk);
            let out_of_range =
                _mm_or_pd(_mm_cmplt_pd(tk, splat(0.0)), _mm_cmpgt_pd(tk, splat(56.0)));
            let scaled = sel(
                out_of_range,
                outside,
                sel(_mm_cmplt_pd(tk, splat(20.0)), below_20, from_20),
            );
            let by_k = sel(
                _mm_cmpeq_pd(tk, splat(0.0)),
                at_k0,
                sel(
                    _mm_cmpeq_pd(tk, splat(-1.0)),
                    at_km1,
                    sel(_mm_cmpeq_pd(tk, splat(1.0)), at_k1, scaled),
                ),
            );
            sel(_mm_cmplt_pd(ay, bits(0x3c900000 << 32)), y, by_k)
        }
    }
}

/// Per-call scratch arrays of the block passes, each large enough for one block of the widest
/// layer, so no block allocates.
struct Scratch {
    bufs: [Vec<f64>; 3],
}

impl Scratch {
    fn new(net: &Mlp) -> Self {
        let len = BLOCK * net.sizes.iter().copied().max().unwrap_or(0);
        Scratch {
            bufs: std::array::from_fn(|_| vec![0.0; len]),
        }
    }
}

/// The transposed weight matrix of every layer of `p` (laid out as `Mlp::params`) that
/// [`dense_into`] runs with output tiles; an empty one for the others.
fn transposed_weights(net: &Mlp, p: &[f64]) -> Vec<Vec<f64>> {
    (0..net.layers())
        .map(|l| {
            let (w0, b0, _) = net.offsets(l);
            let (n_in, n_out) = (net.sizes[l], net.sizes[l + 1]);
            if n_out >= OUTPUT_TILES_FROM {
                transpose(&p[w0..b0], n_out, n_in)
            } else {
                Vec::new()
            }
        })
        .collect()
}

impl Mlp {
    /// A network of the given widths with weights ~ N(0, 1/fan_in), zero biases, and the last
    /// layer's weights multiplied by `out_scale` (a small value starts a policy near zero mean).
    pub fn new(sizes: &[usize], out_scale: f64, rng: &mut Rng) -> Self {
        assert!(
            sizes.len() >= 2,
            "an MLP needs an input and an output width"
        );
        let mut params = Vec::with_capacity(Self::count(sizes));
        let layers = sizes.len() - 1;
        for l in 0..layers {
            let (n_in, n_out) = (sizes[l], sizes[l + 1]);
            let scale = if l + 1 == layers { out_scale } else { 1.0 } / (n_in as f64).sqrt();
            for _ in 0..n_in * n_out {
                let z = crate::normal::standard_normal(rng);
                params.push(scale * z);
            }
            params.extend(std::iter::repeat_n(0.0, n_out));
        }
        Mlp {
            sizes: sizes.to_vec(),
            params,
        }
    }

    /// Number of parameters of a network with these widths.
    pub fn count(sizes: &[usize]) -> usize {
        sizes.windows(2).map(|w| w[0] * w[1] + w[1]).sum()
    }

    /// Input width.
    pub fn n_in(&self) -> usize {
        self.sizes[0]
    }

    /// Output width.
    pub fn n_out(&self) -> usize {
        *self.sizes.last().expect("at least two widths")
    }

    fn layers(&self) -> usize {
        self.sizes.len() - 1
    }

    /// Offsets of layer `l`'s weights and biases in `params`: (w_start, b_start, b_end).
    fn offsets(&self, l: usize) -> (usize, usize, usize) {
        let start = Mlp::count(&self.sizes[..=l]);
        let (n_in, n_out) = (self.sizes[l], self.sizes[l + 1]);
        let b = start + n_in * n_out;
        (start, b, b + n_out)
    }

    /// Forward pass over `n` samples, keeping every activation.
    pub fn forward_trace(&self, x: &[f64], n: usize) -> Trace {
        assert_eq!(
            x.len(),
            n * self.n_in(),
            "batch of {n} rows of {}",
            self.n_in()
        );
        let wt = transposed_weights(self, &self.params);
        let mut acts = vec![x.to_vec()];
        for (l, wt) in wt.iter().enumerate() {
            let mut z = vec![0.0; n * self.sizes[l + 1]];
            self.layer_forward(l, wt, &acts[l], &mut z);
            acts.push(z);
        }
        Trace { n, acts }
    }

    /// The network's outputs for `n` samples, row-major `n × n_out`.
    pub fn forward(&self, x: &[f64], n: usize) -> Vec<f64> {
        assert_eq!(
            x.len(),
            n * self.n_in(),
            "batch of {n} rows of {}",
            self.n_in()
        );
        let wt = transposed_weights(self, &self.params);
        let mut input: Option<Vec<f64>> = None;
        for (l, wt) in wt.iter().enumerate() {
            let mut z = vec![0.0; n * self.sizes[l + 1]];
            self.layer_forward(l, wt, input.as_deref().unwrap_or(x), &mut z);
            input = Some(z);
        }
        input.expect("at least one layer")
    }

    /// Layer `l` applied to the rows of `x`, tanh included for hidden layers; `wt` from
    /// [`transposed_weights`].
    fn layer_forward(&self, l: usize, wt: &[f64], x: &[f64], z: &mut [f64]) {
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: this processor has AVX2, the one feature the twin is compiled for.
            return unsafe { self.layer_forward_avx2(l, wt, x, z) };
        }
        self.layer_forward_any(l, wt, x, z)
    }

    /// [`Self::layer_forward`] compiled for AVX2: the same operations in the same order, in wider lanes.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn layer_forward_avx2(&self, l: usize, wt: &[f64], x: &[f64], z: &mut [f64]) {
        self.layer_forward_any(l, wt, x, z)
    }

    /// The body of [`Self::layer_forward`], inlined into both of its builds.
    #[inline(always)]
    fn layer_forward_any(&self, l: usize, wt: &[f64], x: &[f64], z: &mut [f64]) {
        let (w0, b0, b1) = self.offsets(l);
        let (n_in, n_out) = (self.sizes[l], self.sizes[l + 1]);
        let (w, b) = (&self.params[w0..b0], &self.params[b0..b1]);
        dense_into(z, x, w, wt, Some(b), n_in, n_out);
        if l + 1 < self.layers() {
            tanh_in_place(z);
        }
    }

    /// Reverse mode: Σ_i (dL/dy_i)·∂y_i/∂θ, the gradient of a scalar loss w.r.t. `params`,
    /// given `dout` = dL/d(output) for every sample (row-major `n × n_out`).
    pub fn backward(&self, trace: &Trace, dout: &[f64]) -> Vec<f64> {
        assert_eq!(dout.len(), trace.n * self.n_out());
        let mut grad = vec![0.0; self.params.len()];
        let mut ws = Scratch::new(self);
        let k = self.n_out();
        for (start, end) in blocks(trace.n) {
            let rows = (end - start) * k;
            ws.bufs[0][..rows].copy_from_slice(&dout[start * k..end * k]);
            self.backward_block(trace, start, end, &mut grad, &mut ws);
        }
        grad
    }

    /// Forward mode: (∂y_i/∂θ)·v for every sample, row-major `n × n_out`, at the point of
    /// `trace`. `v` has one entry per parameter.
    pub fn jvp(&self, trace: &Trace, v: &[f64]) -> Vec<f64> {
        assert_eq!(v.len(), self.params.len());
        let (wt, vt) = (
            transposed_weights(self, &self.params),
            transposed_weights(self, v),
        );
        let mut ws = Scratch::new(self);
        let k = self.n_out();
        let mut out = vec![0.0; trace.n * k];
        for (start, end) in blocks(trace.n) {
            self.jvp_block(trace, start, end, v, &wt, &vt, &mut ws);
            out[start * k..end * k].copy_from_slice(&ws.bufs[0][..(end - start) * k]);
        }
        out
    }

    /// Σ_i J_iᵀ diag(w) J_i v with J_i = ∂y_i/∂θ: a Gauss-Newton (or Fisher) matrix times `v`,
    /// with `w` one weight per output. Fuses the JVP and the reverse pass block by block, so
    /// the intermediate arrays stay in cache.
    pub fn jtwj_vp(&self, trace: &Trace, v: &[f64], w: &[f64]) -> Vec<f64> {
        assert_eq!(w.len(), self.n_out());
        assert_eq!(v.len(), self.params.len());
        let (wt, vt) = (
            transposed_weights(self, &self.params),
            transposed_weights(self, v),
        );
        let mut ws = Scratch::new(self);
        let mut out = vec![0.0; self.params.len()];
        for (start, end) in blocks(trace.n) {
            self.jvp_block(trace, start, end, v, &wt, &vt, &mut ws);
            for row in ws.bufs[0][..(end - start) * w.len()].chunks_exact_mut(w.len()) {
                row.iter_mut().zip(w).for_each(|(x, w)| *x *= w);
            }
            self.backward_block(trace, start, end, &mut out, &mut ws);
        }
        out
    }

    /// Rows `start..end` of the activations of layer `l`'s input (`l` = layers: the output).
    fn block_act<'a>(&self, trace: &'a Trace, l: usize, start: usize, end: usize) -> &'a [f64] {
        let w = self.sizes[l];
        &trace.acts[l][start * w..end * w]
    }

    /// The reverse pass over rows `start..end`, adding their gradient to `grad`. Reads dL/dy
    /// from `ws.bufs[0]` (and overwrites the scratch arrays).
    fn backward_block(
        &self,
        trace: &Trace,
        start: usize,
        end: usize,
        grad: &mut [f64],
        ws: &mut Scratch,
    ) {
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: this processor has AVX2, the one feature the twin is compiled for.
            return unsafe { self.backward_block_avx2(trace, start, end, grad, ws) };
        }
        self.backward_block_any(trace, start, end, grad, ws)
    }

    /// [`Self::backward_block`] compiled for AVX2: the same operations in the same order, in wider lanes.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn backward_block_avx2(
        &self,
        trace: &Trace,
        start: usize,
        end: usize,
        grad: &mut [f64],
        ws: &mut Scratch,
    ) {
        self.backward_block_any(trace, start, end, grad, ws)
    }

    /// The body of [`Self::backward_block`], inlined into both of its builds.
    #[inline(always)]
    fn backward_block_any(
        &self,
        trace: &Trace,
        start: usize,
        end: usize,
        grad: &mut [f64],
        ws: &mut Scratch,
    ) {
        let m = end - start;
        let [cur, next, _] = &mut ws.bufs;
        for l in (0..self.layers()).rev() {
            let (w0, b0, b1) = self.offsets(l);
            let (n_in, n_out) = (self.sizes[l], self.sizes[l + 1]);
            let x = self.block_act(trace, l, start, end);
            let delta = &cur[..m * n_out]; // dL/dz of this layer (pre-activation)
            let (gw, gb) = grad[w0..b1].split_at_mut(b0 - w0);
            accumulate_outer(gw, gb, x, delta, n_in, n_out);
            if l == 0 {
                break;
            }
            // dL/dx = δ·W, then through the tanh of the previous layer: (1 − h²).
            let w = &self.params[w0..b0];
            backprop_rows(&mut next[..m * n_in], delta, w, x, n_in, n_out);
            std::mem::swap(cur, next);
        }
    }

    /// The forward-mode pass over rows `start..end`, leaving (∂y_i/∂θ)·v in `ws.bufs[0]`.
    #[allow(clippy::too_many_arguments)] // the block, the tangent and its two transposes
    fn jvp_block(
        &self,
        trace: &Trace,
        start: usize,
        end: usize,
        v: &[f64],
        wt: &[Vec<f64>],
        vt: &[Vec<f64>],
        ws: &mut Scratch,
    ) {
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: this processor has AVX2, the one feature the twin is compiled for.
            return unsafe { self.jvp_block_avx2(trace, start, end, v, wt, vt, ws) };
        }
        self.jvp_block_any(trace, start, end, v, wt, vt, ws)
    }

    /// [`Self::jvp_block`] compiled for AVX2: the same operations in the same order, in wider lanes.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    #[allow(clippy::too_many_arguments)] // as the function it builds
    unsafe fn jvp_block_avx2(
        &self,
        trace: &Trace,
        start: usize,
        end: usize,
        v: &[f64],
        wt: &[Vec<f64>],
        vt: &[Vec<f64>],
        ws: &mut Scratch,
    ) {
        self.jvp_block_any(trace, start, end, v, wt, vt, ws)
    }

    /// The body of [`Self::jvp_block`], inlined into both of its builds.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)] // the block, the tangent and its two transposes
    fn jvp_block_any(
        &self,
        trace: &Trace,
        start: usize,
        end: usize,
        v: &[f64],
        wt: &[Vec<f64>],
        vt: &[Vec<f64>],
        ws: &mut Scratch,
    ) {
        let m = end - start;
        let [prev, cur, through] = &mut ws.bufs; // tangents of the layer's input and output
        for l in 0..self.layers() {
            let (w0, b0, b1) = self.offsets(l);
            let (n_in, n_out) = (self.sizes[l], self.sizes[l + 1]);
            let x = self.block_act(trace, l, start, end);
            let dz = &mut cur[..m * n_out];
            // dz = x·dWᵀ + db (+ dx·Wᵀ when the input itself moves, added after).
            dense_into(dz, x, &v[w0..b0], &vt[l], Some(&v[b0..b1]), n_in, n_out);
            if l > 0 {
                let t = &mut through[..m * n_out];
                let w = &self.params[w0..b0];
                dense_into(t, &prev[..m * n_in], w, &wt[l], None, n_in, n_out);
                dz.iter_mut().zip(t.iter()).for_each(|(a, b)| *a += b);
            }
            if l + 1 < self.layers() {
                let h = self.block_act(trace, l + 1, start, end);
                for (d, h) in dz.iter_mut().zip(h) {
                    *d *= 1.0 - h * h;
                }
            }
            std::mem::swap(prev, cur);
        }
    }
}

/// Rows per block of the reverse and forward-mode passes: small enough that a block's
/// intermediate arrays stay in cache. Part of the result too (see [`outputs_innermost`]).
const BLOCK: usize = 256;

fn blocks(n: usize) -> impl Iterator<Item = (usize, usize)> {
    (0..n).step_by(BLOCK).map(move |s| (s, (s + BLOCK).min(n)))
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)] // index loops read like the formulas they check
mod tests {
    use super::*;
    use crate::rng::seeded;
    use rand::RngExt;

    fn batch(n: usize, dim: usize, seed: u64) -> Vec<f64> {
        let mut r = seeded(seed);
        (0..n * dim).map(|_| r.random_range(-1.5..1.5)).collect()
    }

    /// A loss L = Σ_i Σ_j c_ij y_ij with fixed random weights c, so dL/dy = c.
    fn loss(net: &Mlp, x: &[f64], n: usize, c: &[f64]) -> f64 {
        net.forward(x, n).iter().zip(c).map(|(y, c)| y * c).sum()
    }

    #[test]
    fn linear_net_is_an_affine_map() {
        let mut net = Mlp::new(&[2, 1], 1.0, &mut seeded(0));
        net.params = vec![2.0, -3.0, 0.5];
        let y = net.forward(&[1.0, 1.0, 0.0, 2.0], 2);
        assert_eq!(y, vec![-0.5, -5.5]);
        assert_eq!(Mlp::count(&[4, 20, 1]), 4 * 20 + 20 + 21);
    }

    #[test]
    fn gradient_matches_finite_differences() {
        for sizes in [vec![3, 2], vec![3, 5, 2], vec![4, 6, 5, 3], vec![5, 17, 16]] {
            let net = Mlp::new(&sizes, 1.0, &mut seeded(1));
            let n = 7;
            let x = batch(n, sizes[0], 2);
            let c = batch(n, net.n_out(), 3);
            let grad = net.backward(&net.forward_trace(&x, n), &c);
            for k in 0..net.params.len() {
                let h = 1e-6;
                let mut p = net.clone();
                p.params[k] += h;
                let up = loss(&p, &x, n, &c);
                p.params[k] -= 2.0 * h;
                let down = loss(&p, &x, n, &c);
                let fd = (up - down) / (2.0 * h);
                assert!(
                    (fd - grad[k]).abs() < 1e-6 * (1.0 + fd.abs()),
                    "{sizes:?} param {k}: backward {} vs finite difference {fd}",
                    grad[k]
                );
            }
        }
    }

    #[test]
    fn jvp_matches_finite_differences() {
        for sizes in [vec![3, 2], vec![3, 5, 2], vec![4, 6, 5, 3], vec![5, 17, 16]] {
            let net = Mlp::new(&sizes, 1.0, &mut seeded(4));
            let n = 5;
            let x = batch(n, sizes[0], 5);
            let v = batch(1, net.params.len(), 6);
            let jv = net.jvp(&net.forward_trace(&x, n), &v);
            let h = 1e-6;
            let shifted = |s: f64| {
                let mut p = net.clone();
                p.params.iter_mut().zip(&v).for_each(|(a, b)| *a += s * b);
                p.forward(&x, n)
            };
            let (up, down) = (shifted(h), shifted(-h));
            for i in 0..jv.len() {
                let fd = (up[i] - down[i]) / (2.0 * h);
                assert!(
                    (fd - jv[i]).abs() < 1e-6 * (1.0 + fd.abs()),
                    "{sizes:?} output {i}: jvp {} vs finite difference {fd}",
                    jv[i]
                );
            }
        }
    }

    #[test]
    fn fused_gauss_newton_product_equals_jvp_then_backward() {
        let net = Mlp::new(&[3, 7, 2], 1.0, &mut seeded(11));
        let n = 600; // more than one block
        let x = batch(n, 3, 12);
        let tr = net.forward_trace(&x, n);
        let v = batch(1, net.params.len(), 13);
        let w = [0.5, 2.0];
        let mut jv = net.jvp(&tr, &v);
        jv.iter_mut().enumerate().for_each(|(k, x)| *x *= w[k % 2]);
        let want = net.backward(&tr, &jv);
        let got = net.jtwj_vp(&tr, &v, &w);
        for k in 0..want.len() {
            assert!(
                (got[k] - want[k]).abs() < 1e-10 * (1.0 + want[k].abs()),
                "{k}: {} vs {}",
                got[k],
                want[k]
            );
        }
    }

    #[test]
    #[allow(clippy::excessive_precision, clippy::approx_constant)] // as libm's source has them
    fn expm1_constants_are_libms() {
        assert_eq!(LN2_HI, 6.93147180369123816490e-01);
        assert_eq!(LN2_LO, 1.90821492927058770002e-10);
        assert_eq!(INVLN2, 1.44269504088896338700e+00);
        assert_eq!(Q1, -3.33333333333331316428e-02);
        assert_eq!(Q2, 1.58730158725481460165e-03);
        assert_eq!(Q3, -7.93650757867487942473e-05);
        assert_eq!(Q4, 4.00821782732936239552e-06);
        assert_eq!(Q5, -2.01099218183624371326e-07);
    }

    #[test]
    fn tanh_is_bit_identical_to_libm() {
        let mut r = seeded(70);
        let same = |x: f64, got: f64| {
            let want = libm::tanh(x);
            assert!(
                got.to_bits() == want.to_bits() || (got.is_nan() && want.is_nan()),
                "tanh({x:e}) = {got:e}, libm {want:e}"
            );
        };
        // Every input goes through the one-value function here, and through the batch
        // function (vector lanes on x86-64) at the end.
        let inputs = std::cell::RefCell::new(Vec::new());
        let check = |x: f64| {
            same(x, tanh(x));
            inputs.borrow_mut().push(x);
        };
        for x in [
            0.0,
            -0.0,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MIN_POSITIVE,
        ] {
            check(x);
        }
        // A few thousand ulps either side of every threshold of tanh and expm1 (in |x|).
        let edges = [
            f64::from_bits(0x3fe193ea_00000000),
            f64::from_bits(0x3fd058ae_00000000),
            f64::from_bits(0x40340000_00000000),
            f64::from_bits(0x00100000_00000000),
            0.5 * f64::from_bits(0x3fd62e42_00000000),
            0.5 * f64::from_bits(0x3ff0a2b2_00000000),
            0.5 * f64::from_bits(0x3c900000_00000000),
            0.5 * f64::from_bits(0x4043687a_00000000),
        ];
        for e in edges {
            for d in -3000i64..3000 {
                let x = f64::from_bits((e.to_bits() as i64 + d * 1_000_003) as u64);
                check(x);
                check(-x);
            }
        }
        // Where expm1's k changes (2|x| = (k ± ½) ln 2) and the k < 20 and k > 56 cases.
        for k in 0..60 {
            let e = 0.5 * (k as f64 + 0.5) * std::f64::consts::LN_2;
            for d in -2000i64..2000 {
                check(f64::from_bits((e.to_bits() as i64 + d) as u64));
            }
        }
        // expm1 on its own: through tanh a wrong last bit of a large expm1 can round away.
        let check_expm1 = |y: f64| {
            let (got, want) = (expm1_within_41(y), libm::expm1(y));
            assert_eq!(
                got.to_bits(),
                want.to_bits(),
                "expm1({y:e}) = {got:e}, libm {want:e}"
            );
        };
        for k in -60..60 {
            let e = (k as f64 + 0.5) * std::f64::consts::LN_2;
            for d in -2000i64..2000 {
                check_expm1(f64::from_bits((e.to_bits() as i64 + d) as u64));
            }
        }
        for _ in 0..1_000_000 {
            check_expm1(r.random_range(-41.0..41.0));
            check_expm1(r.random_range(-1.2..1.2));
        }
        for _ in 0..2_000_000 {
            check(r.random_range(-3.0..3.0));
            check(r.random_range(-25.0..25.0));
            let m: f64 = r.random_range(-1080.0..12.0);
            check(libm::exp2(m) * if r.random::<bool>() { 1.0 } else { -1.0 });
        }
        let xs = inputs.into_inner();
        let mut batch = xs.clone();
        tanh_in_place(&mut batch);
        for (x, got) in xs.into_iter().zip(batch) {
            same(x, got);
        }
    }

    /// Every pass of the fast code against the plain loops it replaced, bit for bit: the
    /// widths cover both dense kernels, every tile width and both ways of summing a weight
    /// gradient; the batch sizes cover one row, a last block of fewer than 4 rows (where the
    /// summation order switches), exact blocks and a ragged last row group.
    #[test]
    fn fast_passes_are_bit_identical_to_the_plain_loops() {
        let shapes = [
            vec![4, 20, 1],
            vec![4, 1],
            vec![17, 32, 32, 6],
            vec![3, 7, 2],
            vec![5, 17, 16],
            vec![2, 3, 40, 1],
        ];
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<u64>>();
        for (si, sizes) in shapes.iter().enumerate() {
            let net = Mlp::new(sizes, 0.7, &mut seeded(20 + si as u64));
            for n in [1, 3, 9, 256, 259, 515, 600] {
                let x = batch(n, sizes[0], 30 + n as u64);
                let tr = net.forward_trace(&x, n);
                let old = reference::forward_trace(&net, &x, n);
                for (a, b) in tr.acts.iter().zip(&old.acts) {
                    assert_eq!(bits(a), bits(b), "{sizes:?} n={n}: forward");
                }
                assert_eq!(bits(&net.forward(&x, n)), bits(old.output()));
                let v = batch(1, net.params.len(), 40 + n as u64);
                let u = batch(n, net.n_out(), 50 + n as u64);
                let w = batch(1, net.n_out(), 60);
                let what = format!("{sizes:?} n={n}");
                assert_eq!(
                    bits(&net.backward(&tr, &u)),
                    bits(&reference::backward(&net, &old, &u)),
                    "{what}: backward"
                );
                assert_eq!(
                    bits(&net.jvp(&tr, &v)),
                    bits(&reference::jvp(&net, &old, &v)),
                    "{what}: jvp"
                );
                assert_eq!(
                    bits(&net.jtwj_vp(&tr, &v, &w)),
                    bits(&reference::jtwj_vp(&net, &old, &v, &w)),
                    "{what}: jtwj_vp"
                );
            }
        }
    }

    #[test]
    fn jvp_and_backward_are_adjoint() {
        // uᵀ(J v) = (Jᵀ u)ᵀ v for any u, v: the two modes describe the same Jacobian.
        let net = Mlp::new(&[3, 8, 2], 1.0, &mut seeded(7));
        let n = 6;
        let x = batch(n, 3, 8);
        let tr = net.forward_trace(&x, n);
        let u = batch(n, 2, 9);
        let v = batch(1, net.params.len(), 10);
        let left: f64 = net.jvp(&tr, &v).iter().zip(&u).map(|(a, b)| a * b).sum();
        let right: f64 = net
            .backward(&tr, &u)
            .iter()
            .zip(&v)
            .map(|(a, b)| a * b)
            .sum();
        assert!(
            (left - right).abs() < 1e-12 * (1.0 + left.abs()),
            "{left} vs {right}"
        );
    }
}
