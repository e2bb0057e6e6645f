//! Unit phasors of angles given in turns (revolutions), the hot path of every order estimator: e^{i2πt}
//! with a reduction to the octant [−π/4, π/4] and Taylor polynomials (|error| ≈ 1e-15 near |t| ≤ 1, growing
//! with |t| like any reduction of 2πt), several times cheaper than the general-purpose `sin_cos`.

use rustfft::num_complex::Complex64;
use std::f64::consts::PI;

/// Fractional part, v − ⌊v⌋ ∈ [0, 1): the phase of a large angle in turns.
#[inline]
pub fn frac(v: f64) -> f64 {
    v - v.floor()
}

/// e^{i2πt} for any finite t (in turns).
#[inline]
pub fn turns(t: f64) -> Complex64 {
    let q = (4.0 * t).round();
    let x = 2.0 * PI * (t - 0.25 * q);
    let x2 = x * x;
    // sin x and cos x on |x| ≤ π/4 (Taylor to x¹⁵ and x¹⁶: the remainders are below 1e-16).
    let s = x
        * (1.0
            + x2 * (-1.0 / 6.0
                + x2 * (1.0 / 120.0
                    + x2 * (-1.0 / 5040.0
                        + x2 * (1.0 / 362880.0
                            + x2 * (-1.0 / 39916800.0 + x2 * (1.0 / 6227020800.0 + x2 * (-1.0 / 1307674368000.0))))))));
    let c = 1.0
        + x2 * (-0.5
            + x2 * (1.0 / 24.0
                + x2 * (-1.0 / 720.0
                    + x2 * (1.0 / 40320.0
                        + x2 * (-1.0 / 3628800.0
                            + x2 * (1.0 / 479001600.0
                                + x2 * (-1.0 / 87178291200.0 + x2 * (1.0 / 20922789888000.0))))))));
    match (q as i64).rem_euclid(4) {
        0 => Complex64::new(c, s),
        1 => Complex64::new(-s, c),
        2 => Complex64::new(-c, -s),
        _ => Complex64::new(s, -c),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_the_library_sin_cos() {
        let mut worst = 0.0f64;
        // On |t| ≤ 1/2, where the reference's own 2πt is exact to an ulp.
        for i in 0..200_001 {
            let t = -0.5 + i as f64 / 200_000.0 + 1e-9 * (i % 7) as f64;
            let z = turns(t);
            let (s, c) = (2.0 * PI * t).sin_cos();
            worst = worst.max((z.re - c).abs()).max((z.im - s).abs());
        }
        assert!(worst < 1e-15, "{worst}");
        assert_eq!(turns(0.25), Complex64::new(0.0, 1.0));
        assert!((frac(-0.25) - 0.75).abs() < 1e-16);
    }
}
