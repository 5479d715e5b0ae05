//! The obvhs BVH behind both levels of the scene's geometry: the compressed wide CwBvh by
//! default (faster to trace than Bvh2 here: see docs/benchmarks.md), Bvh2 on request.

use super::Ray;
use crate::math::Vec3;
use glam::Vec3A;
use obvhs::aabb::Aabb;
use obvhs::bvh2::{builder::build_bvh2, Bvh2};
use obvhs::cwbvh::{builder::build_cwbvh, CwBvh};
use obvhs::BvhBuildParams;
use std::time::Duration;

/// Which obvhs BVH to build.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum AccelKind {
    /// Compressed 8-wide BVH (the default).
    CwBvh,
    /// Binary BVH.
    Bvh2,
}

/// Lists with at most this many primitives skip the BVH: a flat loop over a handful of
/// primitives is faster than traversal (measured on `spheres.lua`: see docs/benchmarks.md).
pub const FLAT_MAX: usize = 8;

/// A built BVH over primitive bounds; callbacks get indices into the primitive list as it was
/// reordered by [`Accel::build`].
pub enum Accel {
    /// Compressed wide BVH.
    Cw(CwBvh),
    /// Binary BVH.
    Two(Bvh2),
}

/// An axis-aligned box from corners, padded by a few ulps of its coordinates: the compressed
/// BVH's ray–box test misses rays that touch a box exactly on its boundary (through a mesh's
/// extreme vertex or along its outermost edge), which would leak light through closed meshes.
pub fn aabb((lo, hi): (Vec3, Vec3)) -> Aabb {
    let pad = lo.abs().max(hi.abs()) * (8.0 * f32::EPSILON) + f32::MIN_POSITIVE;
    Aabb {
        min: (lo - pad).into(),
        max: (hi + pad).into(),
    }
}

/// The traversal parameter is the world distance divided by this (a power of two, so exact).
///
/// obvhs's compressed BVH culls every box that the ray leaves before t = 1e-4 (a fixed
/// `EPSILON` in its box test), so geometry closer than that to a ray origin was invisible: at
/// small scene scales bounce and shadow rays went through nearby surfaces (contact shadows,
/// corners, closed meshes). Traversing with the direction scaled by this factor moves the cull
/// down to world distances of 1e-4 · 2⁻²⁴ ≈ 6e-12.
const T_SCALE: f32 = 1.0 / (1u32 << 24) as f32;

/// The obvhs ray for `ray`: direction scaled by [`T_SCALE`] (so the traversal's t is the world
/// distance / `T_SCALE`), with exact reciprocals (obvhs's own clamp components below 1.2e-7,
/// which bends nearly axis-aligned rays in its box test).
#[inline]
fn to_bvh_ray(ray: &Ray) -> obvhs::ray::Ray {
    // `+ 0.0` turns −0.0 into +0.0: CwBvh traversal misses hits for −0.0 direction components.
    let d = Vec3A::from(ray.d) * T_SCALE + Vec3A::ZERO;
    let inv = |x: f32| {
        if x.abs() < 1e-30 {
            1e30f32.copysign(x)
        } else {
            1.0 / x
        }
    };
    obvhs::ray::Ray {
        origin: Vec3A::from(ray.o),
        direction: d,
        inv_direction: Vec3A::new(inv(d.x), inv(d.y), inv(d.z)),
        tmin: 0.0,
        tmax: ray.tmax / T_SCALE,
    }
}

impl Accel {
    /// Builds a BVH over `bounds` (none for an empty or tiny list) and reorders `items` into
    /// BVH order, so traversal ids index them directly.
    pub fn build<T: Copy>(
        kind: AccelKind,
        bounds: &[Aabb],
        items: &mut Vec<T>,
        flat_max: usize,
    ) -> Option<Accel> {
        if bounds.len() <= flat_max {
            return None;
        }
        let params = BvhBuildParams::medium_build();
        let bvh = match kind {
            AccelKind::CwBvh => Accel::Cw(build_cwbvh(bounds, params, &mut Duration::default())),
            AccelKind::Bvh2 => Accel::Two(build_bvh2(bounds, params, &mut Duration::default())),
        };
        let order = match &bvh {
            Accel::Cw(b) => &b.primitive_indices,
            Accel::Two(b) => &b.primitive_indices,
        };
        *items = order.iter().map(|&i| items[i as usize]).collect();
        Some(bvh)
    }

    /// Closest-hit traversal: `hit(id, tmax)` returns the primitive's distance (∞ for a miss).
    #[inline]
    pub fn traverse(&self, ray: &Ray, mut hit: impl FnMut(usize, f32) -> f32) {
        let mut rh = obvhs::ray::RayHit::none();
        let cb = |bray: &obvhs::ray::Ray, id: usize| hit(id, bray.tmax * T_SCALE) / T_SCALE;
        match self {
            Accel::Cw(b) => b.ray_traverse(to_bvh_ray(ray), &mut rh, cb),
            Accel::Two(b) => b.ray_traverse(to_bvh_ray(ray), &mut rh, cb),
        };
    }

    /// Any-hit traversal: whether some primitive's distance (from `hit(id)`) is below tmax.
    #[inline]
    pub fn any(&self, ray: &Ray, mut hit: impl FnMut(&obvhs::ray::Ray, usize) -> f32) -> bool {
        let hit = |bray: &obvhs::ray::Ray, id: usize| hit(bray, id) / T_SCALE;
        !match self {
            Accel::Cw(b) => b.ray_traverse_miss(to_bvh_ray(ray), hit),
            Accel::Two(b) => b.ray_traverse_miss(to_bvh_ray(ray), hit),
        }
    }
}
