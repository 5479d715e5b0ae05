//! One mesh with its own triangle BVH (the bottom level of the scene's geometry), so that an
//! edit to one mesh rebuilds that mesh alone and unchanged meshes are shared between reloads.

use super::accel::{aabb, Accel, AccelKind, FLAT_MAX};
use super::mesh::{intersect_triangle, Mesh};
use super::Ray;
use crate::math::Vec3;

/// A triangle with its vertex data inline for fast intersection.
#[derive(Clone, Copy, Debug)]
struct Tri {
    p0: Vec3,
    p1: Vec3,
    p2: Vec3,
    index: u32,
}

/// Height over longest edge below which a triangle counts as a sliver.
const SLIVER: f64 = 1e-5;

/// Whether a triangle is (numerically) a segment or a point: zero-area triangles, duplicate
/// vertices, and collinear corners that f32 rounding made a hair apart. Such a triangle has no
/// well-defined plane, and ray tests return wrong distances near it (false occluders), so it is
/// left out of the BVH; it covers no area.
fn is_sliver(a: Vec3, b: Vec3, c: Vec3) -> bool {
    let (a, b, c) = (a.as_dvec3(), b.as_dvec3(), c.as_dvec3());
    let twice_area = (b - a).cross(c - a).length();
    let longest = (b - a)
        .length_squared()
        .max((c - a).length_squared())
        .max((c - b).length_squared());
    !(twice_area > SLIVER * longest)
}

/// A mesh ready for ray queries.
pub struct MeshBvh {
    /// The mesh.
    pub mesh: Mesh,
    /// The mesh's content digest ([`Mesh::content_digest`]), the reuse store's key for it.
    pub digest: [u8; 32],
    tris: Vec<Tri>,
    bvh: Option<Accel>,
    bounds: (Vec3, Vec3),
}

/// A triangle hit: distance, triangle index and barycentrics.
pub type TriHit = (f32, u32, f32, f32);

impl MeshBvh {
    /// Builds the triangle BVH of `mesh`.
    pub fn build(mesh: Mesh, kind: AccelKind) -> MeshBvh {
        let mut tris = Vec::with_capacity(mesh.triangles.len());
        let mut boxes = Vec::with_capacity(mesh.triangles.len());
        let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
        for index in 0..mesh.triangles.len() as u32 {
            let [a, b, c] = mesh.corners(index);
            let (l, h) = (a.min(b).min(c), a.max(b).max(c));
            lo = lo.min(l);
            hi = hi.max(h);
            if is_sliver(a, b, c) {
                continue;
            }
            tris.push(Tri {
                p0: a,
                p1: b,
                p2: c,
                index,
            });
            boxes.push(aabb((l, h)));
        }
        let bvh = Accel::build(kind, &boxes, &mut tris, FLAT_MAX);
        MeshBvh {
            digest: mesh.content_digest(),
            mesh,
            tris,
            bvh,
            bounds: (lo, hi),
        }
    }

    /// Number of triangles.
    pub fn len(&self) -> usize {
        self.tris.len()
    }

    /// Whether the mesh has no triangles.
    pub fn is_empty(&self) -> bool {
        self.tris.is_empty()
    }

    /// World-space bounds.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        self.bounds
    }

    #[inline]
    fn tri_t(&self, id: usize, ray: &Ray) -> (f32, f32, f32) {
        let t = &self.tris[id];
        intersect_triangle(ray, t.p0, t.p1, t.p2).unwrap_or((f32::INFINITY, 0.0, 0.0))
    }

    /// The closest triangle hit before `ray.tmax`.
    #[inline]
    pub fn intersect(&self, ray: &Ray) -> Option<TriHit> {
        let mut best: Option<TriHit> = None;
        let mut r = *ray;
        match &self.bvh {
            None => {
                for id in 0..self.tris.len() {
                    let (t, b1, b2) = self.tri_t(id, &r);
                    if t < r.tmax {
                        r.tmax = t;
                        best = Some((t, self.tris[id].index, b1, b2));
                    }
                }
            }
            Some(bvh) => bvh.traverse(ray, |id, tmax| {
                r.tmax = tmax;
                let (t, b1, b2) = self.tri_t(id, &r);
                if t < best.map_or(f32::INFINITY, |b| b.0) {
                    best = Some((t, self.tris[id].index, b1, b2));
                }
                t
            }),
        }
        best
    }

    /// The closest hit by testing every triangle (the reference the BVH is tested against).
    pub fn intersect_flat(&self, ray: &Ray) -> Option<TriHit> {
        let mut best = None;
        let mut r = *ray;
        for id in 0..self.tris.len() {
            let (t, b1, b2) = self.tri_t(id, &r);
            if t < r.tmax {
                r.tmax = t;
                best = Some((t, self.tris[id].index, b1, b2));
            }
        }
        best
    }

    /// Whether some triangle blocks `ray` before `ray.tmax`.
    #[inline]
    pub fn occluded(&self, ray: &Ray) -> bool {
        match &self.bvh {
            None => (0..self.tris.len()).any(|id| self.tri_t(id, ray).0 < ray.tmax),
            Some(bvh) => bvh.any(ray, |_, id| self.tri_t(id, ray).0),
        }
    }
}
