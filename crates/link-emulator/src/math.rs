//! Numerical helpers: the normal CDF and quantile, netem's standardised
//! quantile functions, and the Gaussian-copula calibration (private).

/// Standard normal CDF, Φ(z), to full double precision (via `libm::erfc`).
pub(crate) fn normal_cdf(z: f64) -> f64 {
    0.5 * libm::erfc(-z * std::f64::consts::FRAC_1_SQRT_2)
}

/// Standard normal density φ(z).
pub(crate) fn normal_pdf(z: f64) -> f64 {
    (-0.5 * z * z).exp() / (2.0 * std::f64::consts::PI).sqrt()
}

/// Standard normal quantile Φ⁻¹(u) for u in (0, 1), by P. J. Acklam's
/// rational approximation (relative error below 1.2·10⁻⁹; own code).
pub(crate) fn normal_quantile(u: f64) -> f64 {
    const A: [f64; 6] = [
        -3.969_683_028_665_376e1,
        2.209_460_984_245_205e2,
        -2.759_285_104_469_687e2,
        1.383_577_518_672_69e2,
        -3.066_479_806_614_716e1,
        2.506_628_277_459_239,
    ];
    const B: [f64; 5] = [
        -5.447_609_879_822_406e1,
        1.615_858_368_580_409e2,
        -1.556_989_798_598_866e2,
        6.680_131_188_771_972e1,
        -1.328_068_155_288_572e1,
    ];
    const C: [f64; 6] = [
        -7.784_894_002_430_293e-3,
        -3.223_964_580_411_365e-1,
        -2.400_758_277_161_838,
        -2.549_732_539_343_734,
        4.374_664_141_464_968,
        2.938_163_982_698_783,
    ];
    const D: [f64; 4] =
        [7.784_695_709_041_462e-3, 3.224_671_290_700_398e-1, 2.445_134_137_142_996, 3.754_408_661_907_416];
    const P_LOW: f64 = 0.02425;
    if u <= 0.0 {
        return f64::NEG_INFINITY;
    }
    if u >= 1.0 {
        return f64::INFINITY;
    }
    let tail = |q: f64| {
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    };
    if u < P_LOW {
        tail((-2.0 * u.ln()).sqrt())
    } else if u <= 1.0 - P_LOW {
        let q = u - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    } else {
        -tail((-2.0 * (1.0 - u).ln()).sqrt())
    }
}

/// netem's table saturates at ±32767 / 8192 ≈ ±4 jitter units.
pub(crate) const NETEM_CLAMP: f64 = 4.0;

/// netem's standardised Pareto quantile: X = (1−u)^(−1/3) is Pareto with
/// scale 1 and shape 3 (mean 1.5, std √3/2); netem shifts and scales it as
/// (X − 1.5)·4/3 and saturates the table at 4 (iproute2 `netem/pareto.c`).
pub(crate) fn pareto_std_quantile(u: f64) -> f64 {
    pareto_std_from_tail(1.0 - u)
}

/// [`pareto_std_quantile`] at u = 1 − `tail` (exact in the upper tail).
#[inline]
pub(crate) fn pareto_std_from_tail(tail: f64) -> f64 {
    let x = 1.0 / tail.cbrt();
    ((x - 1.5) * (4.0 / 3.0)).min(NETEM_CLAMP)
}

/// netem's "paretonormal" table (iproute2 `netem/paretonormal.c`) at
/// quantile u: (normal + 3·pareto)/4 of the two tables at the same index,
/// i.e. the quantile blend 0.25·Φ⁻¹(u) + 0.75·pareto(u), saturated at ±4.
pub(crate) fn pareto_normal_std_quantile(u: f64) -> f64 {
    (0.25 * normal_quantile(u) + 0.75 * pareto_std_quantile(u)).clamp(-NETEM_CLAMP, NETEM_CLAMP)
}

/// Latent AR(1) coefficient ρ′ such that, with Z₁, Z₂ standard normal of
/// correlation ρ′, corr(g(Z₁), g(Z₂)) equals `target`.
///
/// Uses Mehler's expansion: cov(g(Z₁), g(Z₂)) = Σₖ cₖ² ρ′ᵏ with cₖ the
/// coefficients of g in normalised Hermite polynomials, computed once by
/// quadrature; ρ′ is then found by bisection (the series is increasing in
/// ρ′ on [0, 1]). The terms past `K` are lumped at order K+1, which keeps
/// the map exact at ρ′ = 0 and ρ′ = 1.
pub(crate) fn copula_latent_rho(g: impl Fn(f64) -> f64, target: f64) -> f64 {
    const K: usize = 40;
    const N: usize = 24_001;
    const Z_MAX: f64 = 8.0;
    if target <= 0.0 {
        return 0.0;
    }
    if target >= 1.0 {
        return 1.0;
    }
    let step = 2.0 * Z_MAX / (N - 1) as f64;
    let mut c = [0.0f64; K + 1];
    let (mut m1, mut m2) = (0.0, 0.0);
    let mut h = [0.0f64; K + 1];
    for i in 0..N {
        let z = -Z_MAX + i as f64 * step;
        let w = if i == 0 || i == N - 1 { 0.5 } else { 1.0 } * step * normal_pdf(z);
        let gz = g(z);
        m1 += w * gz;
        m2 += w * gz * gz;
        h[0] = 1.0;
        h[1] = z;
        for k in 1..K {
            h[k + 1] = (z * h[k] - (k as f64).sqrt() * h[k - 1]) / ((k + 1) as f64).sqrt();
        }
        for k in 1..=K {
            c[k] += w * gz * h[k];
        }
    }
    let var = m2 - m1 * m1;
    if var <= 0.0 {
        return 0.0;
    }
    let explained: f64 = c[1..].iter().map(|x| x * x).sum();
    let rest = (var - explained).max(0.0);
    let corr = |r: f64| {
        let mut s = 0.0;
        let mut rk = 1.0;
        for ck in &c[1..] {
            rk *= r;
            s += ck * ck * rk;
        }
        (s + rest * rk * r) / var
    };
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if corr(mid) < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_quantile_inverts_cdf() {
        for i in 1..1000 {
            let u = i as f64 / 1000.0;
            // Relative error in u below 1e-8 (Acklam: 1.15e-9 relative in z).
            let z = normal_quantile(u);
            assert!((normal_cdf(z) - u).abs() < 1e-8 * u.min(1.0 - u), "u={u}");
        }
        assert!((normal_quantile(0.975) - 1.959_963_984_540_054).abs() < 1e-8);
        assert!((normal_quantile(1e-6) + 4.753_424_308_822_899).abs() < 1e-7);
    }

    #[test]
    fn copula_rho_is_identity_for_linear_maps() {
        let r = copula_latent_rho(|z| 3.0 + 2.0 * z, 0.5);
        assert!((r - 0.5).abs() < 1e-6, "{r}");
    }

    #[test]
    fn copula_rho_matches_uniform_closed_form() {
        // For g = Φ, corr = (6/π)·asin(ρ′/2), so ρ′ = 2·sin(π·ρ/6).
        let r = copula_latent_rho(normal_cdf, 0.5);
        let want = 2.0 * (std::f64::consts::PI * 0.5 / 6.0).sin();
        assert!((r - want).abs() < 1e-4, "{r} vs {want}");
    }
}
