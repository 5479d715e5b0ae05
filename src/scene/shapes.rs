//! Shape plugins: `sphere`, `rectangle` and `mesh` (OBJ through tobj).
//!
//! Parameters (every shape): `to_world` (list of steps, default identity) and `material`
//! (a material name or an inline material table; read by the scene loader).
//! - `sphere`: `center` ({x,y,z}, default {0,0,0}), `radius` (number > 0, default 1).
//! - `rectangle`: no further parameters: the square [−1, 1]² in the xy plane, normal +z.
//! - `mesh`: `file` (string, required: an OBJ file relative to the scene's folder).

use crate::geometry::mesh::Mesh;
use crate::geometry::rectangle::Rectangle;
use crate::geometry::sphere::Sphere;
use crate::geometry::transform::Transform;
use crate::math::Vec3;
use crate::plugin::{Entry, Registry};
use crate::scene::params::Params;
use anyhow::Result;

/// A shape, built but not yet placed in the BVH.
pub enum ShapeDesc {
    /// A sphere.
    Sphere(Sphere),
    /// A rectangle.
    Rect(Rectangle),
    /// A triangle mesh.
    Mesh(Mesh),
}

/// Every shape plugin, by scene name.
pub static SHAPES: Registry<ShapeDesc> = Registry {
    kind: "shape",
    entries: &[
        Entry {
            name: "sphere",
            doc: "analytic sphere (pole +z)",
            build: sphere,
        },
        Entry {
            name: "rectangle",
            doc: "the square [-1,1]² in the xy plane, normal +z",
            build: rectangle,
        },
        Entry {
            name: "mesh",
            doc: "triangle mesh from an OBJ file",
            build: mesh,
        },
    ],
};

fn sphere(p: &mut Params) -> Result<ShapeDesc> {
    let center = p.vec3_or("center", Vec3::ZERO)?;
    let radius = p.positive_or("radius", 1.0)? as f32;
    let t = Transform::from_params(p, "to_world")?;
    Ok(ShapeDesc::Sphere(Sphere::new(center, radius, &t)))
}

fn rectangle(p: &mut Params) -> Result<ShapeDesc> {
    let t = Transform::from_params(p, "to_world")?;
    Ok(ShapeDesc::Rect(Rectangle::new(&t)))
}

fn mesh(p: &mut Params) -> Result<ShapeDesc> {
    let file = p.file_path("file")?;
    let t = Transform::from_params(p, "to_world")?;
    let m = Mesh::load_obj(&file, &t).map_err(|e| p.error_at("file", &e.to_string()))?;
    Ok(ShapeDesc::Mesh(m))
}
