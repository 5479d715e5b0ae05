//! All shapes of a scene in a two-level structure: spheres, rectangles and cylinders are top-level
//! primitives; each mesh is one top-level primitive with its own triangle BVH
//! ([`MeshBvh`]), shared by `Arc`, so an edit to one mesh rebuilds that mesh alone.
//! Both levels use obvhs ([`AccelKind`]); scenes with a handful of shapes skip the top BVH.

pub use super::accel::AccelKind;
use super::accel::{aabb, Accel, FLAT_MAX};
use super::cylinder::Cylinder;
use super::mesh::Mesh;
use super::mesh_bvh::MeshBvh;
use super::rectangle::Rectangle;
use super::sphere::{intersect_centered, Sphere};
use super::{Hit, Ray};
use std::sync::Arc;

/// A shape as the scene sees it: one sphere, rectangle, cylinder or mesh.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShapeRef {
    /// Index into the spheres.
    Sphere(u32),
    /// Index into the rectangles.
    Rect(u32),
    /// Index into the meshes.
    Mesh(u32),
    /// Index into the cylinders.
    Cylinder(u32),
}

/// Collects shapes, then builds the BVH.
#[derive(Default)]
pub struct GeometryBuilder {
    spheres: Vec<Sphere>,
    rects: Vec<Rectangle>,
    cylinders: Vec<Cylinder>,
    meshes: Vec<MeshSlot>,
    shapes: Vec<ShapeRef>,
}

enum MeshSlot {
    Raw(Mesh),
    Built(Arc<MeshBvh>),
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

    /// Adds an open cylinder; returns its shape index.
    pub fn add_cylinder(&mut self, c: Cylinder) -> u32 {
        self.cylinders.push(c);
        self.push(ShapeRef::Cylinder(self.cylinders.len() as u32 - 1))
    }

    /// Adds a mesh (its BVH is built by [`GeometryBuilder::build`]); returns its shape index.
    pub fn add_mesh(&mut self, m: Mesh) -> u32 {
        self.meshes.push(MeshSlot::Raw(m));
        self.push(ShapeRef::Mesh(self.meshes.len() as u32 - 1))
    }

    /// Adds a mesh whose BVH is already built (and may be shared); returns its shape index.
    pub fn add_mesh_bvh(&mut self, m: Arc<MeshBvh>) -> u32 {
        self.meshes.push(MeshSlot::Built(m));
        self.push(ShapeRef::Mesh(self.meshes.len() as u32 - 1))
    }

    fn push(&mut self, s: ShapeRef) -> u32 {
        self.shapes.push(s);
        self.shapes.len() as u32 - 1
    }

    /// Builds the default BVH (CwBvh) at both levels.
    pub fn build(self) -> Geometry {
        self.build_with(AccelKind::CwBvh)
    }

    /// Builds the chosen kind of BVH at both levels (prebuilt meshes keep theirs).
    pub fn build_with(self, kind: AccelKind) -> Geometry {
        let meshes: Vec<Arc<MeshBvh>> = self
            .meshes
            .into_iter()
            .map(|m| match m {
                MeshSlot::Raw(m) => Arc::new(MeshBvh::build(m, kind)),
                MeshSlot::Built(b) => b,
            })
            .collect();
        let mut top: Vec<u32> = Vec::new();
        let mut boxes = Vec::new();
        for (shape, s) in self.shapes.iter().enumerate() {
            let b = match *s {
                ShapeRef::Sphere(i) => self.spheres[i as usize].bounds(),
                ShapeRef::Rect(i) => self.rects[i as usize].bounds(),
                ShapeRef::Cylinder(i) => self.cylinders[i as usize].bounds(),
                ShapeRef::Mesh(m) if meshes[m as usize].is_empty() => continue,
                ShapeRef::Mesh(m) => meshes[m as usize].bounds(),
            };
            top.push(shape as u32);
            boxes.push(aabb(b));
        }
        let bvh = Accel::build(kind, &boxes, &mut top, FLAT_MAX);
        let mut flat = Flat::default();
        if bvh.is_none() {
            for &shape in &top {
                match self.shapes[shape as usize] {
                    ShapeRef::Sphere(i) => match self.spheres[i as usize].world_ball() {
                        Some((c, r2)) => flat.balls.push(Ball { c, r2, shape }),
                        None => flat.spheres.push((shape, i)),
                    },
                    ShapeRef::Rect(i) => flat.rects.push((shape, self.rects[i as usize].clone())),
                    ShapeRef::Cylinder(i) => flat.cylinders.push((shape, i)),
                    ShapeRef::Mesh(i) => flat.meshes.push((shape, i)),
                }
            }
        }
        Geometry {
            spheres: self.spheres,
            rects: self.rects,
            cylinders: self.cylinders,
            meshes,
            shapes: self.shapes,
            top,
            bvh,
            flat,
        }
    }
}

/// The top-level shapes by kind, for scenes small enough to skip the top BVH: one tight loop
/// per kind instead of a dispatch per shape. Entries are (shape index, index within its kind),
/// except for spheres intersected in world space, packed as [`Ball`]s, and rectangles (copied).
#[derive(Default)]
struct Flat {
    balls: Vec<Ball>,
    spheres: Vec<(u32, u32)>,
    rects: Vec<(u32, Rectangle)>,
    cylinders: Vec<(u32, u32)>,
    meshes: Vec<(u32, u32)>,
}

/// A sphere intersected in world space (see [`Sphere::world_ball`]): centre, squared radius and
/// shape index, packed for the flat loop.
#[derive(Clone, Copy)]
struct Ball {
    c: crate::math::Vec3,
    r2: f32,
    shape: u32,
}

/// The scene's geometry, ready for ray queries.
pub struct Geometry {
    /// Spheres.
    pub spheres: Vec<Sphere>,
    /// Rectangles.
    pub rects: Vec<Rectangle>,
    /// Open cylinders.
    pub cylinders: Vec<Cylinder>,
    /// Meshes with their triangle BVHs.
    pub meshes: Vec<Arc<MeshBvh>>,
    /// Scene shapes, by shape index.
    pub shapes: Vec<ShapeRef>,
    /// Shape indices of the top level, in BVH order.
    top: Vec<u32>,
    bvh: Option<Accel>,
    flat: Flat,
}

/// A top-level hit: distance, shape, and (for meshes) triangle and barycentrics.
type ShapeHit = (f32, u32, u32, f32, f32);

impl Geometry {
    /// The bounding box (min, max) of shape `shape`; `None` for an empty mesh.
    pub fn shape_bounds(&self, shape: usize) -> Option<(crate::math::Vec3, crate::math::Vec3)> {
        Some(match self.shapes[shape] {
            ShapeRef::Sphere(i) => self.spheres[i as usize].bounds(),
            ShapeRef::Rect(i) => self.rects[i as usize].bounds(),
            ShapeRef::Cylinder(i) => self.cylinders[i as usize].bounds(),
            ShapeRef::Mesh(m) if self.meshes[m as usize].is_empty() => return None,
            ShapeRef::Mesh(m) => self.meshes[m as usize].bounds(),
        })
    }

    /// Number of primitives (triangles count one each).
    pub fn primitive_count(&self) -> usize {
        self.shapes
            .iter()
            .map(|s| match *s {
                ShapeRef::Mesh(m) => self.meshes[m as usize].len(),
                _ => 1,
            })
            .sum()
    }

    /// The closest hit on one shape before `ray.tmax`.
    #[inline]
    fn shape_hit(&self, shape: u32, ray: &Ray, flat: bool) -> Option<ShapeHit> {
        let miss = |t: f32| (t < ray.tmax).then_some((t, shape, 0, 0.0, 0.0));
        match self.shapes[shape as usize] {
            ShapeRef::Sphere(i) => miss(self.spheres[i as usize].intersect_t(ray)),
            ShapeRef::Rect(i) => miss(self.rects[i as usize].intersect_t(ray)),
            ShapeRef::Cylinder(i) => miss(self.cylinders[i as usize].intersect_t(ray)),
            ShapeRef::Mesh(m) => {
                let mesh = &self.meshes[m as usize];
                let h = if flat {
                    mesh.intersect_flat(ray)
                } else {
                    mesh.intersect(ray)
                };
                h.map(|(t, tri, b1, b2)| (t, shape, tri, b1, b2))
            }
        }
    }

    #[inline]
    fn shape_blocks(&self, shape: u32, ray: &Ray) -> bool {
        match self.shapes[shape as usize] {
            ShapeRef::Sphere(i) => self.spheres[i as usize].intersect_t(ray) < ray.tmax,
            ShapeRef::Rect(i) => self.rects[i as usize].intersect_t(ray) < ray.tmax,
            ShapeRef::Cylinder(i) => self.cylinders[i as usize].intersect_t(ray) < ray.tmax,
            ShapeRef::Mesh(m) => self.meshes[m as usize].occluded(ray),
        }
    }

    /// The closest hit along `ray`, if any.
    pub fn intersect(&self, ray: &Ray) -> Option<Hit> {
        let mut best: Option<ShapeHit> = None;
        let mut r = *ray;
        match &self.bvh {
            None => {
                let a = r.d.length_squared();
                for b in &self.flat.balls {
                    let t = intersect_centered(r.o - b.c, r.d, a, b.r2, r.tmax);
                    if t < r.tmax {
                        r.tmax = t;
                        best = Some((t, b.shape, 0, 0.0, 0.0));
                    }
                }
                for &(shape, i) in &self.flat.spheres {
                    let t = self.spheres[i as usize].intersect_t(&r);
                    if t < r.tmax {
                        r.tmax = t;
                        best = Some((t, shape, 0, 0.0, 0.0));
                    }
                }
                for (shape, rect) in &self.flat.rects {
                    let (shape, t) = (*shape, rect.intersect_t(&r));
                    if t < r.tmax {
                        r.tmax = t;
                        best = Some((t, shape, 0, 0.0, 0.0));
                    }
                }
                for &(shape, i) in &self.flat.cylinders {
                    let t = self.cylinders[i as usize].intersect_t(&r);
                    if t < r.tmax {
                        r.tmax = t;
                        best = Some((t, shape, 0, 0.0, 0.0));
                    }
                }
                for &(shape, i) in &self.flat.meshes {
                    if let Some((t, tri, b1, b2)) = self.meshes[i as usize].intersect(&r) {
                        r.tmax = t;
                        best = Some((t, shape, tri, b1, b2));
                    }
                }
            }
            Some(bvh) => bvh.traverse(ray, |id, tmax| {
                r.tmax = tmax;
                match self.shape_hit(self.top[id], &r, false) {
                    Some(h) => {
                        best = Some(h);
                        h.0
                    }
                    None => f32::INFINITY,
                }
            }),
        }
        best.map(|h| self.hit_record(ray, h))
    }

    /// The closest hit by testing every shape and every triangle (used as the reference the
    /// BVHs are tested against).
    pub fn intersect_flat(&self, ray: &Ray) -> Option<Hit> {
        let mut best = None;
        let mut r = *ray;
        for shape in 0..self.shapes.len() as u32 {
            if let Some(h) = self.shape_hit(shape, &r, true) {
                r.tmax = h.0;
                best = Some(h);
            }
        }
        best.map(|h| self.hit_record(ray, h))
    }

    fn hit_record(&self, ray: &Ray, (t, shape, tri, b1, b2): ShapeHit) -> Hit {
        match self.shapes[shape as usize] {
            ShapeRef::Sphere(i) => self.spheres[i as usize].hit(ray, t, shape),
            ShapeRef::Rect(i) => self.rects[i as usize].hit(ray, t, shape),
            ShapeRef::Cylinder(i) => self.cylinders[i as usize].hit(ray, t, shape),
            ShapeRef::Mesh(m) => self.meshes[m as usize].mesh.hit(tri, t, b1, b2, shape),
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

    /// Computes ∂p/∂u of a hit whose uvs are pending, leaving them pending (cheaper than
    /// [`Geometry::fill_uv`]: no inverse trigonometry).
    #[inline]
    pub fn fill_tangent(&self, hit: &mut Hit) {
        if let Some(po) = hit.uv_pending {
            if let ShapeRef::Sphere(i) = self.shapes[hit.shape as usize] {
                hit.dpdu = self.spheres[i as usize].dpdu(po);
            }
        }
    }

    /// Whether anything blocks `ray` before `ray.tmax`.
    pub fn occluded(&self, ray: &Ray) -> bool {
        match &self.bvh {
            None => {
                let f = &self.flat;
                let a = ray.d.length_squared();
                f.balls
                    .iter()
                    .any(|b| intersect_centered(ray.o - b.c, ray.d, a, b.r2, ray.tmax) < ray.tmax)
                    || f.spheres
                        .iter()
                        .any(|&(_, i)| self.spheres[i as usize].intersect_t(ray) < ray.tmax)
                    || f.rects
                        .iter()
                        .any(|(_, rect)| rect.intersect_t(ray) < ray.tmax)
                    || f.cylinders
                        .iter()
                        .any(|&(_, i)| self.cylinders[i as usize].intersect_t(ray) < ray.tmax)
                    || f.meshes
                        .iter()
                        .any(|&(_, i)| self.meshes[i as usize].occluded(ray))
            }
            Some(bvh) => bvh.any(ray, |_, id| {
                if self.shape_blocks(self.top[id], ray) {
                    0.0
                } else {
                    f32::INFINITY
                }
            }),
        }
    }
}
