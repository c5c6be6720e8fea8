//! The MLP's passes as they were written before the speed work (issue 21): plain loops, fresh
//! arrays for every block. The chapters' wasm module runs these (they are smaller), and the
//! tests hold the fast passes in `mlp.rs` to them, bit for bit, so a rearranged loop that
//! changed the order of a single addition fails them.

use super::{Mlp, Trace};

/// `w` (rows × cols, row-major) transposed to cols × rows.
pub(super) fn transpose(w: &[f64], rows: usize, cols: usize) -> Vec<f64> {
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
pub(super) fn outputs_innermost(n: usize, n_in: usize, n_out: usize) -> bool {
    n >= 4 && (n_out > n_in || n_out >= 16)
}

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

fn offsets(net: &Mlp, l: usize) -> (usize, usize, usize) {
    let start = Mlp::count(&net.sizes[..=l]);
    let (n_in, n_out) = (net.sizes[l], net.sizes[l + 1]);
    let b = start + n_in * n_out;
    (start, b, b + n_out)
}

fn layers(net: &Mlp) -> usize {
    net.sizes.len() - 1
}

/// The old `Mlp::forward_trace`.
pub fn forward_trace(net: &Mlp, x: &[f64], n: usize) -> Trace {
    let mut acts = vec![x.to_vec()];
    for l in 0..layers(net) {
        let (w0, b0, b1) = offsets(net, l);
        let (n_in, n_out) = (net.sizes[l], net.sizes[l + 1]);
        let mut z = dense(
            &acts[l],
            n,
            &net.params[w0..b0],
            &net.params[b0..b1],
            n_in,
            n_out,
        );
        if l + 1 < layers(net) {
            z.iter_mut().for_each(|v| *v = libm::tanh(*v));
        }
        acts.push(z);
    }
    Trace { n, acts }
}

/// The old `Mlp::backward`.
pub fn backward(net: &Mlp, trace: &Trace, dout: &[f64]) -> Vec<f64> {
    let mut grad = vec![0.0; net.params.len()];
    let k = net.n_out();
    for (start, end) in blocks(trace.n) {
        let acts = block_acts(net, trace, start, end);
        backward_block(
            net,
            &acts,
            end - start,
            &dout[start * k..end * k],
            &mut grad,
        );
    }
    grad
}

/// The old `Mlp::jvp`.
pub fn jvp(net: &Mlp, trace: &Trace, v: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(trace.n * net.n_out());
    for (start, end) in blocks(trace.n) {
        let acts = block_acts(net, trace, start, end);
        out.extend(jvp_block(net, &acts, end - start, v));
    }
    out
}

/// The old `Mlp::jtwj_vp`.
pub fn jtwj_vp(net: &Mlp, trace: &Trace, v: &[f64], w: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; net.params.len()];
    for (start, end) in blocks(trace.n) {
        let acts = block_acts(net, trace, start, end);
        let mut jv = jvp_block(net, &acts, end - start, v);
        for (k, x) in jv.iter_mut().enumerate() {
            *x *= w[k % w.len()];
        }
        backward_block(net, &acts, end - start, &jv, &mut out);
    }
    out
}

fn backward_block(net: &Mlp, acts: &[&[f64]], n: usize, dout: &[f64], grad: &mut [f64]) {
    let mut delta = dout.to_vec();
    for l in (0..layers(net)).rev() {
        let (w0, b0, b1) = offsets(net, l);
        let (n_in, n_out) = (net.sizes[l], net.sizes[l + 1]);
        let x = acts[l];
        let (gw, gb) = grad[w0..b1].split_at_mut(b0 - w0);
        accumulate_outer(gw, gb, x, &delta, n, n_in, n_out);
        if l == 0 {
            break;
        }
        let w = &net.params[w0..b0];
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

fn jvp_block(net: &Mlp, acts: &[&[f64]], n: usize, v: &[f64]) -> Vec<f64> {
    let mut dx: Option<Vec<f64>> = None;
    for l in 0..layers(net) {
        let (w0, b0, b1) = offsets(net, l);
        let (n_in, n_out) = (net.sizes[l], net.sizes[l + 1]);
        let mut dz = dense(acts[l], n, &v[w0..b0], &v[b0..b1], n_in, n_out);
        if let Some(dx) = &dx {
            let zero = vec![0.0; n_out];
            let through = dense(dx, n, &net.params[w0..b0], &zero, n_in, n_out);
            dz.iter_mut().zip(&through).for_each(|(a, b)| *a += b);
        }
        if l + 1 < layers(net) {
            for (d, h) in dz.iter_mut().zip(acts[l + 1]) {
                *d *= 1.0 - h * h;
            }
        }
        dx = Some(dz);
    }
    dx.expect("at least one layer")
}

const BLOCK: usize = 256;

fn blocks(n: usize) -> impl Iterator<Item = (usize, usize)> {
    (0..n).step_by(BLOCK).map(move |s| (s, (s + BLOCK).min(n)))
}

fn block_acts<'a>(net: &Mlp, trace: &'a Trace, start: usize, end: usize) -> Vec<&'a [f64]> {
    trace
        .acts
        .iter()
        .zip(&net.sizes)
        .map(|(a, &w)| &a[start * w..end * w])
        .collect()
}
