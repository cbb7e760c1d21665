//! Small dense kernels over row-major f32 buffers (private). Weights are
//! stored input-major (transposed from PyTorch at load time) so every inner
//! loop is an `axpy` over outputs, which the compiler vectorises without
//! reassociating sums.

/// `y[o] += a * w[o]` for all o.
#[inline(always)]
fn axpy(a: f32, w: &[f32], y: &mut [f32]) {
    for (y, w) in y.iter_mut().zip(w) {
        *y += a * *w;
    }
}

/// A dense layer applied to each of `rows` rows: `y = x W^T + b`, with
/// `wt` = W^T laid out `[in][out]`.
pub(crate) fn linear(x: &[f32], rows: usize, wt: &[f32], b: &[f32], y: &mut [f32]) {
    let out = b.len();
    let inp = wt.len() / out;
    debug_assert_eq!(x.len(), rows * inp);
    for r in 0..rows {
        let yr = &mut y[r * out..(r + 1) * out];
        yr.copy_from_slice(b);
        let xr = &x[r * inp..(r + 1) * inp];
        for (i, &xi) in xr.iter().enumerate() {
            axpy(xi, &wt[i * out..(i + 1) * out], yr);
        }
    }
}

/// LayerNorm over the last dimension `d` of each row (eps 1e-5, biased variance, as PyTorch).
pub(crate) fn layer_norm(x: &[f32], d: usize, g: &[f32], b: &[f32], y: &mut [f32]) {
    for (xr, yr) in x.chunks_exact(d).zip(y.chunks_exact_mut(d)) {
        let mean = xr.iter().sum::<f32>() / d as f32;
        let var = xr.iter().map(|v| (v - mean) * (v - mean)).sum::<f32>() / d as f32;
        let inv = 1.0 / (var + 1e-5).sqrt();
        for j in 0..d {
            yr[j] = (xr[j] - mean) * inv * g[j] + b[j];
        }
    }
}

/// 1-D convolution over time with "same" zero padding: `x` is `[t][cin]`,
/// `wt` is `[k][cin][cout]` (PyTorch `[cout][cin][k]` rearranged), `y` is `[t][cout]`.
pub(crate) fn conv1d_same(x: &[f32], t: usize, cin: usize, wt: &[f32], b: &[f32], k: usize, y: &mut [f32]) {
    let cout = b.len();
    let pad = k / 2;
    for s in 0..t {
        let yr = &mut y[s * cout..(s + 1) * cout];
        yr.copy_from_slice(b);
        for j in 0..k {
            let src = s + j;
            if src < pad || src - pad >= t {
                continue;
            }
            let xr = &x[(src - pad) * cin..(src - pad + 1) * cin];
            let wj = &wt[j * cin * cout..(j + 1) * cin * cout];
            for (i, &xi) in xr.iter().enumerate() {
                axpy(xi, &wj[i * cout..(i + 1) * cout], yr);
            }
        }
    }
}

/// In-place ReLU.
pub(crate) fn relu(x: &mut [f32]) {
    for v in x {
        *v = v.max(0.0);
    }
}

/// Multi-head scaled dot-product self-attention. `qkv` is `[t][3d]` (q, k, v
/// concatenated, as PyTorch's `in_proj`), `scores` has room for `t`, `ctx`
/// is `[t][d]` (heads concatenated).
pub(crate) fn attention(qkv: &[f32], t: usize, d: usize, heads: usize, scores: &mut [f32], ctx: &mut [f32]) {
    let hd = d / heads;
    let scale = 1.0 / (hd as f32).sqrt();
    let row = 3 * d;
    for h in 0..heads {
        let off = h * hd;
        for i in 0..t {
            let q = &qkv[i * row + off..i * row + off + hd];
            let mut max = f32::NEG_INFINITY;
            for (j, sc) in scores[..t].iter_mut().enumerate() {
                let kj = &qkv[j * row + d + off..j * row + d + off + hd];
                let mut s = 0.0f32;
                for e in 0..hd {
                    s += q[e] * kj[e];
                }
                *sc = s * scale;
                max = max.max(*sc);
            }
            let mut sum = 0.0f32;
            for sc in &mut scores[..t] {
                *sc = (*sc - max).exp();
                sum += *sc;
            }
            let inv = 1.0 / sum;
            let c = &mut ctx[i * d + off..i * d + off + hd];
            c.fill(0.0);
            for (j, &p) in scores[..t].iter().enumerate() {
                let vj = &qkv[j * row + 2 * d + off..j * row + 2 * d + off + hd];
                axpy(p * inv, vj, c);
            }
        }
    }
}

/// Logistic sigmoid.
#[inline]
pub(crate) fn sigmoid(x: f32) -> f32 {
    1.0 / (1.0 + (-x).exp())
}

/// PyTorch `[out][in]` -> `[in][out]`.
pub(crate) fn transpose(w: &[f32], out: usize, inp: usize) -> Vec<f32> {
    let mut t = vec![0.0; w.len()];
    for o in 0..out {
        for i in 0..inp {
            t[i * out + o] = w[o * inp + i];
        }
    }
    t
}

/// PyTorch conv `[cout][cin][k]` -> `[k][cin][cout]`.
pub(crate) fn conv_layout(w: &[f32], cout: usize, cin: usize, k: usize) -> Vec<f32> {
    let mut t = vec![0.0; w.len()];
    for o in 0..cout {
        for i in 0..cin {
            for j in 0..k {
                t[(j * cin + i) * cout + o] = w[(o * cin + i) * k + j];
            }
        }
    }
    t
}
