//! Light plugins.
//!
//! - `point`: `position` ({x, y, z}, default {0, 0, 0}), `intensity` (color in W/sr, default
//!   {1, 1, 1}).
//! - `area`: `shape` (a `rectangle` or `sphere` table, required; it may carry a `material`,
//!   default none: the emitter reflects nothing), `radiance` (color, default {1, 1, 1});
//!   one-sided, emitting along the shape's normal.
//! - `constant`: `radiance` (color, default {1, 1, 1}): a uniform environment.

use super::shapes::{ShapeDesc, SHAPES};
use crate::math::{Rgb, Vec3};
use crate::params::value::Value;
use crate::params::Params;
use crate::params::{Default, Entry, Kind, Param, Range, Registry, Type};
use anyhow::Result;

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
    ],
};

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
