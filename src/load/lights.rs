//! Light plugins.
//!
//! - `point`: `position` ({x, y, z}, default {0, 0, 0}), `intensity` (color in W/sr, default
//!   {1, 1, 1}).
//! - `area`: `shape` (a `rectangle` or `sphere` table, required; it may carry a `material`,
//!   default none: the emitter reflects nothing), `radiance` (color, default {1, 1, 1});
//!   one-sided, emitting along the shape's normal.
//! - `constant`: `radiance` (color, default {1, 1, 1}): a uniform environment.
//! - `envmap`: `file` (PNG or EXR, required: a latitude–longitude image), `scale` (number ≥ 0,
//!   default 1: multiplies the radiance), `to_world` (rotation steps, default none): an
//!   environment map in Mitsuba 3's orientation (+y up; see [`crate::light::envmap`]).

use super::shapes::{ShapeDesc, SHAPES};
use crate::film::output;
use crate::geometry::transform::Transform;
use crate::light::envmap::Envmap;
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

fn envmap(p: &mut Params) -> Result<LightDesc> {
    let scale = p.number("scale")? as f32;
    let path = p.file_path("file")?;
    let t = Transform::from_params(p, "to_world")?;
    let m = glam::Mat3::from(t.m.matrix3);
    let c = [m.x_axis, m.y_axis, m.z_axis];
    let orthonormal = c.iter().all(|a| (a.length() - 1.0).abs() < 1e-4)
        && c[0].dot(c[1]).abs() < 1e-4
        && c[0].dot(c[2]).abs() < 1e-4
        && c[1].dot(c[2]).abs() < 1e-4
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
        ShapeDesc::Mesh(_) => {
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
