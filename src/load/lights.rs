//! Light plugins.
//!
//! - `point`: `position` ({x, y, z}, default {0, 0, 0}), `intensity` (color in W/sr, default
//!   {1, 1, 1}).
//! - `area`: `shape` (a `rectangle` or `sphere` table, required; it may carry a `material`,
//!   default none: the emitter reflects nothing), `radiance` (color, default {1, 1, 1});
//!   one-sided, emitting along the shape's normal.
//! - `constant`: `radiance` (color, default {1, 1, 1}): a uniform environment.
//! - `spot`: `position` ({x, y, z}) and `target` ({x, y, z}), or `to_world` (steps; the light
//!   sits at the local origin and points along local +z, as Mitsuba 3), `up` ({x, y, z}, default
//!   {0, 1, 0}, with `target`), `intensity` (color in W/sr on the axis, default {1, 1, 1}),
//!   `cutoff_angle` (degrees in (0, 90), default 20), `beam_width` (degrees in (0, cutoff],
//!   default ¾ of the cutoff): full intensity within the beam width, falling linearly in angle to
//!   zero at the cutoff.
//! - `directional`: `direction` ({x, y, z}, default {0, 0, 1}, the direction light travels),
//!   `irradiance` (color in W/m², default {1, 1, 1}): light from infinity, as Mitsuba 3.
//! - `envmap`: `file` (PNG or EXR, required: a latitude–longitude image), `scale` (number ≥ 0,
//!   default 1: multiplies the radiance), `to_world` (rotation steps, default none): an
//!   environment map in Mitsuba 3's orientation (+y up; see [`crate::light::envmap`]).

use super::shapes::{ShapeDesc, SHAPES};
use crate::film::output;
use crate::geometry::transform::Transform;
use crate::light::envmap::Envmap;
use crate::light::{Cone, Light};
use crate::math::{Rgb, Vec3};
use crate::params::value::Value;
use crate::params::Params;
use crate::params::{Default, Entry, Kind, Param, Range, Registry, Type};
use anyhow::Result;
use std::sync::Arc;

/// A light before its shape is placed in the scene.
pub enum LightDesc {
    /// A point light.
    Point {
        /// Position.
        position: Vec3,
        /// W/sr.
        intensity: Rgb,
    },
    /// An area light with its shape and the shape's optional material.
    Area {
        /// The emitting shape.
        shape: Box<ShapeDesc>,
        /// Material of the emitter's surface (`None` = black).
        material: Option<(String, Value)>,
        /// Emitted radiance.
        radiance: Rgb,
    },
    /// A constant environment.
    Constant {
        /// Radiance.
        radiance: Rgb,
    },
    /// An environment map.
    Envmap(Arc<Envmap>),
    /// A light complete as read (spot, directional): nothing to place in the scene.
    Ready(Light),
}

const RADIANCE: Param = Param::new(
    "radiance",
    Type::Color(Range::NON_NEGATIVE),
    Default::Numbers(&[1.0, 1.0, 1.0]),
    "emitted radiance (linear RGB)",
);

/// The keys an area light's shape takes besides its plugin's.
pub static AREA_SHAPE_KEYS: [Param; 1] = [Param::new(
    "material",
    super::shapes::MATERIAL_TYPE,
    Default::Computed("none: the emitter reflects nothing"),
    "the emitter's material: a name from materials, or a material table",
)];

/// Every light plugin, by scene name.
pub static LIGHTS: Registry<LightDesc> = Registry {
    kind: Kind::Light,
    common: &[],
    entries: &[
        Entry {
            name: "point",
            doc: "isotropic point light (intensity in W/sr)",
            params: &[
                Param::new(
                    "position",
                    Type::Vec3,
                    Default::Numbers(&[0.0, 0.0, 0.0]),
                    "where the light is",
                ),
                Param::new(
                    "intensity",
                    Type::Color(Range::NON_NEGATIVE),
                    Default::Numbers(&[1.0, 1.0, 1.0]),
                    "radiant intensity in W/sr (linear RGB)",
                ),
            ],
            example: r#"{ type = "point", position = {3, 3, 2}, intensity = {12, 12, 12} }"#,
            source: file!(),
            build: point,
        },
        Entry {
            name: "area",
            doc: "one-sided area light on a rectangle or sphere",
            params: &[
                Param::required(
                    "shape",
                    Type::Plugin(Kind::Shape),
                    "the emitting rectangle or sphere (it may carry a material)",
                ),
                RADIANCE,
            ],
            example: r#"{ type = "area", radiance = {8, 8, 8},
  shape = { type = "rectangle", to_world = { {scale = 0.5}, {rotate = {1, 0, 0, 90}}, {translate = {0, 3, 0}} } } }"#,
            source: file!(),
            build: area,
        },
        Entry {
            name: "constant",
            doc: "uniform environment radiance",
            params: &[RADIANCE],
            example: r#"{ type = "constant", radiance = {0.1, 0.1, 0.12} }"#,
            source: file!(),
            build: constant,
        },
        Entry {
            name: "spot",
            doc: "a point light with a cone (Mitsuba 3's spot), aimed by position and target",
            params: &[
                Param::optional("position", Type::Vec3, "where the light is (with target)"),
                Param::optional("target", Type::Vec3, "the point the axis aims at"),
                Param::new(
                    "up",
                    Type::Vec3,
                    Default::Numbers(&[0.0, 1.0, 0.0]),
                    "which way the light's local +y leans (with target)",
                ),
                Param::new(
                    "to_world",
                    Type::OneOf(&super::shapes::TO_WORLD_TYPES),
                    Default::Computed("none: at the origin, aimed along +z"),
                    "placement instead of position and target (the axis is local +z)",
                ),
                Param::new(
                    "intensity",
                    Type::Color(Range::NON_NEGATIVE),
                    Default::Numbers(&[1.0, 1.0, 1.0]),
                    "radiant intensity on the axis in W/sr (linear RGB)",
                ),
                Param::new(
                    "cutoff_angle",
                    Type::Number(Range::open(0.0, 90.0)),
                    Default::Number(20.0),
                    "half-angle of the cone, degrees: no light beyond",
                ),
                Param::new(
                    "beam_width",
                    Type::Number(Range::left_open(0.0, 90.0)),
                    Default::Computed("¾ of cutoff_angle"),
                    "half-angle of full intensity, degrees (at most cutoff_angle)",
                ),
            ],
            example: r#"{ type = "spot", position = {2, 4, 2}, target = {0, 0, 0},
  intensity = {40, 40, 40}, cutoff_angle = 25 }"#,
            source: file!(),
            build: spot,
        },
        Entry {
            name: "directional",
            doc: "parallel light from infinity (irradiance in W/m²)",
            params: &[
                Param::new(
                    "direction",
                    Type::Vec3,
                    Default::Numbers(&[0.0, 0.0, 1.0]),
                    "the direction the light travels in",
                ),
                Param::new(
                    "irradiance",
                    Type::Color(Range::NON_NEGATIVE),
                    Default::Numbers(&[1.0, 1.0, 1.0]),
                    "irradiance on a surface facing the light, W/m² (linear RGB)",
                ),
            ],
            example: r#"{ type = "directional", direction = {-1, -2, -1}, irradiance = {3, 3, 3} }"#,
            source: file!(),
            build: directional,
        },
        Entry {
            name: "envmap",
            doc: "an environment map: radiance at infinity from a latitude–longitude image",
            params: &[
                Param::required(
                    "file",
                    Type::File,
                    "the image (PNG or EXR), latitude–longitude",
                ),
                Param::new(
                    "scale",
                    Type::Number(Range::closed(0.0, 1e9)),
                    Default::Number(1.0),
                    "multiplies the radiance",
                ),
                Param::new(
                    "to_world",
                    Type::OneOf(&super::shapes::TO_WORLD_TYPES),
                    Default::Computed("none: +y up, as Mitsuba 3"),
                    "rotation steps that turn the map",
                ),
            ],
            example: r#"{ type = "envmap", file = "sky.exr", scale = 1.5,
  to_world = { {rotate = {0, 1, 0, 90}} } }"#,
            source: file!(),
            build: envmap,
        },
    ],
};

fn spot(p: &mut Params) -> Result<LightDesc> {
    let intensity = p.color("intensity")?;
    let cutoff = p.number("cutoff_angle")? as f32;
    let beam = match p.number_opt("beam_width")? {
        Some(b) if b as f32 > cutoff => {
            return Err(p.error_at(
                "beam_width",
                &format!("the beam width ({b}°) cannot exceed cutoff_angle ({cutoff}°)"),
            ))
        }
        Some(b) => b as f32,
        None => cutoff * 0.75,
    };
    let (position, target) = (p.vec3_opt("position")?, p.vec3_opt("target")?);
    let up = p.vec3("up")?;
    let placed = p.has("to_world");
    let m = match (position, target, placed) {
        (Some(o), Some(t), false) => {
            crate::geometry::transform::look_at(o, t, up).ok_or_else(|| {
                p.error_at(
                    "target",
                    "position and target must differ, and up must not be parallel to the axis",
                )
            })?
        }
        (None, None, _) => Transform::from_params(p, "to_world")?.m,
        _ => {
            return Err(p.error_at(
                "position",
                "give position and target together, or to_world alone",
            ))
        }
    };
    // The frame: the axis is local +z, whatever scale to_world has.
    let axes = glam::Mat3::from(m.matrix3);
    let frame = axes
        .z_axis
        .try_normalize()
        .and_then(|z| crate::math::Frame::from_tangent_normal(axes.x_axis, z))
        .ok_or_else(|| p.error_at("to_world", "the light's frame is degenerate"))?;
    let to_world = glam::Mat3::from_cols(frame.t, frame.b, frame.n);
    Ok(LightDesc::Ready(Light::Spot {
        position: Vec3::from(m.translation),
        to_local: to_world.transpose(),
        intensity,
        cone: Cone::new(cutoff, beam),
    }))
}

fn directional(p: &mut Params) -> Result<LightDesc> {
    let d = p.vec3("direction")?;
    let direction = d
        .try_normalize()
        .ok_or_else(|| p.error_at("direction", "the direction is zero"))?;
    Ok(LightDesc::Ready(Light::Directional {
        direction,
        irradiance: p.color("irradiance")?,
    }))
}

fn envmap(p: &mut Params) -> Result<LightDesc> {
    let scale = p.number("scale")? as f32;
    let path = p.file_path("file")?;
    let t = Transform::from_params(p, "to_world")?;
    let m = glam::Mat3::from(t.m.matrix3);
    let orthonormal = t
        .similarity_scale(1e-4)
        .is_some_and(|s| (s - 1.0).abs() < 1e-4)
        && m.determinant() > 0.0;
    if !orthonormal {
        return Err(p.error_at(
            "to_world",
            "an environment map can only be turned: use rotate (or look_at) steps, no scale or mirror",
        ));
    }
    let img = output::read(&path).map_err(|e| p.error_at("file", &format!("{e:#}")))?;
    let (w, h) = (img.width as usize, img.height as usize);
    if w < 2 || h < 2 {
        return Err(p.error_at(
            "file",
            &format!("an environment map needs at least 2 × 2 pixels, got {w} × {h}"),
        ));
    }
    let bad = img
        .pixels
        .iter()
        .filter(|c| !c.is_finite() || c.min_element() < 0.0)
        .count();
    if bad > 0 {
        return Err(p.error_at(
            "file",
            &format!("{bad} pixels are negative, NaN or infinite; radiance must be finite and ≥ 0"),
        ));
    }
    let texels = img.pixels.iter().map(|&c| c * scale).collect();
    Ok(LightDesc::Envmap(Arc::new(Envmap::new(w, h, texels, m))))
}

fn point(p: &mut Params) -> Result<LightDesc> {
    Ok(LightDesc::Point {
        position: p.vec3("position")?,
        intensity: p.color("intensity")?,
    })
}

fn area(p: &mut Params) -> Result<LightDesc> {
    let radiance = p.color("radiance")?;
    let mut sp = p.child("shape")?.ok_or_else(|| p.missing("shape"))?;
    sp.add_declarations(&AREA_SHAPE_KEYS);
    let material = sp.take("material").map(|v| (sp.key_path("material"), v));
    let shape = SHAPES.build(&mut sp, None)?;
    match &shape {
        ShapeDesc::Mesh(_) | ShapeDesc::Cylinder(_) => {
            return Err(sp.error_at("type", "area lights support rectangle and sphere shapes"))
        }
        ShapeDesc::Sphere(s) if s.radius.is_none() => {
            return Err(sp.error_at(
                "to_world",
                "a spherical area light needs a uniform scale (no ellipsoids)",
            ))
        }
        _ => {}
    }
    Ok(LightDesc::Area {
        shape: Box::new(shape),
        material,
        radiance,
    })
}

fn constant(p: &mut Params) -> Result<LightDesc> {
    Ok(LightDesc::Constant {
        radiance: p.color("radiance")?,
    })
}
