//! Small dense kernels over row-major f32 buffers (private). Weights are
//! stored input-major (transposed from PyTorch at load time) so every inner
//! loop is an `axpy` over outputs, which the compiler vectorises without
//! reassociating sums. Every multiply-add is a fused `mul_add`: one
//! instruction in the AVX2+FMA copy of the forward passes, and the same
//! correctly rounded result (through libm's `fmaf`, slowly) on x86 CPUs
//! without FMA, so both copies give bit-identical outputs.

/// `y[o] += a * w[o]` for all o.
#[inline(always)]
fn axpy(a: f32, w: &[f32], y: &mut [f32]) {
    for (y, w) in y.iter_mut().zip(w) {
        *y = a.mul_add(*w, *y);
    }
}

/// Σ x, in 8 interleaved partial sums (one vector register) so the adds do
/// not wait on each other; a fixed order, so deterministic.
#[inline(always)]
fn sum(x: &[f32]) -> f32 {
    let mut acc = [0.0f32; 8];
    let chunks = x.chunks_exact(8);
    let tail = chunks.remainder();
    for c in chunks {
        for j in 0..8 {
            acc[j] += c[j];
        }
    }
    for (a, &t) in acc.iter_mut().zip(tail) {
        *a += t;
    }
    ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7]))
}

/// max x over finite values, in 8 interleaved lanes (exact in any order).
#[inline(always)]
fn max(x: &[f32]) -> f32 {
    let mut acc = [f32::NEG_INFINITY; 8];
    let chunks = x.chunks_exact(8);
    let tail = chunks.remainder();
    for c in chunks {
        for j in 0..8 {
            acc[j] = if c[j] > acc[j] { c[j] } else { acc[j] };
        }
    }
    for (a, &t) in acc.iter_mut().zip(tail) {
        *a = if t > *a { t } else { *a };
    }
    acc.iter().fold(f32::NEG_INFINITY, |a, &b| if b > a { b } else { a })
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
    ///
    /// The 16-wide output blocks run four rows at a time (eight independent
    /// accumulator registers), or, for a single row, four blocks at a time,
    /// so the multiply-adds are throughput- rather than latency-bound; the
    /// 4- and 1-wide tail blocks run row by row. The weights of the block
    /// that starts at output `o` start at `o * in` in every case.
    #[inline(always)]
    pub(crate) fn apply(&self, x: &[f32], rows: usize, y: &mut [f32]) {
        let (inp, out) = (self.inp, self.out);
        let (x, y) = (&x[..rows * inp], &mut y[..rows * out]);
        let n16 = out / 16 * 16;
        let w16 = |o: usize, n: usize| &self.w[o * inp..(o + n) * inp];
        let mut r = 0;
        while r + 4 <= rows {
            for o in (0..n16).step_by(16) {
                rows_block::<4>(&x[r * inp..(r + 4) * inp], w16(o, 16), &self.b[o..o + 16], &mut y[r * out..], out, o);
            }
            r += 4;
        }
        for r in r..rows {
            let (xr, yr) = (&x[r * inp..(r + 1) * inp], &mut y[r * out..(r + 1) * out]);
            let mut o = 0;
            while o + 64 <= n16 {
                cols_block::<4>(xr, w16(o, 64), &self.b[o..o + 64], &mut yr[o..o + 64]);
                o += 64;
            }
            while o < n16 {
                cols_block::<1>(xr, w16(o, 16), &self.b[o..o + 16], &mut yr[o..o + 16]);
                o += 16;
            }
        }
        for (xr, yr) in x.chunks_exact(inp).zip(y.chunks_exact_mut(out)) {
            let mut o = n16;
            while o + 4 <= out {
                block::<4>(xr, w16(o, 4), &self.b[o..o + 4], &mut yr[o..o + 4]);
                o += 4;
            }
            while o < out {
                block::<1>(xr, w16(o, 1), &self.b[o..o + 1], &mut yr[o..o + 1]);
                o += 1;
            }
        }
    }
}

/// `y = b + Σ_i x[i] * w[i][..]` for one block of N outputs (fused multiply-adds).
#[inline(always)]
fn block<const N: usize>(x: &[f32], w: &[f32], b: &[f32], y: &mut [f32]) {
    let mut acc: [f32; N] = b.try_into().expect("N biases");
    for (xi, wi) in x.iter().zip(w.chunks_exact(N)) {
        for j in 0..N {
            acc[j] = xi.mul_add(wi[j], acc[j]);
        }
    }
    y.copy_from_slice(&acc);
}

/// One 16-wide output block (weights `[in][16]`) for R consecutive rows of
/// `x` (`[R][in]`), written at column `o` of rows of `y` that are `out` long.
#[inline(always)]
fn rows_block<const R: usize>(x: &[f32], w: &[f32], b: &[f32], y: &mut [f32], out: usize, o: usize) {
    let inp = x.len() / R;
    let b: &[f32; 16] = b.try_into().expect("16 biases");
    let mut acc = [*b; R];
    for (i, wi) in w.chunks_exact(16).enumerate().take(inp) {
        let wi: &[f32; 16] = wi.try_into().expect("16 weights");
        for (rr, a) in acc.iter_mut().enumerate() {
            let xv = x[rr * inp + i];
            for j in 0..16 {
                a[j] = xv.mul_add(wi[j], a[j]);
            }
        }
    }
    for (rr, a) in acc.iter().enumerate() {
        y[rr * out + o..rr * out + o + 16].copy_from_slice(a);
    }
}

/// B consecutive 16-wide output blocks (weights `[B][in][16]`) for one row.
#[inline(always)]
fn cols_block<const B: usize>(x: &[f32], w: &[f32], b: &[f32], y: &mut [f32]) {
    let inp = x.len();
    let mut acc = [[0.0f32; 16]; B];
    for (a, bb) in acc.iter_mut().zip(b.chunks_exact(16)) {
        a.copy_from_slice(bb);
    }
    for (i, &xv) in x.iter().enumerate() {
        for (bi, a) in acc.iter_mut().enumerate() {
            let wi: &[f32; 16] = w[(bi * inp + i) * 16..(bi * inp + i + 1) * 16].try_into().expect("16 weights");
            for j in 0..16 {
                a[j] = xv.mul_add(wi[j], a[j]);
            }
        }
    }
    for (a, yy) in acc.iter().zip(y.chunks_exact_mut(16)) {
        yy.copy_from_slice(a);
    }
}

/// LayerNorm over the last dimension `d` of each row (eps 1e-5, biased variance, as PyTorch).
#[inline(always)]
pub(crate) fn layer_norm(x: &[f32], d: usize, g: &[f32], b: &[f32], y: &mut [f32]) {
    for (xr, yr) in x.chunks_exact(d).zip(y.chunks_exact_mut(d)) {
        let mean = sum(xr) / d as f32;
        for (y, &x) in yr.iter_mut().zip(xr) {
            *y = (x - mean) * (x - mean);
        }
        let inv = 1.0 / (sum(yr) / d as f32 + 1e-5).sqrt();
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

/// Keys per vector in [`attention`]'s score rows, which are padded to a multiple of it.
const LANES: usize = 8;

/// The scratch [`attention`] needs for `t` steps of width `d`: `(kt, scores)` lengths.
pub(crate) fn attention_scratch(t: usize, d: usize) -> (usize, usize) {
    let tp = t.div_ceil(LANES) * LANES;
    (d * tp, t * tp)
}

/// Multi-head scaled dot-product self-attention. `qkv` is `[t][3d]` (q, k, v
/// concatenated, as PyTorch's `in_proj`), `ctx` is `[t][d]` (heads
/// concatenated); `kt` and `scores` are scratch of the lengths
/// [`attention_scratch`] gives. The keys are transposed into rows padded to
/// whole vectors (`kt[e][j]`, zero past `t`), so a query's scores are
/// full-width multiply-adds, and the padding's weights are zeroed after the
/// softmax's `exp`.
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
    let tp = t.div_ceil(LANES) * LANES;
    let (kt, scores) = (&mut kt[..d * tp], &mut scores[..t * tp]);
    for (e, kr) in kt.chunks_exact_mut(tp).enumerate() {
        for (j, k) in kr.iter_mut().enumerate() {
            *k = if j < t { qkv[j * row + d + e] } else { 0.0 };
        }
    }
    for h in 0..heads {
        let off = h * hd;
        // S = (Q K^T) * scale, row i = query i, LANES keys per step
        for (i, srow) in scores.chunks_exact_mut(tp).enumerate() {
            let q = &qkv[i * row + off..i * row + off + hd];
            for (c, sc) in srow.chunks_exact_mut(LANES).enumerate() {
                let mut acc = [0.0f32; LANES];
                for (e, &qe) in q.iter().enumerate() {
                    let k: &[f32; LANES] =
                        kt[(off + e) * tp + c * LANES..(off + e) * tp + (c + 1) * LANES].try_into().expect("lanes");
                    for l in 0..LANES {
                        acc[l] = qe.mul_add(k[l], acc[l]);
                    }
                }
                for l in 0..LANES {
                    sc[l] = acc[l] * scale;
                }
            }
            let max = max(&srow[..t]);
            for sc in srow.iter_mut() {
                *sc = exp(*sc - max);
            }
            srow[t..].fill(0.0);
        }
        let v = &qkv[2 * d + off..];
        let mut i = 0;
        if hd == 8 {
            while i + 4 <= t {
                weighted_rows::<4, 8>(&scores[i * tp..(i + 4) * tp], t, v, row, &mut ctx[i * d + off..], d);
                i += 4;
            }
            while i < t {
                weighted_rows::<1, 8>(&scores[i * tp..(i + 1) * tp], t, v, row, &mut ctx[i * d + off..], d);
                i += 1;
            }
        }
        for i in i..t {
            let p = &scores[i * tp..(i + 1) * tp];
            let inv = 1.0 / sum(p);
            let c = &mut ctx[i * d + off..i * d + off + hd];
            c.fill(0.0);
            for (j, &pj) in p[..t].iter().enumerate() {
                axpy(pj * inv, &v[j * row..j * row + hd], c);
            }
        }
    }
}

/// For R consecutive queries (`p`: their unnormalised attention weights,
/// rows `tp` long of which the first `t` count): `c_r = Σ_j p[r][j] v_j / Σ_j
/// p[r][j]` with `v_j = v[j*stride..j*stride+N]`, written to
/// `ctx[r*d..r*d+N]`; the R accumulators stay in registers and each `v_j` is
/// loaded once for all R.
#[inline(always)]
fn weighted_rows<const R: usize, const N: usize>(
    p: &[f32],
    t: usize,
    v: &[f32],
    stride: usize,
    ctx: &mut [f32],
    d: usize,
) {
    let tp = p.len() / R;
    let mut acc = [[0.0f32; N]; R];
    for j in 0..t {
        let vj: &[f32; N] = v[j * stride..j * stride + N].try_into().expect("N values");
        for (r, a) in acc.iter_mut().enumerate() {
            let pr = p[r * tp + j];
            for e in 0..N {
                a[e] = pr.mul_add(vj[e], a[e]);
            }
        }
    }
    for (r, a) in acc.iter().enumerate() {
        let inv = 1.0 / sum(&p[r * tp..(r + 1) * tp]);
        for (c, &a) in ctx[r * d..r * d + N].iter_mut().zip(a) {
            *c = a * inv;
        }
    }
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

/// Whether the AVX2+FMA copy of the forward passes can run here (checked once, at load).
pub(crate) fn has_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Whether the CPU has AVX-512 (AVX512F).
pub(crate) fn has_avx512() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx512f")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// `forward` (the public entry) and `forward_avx2` for a network type with a
/// `forward_impl(&mut self, &[f64], &mut [f64])` and an `avx2: bool` field
/// (or, given `doc name, avx2_name, body`, the same for another body):
/// the same code compiled for AVX2 and FMA where the CPU has them (same
/// operations in the same order, so results are bit-identical to the
/// portable path).
macro_rules! avx2_forward {
    () => {
        crate::nn::avx2_forward!(
            /// Runs the network on a raw window `θ(t-r+1..=t)` (r × C values,
            /// `window[t * C + c]`), writing θ̂(t+1..=t+m) into `out` (m × C,
            /// `out[(k - 1) * C + c]`; C = 1: one axis). Allocates nothing.
            /// This is the function the golden-vector tests check.
            ///
            /// # Panics
            /// If the lengths are not r × C and m × C.
            forward, forward_avx2, forward_impl
        );
    };
    ($(#[$doc:meta])* $name:ident, $avx2:ident, $body:ident) => {
        $(#[$doc])*
        pub fn $name(&mut self, window: &[f64], out: &mut [f64]) {
            #[cfg(target_arch = "x86_64")]
            if self.avx2 {
                // SAFETY: `avx2` is true only where the CPU has AVX2 and FMA (checked at load).
                return unsafe { self.$avx2(window, out) };
            }
            self.$body(window, out)
        }

        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = "avx2,fma")]
        unsafe fn $avx2(&mut self, window: &[f64], out: &mut [f64]) {
            self.$body(window, out)
        }
    };
}
pub(crate) use avx2_forward;
