//! Shape plugins: `sphere`, `rectangle`, `cylinder`, `tube` and `mesh` (an OBJ file through
//! tobj, or inline data), and the keys every entry of the scene's `shapes` list takes.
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
//! - `cylinder`: `radius` (number > 0, default 1); `p0`, `p1` ({x, y, z}, default none: the
//!   axis runs along local +z from z = 0 to z = 1). Open ends. u = φ/2π around (from local +x,
//!   or from an arbitrary direction around p1 − p0), v along (0 at p0). The shading tangent runs
//!   along the axis: hits report ∂p/∂v as `dpdu` (see [`crate::geometry::cylinder`]), so
//!   anisotropic materials see x along the fibre, and `tangent` overrides and frame maps start
//!   from the axis.
//! - `tube`: `points` (list of {x, y, z}, required); `radius` (number > 0 or semi-axes {a, b},
//!   default 0.1); `radii` (list of numbers or {a, b}, one per point, default none: `radius`
//!   everywhere); `curve` ("smooth" = centripetal Catmull–Rom through the points, or
//!   "polyline" with mitred joints; default "smooth"); `closed` (boolean, default false);
//!   `up` ({x, y, z}, default {0, 0, 1}: the a axis of an elliptical section, projected
//!   perpendicular to the curve); `sides` (integer in [3, 1024], default 24: vertices around);
//!   `steps` (integer in [1, 256], default 8: rings per span of a smooth curve). A swept
//!   triangle mesh with smooth normals and tangents along the curve (see
//!   [`crate::geometry::tube`]); u around, v along.
//! - `mesh`: `file` (file name: an OBJ file relative to the scene's folder) or inline data
//!   (see [`super::inline_mesh`]): `positions`, `indices` (0-based triples), and optionally
//!   `normals`, `uvs`, `tangents`, each a flat list of numbers or a list of tuples.

use super::inline_mesh;
use crate::geometry::bvh::GeometryBuilder;
use crate::geometry::cylinder::Cylinder;
use crate::geometry::mesh::Mesh;
use crate::geometry::rectangle::Rectangle;
use crate::geometry::sphere::Sphere;
use crate::geometry::transform::Transform;
use crate::geometry::transform::TO_WORLD_STEP;
use crate::geometry::tube::{Curve, Tube};
use crate::math::{Vec2, Vec3};
use crate::params::value::Value;
use crate::params::Params;
use crate::params::{Default, Entry, Kind, Param, Range, Registry, Schema, Type};
use anyhow::Result;

/// A shape, built but not yet placed in the BVH.
pub enum ShapeDesc {
    /// A sphere.
    Sphere(Sphere),
    /// A rectangle.
    Rect(Rectangle),
    /// A triangle mesh (tubes and inline meshes too).
    Mesh(Mesh),
    /// An open cylinder.
    Cylinder(Cylinder),
}

impl ShapeDesc {
    /// Adds the shape to `geo` (a scene's or a tile's); returns its shape index.
    pub fn add_to(self, geo: &mut GeometryBuilder) -> u32 {
        match self {
            ShapeDesc::Sphere(s) => geo.add_sphere(s),
            ShapeDesc::Rect(r) => geo.add_rect(r),
            ShapeDesc::Mesh(m) => geo.add_mesh(m),
            ShapeDesc::Cylinder(c) => geo.add_cylinder(c),
        }
    }
}

static POINT: Type = Type::Vec3;
static RADIUS_TYPES: [Type; 2] = [Type::Number(Range::POSITIVE), Type::Numbers(2, "{a, b}")];
const RADIUS_TYPE: Type = Type::OneOf(&RADIUS_TYPES);
static RADIUS_ITEM: Type = RADIUS_TYPE;
static NUMBER: Type = Type::Number(Range::ANY);
static TRIPLE: Type = Type::Numbers(3, "{x, y, z}");
static PAIR: Type = Type::Numbers(2, "{u, v}");
static TRIPLES: [Type; 2] = [Type::List(&NUMBER), Type::List(&TRIPLE)];
static PAIRS: [Type; 2] = [Type::List(&NUMBER), Type::List(&PAIR)];
static INDEX_TRIPLE: Type = Type::Numbers(3, "{i, j, k}");
static INDICES: [Type; 2] = [Type::List(&NUMBER), Type::List(&INDEX_TRIPLE)];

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
            params: &[
                Param::optional(
                    "file",
                    Type::File,
                    "the OBJ file (normals and uvs are taken from it); or give inline data",
                ),
                Param::optional(
                    "positions",
                    Type::OneOf(&TRIPLES),
                    "inline vertex positions: flat {x1, y1, z1, x2, …} or {{x, y, z}, …}",
                ),
                Param::optional(
                    "indices",
                    Type::OneOf(&INDICES),
                    "inline triangles as 0-based vertex indices: flat {i1, j1, k1, …} or {{i, j, k}, …}",
                ),
                Param::optional(
                    "normals",
                    Type::OneOf(&TRIPLES),
                    "inline per-vertex shading normals, flat or triples (default: flat shading)",
                ),
                Param::optional(
                    "uvs",
                    Type::OneOf(&PAIRS),
                    "inline per-vertex uvs, flat or pairs (default: barycentrics)",
                ),
                Param::optional(
                    "tangents",
                    Type::OneOf(&TRIPLES),
                    "inline per-vertex tangents, flat or triples (default: from the uvs when needed)",
                ),
            ],
            example: r#"{ type = "mesh", file = "meshes/torus.obj" }"#,
            source: file!(),
            build: mesh,
        },
        Entry {
            name: "cylinder",
            doc: "open cylinder (axis local +z from z = 0 to 1, or p0 to p1); tangent along the axis",
            params: &[
                Param::number("radius", Range::POSITIVE, 1.0, "the cylinder's radius"),
                Param::optional(
                    "p0",
                    Type::Vec3,
                    "the axis's start (with p1; default: the local origin)",
                ),
                Param::optional(
                    "p1",
                    Type::Vec3,
                    "the axis's end (with p0; default: local {0, 0, 1})",
                ),
            ],
            example: r#"{ type = "cylinder", p0 = {-1, 0.3, 0}, p1 = {1, 0.3, 0}, radius = 0.3 }"#,
            source: file!(),
            build: cylinder,
        },
        Entry {
            name: "tube",
            doc: "round or elliptical tube swept along a smooth curve (centripetal Catmull–Rom) or a polyline through points; tangent along the curve",
            params: &[
                Param::required(
                    "points",
                    Type::List(&POINT),
                    "the points the tube's axis passes through, in the shape's frame",
                ),
                Param::new(
                    "radius",
                    RADIUS_TYPE,
                    Default::Number(0.1),
                    "the cross-section: a radius, or semi-axes {a, b} (a along up)",
                ),
                Param::optional(
                    "radii",
                    Type::List(&RADIUS_ITEM),
                    "one radius (or {a, b}) per point, instead of radius",
                ),
                Param::choice(
                    "curve",
                    &["smooth", "polyline"],
                    "smooth (centripetal Catmull–Rom through the points) or polyline (mitred joints)",
                ),
                Param::bool("closed", false, "whether the curve returns to its first point"),
                Param::new(
                    "up",
                    Type::Vec3,
                    Default::Numbers(&[0.0, 0.0, 1.0]),
                    "the direction of the section's a axis, projected perpendicular to the curve",
                ),
                Param::integer(
                    "sides",
                    Range::closed(3.0, 1024.0),
                    24,
                    "vertices around each ring",
                ),
                Param::integer(
                    "steps",
                    Range::closed(1.0, 256.0),
                    8,
                    "rings per span between consecutive points (smooth curves)",
                ),
            ],
            example: r#"{ type = "tube", points = { {-1, 0, 0}, {0, 0.5, 0.3}, {1, 0, 0} }, radius = 0.15 }"#,
            source: file!(),
            build: tube,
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
    let inline = inline_mesh::KEYS.iter().find(|k| p.peek(k).is_some());
    match (p.peek("file").is_some(), inline) {
        (true, Some(k)) => Err(p.error_at(
            k,
            "give either file (an OBJ file) or inline data (positions, indices, …), not both",
        )),
        (true, None) => {
            let file = p.file_path("file")?;
            let t = Transform::from_params(p, "to_world")?;
            let m = Mesh::load_obj(&file, &t).map_err(|e| p.error_at("file", &e.to_string()))?;
            Ok(ShapeDesc::Mesh(m))
        }
        (false, Some(_)) => {
            let t = Transform::from_params(p, "to_world")?;
            Ok(ShapeDesc::Mesh(inline_mesh::read(p, &t)?))
        }
        (false, None) => Err(p.error_at(
            "file",
            "a mesh needs file (an OBJ file) or inline positions and indices; missing",
        )),
    }
}

fn cylinder(p: &mut Params) -> Result<ShapeDesc> {
    let radius = p.number("radius")? as f32;
    let ends = (p.vec3_opt("p0")?, p.vec3_opt("p1")?);
    let t = Transform::from_params(p, "to_world")?;
    let (p0, p1) = match ends {
        (Some(a), Some(b)) => (a, b),
        (None, None) => (Vec3::ZERO, Vec3::Z),
        (Some(_), None) => return Err(p.error_at("p1", "p0 is given: give p1 too; missing")),
        (None, Some(_)) => return Err(p.error_at("p0", "p1 is given: give p0 too; missing")),
    };
    if p0 == p1 {
        return Err(p.error_at("p1", "equals p0: the axis needs a length"));
    }
    let c = Cylinder::between(p0, p1, radius, &t).ok_or_else(|| {
        p.error_at(
            "to_world",
            "the cylinder is degenerate once placed (a singular transform, or too small for f32)",
        )
    })?;
    Ok(ShapeDesc::Cylinder(c))
}

/// A list at `key` whose items `item` reads (with the item's key path for errors).
fn list<T>(
    p: &mut Params,
    key: &str,
    mut item: impl FnMut(&Params, &str, &Value) -> Result<T>,
) -> Result<Option<Vec<T>>> {
    match p.take(key) {
        None => Ok(None),
        Some(Value::List(items)) => items
            .iter()
            .enumerate()
            .map(|(i, v)| item(p, &format!("{key}[{}]", i + 1), v))
            .collect::<Result<Vec<T>>>()
            .map(Some),
        Some(v) => Err(p.invalid(key, &v.show())),
    }
}

/// Finite numbers from a list value of length `n`, or `None`.
fn finite(v: &Value, n: usize) -> Option<Vec<f32>> {
    match v {
        Value::List(l) if l.len() == n => l
            .iter()
            .map(|x| match x {
                Value::Number(x) if x.is_finite() => Some(*x as f32),
                _ => None,
            })
            .collect(),
        _ => None,
    }
}

fn tube(p: &mut Params) -> Result<ShapeDesc> {
    let points = list(p, "points", |p, key, v| match finite(v, 3) {
        Some(c) => Ok(Vec3::new(c[0], c[1], c[2])),
        None => Err(p.error_at(
            key,
            &format!("expected a point {{x, y, z}}, got {}", v.show()),
        )),
    })?
    .ok_or_else(|| p.missing("points"))?;
    if p.peek("radii").is_some() && p.peek("radius").is_some() {
        return Err(p.error_at(
            "radii",
            "give either radius (one for all points) or radii (one per point), not both",
        ));
    }
    let radius = p.pair("radius")?;
    let radii = list(p, "radii", |p, key, v| {
        let r = match v {
            Value::Number(x) if x.is_finite() => Some(Vec2::splat(*x as f32)),
            _ => finite(v, 2).map(|c| Vec2::new(c[0], c[1])),
        };
        match r {
            Some(r) if r.min_element() > 0.0 => Ok(r),
            _ => Err(p.error_at(
                key,
                &format!(
                    "expected a radius > 0 or semi-axes {{a, b}} > 0, got {}",
                    v.show()
                ),
            )),
        }
    })?;
    let curve = match p.choice("curve")?.as_str() {
        "polyline" => Curve::Polyline,
        _ => Curve::Smooth,
    };
    let n = points.len();
    let spec = Tube {
        radii: radii.unwrap_or_else(|| vec![radius; n]),
        points,
        curve,
        closed: p.bool("closed")?,
        up: p.vec3("up")?,
        sides: p.integer("sides")? as u32,
        steps: p.integer("steps")? as u32,
    };
    let t = Transform::from_params(p, "to_world")?;
    let m = spec.sweep(&t).map_err(|e| p.error_at(&e.key, &e.msg))?;
    Ok(ShapeDesc::Mesh(m))
}
