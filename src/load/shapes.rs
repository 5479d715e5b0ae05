//! Shape plugins: `sphere`, `rectangle` and `mesh` (OBJ through tobj), and the keys every entry
//! of the scene's `shapes` list takes.
//!
//! Parameters (every shape):
//! - `to_world` (list of steps, default `{}`, the identity): `scale`, `rotate`, `translate`,
//!   `matrix` or `look_at` steps applied to points in the order written (see
//!   [`crate::geometry::transform`]).
//! - `material` (a material name or an inline material table, default a grey `lambert`; read by
//!   the scene loader; on an area light's shape the default is none: black).
//! - `tangent` (degrees, a direction {x, y, z} or a frame map, default none) and `frame_map`
//!   (a frame map, default none): the shading-frame settings (see [`crate::scene::shading`]).
//!
//! Per shape:
//! - `sphere`: `center` ({x, y, z}, default {0, 0, 0}), `radius` (number > 0, default 1).
//! - `rectangle`: no further parameters: the square [−1, 1]² in the xy plane, normal +z.
//! - `mesh`: `file` (file name, required: an OBJ file relative to the scene's folder).

use crate::geometry::mesh::Mesh;
use crate::geometry::rectangle::Rectangle;
use crate::geometry::sphere::Sphere;
use crate::geometry::transform::Transform;
use crate::geometry::transform::TO_WORLD_STEP;
use crate::params::Params;
use crate::params::{Default, Entry, Kind, Param, Range, Registry, Schema, Type};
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

static STEP: Type = Type::Table(&TO_WORLD_STEP);
/// What a `to_world` key accepts: a list of steps, or one step.
pub static TO_WORLD_TYPES: [Type; 2] = [Type::List(&STEP), Type::Table(&TO_WORLD_STEP)];
static MATERIAL_TYPES: [Type; 2] = [Type::Str, Type::Plugin(Kind::Material)];
static TANGENT_TYPES: [Type; 3] = [
    Type::Number(Range::ANY),
    Type::Vec3,
    Type::OneOf(&crate::framemap::PARAM_TYPES),
];

const TO_WORLD: Param = Param::new(
    "to_world",
    Type::OneOf(&TO_WORLD_TYPES),
    Default::Computed("{} (the identity)"),
    "the shape's placement: steps applied to points in the order written",
);

/// What a `material` key accepts.
pub const MATERIAL_TYPE: Type = Type::OneOf(&MATERIAL_TYPES);

const MATERIAL: Param = Param::new(
    "material",
    MATERIAL_TYPE,
    Default::Computed("a grey lambert"),
    "the surface's material: a name from materials, or a material table",
);
const TANGENT: Param = Param::optional(
    "tangent",
    Type::OneOf(&TANGENT_TYPES),
    "tangent override: degrees about the normal, a world direction, or a frame map",
);
const FRAME_MAP: Param = Param::optional(
    "frame_map",
    Type::OneOf(&crate::framemap::PARAM_TYPES),
    "perturbs the shading frame (tangent and normal) over the surface",
);

/// The keys every shape takes (declared by the registry).
pub static COMMON: [Param; 1] = [TO_WORLD];

/// The keys an entry of the scene's `shapes` list takes besides its plugin's (read by the
/// scene loader).
pub static ENTRY_KEYS: [Param; 3] = [MATERIAL, TANGENT, FRAME_MAP];

/// The keys of a shape in `shapes`, for the docs: [`ENTRY_KEYS`] and [`COMMON`].
pub static SHAPE_KEYS: Schema = Schema {
    name: "shape_keys",
    title: "Keys of every shape",
    doc: "what every entry of `shapes` takes besides its plugin's own parameters",
    params: &[MATERIAL, TANGENT, FRAME_MAP, TO_WORLD],
    example: r#"{ type = "sphere", material = "silk", tangent = 30,
  to_world = { {rotate = {1, 0, 0, -90}}, {translate = {0, 1, 0}} } }"#,
};

/// Every shape plugin, by scene name.
pub static SHAPES: Registry<ShapeDesc> = Registry {
    kind: Kind::Shape,
    common: &COMMON,
    entries: &[
        Entry {
            name: "sphere",
            doc: "analytic sphere (pole +z)",
            params: &[
                Param::new(
                    "center",
                    Type::Vec3,
                    Default::Numbers(&[0.0, 0.0, 0.0]),
                    "the centre, before to_world",
                ),
                Param::number("radius", Range::POSITIVE, 1.0, "the sphere's radius"),
            ],
            example: r#"{ type = "sphere", center = {0, 1, 0}, radius = 1 }"#,
            source: file!(),
            build: sphere,
        },
        Entry {
            name: "rectangle",
            doc: "the square [-1,1]² in the xy plane, normal +z",
            params: &[],
            example: r#"{ type = "rectangle", to_world = { {scale = 2}, {rotate = {1, 0, 0, -90}} } }"#,
            source: file!(),
            build: rectangle,
        },
        Entry {
            name: "mesh",
            doc: "triangle mesh from an OBJ file",
            params: &[Param::required(
                "file",
                Type::File,
                "the OBJ file (normals and uvs are taken from it)",
            )],
            example: r#"{ type = "mesh", file = "meshes/torus.obj" }"#,
            source: file!(),
            build: mesh,
        },
    ],
};

fn sphere(p: &mut Params) -> Result<ShapeDesc> {
    let center = p.vec3("center")?;
    let radius = p.number("radius")? as f32;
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
