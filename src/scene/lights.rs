//! Light plugins.
//!
//! - `point`: `position` ({x,y,z}, default {0,0,0}), `intensity` (color in W/sr, default {1,1,1}).
//! - `area`: `shape` (a `rectangle` or `sphere` table, required; it may carry a `material`,
//!   default none: the emitter reflects nothing), `radiance` (color, default {1,1,1}); one-sided,
//!   emitting along the shape's normal.
//! - `constant`: `radiance` (color, default {1,1,1}): a uniform environment.

use super::shapes::{ShapeDesc, SHAPES};
use crate::math::{Rgb, Vec3};
use crate::plugin::{Entry, Registry};
use crate::scene::params::Params;
use crate::scene::value::Value;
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

/// Every light plugin, by scene name.
pub static LIGHTS: Registry<LightDesc> = Registry {
    kind: "light",
    entries: &[
        Entry {
            name: "point",
            doc: "isotropic point light (intensity in W/sr)",
            build: point,
        },
        Entry {
            name: "area",
            doc: "one-sided area light on a rectangle or sphere",
            build: area,
        },
        Entry {
            name: "constant",
            doc: "uniform environment radiance",
            build: constant,
        },
    ],
};

fn point(p: &mut Params) -> Result<LightDesc> {
    Ok(LightDesc::Point {
        position: p.vec3_or("position", Vec3::ZERO)?,
        intensity: p.color_or("intensity", Rgb::ONE)?,
    })
}

fn area(p: &mut Params) -> Result<LightDesc> {
    let radiance = p.color_or("radiance", Rgb::ONE)?;
    let mut sp = p
        .child("shape")?
        .ok_or_else(|| p.error_at("shape", "missing (a rectangle or sphere table)"))?;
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
        radiance: p.color_or("radiance", Rgb::ONE)?,
    })
}
