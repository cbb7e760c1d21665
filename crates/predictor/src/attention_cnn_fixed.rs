//! The attention-CNN forward pass hand-vectorised for one shape, the
//! shipped model's (r 20, d 16, 2 heads, ff 16, kernel 3, hidden 32, any
//! number of blocks), with 1 to 3 input channels and up to 128 outputs
//! (m × channels: the 3-axis model's 40 × 3, the per-axis model's 20 × 1),
//! on x86-64 CPUs with AVX2 and FMA, and on those with AVX-512
//! (`attention_cnn_avx512.rs`, chosen where the CPU has it).
//!
//! On a network this small the shape-generic code in [`crate::nn`] spends
//! most of its time on loop bookkeeping and bounds checks around short
//! vectors; here every row is whole 8-lane registers (d = 16 is two, a head
//! one, the 20 keys three with the last four masked), the loops have
//! constant bounds, and the accumulators of four rows stay in registers.
//! The operations are those of the generic code (fused multiply-adds, the
//! same `exp` polynomial); sums are reduced in a different order, so the
//! two agree to float rounding, which the tests check, as they check both
//! against PyTorch. Files of any other shape, and other CPUs, run the
//! generic code.

use crate::attention_cnn::AttentionCnnConfig;

/// Window length r.
pub(crate) const R: usize = 20;
/// Model width d.
const D: usize = 16;
/// Heads.
const HEADS: usize = 2;
/// Head width d / heads: one register.
const HD: usize = D / HEADS;
/// Convolution width ff.
const FF: usize = 16;
/// Convolution kernel.
const K: usize = 3;
/// Dense hidden width.
const HID: usize = 32;
/// Most input channels (θx, θy, θz).
pub(crate) const CMAX: usize = 3;
/// Keys padded to whole registers (of either width).
const RP: usize = 32;
/// Most outputs (m × channels), padded: whole groups of four registers of either width.
pub(crate) const MP: usize = 128;
const _: () = assert!(HD == 8 && R.is_multiple_of(4) && RP >= R && RP.is_multiple_of(16) && MP.is_multiple_of(64));

/// Which instruction set runs the pass.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Isa {
    /// AVX2 and FMA: 8 lanes.
    Avx2,
    /// AVX-512 (AVX512F, with AVX2 and FMA): 16 lanes.
    Avx512,
}

impl Isa {
    /// Every instruction set the pass is written for, widest first.
    pub(crate) const WIDEST_FIRST: [Isa; 2] = [Isa::Avx512, Isa::Avx2];

    /// The name `AttentionCnn::kernel` reports.
    pub(crate) fn kernel_name(self) -> &'static str {
        match self {
            Isa::Avx2 => "avx2-fma-shipped-shape",
            Isa::Avx512 => "avx512-shipped-shape",
        }
    }

    /// Whether this CPU runs it.
    pub(crate) fn supported(self) -> bool {
        match self {
            Isa::Avx2 => crate::nn::has_avx2(),
            Isa::Avx512 => crate::nn::has_avx2() && crate::nn::has_avx512(),
        }
    }
}

/// Whether a config is the one this module is compiled for, and the CPU can
/// run it: the widest instruction set it has, if any.
pub(crate) fn available(cfg: &AttentionCnnConfig) -> Option<Isa> {
    let shape = (cfg.r, cfg.d_model, cfg.heads, cfg.ff, cfg.kernel, cfg.hidden) == (R, D, HEADS, FF, K, HID)
        && (1..=CMAX).contains(&cfg.channels)
        && cfg.m * cfg.channels <= MP;
    if !shape {
        return None;
    }
    Isa::WIDEST_FIRST.into_iter().find(|isa| isa.supported())
}

/// `N` floats aligned to a cache line (and so to either register width).
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
struct Al<const N: usize>([f32; N]);

impl<const N: usize> Al<N> {
    const ZERO: Self = Self([0.0; N]);

    fn from(v: &[f32]) -> Self {
        let mut a = Self::ZERO;
        a.0[..v.len()].copy_from_slice(v);
        a
    }
}

/// Weights `[in][out]` (input-major), outputs padded to `O` with zeros.
fn input_major<const O: usize>(w: &[f32], inp: usize, out: usize) -> Vec<Al<O>> {
    assert_eq!(w.len(), inp * out, "weight shape checked at load");
    (0..inp)
        .map(|i| {
            let mut a = Al::<O>::ZERO;
            for o in 0..out {
                a.0[o] = w[o * inp + i];
            }
            a
        })
        .collect()
}

/// PyTorch Conv1d `[out][in][k]` into `[k][in]` rows of `out`.
fn conv_major<const O: usize>(w: &[f32], inp: usize) -> Vec<Al<O>> {
    assert_eq!(w.len(), O * inp * K, "weight shape checked at load");
    let mut t = vec![Al::<O>::ZERO; K * inp];
    for (n, row) in t.iter_mut().enumerate() {
        let (j, i) = (n / inp, n % inp);
        for o in 0..O {
            row.0[o] = w[(o * inp + i) * K + j];
        }
    }
    t
}

/// One encoder block's weights.
#[derive(Clone, Debug)]
pub(crate) struct FixedBlock {
    ln1: (Al<D>, Al<D>),
    wq: Vec<Al<D>>,
    wk: Vec<Al<D>>,
    wv: Vec<Al<D>>,
    bq: Al<D>,
    bk: Al<D>,
    bv: Al<D>,
    wo: Vec<Al<D>>,
    bo: Al<D>,
    ln2: (Al<D>, Al<D>),
    conv1: Vec<Al<FF>>,
    b1: Al<FF>,
    conv2: Vec<Al<D>>,
    b2: Al<D>,
}

/// PyTorch tensors of one block, in the module's order: ln1 weight and
/// bias, attention in-projection weight and bias, out-projection weight and
/// bias, ln2 weight and bias, conv1 weight and bias, conv2 weight and bias.
pub(crate) type TorchBlock = [Vec<f32>; 12];

impl FixedBlock {
    pub(crate) fn new(t: &TorchBlock) -> Self {
        let [ln1_w, ln1_b, in_w, in_b, out_w, out_b, ln2_w, ln2_b, c1_w, c1_b, c2_w, c2_b] = t;
        Self {
            ln1: (Al::from(ln1_w), Al::from(ln1_b)),
            wq: input_major(&in_w[..D * D], D, D),
            wk: input_major(&in_w[D * D..2 * D * D], D, D),
            wv: input_major(&in_w[2 * D * D..], D, D),
            bq: Al::from(&in_b[..D]),
            bk: Al::from(&in_b[D..2 * D]),
            bv: Al::from(&in_b[2 * D..]),
            wo: input_major(out_w, D, D),
            bo: Al::from(out_b),
            ln2: (Al::from(ln2_w), Al::from(ln2_b)),
            conv1: conv_major(c1_w, D),
            b1: Al::from(c1_b),
            conv2: conv_major(c2_w, FF),
            b2: Al::from(c2_b),
        }
    }
}

/// The whole network's weights, in the kernels' layouts.
#[derive(Debug)]
pub(crate) struct FixedWeights {
    /// Input channels C.
    channels: usize,
    /// Outputs m × C.
    outputs: usize,
    /// `[C]` rows of d.
    inp_w: Vec<Al<D>>,
    inp_b: Al<D>,
    blocks: Vec<FixedBlock>,
    lnf: (Al<D>, Al<D>),
    /// `[r * d]` rows of `hidden`.
    fc1: Vec<Al<HID>>,
    fc1_b: Al<HID>,
    /// `[hidden]` rows of m × C (padded).
    fc2: Vec<Al<MP>>,
    fc2_b: Al<MP>,
}

/// The weights and one instance's activations. Clones share the weights
/// (the daemon runs one model per rotation axis: one copy of 66 KB of
/// weights instead of three, fewer cache lines to fetch after a sleep).
#[derive(Clone, Debug)]
pub(crate) struct FixedNet {
    w: std::sync::Arc<FixedWeights>,
    act: Box<Activations>,
    isa: Isa,
}

#[derive(Clone, Debug)]
struct Activations {
    h: [Al<D>; R],
    a: [Al<D>; R],
    q: [Al<D>; R],
    k: [Al<D>; R],
    v: [Al<D>; R],
    ctx: [Al<D>; R],
    c: [Al<FF>; R],
    /// Keys transposed, `[d]` rows of r keys (zero past r).
    kt: [Al<RP>; D],
    /// One head's attention weights, unnormalised (zero past r).
    p: [Al<RP>; R],
    /// The AVX-512 pass's: convolution inputs with a zero row before and
    /// after; Q^T (`[d]` rows of r queries), one head's attention weights
    /// transposed (`[r]` key rows of r queries), and the context transposed.
    ap: [Al<D>; R + 2],
    cp: [Al<FF>; R + 2],
    qt: [Al<RP>; D],
    pt: [Al<RP>; R],
    ctxt: [Al<RP>; D],
}

impl FixedNet {
    /// From PyTorch tensors (shapes already checked by the loader); `None`
    /// where [`available`] is.
    pub(crate) fn new(
        cfg: &AttentionCnnConfig,
        inp: (&[f32], &[f32]),
        blocks: &[TorchBlock],
        lnf: (&[f32], &[f32]),
        fc1: (&[f32], &[f32]),
        fc2: (&[f32], &[f32]),
    ) -> Option<Self> {
        available(cfg).map(|isa| Self {
            w: std::sync::Arc::new(FixedWeights {
                channels: cfg.channels,
                outputs: cfg.m * cfg.channels,
                inp_w: input_major(inp.0, cfg.channels, D),
                inp_b: Al::from(inp.1),
                blocks: blocks.iter().map(FixedBlock::new).collect(),
                lnf: (Al::from(lnf.0), Al::from(lnf.1)),
                fc1: input_major(fc1.0, R * D, HID),
                fc1_b: Al::from(fc1.1),
                fc2: input_major(fc2.0, HID, cfg.m * cfg.channels),
                fc2_b: Al::from(fc2.1),
            }),
            act: Box::new(Activations {
                h: [Al::ZERO; R],
                a: [Al::ZERO; R],
                q: [Al::ZERO; R],
                k: [Al::ZERO; R],
                v: [Al::ZERO; R],
                ctx: [Al::ZERO; R],
                c: [Al::ZERO; R],
                kt: [Al::ZERO; D],
                p: [Al::ZERO; R],
                ap: [Al::ZERO; R + 2],
                cp: [Al::ZERO; R + 2],
                qt: [Al::ZERO; D],
                pt: [Al::ZERO; R],
                ctxt: [Al::ZERO; D],
            }),
            isa,
        })
    }

    /// The instruction set that runs [`forward`](Self::forward).
    pub(crate) fn isa(&self) -> Isa {
        self.isa
    }

    /// Runs the pass on `isa` from now on, if this CPU has it (else false,
    /// nothing changed).
    pub(crate) fn set_isa(&mut self, isa: Isa) -> bool {
        let ok = isa.supported();
        if ok {
            self.isa = isa;
        }
        ok
    }

    /// Normalised window `x` (r × C values, time-major) to normalised
    /// outputs `y` (m × C values, lookahead-major).
    ///
    /// # Panics
    /// If the lengths are not those.
    pub(crate) fn forward(&mut self, x: &[f32], y: &mut [f32]) {
        assert!(x.len() == R * self.w.channels && y.len() == self.w.outputs, "window or output length");
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `isa` is set only to what `Isa::supported` found on this CPU.
        unsafe {
            match self.isa {
                Isa::Avx2 => simd::forward(self, x, y),
                Isa::Avx512 => avx512::forward(self, x, y),
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        unreachable!("FixedNet is built only on x86-64 ({x:?} {y:?})")
    }
}

#[cfg(target_arch = "x86_64")]
#[path = "attention_cnn_avx512.rs"]
mod avx512;

#[cfg(target_arch = "x86_64")]
mod simd {
    use std::arch::x86_64::*;

    use super::*;

    type V = __m256;

    #[target_feature(enable = "avx2,fma")]
    #[inline]
    fn ld<const N: usize>(a: &Al<N>, i: usize) -> V {
        let s = &a.0[8 * i..8 * i + 8];
        // SAFETY: `s` is 8 floats in bounds, 32-byte aligned (Al's alignment, 8-float steps).
        unsafe { _mm256_load_ps(s.as_ptr()) }
    }

    #[target_feature(enable = "avx2,fma")]
    #[inline]
    fn st<const N: usize>(a: &mut Al<N>, i: usize, v: V) {
        let s = &mut a.0[8 * i..8 * i + 8];
        // SAFETY: as in `ld`.
        unsafe { _mm256_store_ps(s.as_mut_ptr(), v) }
    }

    #[target_feature(enable = "avx2,fma")]
    #[inline]
    fn hsum(v: V) -> f32 {
        let s = _mm_add_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps::<1>(v));
        let s = _mm_add_ps(s, _mm_movehl_ps(s, s));
        let s = _mm_add_ss(s, _mm_movehdup_ps(s));
        _mm_cvtss_f32(s)
    }

    #[target_feature(enable = "avx2,fma")]
    #[inline]
    fn hmax(v: V) -> f32 {
        let s = _mm_max_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps::<1>(v));
        let s = _mm_max_ps(s, _mm_movehl_ps(s, s));
        let s = _mm_max_ss(s, _mm_movehdup_ps(s));
        _mm_cvtss_f32(s)
    }

    /// `nn::exp` on 8 lanes (same clamp, polynomial and exponent trick).
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    fn exp(x: V) -> V {
        let round = _mm256_set1_ps(12_582_912.0);
        let x = _mm256_min_ps(_mm256_max_ps(x, _mm256_set1_ps(-87.3)), _mm256_set1_ps(88.7));
        let kr = _mm256_add_ps(_mm256_mul_ps(x, _mm256_set1_ps(std::f32::consts::LOG2_E)), round);
        let k = _mm256_sub_ps(kr, round);
        let r = _mm256_sub_ps(
            _mm256_sub_ps(x, _mm256_mul_ps(k, _mm256_set1_ps(0.693_359_4))),
            _mm256_mul_ps(k, _mm256_set1_ps(-2.121_944_4e-4)),
        );
        let mut p = _mm256_set1_ps(1.987_569_2e-4);
        for c in [1.398_199_9e-3, 8.333_452e-3, 4.166_579_6e-2, 1.666_666_5e-1, 0.5] {
            p = _mm256_add_ps(_mm256_mul_ps(p, r), _mm256_set1_ps(c));
        }
        let e = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(_mm256_mul_ps(p, r), r), r), _mm256_set1_ps(1.0));
        let ki = _mm256_sub_epi32(_mm256_castps_si256(kr), _mm256_castps_si256(round));
        let two_k = _mm256_castsi256_ps(_mm256_slli_epi32::<23>(_mm256_add_epi32(ki, _mm256_set1_epi32(127))));
        _mm256_mul_ps(e, two_k)
    }

    #[target_feature(enable = "avx2,fma")]
    #[inline]
    fn layer_norm((g, b): &(Al<16>, Al<16>), x: &[Al<16>; R], y: &mut [Al<16>; R]) {
        let n = _mm256_set1_ps(1.0 / 16.0);
        for (xr, yr) in x.iter().zip(y.iter_mut()) {
            let (x0, x1) = (ld(xr, 0), ld(xr, 1));
            let mean = _mm256_set1_ps(hsum(_mm256_add_ps(x0, x1)));
            let mean = _mm256_mul_ps(mean, n);
            let (c0, c1) = (_mm256_sub_ps(x0, mean), _mm256_sub_ps(x1, mean));
            let var = hsum(_mm256_fmadd_ps(c1, c1, _mm256_mul_ps(c0, c0))) / 16.0;
            let inv = _mm256_set1_ps(1.0 / (var + 1e-5).sqrt());
            st(yr, 0, _mm256_fmadd_ps(_mm256_mul_ps(c0, inv), ld(g, 0), ld(b, 0)));
            st(yr, 1, _mm256_fmadd_ps(_mm256_mul_ps(c1, inv), ld(g, 1), ld(b, 1)));
        }
    }

    /// `y = x W + b` for 16-wide rows, four rows at a time (eight accumulators).
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    fn dense16(x: &[Al<16>; R], w: &[Al<16>], b: &Al<16>, y: &mut [Al<16>; R]) {
        let w = &w[..16];
        for (xs, ys) in x.chunks_exact(4).zip(y.chunks_exact_mut(4)) {
            let mut acc = [[ld(b, 0), ld(b, 1)]; 4];
            for (i, wi) in w.iter().enumerate() {
                let (w0, w1) = (ld(wi, 0), ld(wi, 1));
                for (a, xr) in acc.iter_mut().zip(xs) {
                    let xi = _mm256_set1_ps(xr.0[i]);
                    a[0] = _mm256_fmadd_ps(xi, w0, a[0]);
                    a[1] = _mm256_fmadd_ps(xi, w1, a[1]);
                }
            }
            for (a, yr) in acc.iter().zip(ys) {
                st(yr, 0, a[0]);
                st(yr, 1, a[1]);
            }
        }
    }

    /// "Same"-padded convolution over time, 16 channels in and out, four
    /// steps at a time, with a ReLU on the output where `RELU`.
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    fn conv16<const RELU: bool>(x: &[Al<16>; R], w: &[Al<16>], b: &Al<16>, y: &mut [Al<16>; R]) {
        const PAD: usize = K / 2;
        let w = &w[..K * 16];
        for (blk, ys) in y.chunks_exact_mut(4).enumerate() {
            let mut acc = [[ld(b, 0), ld(b, 1)]; 4];
            for (j, wj) in w.chunks_exact(16).enumerate() {
                for (r, a) in acc.iter_mut().enumerate() {
                    let src = blk * 4 + r + j;
                    if src < PAD || src - PAD >= R {
                        continue;
                    }
                    let xr = &x[src - PAD];
                    for (i, wi) in wj.iter().enumerate() {
                        let xi = _mm256_set1_ps(xr.0[i]);
                        a[0] = _mm256_fmadd_ps(xi, ld(wi, 0), a[0]);
                        a[1] = _mm256_fmadd_ps(xi, ld(wi, 1), a[1]);
                    }
                }
            }
            for (a, yr) in acc.iter().zip(ys) {
                for (o, &v) in a.iter().enumerate() {
                    st(yr, o, if RELU { _mm256_max_ps(v, _mm256_setzero_ps()) } else { v });
                }
            }
        }
    }

    #[target_feature(enable = "avx2,fma")]
    #[inline]
    fn add(h: &mut [Al<16>; R], a: &[Al<16>; R]) {
        for (h, a) in h.iter_mut().zip(a) {
            st(h, 0, _mm256_add_ps(ld(h, 0), ld(a, 0)));
            st(h, 1, _mm256_add_ps(ld(h, 1), ld(a, 1)));
        }
    }

    #[target_feature(enable = "avx2,fma")]
    #[inline]
    fn attention(s: &mut Activations) {
        let scale = _mm256_set1_ps(1.0 / (HD as f32).sqrt());
        // lanes 16..24 of the third key register: the first R - 16 are keys
        let valid = _mm256_castsi256_ps(_mm256_cmpgt_epi32(
            _mm256_set1_epi32((R - 16) as i32),
            _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7),
        ));
        for (j, kr) in s.k.iter().enumerate() {
            for e in 0..D {
                s.kt[e].0[j] = kr.0[e];
            }
        }
        for h in 0..HEADS {
            let off = h * HD;
            for (qs, ps) in s.q.chunks_exact(2).zip(s.p.chunks_exact_mut(2)) {
                let z = _mm256_setzero_ps();
                let mut acc = [[z; 3]; 2];
                for e in off..off + HD {
                    let kt = &s.kt[e];
                    let k = [ld(kt, 0), ld(kt, 1), ld(kt, 2)];
                    for (a, q) in acc.iter_mut().zip(qs) {
                        let qe = _mm256_set1_ps(q.0[e]);
                        for c in 0..3 {
                            a[c] = _mm256_fmadd_ps(qe, k[c], a[c]);
                        }
                    }
                }
                for (a, p) in acc.iter().zip(ps.iter_mut()) {
                    let s0 = _mm256_mul_ps(a[0], scale);
                    let s1 = _mm256_mul_ps(a[1], scale);
                    let s2 = _mm256_blendv_ps(_mm256_set1_ps(f32::NEG_INFINITY), _mm256_mul_ps(a[2], scale), valid);
                    let max = _mm256_set1_ps(hmax(_mm256_max_ps(_mm256_max_ps(s0, s1), s2)));
                    st(p, 0, exp(_mm256_sub_ps(s0, max)));
                    st(p, 1, exp(_mm256_sub_ps(s1, max)));
                    st(p, 2, _mm256_and_ps(exp(_mm256_sub_ps(s2, max)), valid));
                }
            }
            for (ps, cs) in s.p.chunks_exact(4).zip(s.ctx.chunks_exact_mut(4)) {
                let mut acc = [_mm256_setzero_ps(); 4];
                for (j, vr) in s.v.iter().enumerate() {
                    let vj = ld(vr, h);
                    for (a, p) in acc.iter_mut().zip(ps) {
                        *a = _mm256_fmadd_ps(_mm256_set1_ps(p.0[j]), vj, *a);
                    }
                }
                for ((a, p), c) in acc.iter().zip(ps).zip(cs.iter_mut()) {
                    let total = hsum(_mm256_add_ps(_mm256_add_ps(ld(p, 0), ld(p, 1)), ld(p, 2)));
                    st(c, h, _mm256_mul_ps(*a, _mm256_set1_ps(1.0 / total)));
                }
            }
        }
    }

    #[target_feature(enable = "avx2,fma")]
    pub(super) fn forward(net: &mut FixedNet, x: &[f32], y: &mut [f32]) {
        let (net, s) = (&*net.w, &mut *net.act);
        let (b0, b1) = (ld(&net.inp_b, 0), ld(&net.inp_b, 1));
        for (h, xt) in s.h.iter_mut().zip(x.chunks_exact(net.channels)) {
            let (mut a0, mut a1) = (b0, b1);
            for (&xi, w) in xt.iter().zip(&net.inp_w) {
                let xi = _mm256_set1_ps(xi);
                a0 = _mm256_fmadd_ps(xi, ld(w, 0), a0);
                a1 = _mm256_fmadd_ps(xi, ld(w, 1), a1);
            }
            st(h, 0, a0);
            st(h, 1, a1);
        }
        for b in &net.blocks {
            layer_norm(&b.ln1, &s.h, &mut s.a);
            dense16(&s.a, &b.wq, &b.bq, &mut s.q);
            dense16(&s.a, &b.wk, &b.bk, &mut s.k);
            dense16(&s.a, &b.wv, &b.bv, &mut s.v);
            attention(s);
            dense16(&s.ctx, &b.wo, &b.bo, &mut s.a);
            add(&mut s.h, &s.a);
            layer_norm(&b.ln2, &s.h, &mut s.a);
            conv16::<true>(&s.a, &b.conv1, &b.b1, &mut s.c);
            conv16::<false>(&s.c, &b.conv2, &b.b2, &mut s.a);
            add(&mut s.h, &s.a);
        }
        layer_norm(&net.lnf, &s.h, &mut s.a);
        // fc1 over the flattened [r][d]: two partial sums (even and odd
        // steps), eight accumulators in flight
        let fb = &net.fc1_b;
        let z = _mm256_setzero_ps();
        let mut acc = [[ld(fb, 0), ld(fb, 1), ld(fb, 2), ld(fb, 3)], [z; 4]];
        for (t, (xr, wr)) in s.a.iter().zip(net.fc1.chunks_exact(D)).enumerate() {
            let a = &mut acc[t % 2];
            for (e, we) in wr.iter().enumerate() {
                let xe = _mm256_set1_ps(xr.0[e]);
                for (o, a) in a.iter_mut().enumerate() {
                    *a = _mm256_fmadd_ps(xe, ld(we, o), *a);
                }
            }
        }
        let mut hid = Al::<HID>::ZERO;
        for (o, (a0, a1)) in acc[0].iter().zip(&acc[1]).enumerate() {
            st(&mut hid, o, _mm256_max_ps(_mm256_add_ps(*a0, *a1), z));
        }
        // fc2: the outputs four registers at a time (the zero padding
        // past m × C keeps the last group whole)
        let fb = &net.fc2_b;
        let mut res = Al::<MP>::ZERO;
        for g in (0..net.outputs.div_ceil(8)).step_by(4) {
            let mut out = [ld(fb, g), ld(fb, g + 1), ld(fb, g + 2), ld(fb, g + 3)];
            for (hi, w) in hid.0.iter().zip(&net.fc2) {
                let hi = _mm256_set1_ps(*hi);
                for (o, v) in out.iter_mut().enumerate() {
                    *v = _mm256_fmadd_ps(hi, ld(w, g + o), *v);
                }
            }
            for (o, v) in out.into_iter().enumerate() {
                st(&mut res, g + o, v);
            }
        }
        y.copy_from_slice(&res.0[..net.outputs]);
    }
}
