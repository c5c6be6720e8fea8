//! A small multilayer perceptron (tanh hidden layers, linear output) with hand-written
//! reverse-mode gradients and forward-mode Jacobian-vector products over a whole batch.
//!
//! All parameters live in one flat `Vec<f64>` so trust-region code can treat them as a vector.
//! Layout, layer by layer: the weight matrix `W` (outputs × inputs, row-major), then the bias.
//! Batches are row-major too: sample `i`'s features are `x[i*dim .. (i+1)*dim]`.

use crate::rl::tanh;
use crate::rng::Rng;
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicUsize, Ordering};

// The plain loops: what the chapters' module runs (below), and what the tests hold the fast
// passes to.
#[path = "mlp_reference.rs"]
mod reference;

/// Whether this build runs the plain loops of `mlp_reference.rs` instead of the fast passes.
/// The chapters' module does: its networks are tiny, and the fast passes' unrolled and tiled
/// code would cost it 4 KB of its 260 KB gzipped budget. The two give the same bits (tested),
/// so a result does not depend on the build.
const PLAIN_LOOPS: bool = cfg!(not(feature = "walker"));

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

    /// The trace of the batch made of rows `rows` (in that order): the same bits as a forward
    /// pass over those rows, since every row of a pass is computed on its own.
    pub fn select(&self, rows: &[usize]) -> Trace {
        let acts = self
            .acts
            .iter()
            .map(|a| pick_rows(a, a.len() / self.n.max(1), rows))
            .collect();
        Trace {
            n: rows.len(),
            acts,
        }
    }
}

/// Rows `rows` of the row-major `a` (rows of `w` numbers), in that order.
pub(crate) fn pick_rows(a: &[f64], w: usize, rows: &[usize]) -> Vec<f64> {
    let mut out = Vec::with_capacity(rows.len() * w);
    for &i in rows {
        out.extend_from_slice(&a[i * w..(i + 1) * w]);
    }
    out
}

// The transpose and the rule for which way a block sums are the plain loops' own
// (`reference::transpose`, `reference::outputs_innermost`): the rule is part of every result,
// so the two passes share it rather than keep two copies that must agree.
use reference::{outputs_innermost, transpose};

// The kernels below keep their running sums in fixed-size local arrays (registers) rather than
// in the output arrays, and sum in exactly the order of the plain loops they replaced (kept in
// `mlp_reference.rs`, which the tests compare with bit for bit): every sum starts from its
// bias (or +0.0) and adds its terms in ascending index order, rows in ascending order.

/// Layers at least this wide run their dense products with a tile of outputs per row (over the
/// transposed weights); narrower ones run a group of rows per output, so the short sums of
/// different rows overlap instead of waiting on one another.
const OUTPUT_TILES_FROM: usize = 4;

/// Threads a large forward pass splits its rows over ([`set_row_threads`]); 1 until set.
static ROW_THREADS: AtomicUsize = AtomicUsize::new(1);

/// Fewest rows each thread of a split forward pass gets: below this the threads' start-up
/// (tens of microseconds) would outweigh the work.
const PARALLEL_FROM_ROWS: usize = 1024;

/// Lets forward passes over large batches (policy means in TRPO's line search, the value
/// function's traces) split their rows over `threads` threads, natively (wasm stays on one).
/// Every result is the same bits for any count; `walker train --threads N` sets it.
pub fn set_row_threads(threads: usize) {
    ROW_THREADS.store(threads.max(1), Ordering::Relaxed);
}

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
        if PLAIN_LOOPS {
            reference::forward_trace(self, x, n)
        } else {
            self.forward_trace_fast(x, n)
        }
    }

    fn forward_trace_fast(&self, x: &[f64], n: usize) -> Trace {
        assert_eq!(
            x.len(),
            n * self.n_in(),
            "batch of {n} rows of {}",
            self.n_in()
        );
        let wt = transposed_weights(self, &self.params);
        let parts = self.on_rows(x, n, |x, m| self.trace_rows(&wt, x, m));
        if parts.len() == 1 {
            return parts.into_iter().next().expect("one part");
        }
        let mut acts: Vec<Vec<f64>> = self
            .sizes
            .iter()
            .map(|w| Vec::with_capacity(n * w))
            .collect();
        for part in parts {
            for (all, a) in acts.iter_mut().zip(part.acts) {
                all.extend(a);
            }
        }
        Trace { n, acts }
    }

    /// [`Self::forward_trace_fast`] on the `n` rows of `x`, on this thread.
    fn trace_rows(&self, wt: &[Vec<f64>], x: &[f64], n: usize) -> Trace {
        let mut acts = vec![x.to_vec()];
        for (l, wt) in wt.iter().enumerate() {
            let mut z = vec![0.0; n * self.sizes[l + 1]];
            self.layer_forward(l, wt, &acts[l], &mut z);
            acts.push(z);
        }
        Trace { n, acts }
    }

    /// `pass` over the `n` rows of `x`, the rows split into contiguous runs over
    /// [`set_row_threads`] threads when the batch is large: its results, one per run, in row
    /// order. Every row of a forward pass is computed on its own, by the same operations in the
    /// same order wherever it runs, so the results are the same bits for any split.
    fn on_rows<T: Send>(
        &self,
        x: &[f64],
        n: usize,
        pass: impl Fn(&[f64], usize) -> T + Sync,
    ) -> Vec<T> {
        let threads = if cfg!(target_arch = "wasm32") {
            1
        } else {
            ROW_THREADS.load(Ordering::Relaxed)
        };
        let runs = threads.min(n / PARALLEL_FROM_ROWS).max(1);
        if runs == 1 {
            return vec![pass(x, n)];
        }
        let k = self.n_in();
        let (base, extra) = (n / runs, n % runs);
        let pass = &pass;
        std::thread::scope(|scope| {
            let mut start = 0;
            let handles: Vec<_> = (0..runs)
                .map(|r| {
                    let m = base + usize::from(r < extra);
                    let rows = &x[start * k..(start + m) * k];
                    start += m;
                    scope.spawn(move || pass(rows, m))
                })
                .collect();
            handles
                .into_iter()
                .map(|h| h.join().expect("a forward-pass thread panicked"))
                .collect()
        })
    }

    /// The network's outputs for `n` samples, row-major `n × n_out`.
    pub fn forward(&self, x: &[f64], n: usize) -> Vec<f64> {
        if PLAIN_LOOPS {
            reference::forward_trace(self, x, n)
                .acts
                .pop()
                .unwrap_or_default()
        } else {
            self.forward_fast(x, n)
        }
    }

    fn forward_fast(&self, x: &[f64], n: usize) -> Vec<f64> {
        assert_eq!(
            x.len(),
            n * self.n_in(),
            "batch of {n} rows of {}",
            self.n_in()
        );
        let wt = transposed_weights(self, &self.params);
        self.on_rows(x, n, |x, m| self.forward_rows(&wt, x, m))
            .concat()
    }

    /// [`Self::forward_fast`] on the `n` rows of `x`, on this thread.
    fn forward_rows(&self, wt: &[Vec<f64>], x: &[f64], n: usize) -> Vec<f64> {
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
            tanh::tanh_in_place(z);
        }
    }

    /// Reverse mode: Σ_i (dL/dy_i)·∂y_i/∂θ, the gradient of a scalar loss w.r.t. `params`,
    /// given `dout` = dL/d(output) for every sample (row-major `n × n_out`).
    pub fn backward(&self, trace: &Trace, dout: &[f64]) -> Vec<f64> {
        if PLAIN_LOOPS {
            reference::backward(self, trace, dout)
        } else {
            self.backward_fast(trace, dout)
        }
    }

    fn backward_fast(&self, trace: &Trace, dout: &[f64]) -> Vec<f64> {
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
        if PLAIN_LOOPS {
            reference::jvp(self, trace, v)
        } else {
            self.jvp_fast(trace, v)
        }
    }

    fn jvp_fast(&self, trace: &Trace, v: &[f64]) -> Vec<f64> {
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
        if PLAIN_LOOPS {
            reference::jtwj_vp(self, trace, v, w)
        } else {
            self.jtwj_vp_fast(trace, v, w)
        }
    }

    fn jtwj_vp_fast(&self, trace: &Trace, v: &[f64], w: &[f64]) -> Vec<f64> {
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
    fn forward_passes_split_over_threads_are_the_same_bits() {
        // Wide and narrow layers (both kernels), 5,003 rows: three runs of 1,668, 1,668, 1,667.
        let net = Mlp::new(&[7, 64, 3, 2], 0.5, &mut seeded(5));
        let n = 5_003;
        let x = batch(n, 7, 6);
        let (one, trace_one) = (net.forward(&x, n), net.forward_trace(&x, n));
        set_row_threads(3);
        let (three, trace_three) = (net.forward(&x, n), net.forward_trace(&x, n));
        assert_eq!(net.on_rows(&x, n, |_, m| m), [1_668, 1_668, 1_667]);
        set_row_threads(1);
        assert_eq!(one, three);
        assert_eq!(trace_one.acts, trace_three.acts);
        assert_eq!(trace_three.n, n);
        // A small batch stays on the calling thread.
        assert_eq!(net.on_rows(&x[..7 * 100], 100, |_, m| m), [100]);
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
