//! Frame maps (the paper's §4): per-point perturbation of the whole surface frame.
//!
//! A frame map takes the surface parameterization (u, v) — and the point, when it asks — and
//! returns a perturbed tangent and normal in *plain-frame* coordinates (x = the plain tangent
//! ∂p/∂u made orthogonal to the shading normal, y = the binormal, z = the shading normal). The
//! binormal of the result is their cross product, and the frame is re-orthonormalized; a
//! degenerate or NaN result falls back to the plain frame and is counted.
//!
//! Parameters every frame map table takes (read by [`crate::scene::shading`]):
//! - `mode` (`"exact"` | `"bake"`, default `"exact"` for built-in maps, `"bake"` for Lua maps):
//!   evaluate the map at every shading point, or sample it once at load into a texture.
//! - `resolution` (integer in [1, 16384], default 512): texels per side of the bake.

pub mod baked;
pub mod lua;
pub mod rotate;
pub mod stripes;
pub mod weave;

use crate::math::{Frame, Vec2, Vec3};
use crate::params::{Kind, Param, Registry, Type};
use std::sync::Arc;

/// A perturbation of the surface frame.
pub trait FrameMap: Send + Sync {
    /// The perturbed (tangent, normal) at `uv` (and point `p`), in plain-frame coordinates.
    /// Neither needs to be normalized or exactly orthogonal.
    fn eval(&self, uv: Vec2, p: Vec3) -> (Vec3, Vec3);
    /// Whether [`FrameMap::eval`] reads the point (then it cannot be baked over uv alone).
    fn needs_point(&self) -> bool {
        false
    }
}

/// Shared handle to a frame map.
pub type FrameMapRef = Arc<dyn FrameMap>;

use crate::params::lua_field::{MODE, RESOLUTION};

const FN: Param = Param::required(
    "fn",
    Type::Function(&lua::FRAME_FN),
    "the map: perturbed tangent and normal in the plain frame",
);

/// The keys every frame map table takes.
pub static COMMON: [Param; 2] = [MODE, RESOLUTION];

/// The keys a frame-map bag accepts before its kind is known: `fn` (the Lua form), `mode` and
/// `resolution`.
pub static MAP_KEYS: [Param; 3] = [FN, MODE, RESOLUTION];

/// What a `frame_map` parameter accepts.
pub static PARAM_TYPES: [Type; 3] = [
    Type::Plugin(Kind::FrameMap),
    Type::Function(&lua::FRAME_FN),
    Type::Table(&lua::TABLE),
];

/// Every built-in frame map, by scene name.
pub static FRAME_MAPS: Registry<FrameMapRef> = Registry {
    kind: Kind::FrameMap,
    common: &COMMON,
    entries: &[stripes::ENTRY, rotate::ENTRY, weave::ENTRY],
};

/// The perturbed frame from a map's local (tangent, normal), or `None` if they are degenerate
/// (zero, NaN, or parallel): the caller then keeps the plain frame and counts the fallback.
#[inline]
pub fn perturb(plain: &Frame, t_local: Vec3, n_local: Vec3) -> Option<Frame> {
    let n = plain.to_world(n_local).try_normalize()?;
    Frame::from_tangent_normal(plain.to_world(t_local), n)
}

/// A tangent rotated by `angle` radians about the plain normal, in plain-frame coordinates.
#[inline]
pub fn rotated_tangent(angle: f32) -> Vec3 {
    let (s, c) = angle.sin_cos();
    Vec3::new(c, s, 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn perturbed_frames_are_orthonormal_and_right_handed_or_rejected() {
        let plain =
            Frame::from_tangent_normal(Vec3::new(1.0, 0.2, 0.1), Vec3::new(0.0, 0.0, 1.0)).unwrap();
        let cases = [
            (Vec3::X, Vec3::Z, true),
            (Vec3::new(1.0, 1.0, 0.3), Vec3::new(0.2, -0.1, 1.0), true),
            (Vec3::ZERO, Vec3::Z, false),
            (Vec3::X, Vec3::ZERO, false),
            (Vec3::Z, Vec3::Z, false),
            (Vec3::splat(f32::NAN), Vec3::Z, false),
            (Vec3::X, Vec3::new(f32::INFINITY, 0.0, 1.0), false),
        ];
        for (t, n, ok) in cases {
            let f = perturb(&plain, t, n);
            assert_eq!(f.is_some(), ok, "{t} {n}");
            if let Some(f) = f {
                for v in [f.t, f.b, f.n] {
                    assert!((v.length() - 1.0).abs() < 1e-5);
                }
                assert!(f.t.dot(f.n).abs() < 1e-5 && f.t.dot(f.b).abs() < 1e-5);
                assert!((f.t.cross(f.b) - f.n).length() < 1e-5);
            }
        }
    }
}
