//! Orthonormal shading frames: x = tangent, y = binormal, z = normal.

use glam::Vec3;

/// A right-handed orthonormal frame (`t × b = n`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    /// Tangent (local x).
    pub t: Vec3,
    /// Binormal (local y).
    pub b: Vec3,
    /// Normal (local z).
    pub n: Vec3,
}

impl Frame {
    /// A frame around the unit normal `n` with an arbitrary but continuous tangent
    /// (Duff et al. 2017, "Building an Orthonormal Basis, Revisited").
    pub fn from_normal(n: Vec3) -> Frame {
        let sign = 1.0f32.copysign(n.z);
        let a = -1.0 / (sign + n.z);
        let b = n.x * n.y * a;
        let t = Vec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x);
        let bi = Vec3::new(b, sign + n.y * n.y * a, -n.y);
        Frame { t, b: bi, n }
    }

    /// Gram–Schmidt of `tangent` against the unit normal `n`; the binormal is `n × t`.
    ///
    /// Returns `None` when the tangent is zero, not finite or parallel to the normal, so the
    /// caller can fall back (and count the fallback) instead of producing NaN.
    pub fn from_tangent_normal(tangent: Vec3, n: Vec3) -> Option<Frame> {
        let t = tangent - n * n.dot(tangent);
        let len2 = t.length_squared();
        if len2.is_nan() || len2 <= 1e-12 * tangent.length_squared().max(1e-30) || !len2.is_finite()
        {
            return None;
        }
        let t = t / len2.sqrt();
        // A second pass: when the tangent was nearly parallel to the normal, the first leaves
        // an error of about ε·|tangent|/|t| along n (0.06 at the threshold) in f32.
        let t = (t - n * n.dot(t)).normalize();
        Some(Frame {
            t,
            b: n.cross(t),
            n,
        })
    }

    /// Like [`Frame::from_tangent_normal`], falling back to [`Frame::from_normal`] on degenerate input.
    pub fn from_tangent_normal_or_any(tangent: Vec3, n: Vec3) -> Frame {
        Frame::from_tangent_normal(tangent, n).unwrap_or_else(|| Frame::from_normal(n))
    }

    /// World → local coordinates.
    #[inline]
    pub fn to_local(&self, v: Vec3) -> Vec3 {
        Vec3::new(v.dot(self.t), v.dot(self.b), v.dot(self.n))
    }

    /// Local → world coordinates.
    #[inline]
    pub fn to_world(&self, v: Vec3) -> Vec3 {
        self.t * v.x + self.b * v.y + self.n * v.z
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn assert_orthonormal(f: &Frame) {
        for v in [f.t, f.b, f.n] {
            assert!((v.length() - 1.0).abs() < 1e-5, "{f:?}");
        }
        assert!(
            f.t.dot(f.b).abs() < 1e-5 && f.t.dot(f.n).abs() < 1e-5 && f.b.dot(f.n).abs() < 1e-5
        );
        assert!((f.t.cross(f.b) - f.n).length() < 1e-5, "left-handed: {f:?}");
    }

    #[test]
    fn from_normal_is_orthonormal_everywhere() {
        let mut s = 1u32;
        for _ in 0..10_000 {
            s = s.wrapping_mul(1664525).wrapping_add(1013904223);
            let a = (s >> 8) as f32 / 16777216.0 * std::f32::consts::TAU;
            s = s.wrapping_mul(1664525).wrapping_add(1013904223);
            let z = (s >> 8) as f32 / 16777216.0 * 2.0 - 1.0;
            let r = (1.0 - z * z).max(0.0).sqrt();
            assert_orthonormal(&Frame::from_normal(Vec3::new(r * a.cos(), r * a.sin(), z)));
        }
        assert_orthonormal(&Frame::from_normal(Vec3::Z));
        assert_orthonormal(&Frame::from_normal(-Vec3::Z));
    }

    #[test]
    fn degenerate_tangents_fall_back() {
        let n = Vec3::new(0.0, 0.6, 0.8);
        assert!(Frame::from_tangent_normal(Vec3::ZERO, n).is_none());
        assert!(Frame::from_tangent_normal(n * 3.0, n).is_none());
        assert!(Frame::from_tangent_normal(Vec3::splat(f32::NAN), n).is_none());
        assert_orthonormal(&Frame::from_tangent_normal_or_any(Vec3::ZERO, n));
        let f = Frame::from_tangent_normal(Vec3::new(2.0, 1.0, 0.0), n).unwrap();
        assert_orthonormal(&f);
        let v = Vec3::new(0.3, -0.2, 0.9);
        assert!((f.to_world(f.to_local(v)) - v).length() < 1e-6);
    }
}
