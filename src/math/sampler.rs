//! Deterministic quasi-random samples: Owen-scrambled Sobol points, padded per dimension pair.
//!
//! Each 2D request of a pixel sample uses the first two Sobol dimensions (a (0,2)-sequence), with the
//! sample index shuffled and the coordinates Owen-scrambled by hashes of (seed, pixel, dimension),
//! after Burley, "Practical Hash-based Owen Scrambling" (JCGT 2020). A pixel's samples depend only on
//! (seed, pixel, sample index), so renders are identical for any thread count or pass split, and any
//! power-of-two prefix of a pixel's samples is stratified (16 spp = a 4 × 4 grid, jittered).

use super::Vec2;

/// A 64-bit mixing hash (SplitMix64 finalizer).
#[inline]
pub fn mix64(mut x: u64) -> u64 {
    x ^= x >> 30;
    x = x.wrapping_mul(0xbf58_476d_1ce4_e5b9);
    x ^= x >> 27;
    x = x.wrapping_mul(0x94d0_49bb_1331_11eb);
    x ^ (x >> 31)
}

#[inline]
fn laine_karras(mut x: u32, seed: u32) -> u32 {
    x = x.wrapping_add(seed);
    x ^= x.wrapping_mul(0x6c50_b47c);
    x ^= x.wrapping_mul(0xb82f_1e52);
    x ^= x.wrapping_mul(0xc7af_e638);
    x ^= x.wrapping_mul(0x8d22_f6e6);
    x
}

/// Owen scrambling of a 32-bit fixed-point number in [0, 1) (a nested uniform scramble).
#[inline]
pub fn owen_scramble(x: u32, seed: u32) -> u32 {
    laine_karras(x.reverse_bits(), seed).reverse_bits()
}

/// Generator matrix columns of the second Sobol dimension (primitive polynomial x + 1).
const SOBOL1: [u32; 32] = {
    let mut v = [0u32; 32];
    v[0] = 1 << 31;
    let mut i = 1;
    while i < 32 {
        v[i] = v[i - 1] ^ (v[i - 1] >> 1);
        i += 1;
    }
    v
};

#[inline]
fn sobol1(mut index: u32) -> u32 {
    let mut x = 0;
    let mut i = 0;
    while index != 0 {
        if index & 1 != 0 {
            x ^= SOBOL1[i];
        }
        index >>= 1;
        i += 1;
    }
    x
}

#[inline]
fn to_unit(x: u32) -> f32 {
    // 24 bits, so the result is strictly below 1.
    (x >> 8) as f32 * (1.0 / 16_777_216.0)
}

/// The sample stream of one pixel sample: successive calls give successive dimensions.
#[derive(Clone, Debug)]
pub struct Sampler {
    key: u64,
    index: u32,
    dim: u32,
}

impl Sampler {
    /// The stream for sample `index` of pixel (`x`, `y`) under `seed`.
    pub fn new(seed: u64, x: u32, y: u32, index: u32) -> Sampler {
        let key = mix64(seed ^ mix64(((y as u64) << 32) | x as u64));
        Sampler { key, index, dim: 0 }
    }

    /// The next 2D point in [0, 1)².
    #[inline]
    pub fn next_2d(&mut self) -> Vec2 {
        let h = mix64(self.key ^ (self.dim as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15));
        self.dim += 1;
        let i = owen_scramble(self.index, h as u32);
        let x = owen_scramble(i.reverse_bits(), (h >> 32) as u32);
        let y = owen_scramble(sobol1(i), (h >> 16) as u32 ^ 0x5bd1_e995);
        Vec2::new(to_unit(x), to_unit(y))
    }

    /// The next 1D value in [0, 1) (uses up one 2D dimension pair).
    #[inline]
    pub fn next_1d(&mut self) -> f32 {
        self.next_2d().x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sixteen_samples_stratify_a_4x4_grid_in_every_dimension() {
        for dim in 0..6 {
            let mut cells = [0u32; 16];
            let mut fine_x = [0u32; 16];
            for s in 0..16 {
                let mut smp = Sampler::new(7, 3, 9, s);
                let mut p = Vec2::ZERO;
                for _ in 0..=dim {
                    p = smp.next_2d();
                }
                assert!(p.x >= 0.0 && p.x < 1.0 && p.y >= 0.0 && p.y < 1.0);
                cells[(p.x * 4.0) as usize * 4 + (p.y * 4.0) as usize] += 1;
                fine_x[(p.x * 16.0) as usize] += 1;
            }
            assert!(cells.iter().all(|&c| c == 1), "dim {dim}: {cells:?}");
            assert!(fine_x.iter().all(|&c| c == 1), "dim {dim}: {fine_x:?}");
        }
    }

    #[test]
    fn streams_differ_between_pixels_and_seeds() {
        let a = Sampler::new(1, 0, 0, 0).next_2d();
        assert_ne!(a, Sampler::new(1, 1, 0, 0).next_2d());
        assert_ne!(a, Sampler::new(2, 0, 0, 0).next_2d());
        assert_eq!(a, Sampler::new(1, 0, 0, 0).next_2d());
    }

    #[test]
    fn sobol_matrix_is_pascal_mod_2() {
        assert_eq!(SOBOL1[1], 0xC000_0000);
        assert_eq!(SOBOL1[2], 0xA000_0000);
        assert_eq!(SOBOL1[3], 0xF000_0000);
    }
}
