//! Branch-free exp, ln and sigmoid for the vectorised inner loops (the MDP's sweeps, the
//! network's activations): polynomials that LLVM turns into SIMD, where libm's calls would
//! keep each loop scalar.

/// `a * b + c`: one fused instruction where the caller's code is compiled with FMA (`fma` is
/// a constant there, so the branch folds away), a multiply and an add elsewhere (a fused
/// multiply-add without the instruction would be a slow library call).
#[inline(always)]
pub(crate) fn madd(a: f32, b: f32, c: f32, fma: bool) -> f32 {
    if fma {
        a.mul_add(b, c)
    } else {
        a * b + c
    }
}

/// e^x for x <= 0: Cody-Waite reduction to r in [-ln2/2, ln2/2], then a degree-7 Taylor
/// polynomial in Horner form (relative error ~1e-7); tiny for the sentinel.
#[inline(always)]
pub(crate) fn exp_neg(x: f32, fma: bool) -> f32 {
    // Adding 1.5 * 2^23 rounds to an integer held in the low mantissa bits: n as a float and
    // as an integer without a (scalarising) float-to-int conversion.
    const MAGIC: f32 = 12_582_912.0;
    let x = x.max(-87.0);
    let shifted = madd(x, std::f32::consts::LOG2_E, MAGIC, fma);
    let n = shifted - MAGIC;
    let k = shifted.to_bits() as i32 - MAGIC.to_bits() as i32;
    let r = madd(-n, 1.428_606_8e-6, madd(-n, 0.693_145_75, x, fma), fma);
    let p = [1.0 / 720.0, 1.0 / 120.0, 1.0 / 24.0, 1.0 / 6.0, 0.5, 1.0, 1.0].iter().fold(1.0 / 5040.0, |p, &c| madd(p, r, c, fma));
    f32::from_bits((p.to_bits() as i32 + (k << 23)) as u32)
}

/// ln y for y in [1, 8] (the sum of a log-sum-exp after subtracting the max).
#[inline(always)]
pub(crate) fn ln_small(y: f32) -> f32 {
    let bits = y.to_bits() as i32;
    let e = (bits >> 23) - 127;
    let m = f32::from_bits(((bits & 0x007f_ffff) | 0x3f80_0000) as u32);
    // Keep m in [sqrt(1/2), sqrt(2)) so the series converges fast.
    let big = m > std::f32::consts::SQRT_2;
    let (m, e) = (if big { m * 0.5 } else { m }, e + big as i32);
    let s = (m - 1.0) / (m + 1.0);
    let s2 = s * s;
    let series = 2.0 * s * (1.0 + s2 * (1.0 / 3.0 + s2 * (1.0 / 5.0 + s2 * (1.0 / 7.0 + s2 * (1.0 / 9.0)))));
    e as f32 * std::f32::consts::LN_2 + series
}

/// The logistic function 1 / (1 + e^-x), from e^-|x| so it never overflows; NaN stays NaN
/// (a poisoned weight must reach the published map as what it is, never as a cost near 0).
#[inline(always)]
pub(crate) fn sigmoid(x: f32, fma: bool) -> f32 {
    let e = exp_neg(-x.abs(), fma);
    let s = 1.0 / (1.0 + e);
    if x >= 0.0 {
        s
    } else if x < 0.0 {
        e * s
    } else {
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_exp_and_ln_are_accurate() {
        for k in 0..2000 {
            let x = -(k as f32) * 0.02;
            for fma in [false, true] {
                let (fast, exact) = (exp_neg(x, fma), x.exp());
                assert!((fast - exact).abs() <= 2.5e-7 * exact + 1e-38, "exp({x}): {fast} vs {exact}");
            }
        }
        for k in 0..700 {
            let y = 1.0 + k as f32 * 0.01;
            assert!((ln_small(y) - y.ln()).abs() < 3e-7, "ln({y})");
        }
    }

    #[test]
    fn sigmoid_matches_its_definition() {
        for k in -4000..4000 {
            let x = k as f32 * 0.01;
            let exact = 1.0 / (1.0 + (-(x as f64)).exp());
            assert!((sigmoid(x, false) as f64 - exact).abs() < 1e-7, "sigmoid({x})");
            assert!((sigmoid(x, true) as f64 - exact).abs() < 1e-7, "sigmoid({x})");
        }
        // Far out it saturates, without overflow: exp's argument is clamped at -87.
        assert!((0.0..1e-37).contains(&sigmoid(-200.0, false)), "{}", sigmoid(-200.0, false));
        assert_eq!(sigmoid(200.0, false), 1.0);
        assert!(sigmoid(f32::NAN, false).is_nan() && sigmoid(f32::NAN, true).is_nan(), "NaN in, NaN out");
    }
}
