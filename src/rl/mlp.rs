//! A small multilayer perceptron (tanh hidden layers, linear output) with hand-written
//! reverse-mode gradients and forward-mode Jacobian-vector products over a whole batch.
//!
//! All parameters live in one flat `Vec<f64>` so trust-region code can treat them as a vector.
//! Layout, layer by layer: the weight matrix `W` (outputs × inputs, row-major), then the bias.
//! Batches are row-major too: sample `i`'s features are `x[i*dim .. (i+1)*dim]`.

use crate::rng::Rng;
use serde::{Deserialize, Serialize};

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

/// Whether a layer's products should run with the outputs innermost (an axpy over `n_out`
/// contiguous values, which the compiler vectorises) rather than as dot products over `n_in`.
fn outputs_innermost(n: usize, n_in: usize, n_out: usize) -> bool {
    n >= 4 && (n_out > n_in || n_out >= 16)
}

/// `out[i][j] = b[j] + Σ_k x[i][k] w[j][k]`: one dense layer over a batch (x·Wᵀ + b).
///
/// Wide layers loop over outputs innermost (using Wᵀ); narrow ones take streaming dot products
/// of contiguous rows. Either way the order of additions depends only on the sizes, so results
/// are the same on every target.
fn dense(x: &[f64], n: usize, w: &[f64], b: &[f64], n_in: usize, n_out: usize) -> Vec<f64> {
    let mut out = vec![0.0; n * n_out];
    if outputs_innermost(n, n_in, n_out) {
        let wt = transpose(w, n_out, n_in);
        for (xi, oi) in x.chunks_exact(n_in).zip(out.chunks_exact_mut(n_out)) {
            oi.copy_from_slice(b);
            for (a, wk) in xi.iter().zip(wt.chunks_exact(n_out)) {
                for (o, c) in oi.iter_mut().zip(wk) {
                    *o += a * c;
                }
            }
        }
        return out;
    }
    for (xi, oi) in x.chunks_exact(n_in).zip(out.chunks_exact_mut(n_out)) {
        for ((o, wj), bj) in oi.iter_mut().zip(w.chunks_exact(n_in)).zip(b) {
            let mut s = *bj;
            for (a, c) in xi.iter().zip(wj) {
                s += a * c;
            }
            *o = s;
        }
    }
    out
}

/// Adds δᵀ·x to `gw` (n_out × n_in) and the column sums of δ to `gb`: a layer's parameter
/// gradient, Σ_i δ_i x_iᵀ, accumulated with the longer dimension innermost.
fn accumulate_outer(
    gw: &mut [f64],
    gb: &mut [f64],
    x: &[f64],
    delta: &[f64],
    n: usize,
    n_in: usize,
    n_out: usize,
) {
    for di in delta.chunks_exact(n_out) {
        gb.iter_mut().zip(di).for_each(|(g, d)| *g += d);
    }
    if outputs_innermost(n, n_in, n_out) {
        let mut gwt = vec![0.0; n_in * n_out];
        for (xi, di) in x.chunks_exact(n_in).zip(delta.chunks_exact(n_out)) {
            for (a, gk) in xi.iter().zip(gwt.chunks_exact_mut(n_out)) {
                for (g, d) in gk.iter_mut().zip(di) {
                    *g += a * d;
                }
            }
        }
        gw.iter_mut()
            .zip(transpose(&gwt, n_in, n_out))
            .for_each(|(g, t)| *g += t);
        return;
    }
    for (xi, di) in x.chunks_exact(n_in).zip(delta.chunks_exact(n_out)) {
        for (gwj, dij) in gw.chunks_exact_mut(n_in).zip(di) {
            for (g, a) in gwj.iter_mut().zip(xi) {
                *g += dij * a;
            }
        }
    }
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
        let mut acts = vec![x.to_vec()];
        for l in 0..self.layers() {
            let (w0, b0, b1) = self.offsets(l);
            let (n_in, n_out) = (self.sizes[l], self.sizes[l + 1]);
            let mut z = dense(
                &acts[l],
                n,
                &self.params[w0..b0],
                &self.params[b0..b1],
                n_in,
                n_out,
            );
            if l + 1 < self.layers() {
                z.iter_mut().for_each(|v| *v = libm::tanh(*v));
            }
            acts.push(z);
        }
        Trace { n, acts }
    }

    /// The network's outputs for `n` samples, row-major `n × n_out`.
    pub fn forward(&self, x: &[f64], n: usize) -> Vec<f64> {
        self.forward_trace(x, n).acts.pop().expect("output layer")
    }

    /// Reverse mode: Σ_i (dL/dy_i)·∂y_i/∂θ, the gradient of a scalar loss w.r.t. `params`,
    /// given `dout` = dL/d(output) for every sample (row-major `n × n_out`).
    pub fn backward(&self, trace: &Trace, dout: &[f64]) -> Vec<f64> {
        assert_eq!(dout.len(), trace.n * self.n_out());
        let mut grad = vec![0.0; self.params.len()];
        let k = self.n_out();
        for (start, end) in blocks(trace.n) {
            let acts = block_acts(self, trace, start, end);
            self.backward_block(&acts, end - start, &dout[start * k..end * k], &mut grad);
        }
        grad
    }

    /// Forward mode: (∂y_i/∂θ)·v for every sample, row-major `n × n_out`, at the point of
    /// `trace`. `v` has one entry per parameter.
    pub fn jvp(&self, trace: &Trace, v: &[f64]) -> Vec<f64> {
        assert_eq!(v.len(), self.params.len());
        let mut out = Vec::with_capacity(trace.n * self.n_out());
        for (start, end) in blocks(trace.n) {
            let acts = block_acts(self, trace, start, end);
            out.extend(self.jvp_block(&acts, end - start, v));
        }
        out
    }

    /// Σ_i J_iᵀ diag(w) J_i v with J_i = ∂y_i/∂θ: a Gauss-Newton (or Fisher) matrix times `v`,
    /// with `w` one weight per output. Fuses the JVP and the reverse pass block by block, so
    /// the intermediate arrays stay in cache.
    pub fn jtwj_vp(&self, trace: &Trace, v: &[f64], w: &[f64]) -> Vec<f64> {
        assert_eq!(w.len(), self.n_out());
        let mut out = vec![0.0; self.params.len()];
        for (start, end) in blocks(trace.n) {
            let acts = block_acts(self, trace, start, end);
            let mut jv = self.jvp_block(&acts, end - start, v);
            for (k, x) in jv.iter_mut().enumerate() {
                *x *= w[k % w.len()];
            }
            self.backward_block(&acts, end - start, &jv, &mut out);
        }
        out
    }

    fn backward_block(&self, acts: &[&[f64]], n: usize, dout: &[f64], grad: &mut [f64]) {
        let mut delta = dout.to_vec(); // dL/dz of the current layer (pre-activation)
        for l in (0..self.layers()).rev() {
            let (w0, b0, b1) = self.offsets(l);
            let (n_in, n_out) = (self.sizes[l], self.sizes[l + 1]);
            let x = acts[l];
            let (gw, gb) = grad[w0..b1].split_at_mut(b0 - w0);
            accumulate_outer(gw, gb, x, &delta, n, n_in, n_out);
            if l == 0 {
                break;
            }
            // dL/dx = δ·W, then through the tanh of the previous layer: (1 − h²).
            let w = &self.params[w0..b0];
            let mut dx = vec![0.0; n * n_in];
            for (dxi, di) in dx.chunks_exact_mut(n_in).zip(delta.chunks_exact(n_out)) {
                for (wj, dij) in w.chunks_exact(n_in).zip(di) {
                    for (d, c) in dxi.iter_mut().zip(wj) {
                        *d += dij * c;
                    }
                }
            }
            for (d, h) in dx.iter_mut().zip(x) {
                *d *= 1.0 - h * h;
            }
            delta = dx;
        }
    }

    fn jvp_block(&self, acts: &[&[f64]], n: usize, v: &[f64]) -> Vec<f64> {
        let mut dx: Option<Vec<f64>> = None; // tangent of the layer input (0 for the data)
        for l in 0..self.layers() {
            let (w0, b0, b1) = self.offsets(l);
            let (n_in, n_out) = (self.sizes[l], self.sizes[l + 1]);
            // dz = x·dWᵀ + db (+ dx·Wᵀ when the input itself moves).
            let mut dz = dense(acts[l], n, &v[w0..b0], &v[b0..b1], n_in, n_out);
            if let Some(dx) = &dx {
                let zero = vec![0.0; n_out];
                let through = dense(dx, n, &self.params[w0..b0], &zero, n_in, n_out);
                dz.iter_mut().zip(&through).for_each(|(a, b)| *a += b);
            }
            if l + 1 < self.layers() {
                for (d, h) in dz.iter_mut().zip(acts[l + 1]) {
                    *d *= 1.0 - h * h;
                }
            }
            dx = Some(dz);
        }
        dx.expect("at least one layer")
    }
}

/// Rows per block of the reverse and forward-mode passes: small enough that a block's
/// intermediate arrays stay in cache.
const BLOCK: usize = 256;

fn blocks(n: usize) -> impl Iterator<Item = (usize, usize)> {
    (0..n).step_by(BLOCK).map(move |s| (s, (s + BLOCK).min(n)))
}

/// Rows `start..end` of every layer's activations.
fn block_acts<'a>(net: &Mlp, trace: &'a Trace, start: usize, end: usize) -> Vec<&'a [f64]> {
    trace
        .acts
        .iter()
        .zip(&net.sizes)
        .map(|(a, &w)| &a[start * w..end * w])
        .collect()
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
