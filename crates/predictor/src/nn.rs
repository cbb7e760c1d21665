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

/// Outputs `o..o+N` of one row of a dense layer, accumulated in registers.
#[inline(always)]
fn dense_block<const N: usize>(xr: &[f32], wt: &[f32], out: usize, o: usize, b: &[f32], yr: &mut [f32]) {
    let mut acc: [f32; N] = b[o..o + N].try_into().expect("N outputs");
    for (xi, wrow) in xr.iter().zip(wt.chunks_exact(out)) {
        let w: &[f32; N] = wrow[o..o + N].try_into().expect("N weights");
        for j in 0..N {
            acc[j] += *xi * w[j];
        }
    }
    yr[o..o + N].copy_from_slice(&acc);
}

/// A dense layer applied to each of `rows` rows: `y = x W^T + b`, with
/// `wt` = W^T laid out `[in][out]`.
#[inline(always)]
pub(crate) fn linear(x: &[f32], rows: usize, wt: &[f32], b: &[f32], y: &mut [f32]) {
    let out = b.len();
    let inp = wt.len() / out;
    debug_assert_eq!(x.len(), rows * inp);
    for (xr, yr) in x.chunks_exact(inp).zip(y.chunks_exact_mut(out)).take(rows) {
        let mut o = 0;
        while o + 16 <= out {
            dense_block::<16>(xr, wt, out, o, b, yr);
            o += 16;
        }
        while o + 4 <= out {
            dense_block::<4>(xr, wt, out, o, b, yr);
            o += 4;
        }
        for oo in o..out {
            let mut a = b[oo];
            for (xi, wrow) in xr.iter().zip(wt.chunks_exact(out)) {
                a += *xi * wrow[oo];
            }
            yr[oo] = a;
        }
    }
}

/// LayerNorm over the last dimension `d` of each row (eps 1e-5, biased variance, as PyTorch).
#[inline(always)]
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
/// `wt` is `[k][cin][cout]` (PyTorch `[cout][cin][k]` rearranged), `y` is
/// `[t][cout]`; `col` (room for `t*k*cin`) holds the unfolded input, so the
/// convolution is one dense layer over `k*cin` inputs.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(crate) fn conv1d_same(
    x: &[f32],
    t: usize,
    cin: usize,
    wt: &[f32],
    b: &[f32],
    k: usize,
    col: &mut [f32],
    y: &mut [f32],
) {
    let pad = k / 2;
    let w = k * cin;
    for s in 0..t {
        for j in 0..k {
            let dst = &mut col[s * w + j * cin..s * w + (j + 1) * cin];
            let src = s + j;
            if src < pad || src - pad >= t {
                dst.fill(0.0);
            } else {
                dst.copy_from_slice(&x[(src - pad) * cin..(src - pad + 1) * cin]);
            }
        }
    }
    linear(&col[..t * w], t, wt, b, y);
}

/// In-place ReLU.
#[inline(always)]
pub(crate) fn relu(x: &mut [f32]) {
    for v in x {
        *v = v.max(0.0);
    }
}

/// Multi-head scaled dot-product self-attention. `qkv` is `[t][3d]` (q, k, v
/// concatenated, as PyTorch's `in_proj`), `kt` has room for `d*t` (keys
/// transposed), `scores` for `t*t`, `ctx` is `[t][d]` (heads concatenated).
#[inline(always)]
pub(crate) fn attention(
    qkv: &[f32],
    t: usize,
    d: usize,
    heads: usize,
    kt: &mut [f32],
    scores: &mut [f32],
    ctx: &mut [f32],
) {
    let hd = d / heads;
    let scale = 1.0 / (hd as f32).sqrt();
    let row = 3 * d;
    // kt[e][j] = k[j][e]
    for j in 0..t {
        for e in 0..d {
            kt[e * t + j] = qkv[j * row + d + e];
        }
    }
    let scores = &mut scores[..t * t];
    for h in 0..heads {
        let off = h * hd;
        // S = (Q K^T) * scale, row i = query i
        for (i, srow) in scores.chunks_exact_mut(t).enumerate() {
            srow.fill(0.0);
            let q = &qkv[i * row + off..i * row + off + hd];
            for (e, &qe) in q.iter().enumerate() {
                axpy(qe * scale, &kt[(off + e) * t..(off + e + 1) * t], srow);
            }
            let max = srow.iter().fold(f32::NEG_INFINITY, |a, &b| if b > a { b } else { a });
            for sc in srow.iter_mut() {
                *sc -= max;
            }
        }
        for sc in scores.iter_mut() {
            *sc = exp(*sc);
        }
        for (i, srow) in scores.chunks_exact(t).enumerate() {
            let inv = 1.0 / srow.iter().sum::<f32>();
            let c = &mut ctx[i * d + off..i * d + off + hd];
            if hd == 8 {
                weighted_rows::<8>(srow, inv, &qkv[2 * d + off..], row, c);
            } else {
                c.fill(0.0);
                for (j, &p) in srow.iter().enumerate() {
                    axpy(p * inv, &qkv[j * row + 2 * d + off..j * row + 2 * d + off + hd], c);
                }
            }
        }
    }
}

/// `c = Σ_j p[j] * inv * v_j` with `v_j = v[j*stride..j*stride+N]`, in registers.
#[inline(always)]
fn weighted_rows<const N: usize>(p: &[f32], inv: f32, v: &[f32], stride: usize, c: &mut [f32]) {
    let mut acc = [0.0f32; N];
    for (j, &pj) in p.iter().enumerate() {
        let vj: &[f32; N] = v[j * stride..j * stride + N].try_into().expect("N values");
        let w = pj * inv;
        for e in 0..N {
            acc[e] += w * vj[e];
        }
    }
    c.copy_from_slice(&acc);
}

/// e^x to about 1 ulp (Cephes `expf` polynomial), branch-free so loops over
/// slices vectorise; inputs are clamped to [-87.3, 88.7] (no inf, no denormals).
#[inline(always)]
pub(crate) fn exp(x: f32) -> f32 {
    const LOG2E: f32 = std::f32::consts::LOG2_E;
    const LN2_HI: f32 = 0.693_359_4;
    const LN2_LO: f32 = -2.121_944_4e-4;
    const ROUND: f32 = 12_582_912.0; // 1.5 * 2^23: adding and subtracting rounds to an integer
    // clamp as selects (no NaN branches, so it vectorises); inputs are finite
    let x = if x < -87.3 { -87.3 } else { x };
    let x = if x > 88.7 { 88.7 } else { x };
    let k = (x * LOG2E + ROUND) - ROUND;
    let r = x - k * LN2_HI - k * LN2_LO;
    let mut p = 1.987_569_2e-4f32;
    p = p * r + 1.398_199_9e-3;
    p = p * r + 8.333_452e-3;
    p = p * r + 4.166_579_6e-2;
    p = p * r + 1.666_666_5e-1;
    p = p * r + 0.5;
    let e = p * r * r + r + 1.0;
    e * f32::from_bits(((k as i32 + 127) << 23) as u32)
}

/// In-place logistic sigmoid.
#[inline(always)]
pub(crate) fn sigmoid_in_place(x: &mut [f32]) {
    for v in x {
        *v = 1.0 / (1.0 + exp(-*v));
    }
}

/// In-place tanh, as `1 - 2 / (e^{2x} + 1)` (absolute error ~1e-7).
#[inline(always)]
pub(crate) fn tanh_in_place(x: &mut [f32]) {
    for v in x {
        *v = 1.0 - 2.0 / (exp(2.0 * *v) + 1.0);
    }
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

/// Whether the AVX2 copy of the forward passes can run here (checked once, at load).
pub(crate) fn has_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}
