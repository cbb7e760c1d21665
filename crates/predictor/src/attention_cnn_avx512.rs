//! The shipped-shape forward pass of [`super`] on AVX-512 (x86-64 CPUs with
//! AVX512F, such as Xeons since Skylake-SP): a d = 16 row is one register,
//! twice the AVX2 pass's lanes, and twice the registers, which lets ten
//! rows' accumulators stay in flight instead of four. The attention runs
//! transposed (one lane per query), so its softmax needs no horizontal
//! reductions.
//!
//! The operations are the AVX2 pass's; sums reduce in other orders and the
//! queries are scaled before the scores rather than the scores after, so
//! the two agree to float rounding (`tests/golden.rs` checks both against
//! PyTorch and each other).

use std::arch::x86_64::*;

use super::{Activations, Al, D, FF, FixedNet, HD, HEADS, HID, K, MP, R, RP};

type Z = __m512;

/// Rows per block of accumulators: ten rows, ten registers, a weight and a
/// broadcast stay under the 32 registers.
const ROWS: usize = 10;
const _: () = assert!(R.is_multiple_of(ROWS) && D == 16 && FF == 16 && HID == 32 && RP == 32 && MP.is_multiple_of(64));

#[target_feature(enable = "avx512f")]
#[inline]
fn ld<const N: usize>(a: &Al<N>, i: usize) -> Z {
    let s = &a.0[16 * i..16 * i + 16];
    // SAFETY: `s` is 16 floats in bounds, 64-byte aligned (Al's alignment, 16-float steps).
    unsafe { _mm512_load_ps(s.as_ptr()) }
}

#[target_feature(enable = "avx512f")]
#[inline]
fn st<const N: usize>(a: &mut Al<N>, i: usize, v: Z) {
    let s = &mut a.0[16 * i..16 * i + 16];
    // SAFETY: as in `ld`.
    unsafe { _mm512_store_ps(s.as_mut_ptr(), v) }
}

/// `nn::exp` on 16 lanes (same clamp, polynomial and exponent trick).
#[target_feature(enable = "avx512f")]
#[inline]
fn exp(x: Z) -> Z {
    let round = _mm512_set1_ps(12_582_912.0);
    let x = _mm512_min_ps(_mm512_max_ps(x, _mm512_set1_ps(-87.3)), _mm512_set1_ps(88.7));
    let kr = _mm512_fmadd_ps(x, _mm512_set1_ps(std::f32::consts::LOG2_E), round);
    let k = _mm512_sub_ps(kr, round);
    let r = _mm512_fnmadd_ps(k, _mm512_set1_ps(0.693_359_4), x);
    let r = _mm512_fnmadd_ps(k, _mm512_set1_ps(-2.121_944_4e-4), r);
    let mut p = _mm512_set1_ps(1.987_569_2e-4);
    for c in [1.398_199_9e-3, 8.333_452e-3, 4.166_579_6e-2, 1.666_666_5e-1, 0.5] {
        p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(c));
    }
    let e = _mm512_add_ps(_mm512_fmadd_ps(_mm512_mul_ps(p, r), r, r), _mm512_set1_ps(1.0));
    let ki = _mm512_sub_epi32(_mm512_castps_si512(kr), _mm512_castps_si512(round));
    let two_k = _mm512_castsi512_ps(_mm512_slli_epi32::<23>(_mm512_add_epi32(ki, _mm512_set1_epi32(127))));
    _mm512_mul_ps(e, two_k)
}

/// Layer norm of each row of `x` into `y` (which may be a padded buffer's
/// interior: `y.len() == R`).
#[target_feature(enable = "avx512f")]
#[inline]
fn layer_norm((g, b): &(Al<16>, Al<16>), x: &[Al<16>; R], y: &mut [Al<16>]) {
    let n = 1.0 / 16.0;
    let (g, b) = (ld(g, 0), ld(b, 0));
    for (xr, yr) in x.iter().zip(y.iter_mut()) {
        let x = ld(xr, 0);
        let c = _mm512_sub_ps(x, _mm512_set1_ps(_mm512_reduce_add_ps(x) * n));
        let var = _mm512_reduce_add_ps(_mm512_mul_ps(c, c)) * n;
        let inv = _mm512_set1_ps(1.0 / (var + 1e-5).sqrt());
        st(yr, 0, _mm512_fmadd_ps(_mm512_mul_ps(c, inv), g, b));
    }
}

/// `y = x W + b` for 16-wide rows, ten rows at a time.
#[target_feature(enable = "avx512f")]
#[inline]
fn dense16(x: &[Al<16>; R], w: &[Al<16>], b: &Al<16>, y: &mut [Al<16>; R]) {
    let w = &w[..16];
    for (xs, ys) in x.chunks_exact(ROWS).zip(y.chunks_exact_mut(ROWS)) {
        let mut acc = [ld(b, 0); ROWS];
        for (i, wi) in w.iter().enumerate() {
            let wi = ld(wi, 0);
            for (a, xr) in acc.iter_mut().zip(xs) {
                *a = _mm512_fmadd_ps(_mm512_set1_ps(xr.0[i]), wi, *a);
            }
        }
        for (a, yr) in acc.iter().zip(ys) {
            st(yr, 0, *a);
        }
    }
}

/// "Same"-padded convolution over time, 16 channels in and out, from a
/// buffer `xp` whose first and last rows are zero (the padding), ten steps
/// at a time, with a ReLU on the output where `RELU`; `y.len() == R`.
#[target_feature(enable = "avx512f")]
#[inline]
fn conv16<const RELU: bool>(xp: &[Al<16>; R + 2], w: &[Al<16>], b: &Al<16>, y: &mut [Al<16>]) {
    const _: () = assert!(K == 3);
    let w = &w[..K * 16];
    for (blk, ys) in y.chunks_exact_mut(ROWS).enumerate() {
        let mut acc = [ld(b, 0); ROWS];
        for (j, wj) in w.chunks_exact(16).enumerate() {
            // output step t reads input steps t - 1 + j, row t + j of `xp`
            let xs = &xp[blk * ROWS + j..blk * ROWS + j + ROWS];
            for (i, wi) in wj.iter().enumerate() {
                let wi = ld(wi, 0);
                for (a, xr) in acc.iter_mut().zip(xs) {
                    *a = _mm512_fmadd_ps(_mm512_set1_ps(xr.0[i]), wi, *a);
                }
            }
        }
        for (a, yr) in acc.iter().zip(ys) {
            st(yr, 0, if RELU { _mm512_max_ps(*a, _mm512_setzero_ps()) } else { *a });
        }
    }
}

#[target_feature(enable = "avx512f")]
#[inline]
fn add(h: &mut [Al<16>; R], a: &[Al<16>; R]) {
    for (h, a) in h.iter_mut().zip(a) {
        st(h, 0, _mm512_add_ps(ld(h, 0), ld(a, 0)));
    }
}

/// `y = x W + b` for 16-wide rows given transposed (`xt[i]` holds input
/// feature i of every row, one row per lane), ten rows at a time.
#[target_feature(enable = "avx512f")]
#[inline]
fn dense16_t(xt: &[Al<RP>; D], w: &[Al<16>], b: &Al<16>, y: &mut [Al<16>; R]) {
    let w = &w[..16];
    for (blk, ys) in y.chunks_exact_mut(ROWS).enumerate() {
        let mut acc = [ld(b, 0); ROWS];
        for (wi, xi) in w.iter().zip(xt) {
            let wi = ld(wi, 0);
            for (r, a) in acc.iter_mut().enumerate() {
                *a = _mm512_fmadd_ps(_mm512_set1_ps(xi.0[blk * ROWS + r]), wi, *a);
            }
        }
        for (a, yr) in acc.iter().zip(ys) {
            st(yr, 0, *a);
        }
    }
}

/// Multi-head self-attention, computed transposed: one lane per query.
/// The scores of key j for all queries are two registers, so the softmax's
/// maximum and sum over keys are lane-wise maxima and sums across key rows,
/// with no horizontal reductions; the context comes out transposed
/// (`ctxt`), which [`dense16_t`] reads.
#[target_feature(enable = "avx512f")]
#[inline]
fn attention(s: &mut Activations) {
    let scale = 1.0 / (HD as f32).sqrt();
    // Q^T, scaled; lanes past R stay zero (their scores are zero, finite, unused)
    for (r, q) in s.q.iter().enumerate() {
        for e in 0..D {
            s.qt[e].0[r] = q.0[e] * scale;
        }
    }
    let z = _mm512_setzero_ps();
    for h in 0..HEADS {
        let off = h * HD;
        let qt: [[Z; 2]; HD] = std::array::from_fn(|e| [ld(&s.qt[off + e], 0), ld(&s.qt[off + e], 1)]);
        let mut max = [_mm512_set1_ps(f32::NEG_INFINITY); 2];
        for (kr, pt) in s.k.iter().zip(s.pt.iter_mut()) {
            let mut a = [z; 2];
            for (e, q) in qt.iter().enumerate() {
                let ke = _mm512_set1_ps(kr.0[off + e]);
                a[0] = _mm512_fmadd_ps(q[0], ke, a[0]);
                a[1] = _mm512_fmadd_ps(q[1], ke, a[1]);
            }
            st(pt, 0, a[0]);
            st(pt, 1, a[1]);
            max = [_mm512_max_ps(max[0], a[0]), _mm512_max_ps(max[1], a[1])];
        }
        let mut total = [z; 2];
        for pt in s.pt.iter_mut() {
            for (c, (m, t)) in max.iter().zip(total.iter_mut()).enumerate() {
                let p = exp(_mm512_sub_ps(ld(pt, c), *m));
                st(pt, c, p);
                *t = _mm512_add_ps(*t, p);
            }
        }
        let mut acc = [[z; 2]; HD];
        for (pt, vr) in s.pt.iter().zip(&s.v) {
            let p = [ld(pt, 0), ld(pt, 1)];
            for (e, a) in acc.iter_mut().enumerate() {
                let ve = _mm512_set1_ps(vr.0[off + e]);
                a[0] = _mm512_fmadd_ps(p[0], ve, a[0]);
                a[1] = _mm512_fmadd_ps(p[1], ve, a[1]);
            }
        }
        let one = _mm512_set1_ps(1.0);
        let inv = [_mm512_div_ps(one, total[0]), _mm512_div_ps(one, total[1])];
        for (e, a) in acc.iter().enumerate() {
            st(&mut s.ctxt[off + e], 0, _mm512_mul_ps(a[0], inv[0]));
            st(&mut s.ctxt[off + e], 1, _mm512_mul_ps(a[1], inv[1]));
        }
    }
}

/// The whole pass; see [`FixedNet::forward`].
#[target_feature(enable = "avx512f,avx2,fma")]
pub(super) fn forward(net: &mut FixedNet, x: &[f32], y: &mut [f32]) {
    let (net, s) = (&*net.w, &mut *net.act);
    let b = ld(&net.inp_b, 0);
    for (h, xt) in s.h.iter_mut().zip(x.chunks_exact(net.channels)) {
        let mut a = b;
        for (&xi, w) in xt.iter().zip(&net.inp_w) {
            a = _mm512_fmadd_ps(_mm512_set1_ps(xi), ld(w, 0), a);
        }
        st(h, 0, a);
    }
    for b in &net.blocks {
        layer_norm(&b.ln1, &s.h, &mut s.a);
        dense16(&s.a, &b.wq, &b.bq, &mut s.q);
        dense16(&s.a, &b.wk, &b.bk, &mut s.k);
        dense16(&s.a, &b.wv, &b.bv, &mut s.v);
        attention(s);
        dense16_t(&s.ctxt, &b.wo, &b.bo, &mut s.a);
        add(&mut s.h, &s.a);
        // the convolutions read zero-padded buffers: rows 0 and R + 1 stay zero
        layer_norm(&b.ln2, &s.h, &mut s.ap[1..=R]);
        conv16::<true>(&s.ap, &b.conv1, &b.b1, &mut s.cp[1..=R]);
        conv16::<false>(&s.cp, &b.conv2, &b.b2, &mut s.a);
        add(&mut s.h, &s.a);
    }
    layer_norm(&net.lnf, &s.h, &mut s.a);
    // fc1 over the flattened [r][d]: four partial sums (steps mod 4), eight
    // accumulators in flight
    let z = _mm512_setzero_ps();
    let mut acc = [[z; 2]; 4];
    acc[0] = [ld(&net.fc1_b, 0), ld(&net.fc1_b, 1)];
    for (t, (xr, wr)) in s.a.iter().zip(net.fc1.chunks_exact(D)).enumerate() {
        let a = &mut acc[t % 4];
        for (e, we) in wr.iter().enumerate() {
            let xe = _mm512_set1_ps(xr.0[e]);
            a[0] = _mm512_fmadd_ps(xe, ld(we, 0), a[0]);
            a[1] = _mm512_fmadd_ps(xe, ld(we, 1), a[1]);
        }
    }
    let mut hid = Al::<HID>::ZERO;
    let [a0, a1, a2, a3] = acc;
    for (o, (((p0, p1), p2), p3)) in a0.iter().zip(&a1).zip(&a2).zip(&a3).enumerate() {
        let sum = _mm512_add_ps(_mm512_add_ps(*p0, *p1), _mm512_add_ps(*p2, *p3));
        st(&mut hid, o, _mm512_max_ps(sum, z));
    }
    // fc2: the outputs four registers at a time (the zero padding past
    // m × C keeps the last group whole), two partial sums each (even and
    // odd hidden units)
    let fb = &net.fc2_b;
    let mut res = Al::<MP>::ZERO;
    for g in (0..net.outputs.div_ceil(16)).step_by(4) {
        let mut out = [[ld(fb, g), ld(fb, g + 1), ld(fb, g + 2), ld(fb, g + 3)], [z; 4]];
        for (n, (hi, w)) in hid.0.iter().zip(&net.fc2).enumerate() {
            let hi = _mm512_set1_ps(*hi);
            for (o, v) in out[n % 2].iter_mut().enumerate() {
                *v = _mm512_fmadd_ps(hi, ld(w, g + o), *v);
            }
        }
        for o in 0..4 {
            st(&mut res, g + o, _mm512_add_ps(out[0][o], out[1][o]));
        }
    }
    y.copy_from_slice(&res.0[..net.outputs]);
}
