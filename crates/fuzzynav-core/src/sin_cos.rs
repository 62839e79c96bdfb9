//! Sines and cosines of many angles at once, bit for bit those of the `libm` crate's `sincos`
//! (the pure-Rust port of musl's, itself FreeBSD's fdlibm).
//!
//! Why: [`crate::ray_grid::RayGrid::cast_rays`] turns every ray's angle into a direction, and
//! glibc's `sincos` cost it about 120 instructions and one branch misprediction a ray, out of
//! 530 to 870 (its branches follow the angle's range and quadrant). fdlibm's algorithm for
//! moderate angles is a fixed sequence of floating-point operations once its branches are
//! written as selects, so a loop over a batch of angles vectorizes (two lanes with SSE2, the
//! x86-64 baseline) and has no data-dependent branch. Why `libm`'s bits rather than glibc's:
//! glibc picks its implementation at run time by CPU (an FMA variant where the CPU has FMA),
//! while fdlibm's sequence of IEEE-754 operations in round-to-nearest gives the same bits on
//! every platform, and `libm::sincos` is a reference that the tests can compare against
//! for every input.
//!
//! How: for `|x| < 2^20·π/2` fdlibm reduces `x` to `y0 + y1 ∈ [-π/4, π/4]` by `n` quarter
//! turns (`__rem_pio2`), evaluates its sine and cosine polynomials (`__kernel_sin`,
//! `__kernel_cos`) on `y0 + y1` and swaps and negates them by `n mod 4`. Here every angle
//! takes `n = rint(x·2/π)` (the `1.5/ε` trick) and one reduction round, both kernels' variants
//! (with and without reduction) and the quadrant's swaps and signs as selects and bit masks.
//! Where fdlibm does something else, the element is redone by `libm::sincos` itself: where its
//! `n` from the high word (below `9π/4`) may differ from `rint`, within `2^-16` of an odd
//! multiple of π/4; where it takes a second or third reduction round (cancellation), within
//! about `2^-16·|x|` of a multiple of π/2; `|x| ≥ 2^20·π/2`, NaN and ±∞. That is none of the
//! angles in `[-π, π]` but those near ±π/4, ±π/2, ±3π/4 and ±π, about 0.1 % of angles near
//! 100 rad, 1 % near 1000, and every angle from `2^16` rad on. The fallback is a branch once
//! per chunk of [`CHUNK`] angles, taken only for a chunk that needs it.
//!
//! Exactness relies on the operations being done as written, each rounded to `f64` in
//! round-to-nearest: Rust neither reassociates nor fuses them into FMAs. The exception would
//! be 32-bit x86 without SSE2, whose x87 excess precision `libm` works around and this does
//! not; no target of this project is one.

/// Angles handled together: one check for the rare fallback a chunk.
pub const CHUNK: usize = 32;

// fdlibm's `__rem_pio2` constants, as in `libm`'s `rem_pio2.rs` (the bits its comments give).
/// `1.5 / f64::EPSILON`: adding it rounds to an integer, kept in the low mantissa bits.
const TO_INT: f64 = 1.5 / f64::EPSILON;
/// 53 bits of 2/π.
const INV_PIO2: f64 = f64::from_bits(0x3fe4_5f30_6dc9_c883);
/// The first 33 bits of π/2.
const PIO2_1: f64 = f64::from_bits(0x3ff9_21fb_5440_0000);
/// π/2 − `PIO2_1`.
const PIO2_1T: f64 = f64::from_bits(0x3dd0_b461_1a62_6331);

// `__kernel_sin`'s and `__kernel_cos`'s coefficients, as in `libm`'s `k_sin.rs`, `k_cos.rs`
// (the bits their comments give).
const S1: f64 = f64::from_bits(0xbfc5_5555_5555_5549);
const S2: f64 = f64::from_bits(0x3f81_1111_1110_f8a6);
const S3: f64 = f64::from_bits(0xbf2a_01a0_19c1_61d5);
const S4: f64 = f64::from_bits(0x3ec7_1de3_57b1_fe7d);
const S5: f64 = f64::from_bits(0xbe5a_e5e6_8a2b_9ceb);
const S6: f64 = f64::from_bits(0x3de5_d93a_5acf_d57c);
const C1: f64 = f64::from_bits(0x3fa5_5555_5555_554c);
const C2: f64 = f64::from_bits(0xbf56_c16c_16c1_5177);
const C3: f64 = f64::from_bits(0x3efa_01a0_19cb_1590);
const C4: f64 = f64::from_bits(0xbe92_7e4f_809c_52ad);
const C5: f64 = f64::from_bits(0x3e21_ee9e_bdb4_b1c4);
const C6: f64 = f64::from_bits(0xbda8_fae9_be88_38d4);

/// The smallest `|x|` whose high word (sign cleared) is `hi`: `ix < hi` ⇔ `|x| < below(hi)`,
/// and `ix ≤ hi` ⇔ `|x| < below(hi + 1)`, for any `x` but NaN.
const fn below(hi: u64) -> f64 {
    f64::from_bits(hi << 32)
}

/// Below it `sincos` returns `(x, 1)` (`|x| < 2^-27·√2`).
const TINY: f64 = below(0x3e46_a09e);
/// Below it `sincos` skips the reduction (`|x| ≲ π/4`).
const NO_REDUCTION: f64 = below(0x3fe9_21fc);
/// Up to it (excluded) `__rem_pio2` reduces by at most three rounds (`|x| ≲ 2^20·π/2`).
const MEDIUM_END: f64 = below(0x4139_21fb);
/// `__rem_pio2`'s medium path takes a second round when `y0`'s exponent is more than 16 below
/// `x`'s; `|y0| < |x|·2^-16` holds then (and a little more often).
const SECOND_ROUND: f64 = 1.0 / 65536.0;
/// A reduced `|y0|` above it is within `2^-16` of π/4: where `rint(x·2/π)` may differ from
/// the `n` that `sincos` and `__rem_pio2` take from the high word below `9π/4` (their bounds
/// at π/4, 3π/4, 5π/4, 7π/4 and 9π/4 are high words, up to `2^-17` above the true values).
const QUADRANT_EDGE: f64 = std::f64::consts::FRAC_PI_4 - SECOND_ROUND;

/// `libm::sincos(x)`, or a NaN sine where this does not reproduce it, for [`sin_cos_into`]
/// to redo by `libm::sincos`.
///
/// Below `9π/4` fdlibm reduces by `n` from comparisons of the high word and one round of
/// `x − n·π/2` (`PIO2_1`, then `PIO2_1T`), above by `n = rint(x·2/π)` and the same round,
/// followed by a second (and third) one where the first cancels. The first round is the
/// same operations in both, and both `n` agree but within `2^-16` of an odd multiple of π/4,
/// so this computes `n = rint(x·2/π)` and one round for every `x` and flags what would have
/// been done otherwise: `|y0|` near π/4, or small enough for a second round (this includes
/// the high words next to π/2, π, 3π/2 and 2π where fdlibm takes the medium path below
/// `9π/4`), and what lies beyond the medium path. Flagging more than needed only costs time.
///
/// Written without branches (both kernels' variants computed and selected) so that a loop
/// over it vectorizes.
#[inline(always)]
fn sin_cos_or_nan(x: f64) -> (f64, f64) {
    let ax = x.abs();
    // n = rint(x·2/π), whose low bits are those of `tmp`'s mantissa (2^52 ≤ tmp < 2^53).
    let tmp = x * INV_PIO2 + TO_INT;
    let f_n = tmp - TO_INT;
    // The first round. With n = 0 (|x| < π/4) it gives y0 = x and y1 = +0, what `sincos`
    // passes to the kernels without reduction.
    let r = x - f_n * PIO2_1;
    let w = f_n * PIO2_1T;
    let y0 = r - w;
    let y1 = (r - y0) - w;
    let ay0 = y0.abs();
    // False for NaN and ±∞ too.
    let reproduced = (ax < MEDIUM_END) & (ay0 >= ax * SECOND_ROUND) & (ay0 <= QUADRANT_EDGE);

    // __kernel_sin(y0, y1, iy) and __kernel_cos(y0, y1): iy = 0 (y1 taken as 0) without
    // reduction, 1 after.
    let z = y0 * y0;
    let w = z * z;
    let r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
    let v = z * y0;
    let s = if ax < NO_REDUCTION { y0 + v * (S1 + z * r) } else { y0 - ((z * (0.5 * y1 - v * r) - y1) - v * S1) };
    let r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    let c = w + (((1.0 - w) - hz) + (z * r - y0 * y1));

    // Quadrant n mod 4: odd quadrants swap sine and cosine; quadrants 2 and 3 negate the
    // sine, 1 and 2 the cosine.
    let q = tmp.to_bits();
    let swap = (q & 1).wrapping_neg();
    let (s_bits, c_bits) = (s.to_bits(), c.to_bits());
    let sin = f64::from_bits(((s_bits & !swap) | (c_bits & swap)) ^ ((q & 2) << 62));
    let cos = f64::from_bits(((c_bits & !swap) | (s_bits & swap)) ^ (((q + 1) & 2) << 62));

    let (sin, cos) = if ax < TINY { (x, 1.0) } else { (sin, cos) };
    (if reproduced { sin } else { f64::NAN }, cos)
}

/// `(sin[i], cos[i]) = libm::sincos(angles_rad[i])`, bit for bit, for every `i` below the
/// shortest of the three lengths.
///
/// Chunks of [`CHUNK`] angles go through a branch-free, vectorized evaluation; a chunk with
/// an angle it does not reproduce (see the module's doc: next to a multiple of π/4, large,
/// NaN or infinite) then has those angles redone by `libm::sincos`.
pub fn sin_cos_into(angles_rad: &[f64], sin: &mut [f64], cos: &mut [f64]) {
    for ((angles, sin), cos) in angles_rad.chunks(CHUNK).zip(sin.chunks_mut(CHUNK)).zip(cos.chunks_mut(CHUNK)) {
        let mut redo = false;
        for ((&x, s), c) in angles.iter().zip(sin.iter_mut()).zip(cos.iter_mut()) {
            (*s, *c) = sin_cos_or_nan(x);
            redo |= s.is_nan();
        }
        if redo {
            for ((&x, s), c) in angles.iter().zip(sin.iter_mut()).zip(cos.iter_mut()) {
                if s.is_nan() {
                    (*s, *c) = libm::sincos(x);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;
    use std::f64::consts::{FRAC_PI_2, PI};

    /// Asserts `sin_cos_into` equals `libm::sincos` bit for bit on `angles`, in chunks whose
    /// lengths are not all multiples of `CHUNK`.
    fn assert_libm(angles: &[f64]) {
        let mut sin = vec![0.0; angles.len()];
        let mut cos = vec![0.0; angles.len()];
        sin_cos_into(angles, &mut sin, &mut cos);
        for ((&x, &s), &c) in angles.iter().zip(&sin).zip(&cos) {
            let (es, ec) = libm::sincos(x);
            assert!(
                s.to_bits() == es.to_bits() && c.to_bits() == ec.to_bits(),
                "x {x:e} ({:016x}): got ({s:e}, {c:e}), libm ({es:e}, {ec:e})",
                x.to_bits()
            );
        }
        // Also an odd-length call, so chunks are split differently.
        if angles.len() > 7 {
            let n = angles.len() - 7;
            let (mut s2, mut c2) = (vec![0.0; n], vec![0.0; n]);
            sin_cos_into(&angles[7..], &mut s2, &mut c2);
            assert_eq!(
                s2.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                sin[7..].iter().map(|v| v.to_bits()).collect::<Vec<_>>()
            );
            assert_eq!(
                c2.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                cos[7..].iter().map(|v| v.to_bits()).collect::<Vec<_>>()
            );
        }
    }

    /// `x` and its `k` neighbours on each side, by steps of one ulp.
    fn neighbours(x: f64, k: u32) -> Vec<f64> {
        let (mut up, mut down) = (x, x);
        let mut out = vec![x];
        for _ in 0..k {
            up = up.next_up();
            down = down.next_down();
            out.extend([up, down]);
        }
        out
    }

    #[test]
    fn dense_sweep_matches_libm() {
        let n = 2_000_001;
        let angles: Vec<f64> = (0..n).map(|i| -4.0 * PI + 8.0 * PI * i as f64 / (n - 1) as f64).collect();
        assert_libm(&angles);
    }

    #[test]
    fn random_angles_match_libm() {
        let mut rng = Rng::new(21);
        for bound in [1.0, PI, 10.0, 100.0, 1e4, 1e6, 1e9, 1e300, (1 << 20) as f64 * FRAC_PI_2] {
            let angles: Vec<f64> = (0..200_000).map(|_| rng.uniform(-bound, bound)).collect();
            assert_libm(&angles);
        }
        // Random bit patterns: every exponent, subnormals, NaNs and infinities included.
        let angles: Vec<f64> = (0..200_000).map(|_| f64::from_bits(rng.next_u64())).collect();
        assert_libm(&angles);
        // Log-uniform magnitudes from 1e-320 to 1e7, either sign.
        let angles: Vec<f64> = (0..200_000)
            .map(|_| {
                let v = 10f64.powf(rng.uniform(-320.0, 7.0));
                if rng.uniform01() < 0.5 {
                    -v
                } else {
                    v
                }
            })
            .collect();
        assert_libm(&angles);
    }

    #[test]
    fn bounds_multiples_and_special_values_match_libm() {
        let mut angles = Vec::new();
        // Multiples of π/2 (and π/4, for the fast path's bounds) and their neighbours, where
        // the reduction cancels, up past 2^20·π/2.
        for k in (0..64).chain((1..40).map(|e| 1_i64 << e)).chain((1..40).map(|e| (1_i64 << e) + 1)) {
            for base in [FRAC_PI_2, PI / 4.0] {
                let x = k as f64 * base;
                for v in neighbours(x, 40) {
                    angles.extend([v, -v]);
                }
            }
        }
        // Where fdlibm's paths change, and this module's thresholds, each side.
        // Those of `sincos` and `__rem_pio2`'s fast paths up to 9π/4 and their exceptions
        // near π/2, π, 3π/2 and 2π; the flags' thresholds.
        let high_words = [
            0x3e46_a09e,
            0x3fe9_21fb,
            0x4002_d97c,
            0x400f_6a7a,
            0x4015_fdbc,
            0x401c_463b,
            0x3ff9_21fb,
            0x4009_21fb,
            0x4012_d97c,
            0x4019_21fb,
            0x4139_21fb,
        ];
        let bounds = high_words
            .iter()
            .flat_map(|&hi| [below(hi), below(hi + 1)])
            .chain([(1 << 20) as f64 * FRAC_PI_2, QUADRANT_EDGE, SECOND_ROUND])
            .chain([3.0, 5.0, 7.0, 9.0].map(|k| k * PI / 4.0));
        for b in bounds {
            for v in neighbours(b, 40) {
                angles.extend([v, -v]);
            }
        }
        // Tiny values, subnormals, zeros, huge values, NaNs and infinities.
        let specials = [
            0.0,
            f64::MIN_POSITIVE,
            f64::MIN_POSITIVE / 3.0,
            5e-324,
            1e-310,
            1e-300,
            1e-20,
            1e-9,
            f64::EPSILON,
            f64::MAX,
            1e22,
            f64::INFINITY,
            f64::NAN,
            f64::from_bits(0x7ff0_0000_0000_0001),
            f64::from_bits(0x7ff8_dead_beef_0001),
        ];
        for v in specials {
            angles.extend([v, -v]);
        }
        assert_libm(&angles);
    }

    #[test]
    fn the_fallback_is_rare_for_moderate_angles() {
        // Else the comparisons with libm would pass by calling it.
        let mut rng = Rng::new(22);
        for (bound, most) in [(PI, 20), (4.0 * PI, 40), (100.0, 250), (1e4, 15_000)] {
            let redone = (0..100_000).filter(|_| sin_cos_or_nan(rng.uniform(-bound, bound)).0.is_nan()).count();
            assert!(redone <= most, "{redone} of 100000 angles up to {bound} redone");
        }
        // The neighbourhoods of π/2 and π where fdlibm itself takes the medium path.
        assert!(!sin_cos_or_nan(FRAC_PI_2 + 1e-3).0.is_nan());
        assert!(sin_cos_or_nan(FRAC_PI_2).0.is_nan());
        assert!(sin_cos_or_nan(1e6).0.is_nan());
    }

    #[test]
    fn within_one_ulp_of_std() {
        let ulps = |a: f64, b: f64| (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs();
        let n = 100_001;
        let angles: Vec<f64> = (0..n).map(|i| -PI + 2.0 * PI * i as f64 / (n - 1) as f64).collect();
        let (mut sin, mut cos) = (vec![0.0; n], vec![0.0; n]);
        sin_cos_into(&angles, &mut sin, &mut cos);
        for ((&x, &s), &c) in angles.iter().zip(&sin).zip(&cos) {
            let (es, ec) = x.sin_cos();
            // Equal signs (or a zero), then at most one ulp apart.
            assert!(s == es || (s.signum() == es.signum() && ulps(s, es) <= 1), "sin {x}: {s:e} vs {es:e}");
            assert!(c == ec || (c.signum() == ec.signum() && ulps(c, ec) <= 1), "cos {x}: {c:e} vs {ec:e}");
        }
    }
}
