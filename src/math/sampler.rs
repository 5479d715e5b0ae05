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

/// The second Sobol dimension, bit-reversed, by bytes of the index: entry `[k][b]` is the XOR
/// of the reversed columns selected by byte `b` in position `k` (four lookups per point).
static SOBOL1_REV_BYTES: [[u32; 256]; 4] = {
    let mut t = [[0u32; 256]; 4];
    let mut k = 0;
    while k < 4 {
        let mut b = 0;
        while b < 256 {
            let mut x = 0u32;
            let mut bit = 0;
            while bit < 8 {
                if b & (1 << bit) != 0 {
                    x ^= SOBOL1[k * 8 + bit].reverse_bits();
                }
                bit += 1;
            }
            t[k][b] = x;
            b += 1;
        }
        k += 1;
    }
    t
};

/// [`SOBOL1_REV_BYTES`] indexed by the bytes of the *reversed* index: entry `[k][b]` is
/// `SOBOL1_REV_BYTES[3 - k][b.reverse_bits()]`, so the point of an index known only bit-reversed
/// needs no reversal.
static SOBOL1_REV_BYTES_OF_REVERSED: [[u32; 256]; 4] = {
    let mut t = [[0u32; 256]; 4];
    let mut k = 0;
    while k < 4 {
        let mut b = 0;
        while b < 256 {
            t[k][b] = SOBOL1_REV_BYTES[3 - k][(b as u8).reverse_bits() as usize];
            b += 1;
        }
        k += 1;
    }
    t
};

/// [`sobol1_reversed`] of the index whose bit reversal is `rindex`.
#[inline]
fn sobol1_reversed_of_reversed(rindex: u32) -> u32 {
    let t = &SOBOL1_REV_BYTES_OF_REVERSED;
    t[0][(rindex & 0xff) as usize]
        ^ t[1][((rindex >> 8) & 0xff) as usize]
        ^ t[2][((rindex >> 16) & 0xff) as usize]
        ^ t[3][(rindex >> 24) as usize]
}

/// The second Sobol dimension of point `index`, with its bits reversed.
#[cfg(test)]
fn sobol1_reversed(index: u32) -> u32 {
    let t = &SOBOL1_REV_BYTES;
    t[0][(index & 0xff) as usize]
        ^ t[1][((index >> 8) & 0xff) as usize]
        ^ t[2][((index >> 16) & 0xff) as usize]
        ^ t[3][(index >> 24) as usize]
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
    /// The sample index, bit-reversed (the form its scramble takes).
    rindex: u32,
    dim: u32,
}

impl Sampler {
    /// The stream for sample `index` of pixel (`x`, `y`) under `seed`.
    pub fn new(seed: u64, x: u32, y: u32, index: u32) -> Sampler {
        let key = mix64(seed ^ mix64(((y as u64) << 32) | x as u64));
        Sampler {
            key,
            rindex: index.reverse_bits(),
            dim: 0,
        }
    }

    /// The next 2D point in [0, 1)².
    #[inline]
    pub fn next_2d(&mut self) -> Vec2 {
        let h = mix64(self.key ^ (self.dim as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15));
        self.dim += 1;
        // Shuffled index, then Owen-scrambled coordinates. Dimension 0 is the van der Corput
        // sequence (the index bit-reversed), so its scramble needs no reversal of the input;
        // dimension 1 comes bit-reversed from the table for the same reason.
        // The shuffled index i = owen_scramble(index) is kept reversed (`ri`), which is how
        // dimension 1's table reads it.
        let ri = laine_karras(self.rindex, h as u32);
        let x = laine_karras(ri.reverse_bits(), (h >> 32) as u32).reverse_bits();
        let y = laine_karras(
            sobol1_reversed_of_reversed(ri),
            (h >> 16) as u32 ^ 0x5bd1_e995,
        )
        .reverse_bits();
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
    fn table_sobol_matches_the_matrix_product() {
        for i in [0u32, 1, 2, 3, 7, 255, 256, 12345, 0xdead_beef, u32::MAX] {
            let mut x = 0;
            for (bit, col) in SOBOL1.iter().enumerate() {
                if i & (1 << bit) != 0 {
                    x ^= col;
                }
            }
            assert_eq!(sobol1_reversed(i), x.reverse_bits(), "index {i}");
            assert_eq!(
                sobol1_reversed_of_reversed(i.reverse_bits()),
                sobol1_reversed(i)
            );
        }
    }

    #[test]
    fn sobol_matrix_is_pascal_mod_2() {
        assert_eq!(SOBOL1[1], 0xC000_0000);
        assert_eq!(SOBOL1[2], 0xA000_0000);
        assert_eq!(SOBOL1[3], 0xF000_0000);
    }
}
