//! Helpers for the random surfaces: a small deterministic PRNG (splitmix64 + Box–Muller), a 2D
//! inverse FFT (rows then columns, with rustfft), and synthesis of a real periodic field from
//! Fourier coefficients given per lattice frequency.
//!
//! Coefficients are keyed by the frequency (m, n) (cycles per patch), not by grid bin, and every
//! frequency outside the grid's band is folded onto the bin it aliases to. The result is therefore
//! the exact point sample, at the grid points, of one continuous band-limited surface: sampling
//! the same surface at resolutions n and 2n gives the same heights at the common points.

use num_complex::Complex64;
use rustfft::FftPlanner;

/// One step of splitmix64: advances `state` and returns a well-mixed 64-bit value.
#[inline]
pub fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A tiny deterministic generator (splitmix64) with uniform and Gaussian draws.
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    /// The generator for `seed`, stream `a`, `b` (e.g. a frequency (m, n)), `c` (a realization).
    pub fn keyed(seed: u64, a: i64, b: i64, c: u64) -> Rng {
        let mut s = seed;
        let mut k = splitmix64(&mut s);
        for x in [a as u64, b as u64, c] {
            k ^= x;
            k = splitmix64(&mut k);
        }
        Rng(k)
    }

    /// A uniform number in (0, 1) (never exactly 0 or 1).
    #[inline]
    pub fn uniform(&mut self) -> f64 {
        ((splitmix64(&mut self.0) >> 11) as f64 + 0.5) * (1.0 / (1u64 << 53) as f64)
    }

    /// Two independent standard normal numbers (Box–Muller).
    #[inline]
    pub fn normal_pair(&mut self) -> (f64, f64) {
        let r = (-2.0 * self.uniform().ln()).sqrt();
        let t = std::f64::consts::TAU * self.uniform();
        (r * t.cos(), r * t.sin())
    }
}

/// In-place 2D inverse DFT of an `n` × `n` row-major array, unnormalized (rustfft's inverse):
/// `out[j][i] = Σ X[q][p] exp(+2πi (p i + q j) / n)`. Rows first, then columns.
pub fn inverse_fft2(data: &mut [Complex64], n: usize) {
    assert_eq!(data.len(), n * n);
    let fft = FftPlanner::<f64>::new().plan_fft_inverse(n);
    // Rows: rustfft transforms consecutive chunks of length n.
    fft.process(data);
    // Columns: transpose, transform the rows, transpose back.
    let mut t = vec![Complex64::new(0.0, 0.0); n * n];
    for j in 0..n {
        for i in 0..n {
            t[i * n + j] = data[j * n + i];
        }
    }
    fft.process(&mut t);
    for j in 0..n {
        for i in 0..n {
            data[j * n + i] = t[i * n + j];
        }
    }
}

/// The real field `h(i, j) = Σ_{m² + n² ≤ kmax²} c(m, n) exp(2πi (m i + n j) / n_grid)` at the
/// points of an `n_grid` × `n_grid` grid (row-major, rows along y). `coef` must be Hermitian
/// (c(−m, −n) = conj c(m, n)), so the field is real; it is only called for the half-plane
/// n > 0 or (n = 0, m > 0), and the other half is its conjugate. The DC term is zero.
pub fn synthesize(n_grid: usize, kmax: f64, coef: impl Fn(i64, i64) -> Complex64) -> Vec<f64> {
    let ng = n_grid as i64;
    let mut bins = vec![Complex64::new(0.0, 0.0); n_grid * n_grid];
    let k = kmax.floor() as i64;
    let k2 = kmax * kmax;
    for q in 0..=k {
        for m in -k..=k {
            if (q == 0 && m <= 0) || ((m * m + q * q) as f64) > k2 {
                continue;
            }
            let c = coef(m, q);
            let a = (m.rem_euclid(ng) + q.rem_euclid(ng) * ng) as usize;
            let b = ((-m).rem_euclid(ng) + (-q).rem_euclid(ng) * ng) as usize;
            bins[a] += c;
            bins[b] += c.conj();
        }
    }
    inverse_fft2(&mut bins, n_grid);
    bins.into_iter().map(|c| c.re).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_and_normal_moments() {
        let mut r = Rng::keyed(7, 1, 2, 0);
        let n = 200_000;
        let (mut s, mut s2) = (0.0, 0.0);
        for _ in 0..n / 2 {
            let (a, b) = r.normal_pair();
            s += a + b;
            s2 += a * a + b * b;
        }
        let mean = s / n as f64;
        let var = s2 / n as f64 - mean * mean;
        assert!(mean.abs() < 0.01, "{mean}");
        assert!((var - 1.0).abs() < 0.01, "{var}");
    }

    #[test]
    fn synthesis_matches_a_direct_sum_and_aliases() {
        // One coefficient at (−3, 2) plus one beyond the grid band at (9, 1): on an 8-point grid
        // (9, 1) aliases to (1, 1).
        let c1 = Complex64::new(0.3, -0.2);
        let c2 = Complex64::new(-0.1, 0.4);
        let coef = |m: i64, q: i64| match (m, q) {
            (-3, 2) => c1,
            (9, 1) => c2,
            _ => Complex64::new(0.0, 0.0),
        };
        let n = 8;
        let h = synthesize(n, 10.0, coef);
        for j in 0..n {
            for i in 0..n {
                let ph = |m: f64, q: f64| {
                    Complex64::from_polar(
                        1.0,
                        std::f64::consts::TAU * (m * i as f64 + q * j as f64) / n as f64,
                    )
                };
                let want = 2.0 * (c1 * ph(-3.0, 2.0)).re + 2.0 * (c2 * ph(9.0, 1.0)).re;
                assert!((h[j * n + i] - want).abs() < 1e-12);
            }
        }
    }
}
