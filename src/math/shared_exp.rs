//! Shared-exponent RGB in 32 bits (the RGB9E5 layout: three 9-bit mantissas and one 5-bit
//! exponent), for values in [0, 1] — callers scale their data to that range. The largest
//! channel keeps 9 significant bits (relative error ≤ 2⁻¹⁰ after rounding); smaller channels
//! keep the same absolute precision; below 2⁻³¹ the precision is 2⁻⁴⁰ of full scale.

/// Encodes `rgb` (each channel clamped to [0, 1]; NaN counts as 0).
pub fn encode(rgb: [f32; 3]) -> u32 {
    let c = rgb.map(|x| if x > 0.0 { x.min(1.0) } else { 0.0 });
    let m = c[0].max(c[1]).max(c[2]);
    if !(m > 0.0) {
        return 0;
    }
    // m = f · 2^k with f ∈ [0.5, 1): exponent e = k + 31 keeps m's mantissa in 9 bits.
    let k = ((m.to_bits() >> 23) & 0xff) as i32 - 126;
    let mut e = (k + 31).clamp(0, 31);
    let mut step = exp_step(e);
    if (m / step).round() > 511.0 {
        if e == 31 {
            step = exp_step(31);
        } else {
            e += 1;
            step = exp_step(e);
        }
    }
    let q = c.map(|x| ((x / step).round() as u32).min(511));
    q[0] | q[1] << 9 | q[2] << 18 | (e as u32) << 27
}

/// The value of one mantissa unit at exponent `e`: 2^(e − 40).
#[inline]
fn exp_step(e: i32) -> f32 {
    f32::from_bits(((e - 40 + 127) as u32) << 23)
}

/// Decodes to linear values in [0, 1].
#[inline]
pub fn decode(bits: u32) -> [f32; 3] {
    let step = exp_step((bits >> 27) as i32);
    [
        (bits & 0x1ff) as f32 * step,
        (bits >> 9 & 0x1ff) as f32 * step,
        (bits >> 18 & 0x1ff) as f32 * step,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_within_half_a_unit_of_the_largest_channel() {
        let mut x = 0x9e3779b9u32;
        for _ in 0..100_000 {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            let scale = 2f32.powi(-((x >> 27) as i32));
            let rgb = [
                (x & 0x3ff) as f32 / 1023.0 * scale,
                (x >> 10 & 0x3ff) as f32 / 1023.0 * scale,
                (x >> 20 & 0x7f) as f32 / 127.0 * scale,
            ];
            let back = decode(encode(rgb));
            let m = rgb[0].max(rgb[1]).max(rgb[2]);
            for c in 0..3 {
                assert!(
                    (back[c] - rgb[c]).abs() <= m / 512.0 + 2f32.powi(-41),
                    "{rgb:?} → {back:?}"
                );
            }
        }
        assert_eq!(decode(encode([1.0, 0.5, 0.0])), [511.0 / 512.0, 0.5, 0.0]);
        assert_eq!(decode(encode([0.0; 3])), [0.0; 3]);
        assert_eq!(decode(encode([f32::NAN, -1.0, 2.0]))[0], 0.0);
    }
}
