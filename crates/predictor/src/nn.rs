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

/// A dense layer `y = x W^T + b` with its weights rearranged at load for
/// speed: outputs in blocks of 16, then 4, then 1; each block's weights
/// `[in][n]` contiguous, so the inner loop is a fixed-width, bounds-check-
/// free multiply-add into register accumulators. Per output the sum runs
/// over inputs in order (bias first).
#[derive(Clone, Debug)]
pub(crate) struct Dense {
    inp: usize,
    out: usize,
    w: Vec<f32>,
    b: Vec<f32>,
}

/// The block widths of an output count.
fn blocks(out: usize) -> impl Iterator<Item = (usize, usize)> {
    let n16 = out / 16 * 16;
    let n4 = n16 + (out - n16) / 4 * 4;
    (0..n16).step_by(16).map(|o| (o, 16)).chain((n16..n4).step_by(4).map(|o| (o, 4))).chain((n4..out).map(|o| (o, 1)))
}

impl Dense {
    /// From PyTorch's `[out][in]` weight and `[out]` bias.
    pub(crate) fn from_torch(w: &[f32], b: Vec<f32>, inp: usize) -> Self {
        let out = b.len();
        assert_eq!(w.len(), out * inp);
        let mut blocked = Vec::with_capacity(w.len());
        for (o, n) in blocks(out) {
            for i in 0..inp {
                for j in 0..n {
                    blocked.push(w[(o + j) * inp + i]);
                }
            }
        }
        Self { inp, out, w: blocked, b }
    }

    /// From PyTorch's Conv1d weight `[cout][cin][k]`: a dense layer over the
    /// unfolded input `[k][cin]` (see [`conv1d_same`]).
    pub(crate) fn from_torch_conv(w: &[f32], b: Vec<f32>, cin: usize, k: usize) -> Self {
        let cout = b.len();
        let mut d = vec![0.0; w.len()];
        for o in 0..cout {
            for i in 0..cin {
                for j in 0..k {
                    d[o * k * cin + j * cin + i] = w[(o * cin + i) * k + j];
                }
            }
        }
        Self::from_torch(&d, b, k * cin)
    }

    /// Applies the layer to `rows` rows of `x` (`[rows][in]`) into `y` (`[rows][out]`).
    #[inline(always)]
    pub(crate) fn apply(&self, x: &[f32], rows: usize, y: &mut [f32]) {
        let (inp, out) = (self.inp, self.out);
        for (xr, yr) in x.chunks_exact(inp).zip(y.chunks_exact_mut(out)).take(rows) {
            let mut off = 0;
            let mut o = 0;
            while o + 16 <= out {
                block::<16>(xr, &self.w[off..off + 16 * inp], &self.b[o..o + 16], &mut yr[o..o + 16]);
                off += 16 * inp;
                o += 16;
            }
            while o + 4 <= out {
                block::<4>(xr, &self.w[off..off + 4 * inp], &self.b[o..o + 4], &mut yr[o..o + 4]);
                off += 4 * inp;
                o += 4;
            }
            while o < out {
                block::<1>(xr, &self.w[off..off + inp], &self.b[o..o + 1], &mut yr[o..o + 1]);
                off += inp;
                o += 1;
            }
        }
    }
}

/// `y = b + Σ_i x[i] * w[i][..]` for one block of N outputs.
#[inline(always)]
fn block<const N: usize>(x: &[f32], w: &[f32], b: &[f32], y: &mut [f32]) {
    let mut acc: [f32; N] = b.try_into().expect("N biases");
    for (xi, wi) in x.iter().zip(w.chunks_exact(N)) {
        for j in 0..N {
            acc[j] += *xi * wi[j];
        }
    }
    y.copy_from_slice(&acc);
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
/// `y` is `[t][cout]`; `col` (room for `t*k*cin`) holds the unfolded input
/// `[t][k][cin]`, so the convolution is one dense layer over `k*cin` inputs.
#[inline(always)]
pub(crate) fn conv1d_same(x: &[f32], t: usize, cin: usize, conv: &Dense, k: usize, col: &mut [f32], y: &mut [f32]) {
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
    conv.apply(&col[..t * w], t, y);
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
    let kr = x * LOG2E + ROUND; // its low mantissa bits hold k + 2^22 as an integer
    let k = kr - ROUND;
    let r = x - k * LN2_HI - k * LN2_LO;
    let mut p = 1.987_569_2e-4f32;
    p = p * r + 1.398_199_9e-3;
    p = p * r + 8.333_452e-3;
    p = p * r + 4.166_579_6e-2;
    p = p * r + 1.666_666_5e-1;
    p = p * r + 0.5;
    let e = p * r * r + r + 1.0;
    // 2^k from the integer bits (no float-to-int conversion, so it vectorises)
    let ki = kr.to_bits().wrapping_sub(ROUND.to_bits());
    e * f32::from_bits(ki.wrapping_add(127) << 23)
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

/// `forward` (the public entry) and `forward_avx2` for a network type with a
/// `forward_impl(&mut self, &[f64], &mut [f64])` and an `avx2: bool` field:
/// the same code compiled for AVX2 where the CPU has it (same operations in
/// the same order, so results are bit-identical to the portable path).
macro_rules! avx2_forward {
    () => {
        /// Runs the network on a raw window `θ(t-r+1..=t)` (length r),
        /// writing θ̂(t+1..=t+m) into `out` (length m). Allocates nothing.
        /// This is the function the golden-vector tests check.
        ///
        /// # Panics
        /// If the lengths are not r and m.
        pub fn forward(&mut self, window: &[f64], out: &mut [f64]) {
            #[cfg(target_arch = "x86_64")]
            if self.avx2 {
                // SAFETY: `avx2` is true only where the CPU has AVX2 (checked at load).
                return unsafe { self.forward_avx2(window, out) };
            }
            self.forward_impl(window, out)
        }

        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = "avx2")]
        unsafe fn forward_avx2(&mut self, window: &[f64], out: &mut [f64]) {
            self.forward_impl(window, out)
        }
    };
}
pub(crate) use avx2_forward;
