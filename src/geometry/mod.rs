//! Geometry: analytic spheres, rectangles and open cylinders, triangle meshes (swept tubes among
//! them), transforms, and the BVH over them.

pub mod accel;
pub mod bvh;
pub mod cylinder;
pub mod mesh;
pub mod mesh_bvh;
pub mod rectangle;
pub mod sphere;
pub mod transform;
pub mod tube;

use crate::math::{Vec2, Vec3};

/// A ray with origin, unit direction and a maximum distance.
#[derive(Clone, Copy, Debug)]
pub struct Ray {
    /// Origin.
    pub o: Vec3,
    /// Unit direction.
    pub d: Vec3,
    /// Largest accepted hit distance.
    pub tmax: f32,
}

impl Ray {
    /// An unbounded ray.
    pub fn new(o: Vec3, d: Vec3) -> Ray {
        Ray {
            o,
            d,
            tmax: f32::INFINITY,
        }
    }

    /// The point at distance `t`.
    #[inline]
    pub fn at(&self, t: f32) -> Vec3 {
        self.o + self.d * t
    }
}

/// What a ray hit: position, normals, parameterization and its derivatives.
#[derive(Clone, Copy, Debug)]
pub struct Hit {
    /// Hit distance along the ray.
    pub t: f32,
    /// Hit point (re-projected onto the surface where possible).
    pub p: Vec3,
    /// Unit geometric normal (the shape's outward/front side).
    pub ng: Vec3,
    /// Unit shading normal (interpolated for meshes), on the same side as `ng`.
    pub ns: Vec3,
    /// Surface parameterization.
    pub uv: Vec2,
    /// The shading tangent's derivative (the plain frame's x comes from it): ∂p/∂u for spheres,
    /// rectangles and meshes without tangents; a mesh's interpolated tangent when it has them;
    /// ∂p/∂v, along the axis, for cylinders and tubes (their u runs around, their highlights
    /// across the axis).
    pub dpdu: Vec3,
    /// The other derivative: ∂p/∂v, or ∂p/∂u (around) for cylinders.
    pub dpdv: Vec3,
    /// Index of the shape (scene-level) that was hit.
    pub shape: u32,
    /// For spheres: the unit-sphere point, when `uv`, `dpdu` and `dpdv` are not computed yet
    /// (call [`bvh::Geometry::fill_uv`]); `None` when they are valid.
    pub uv_pending: Option<Vec3>,
}

/// Relative size of the offset that moves a ray origin off a surface: a few hundred ulps of the
/// hit point's largest coordinate, so the offset scales with the scene instead of being fixed.
const OFFSET_ULPS: f32 = 256.0 * f32::EPSILON;

/// Moves `p` off the surface with normal `ng` towards the side of direction `w`, by an amount
/// proportional to the magnitude of `p` (robust at any scene scale).
#[inline]
pub fn offset_origin(p: Vec3, ng: Vec3, w: Vec3) -> Vec3 {
    let mag = p.abs().max_element().max(f32::MIN_POSITIVE * 1e6);
    let off = ng * (mag * OFFSET_ULPS);
    if w.dot(ng) < 0.0 {
        p - off
    } else {
        p + off
    }
}

/// A ray leaving a surface point towards `w`.
#[inline]
pub fn spawn_ray(p: Vec3, ng: Vec3, w: Vec3) -> Ray {
    Ray::new(offset_origin(p, ng, w), w)
}

/// A shadow ray from a surface point to a target point (stops just short of it).
#[inline]
pub fn spawn_ray_to(p: Vec3, ng: Vec3, target: Vec3) -> Ray {
    let o = offset_origin(p, ng, target - p);
    let d = target - o;
    let dist = d.length();
    Ray {
        o,
        d: d / dist,
        tmax: dist * (1.0 - 1e-4),
    }
}
