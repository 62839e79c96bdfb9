//! The run's random generator: every random draw of fuzzynav comes from one of these.
//!
//! PCG-64 (`rand_pcg::Pcg64`, the XSL-RR 128/64 generator) seeded from a `(seed, stream)`
//! pair through SplitMix64, so that each environment, worker or sensor gets an independent,
//! reproducible stream: the same `(seed, stream)` gives the same bits on every machine and
//! whatever the number of worker processes. Gaussian draws use `rand_distr`'s ziggurat.

use rand_core::Rng as _;
use rand_distr::{Distribution, StandardNormal};
use rand_pcg::Pcg64;

/// A seeded random generator.
#[derive(Clone, Debug)]
pub struct Rng {
    pcg: Pcg64,
}

fn splitmix64(x: &mut u64) -> u64 {
    *x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *x;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl Rng {
    /// The generator for `seed` and stream 0.
    pub fn new(seed: u64) -> Self {
        Self::with_stream(seed, 0)
    }

    /// The generator for `(seed, stream)`; distinct streams are statistically independent.
    ///
    /// # Examples
    /// ```
    /// use fuzzynav_core::rng::Rng;
    /// let (mut a, mut b) = (Rng::with_stream(7, 1), Rng::with_stream(7, 1));
    /// assert_eq!(a.next_u64(), b.next_u64());
    /// assert_ne!(Rng::with_stream(7, 2).next_u64(), Rng::with_stream(7, 1).next_u64());
    /// ```
    pub fn with_stream(seed: u64, stream: u64) -> Self {
        let mut sm = seed ^ stream.wrapping_mul(0xD1B5_4A32_D192_ED03);
        let mut word = || splitmix64(&mut sm) as u128;
        let state = (word() << 64) | word();
        let increment = (word() << 64) | word();
        Rng { pcg: Pcg64::new(state, increment) }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.pcg.next_u64()
    }

    /// A uniform draw in `[0, 1)` with 53 random bits.
    pub fn uniform01(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// A uniform draw in `[low, high)` (`low` when they are equal). Exact at the ends: the
    /// blend never overflows, even for `[-f64::MAX, f64::MAX]`, and never rounds up to `high`.
    pub fn uniform(&mut self, low: f64, high: f64) -> f64 {
        let u = self.uniform01();
        let v = low * (1.0 - u) + high * u;
        if v >= high {
            high.next_down().max(low)
        } else {
            v.max(low)
        }
    }

    /// A standard normal draw, N(0, 1).
    pub fn standard_normal(&mut self) -> f64 {
        StandardNormal.sample(&mut self.pcg)
    }

    /// A draw from N(`mean`, `std`²).
    pub fn normal(&mut self, mean: f64, std: f64) -> f64 {
        mean + std * self.standard_normal()
    }

    /// A uniform integer in `[low, high)` (Lemire's unbiased method); `low` when empty.
    pub fn integer(&mut self, low: i64, high: i64) -> i64 {
        if high <= low {
            return low;
        }
        let span = high.wrapping_sub(low) as u64;
        let threshold = span.wrapping_neg() % span;
        loop {
            let m = (self.next_u64() as u128) * (span as u128);
            if (m as u64) >= threshold {
                return low.wrapping_add((m >> 64) as i64);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_seed_same_bits_and_streams_differ() {
        let mut a = Rng::new(42);
        let mut b = Rng::new(42);
        let xs: Vec<u64> = (0..100).map(|_| a.next_u64()).collect();
        let ys: Vec<u64> = (0..100).map(|_| b.next_u64()).collect();
        assert_eq!(xs, ys);
        let mut c = Rng::with_stream(42, 1);
        assert_ne!(xs[0], c.next_u64());
    }

    #[test]
    fn draws_have_the_right_moments() {
        let mut r = Rng::new(1);
        let n = 200_000;
        let (mut s, mut s2, mut u) = (0.0, 0.0, 0.0);
        for _ in 0..n {
            let x = r.normal(1.0, 2.0);
            s += x;
            s2 += x * x;
            u += r.uniform(-1.0, 3.0);
        }
        let mean = s / n as f64;
        let var = s2 / n as f64 - mean * mean;
        assert!((mean - 1.0).abs() < 0.03, "{mean}");
        assert!((var - 4.0).abs() < 0.08, "{var}");
        assert!((u / n as f64 - 1.0).abs() < 0.02);
        let mut counts = [0usize; 3];
        for _ in 0..30_000 {
            let k = r.integer(-1, 2);
            counts[(k + 1) as usize] += 1;
        }
        assert!(counts.iter().all(|&c| (c as f64 - 10_000.0).abs() < 500.0), "{counts:?}");
    }
}
