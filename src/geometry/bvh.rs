//! All primitives of a scene (sphere, rectangle and triangle) in one obvhs BVH: the compressed
//! wide CwBvh by default (faster to trace than Bvh2 here: see docs/benchmarks.md), Bvh2 on request.

use super::mesh::{intersect_triangle, Mesh};
use super::rectangle::Rectangle;
use super::sphere::Sphere;
use super::{Hit, Ray};
use crate::math::Vec3;
use glam::Vec3A;
use obvhs::aabb::Aabb;
use obvhs::bvh2::{builder::build_bvh2, Bvh2};
use obvhs::cwbvh::{builder::build_cwbvh, CwBvh};
use obvhs::BvhBuildParams;
use std::time::Duration;

/// One primitive, in BVH order. Triangles carry their vertex data inline for fast intersection.
#[derive(Clone, Copy, Debug)]
enum Prim {
    Sphere(u32),
    Rect(u32),
    Tri {
        p0: Vec3,
        p1: Vec3,
        p2: Vec3,
        mesh: u32,
        tri: u32,
    },
}

/// A shape as the scene sees it: one sphere, rectangle or mesh.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShapeRef {
    /// Index into the spheres.
    Sphere(u32),
    /// Index into the rectangles.
    Rect(u32),
    /// Index into the meshes.
    Mesh(u32),
}

/// Which obvhs BVH to build.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AccelKind {
    /// Compressed 8-wide BVH (the default).
    CwBvh,
    /// Binary BVH.
    Bvh2,
}

enum Accel {
    Cw(CwBvh),
    Two(Bvh2),
}

impl Accel {
    fn primitive_indices(&self) -> &[u32] {
        match self {
            Accel::Cw(b) => &b.primitive_indices,
            Accel::Two(b) => &b.primitive_indices,
        }
    }
}

/// Collects shapes, then builds the BVH.
#[derive(Default)]
pub struct GeometryBuilder {
    spheres: Vec<Sphere>,
    rects: Vec<Rectangle>,
    meshes: Vec<Mesh>,
    shapes: Vec<ShapeRef>,
}

impl GeometryBuilder {
    /// Adds a sphere; returns its shape index.
    pub fn add_sphere(&mut self, s: Sphere) -> u32 {
        self.spheres.push(s);
        self.push(ShapeRef::Sphere(self.spheres.len() as u32 - 1))
    }

    /// Adds a rectangle; returns its shape index.
    pub fn add_rect(&mut self, r: Rectangle) -> u32 {
        self.rects.push(r);
        self.push(ShapeRef::Rect(self.rects.len() as u32 - 1))
    }

    /// Adds a mesh; returns its shape index.
    pub fn add_mesh(&mut self, m: Mesh) -> u32 {
        self.meshes.push(m);
        self.push(ShapeRef::Mesh(self.meshes.len() as u32 - 1))
    }

    fn push(&mut self, s: ShapeRef) -> u32 {
        self.shapes.push(s);
        self.shapes.len() as u32 - 1
    }

    /// Builds the default BVH (CwBvh) over every primitive.
    pub fn build(self) -> Geometry {
        self.build_with(AccelKind::CwBvh)
    }

    /// Builds the chosen kind of BVH over every primitive.
    pub fn build_with(self, kind: AccelKind) -> Geometry {
        let mut prims = Vec::new();
        let mut prim_shape = Vec::new();
        let mut aabbs = Vec::new();
        // Boxes padded by a few ulps of their coordinates: the compressed BVH's ray–box test
        // misses rays that touch a box exactly on its boundary (through a mesh's extreme vertex
        // or along its outermost edge), which would leak light through closed meshes.
        let aabb = |(lo, hi): (Vec3, Vec3)| {
            let pad = lo.abs().max(hi.abs()) * (8.0 * f32::EPSILON) + f32::MIN_POSITIVE;
            Aabb {
                min: (lo - pad).into(),
                max: (hi + pad).into(),
            }
        };
        for (shape, s) in self.shapes.iter().enumerate() {
            match *s {
                ShapeRef::Sphere(i) => {
                    prims.push(Prim::Sphere(i));
                    prim_shape.push(shape as u32);
                    aabbs.push(aabb(self.spheres[i as usize].bounds()));
                }
                ShapeRef::Rect(i) => {
                    prims.push(Prim::Rect(i));
                    prim_shape.push(shape as u32);
                    aabbs.push(aabb(self.rects[i as usize].bounds()));
                }
                ShapeRef::Mesh(m) => {
                    let mesh = &self.meshes[m as usize];
                    for tri in 0..mesh.triangles.len() as u32 {
                        let [a, b, c] = mesh.corners(tri);
                        if is_sliver(a, b, c) {
                            continue;
                        }
                        prims.push(Prim::Tri {
                            p0: a,
                            p1: b,
                            p2: c,
                            mesh: m,
                            tri,
                        });
                        prim_shape.push(shape as u32);
                        aabbs.push(aabb((a.min(b).min(c), a.max(b).max(c))));
                    }
                }
            }
        }
        let params = BvhBuildParams::medium_build();
        let bvh = (!prims.is_empty()).then(|| match kind {
            AccelKind::CwBvh => Accel::Cw(build_cwbvh(&aabbs, params, &mut Duration::default())),
            AccelKind::Bvh2 => Accel::Two(build_bvh2(&aabbs, params, &mut Duration::default())),
        });
        // Reorder primitives once so traversal callback ids index them directly.
        let (prims, prim_shape) = match &bvh {
            Some(b) => {
                let order = b.primitive_indices();
                (
                    order.iter().map(|&i| prims[i as usize]).collect(),
                    order.iter().map(|&i| prim_shape[i as usize]).collect(),
                )
            }
            None => (prims, prim_shape),
        };
        Geometry {
            spheres: self.spheres,
            rects: self.rects,
            meshes: self.meshes,
            shapes: self.shapes,
            prims,
            prim_shape,
            bvh,
        }
    }
}

/// The scene's geometry, ready for ray queries.
pub struct Geometry {
    /// Spheres.
    pub spheres: Vec<Sphere>,
    /// Rectangles.
    pub rects: Vec<Rectangle>,
    /// Meshes.
    pub meshes: Vec<Mesh>,
    /// Scene shapes, by shape index.
    pub shapes: Vec<ShapeRef>,
    prims: Vec<Prim>,
    prim_shape: Vec<u32>,
    bvh: Option<Accel>,
}

/// Scenes with at most this many primitives skip the BVH: a flat loop over a handful of
/// analytic shapes is faster than traversal (measured on `spheres.lua`: see docs/benchmarks.md).
const FLAT_MAX: usize = 8;

/// Height over longest edge below which a triangle counts as a sliver.
const SLIVER: f64 = 1e-5;

/// Whether a triangle is (numerically) a segment or a point: zero-area triangles, duplicate
/// vertices, and collinear corners that f32 rounding made a hair apart. Such a triangle has no
/// well-defined plane, and Möller–Trumbore returns wrong distances for rays near it (false
/// occluders, light leaks), so it is left out of the BVH; it covers no area.
fn is_sliver(a: Vec3, b: Vec3, c: Vec3) -> bool {
    let (a, b, c) = (a.as_dvec3(), b.as_dvec3(), c.as_dvec3());
    let twice_area = (b - a).cross(c - a).length();
    let longest = (b - a)
        .length_squared()
        .max((c - a).length_squared())
        .max((c - b).length_squared());
    !(twice_area > SLIVER * longest)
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

impl Geometry {
    /// Number of primitives (triangles count one each).
    pub fn primitive_count(&self) -> usize {
        self.prims.len()
    }

    #[inline]
    fn prim_t(&self, prim: &Prim, ray: &Ray) -> (f32, f32, f32) {
        match *prim {
            Prim::Sphere(i) => (self.spheres[i as usize].intersect_t(ray), 0.0, 0.0),
            Prim::Rect(i) => (self.rects[i as usize].intersect_t(ray), 0.0, 0.0),
            Prim::Tri { p0, p1, p2, .. } => {
                intersect_triangle(ray, p0, p1, p2).unwrap_or((f32::INFINITY, 0.0, 0.0))
            }
        }
    }

    /// The closest hit along `ray`, if any.
    pub fn intersect(&self, ray: &Ray) -> Option<Hit> {
        let mut best = (u32::MAX, f32::INFINITY, 0.0f32, 0.0f32);
        let mut r = *ray;
        if self.prims.len() <= FLAT_MAX {
            return self.intersect_flat(ray);
        } else {
            let bvh = self.bvh.as_ref()?;
            let mut hit = obvhs::ray::RayHit::none();
            let callback = |bray: &obvhs::ray::Ray, id: usize| {
                r.tmax = bray.tmax * T_SCALE;
                let (t, b1, b2) = self.prim_t(&self.prims[id], &r);
                if t < best.1 {
                    best = (id as u32, t, b1, b2);
                }
                t / T_SCALE
            };
            match bvh {
                Accel::Cw(b) => b.ray_traverse(to_bvh_ray(ray), &mut hit, callback),
                Accel::Two(b) => b.ray_traverse(to_bvh_ray(ray), &mut hit, callback),
            };
        }
        if best.0 == u32::MAX {
            return None;
        }
        let (id, t, b1, b2) = best;
        Some(self.hit_record(ray, id, t, b1, b2))
    }

    /// The closest hit by testing every primitive (used for tiny scenes, and as the reference
    /// the BVH is tested against).
    pub fn intersect_flat(&self, ray: &Ray) -> Option<Hit> {
        let mut best = (u32::MAX, 0.0f32, 0.0f32);
        let mut r = *ray;
        for (id, prim) in self.prims.iter().enumerate() {
            let (t, b1, b2) = self.prim_t(prim, &r);
            if t < r.tmax {
                r.tmax = t;
                best = (id as u32, b1, b2);
            }
        }
        (best.0 != u32::MAX).then(|| self.hit_record(ray, best.0, r.tmax, best.1, best.2))
    }

    fn hit_record(&self, ray: &Ray, id: u32, t: f32, b1: f32, b2: f32) -> Hit {
        let shape = self.prim_shape[id as usize];
        match self.prims[id as usize] {
            Prim::Sphere(i) => self.spheres[i as usize].hit(ray, t, shape),
            Prim::Rect(i) => self.rects[i as usize].hit(ray, t, shape),
            Prim::Tri { mesh, tri, .. } => self.meshes[mesh as usize].hit(tri, t, b1, b2, shape),
        }
    }

    /// Computes the uv parameterization and ∂p/∂u, ∂p/∂v of a hit if they are still pending.
    #[inline]
    pub fn fill_uv(&self, hit: &mut Hit) {
        if let Some(po) = hit.uv_pending.take() {
            if let ShapeRef::Sphere(i) = self.shapes[hit.shape as usize] {
                (hit.uv, hit.dpdu, hit.dpdv) = self.spheres[i as usize].uv_frame(po);
            }
        }
    }

    /// Whether anything blocks `ray` before `ray.tmax`.
    pub fn occluded(&self, ray: &Ray) -> bool {
        if self.prims.len() <= FLAT_MAX {
            return self.prims.iter().any(|p| self.prim_t(p, ray).0 < ray.tmax);
        }
        let Some(bvh) = self.bvh.as_ref() else {
            return false;
        };
        let callback =
            |_: &obvhs::ray::Ray, id: usize| self.prim_t(&self.prims[id], ray).0 / T_SCALE;
        !match bvh {
            Accel::Cw(b) => b.ray_traverse_miss(to_bvh_ray(ray), callback),
            Accel::Two(b) => b.ray_traverse_miss(to_bvh_ray(ray), callback),
        }
    }
}
