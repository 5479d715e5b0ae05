//! `rotate`: turns the tangent about the normal by a constant or a mapped angle (an anisotropy
//! rotation map).
//!
//! Parameters:
//! - `angle` (default 0): the rotation of the tangent towards the binormal, in degrees — a number;
//!   a Lua function `function(u, v) return degrees end` (baked at load on `resolution`² texels,
//!   interpolated as unit vectors so 359° and 1° blend through 0°; or evaluated per shading point
//!   with `mode = "exact"`); or a color map (e.g. `{ type = "image", file = "aniso.png" }`) whose
//!   red channel times `scale` gives the degrees.
//! - `scale` (number, default 360): degrees per unit of a color map's red channel.
//! - `resolution` (integer, default 512): texels per side when a Lua angle is baked.
//! - `mode` (`"bake"` or `"exact"`, default `"bake"`): how a Lua angle is evaluated.

use super::baked::Baked;
use super::{rotated_tangent, FrameMap, FrameMapRef};
use crate::math::{Vec2, Vec3};
use crate::scene::exact::ThreadFunction;
use crate::scene::params::Params;
use crate::scene::value::Value;
use crate::script::Sandbox;
use crate::texture::Texture;
use anyhow::{anyhow, Result};
use mlua::MultiValue;
use std::sync::Arc;

/// A constant rotation of the tangent.
pub struct Rotate {
    tangent: Vec3,
}

/// A rotation read from a color map's red channel.
pub struct Mapped {
    map: Texture,
    scale: f32,
}

/// A rotation computed by Lua at every shading point.
pub struct Exact {
    func: ThreadFunction,
}

/// Builds a rotation from its parameters.
pub fn build(p: &mut Params) -> Result<FrameMapRef> {
    let is_fn = match p.peek("angle") {
        Some(Value::Function(_)) => true,
        Some(Value::Table(t)) => t.contains_key("fn"),
        _ => false,
    };
    if is_fn {
        return lua_angle(p);
    }
    if matches!(p.peek("angle"), Some(Value::Table(_))) {
        let map = p.texture_or("angle", crate::math::Rgb::ZERO, f32::MAX)?;
        let scale = p.number_or("scale", 360.0)? as f32;
        return Ok(Arc::new(Mapped { map, scale }));
    }
    let angle = p.number_or("angle", 0.0)? as f32;
    Ok(Arc::new(Rotate {
        tangent: rotated_tangent(angle.to_radians()),
    }))
}

/// A Lua angle: the bare function, or `{ fn = …, mode = …, resolution = … }` at `angle`.
fn lua_angle(p: &mut Params) -> Result<FrameMapRef> {
    let (f, mut opts, path) = match p.take("angle").expect("peeked") {
        Value::Function(f) => (f, None, p.key_path("angle")),
        Value::Table(t) => {
            let mut o = Params::new(p.file(), &p.key_path("angle"), t).inherit(p);
            let path = o.key_path("fn");
            match o.take("fn") {
                Some(Value::Function(f)) => (f, Some(o), path),
                _ => return Err(o.error_at("fn", "expected a Lua function")),
            }
        }
        _ => unreachable!("peeked a function or a table"),
    };
    let (mode, res) = match opts.as_mut() {
        Some(o) => {
            let mode = o.choice("mode", &["bake", "exact"])?;
            let res = o.integer_or("resolution", 512, 1, 16384)? as usize;
            o.finish()?;
            (mode, res)
        }
        None => (
            p.choice("mode", &["bake", "exact"])?,
            p.integer_or("resolution", 512, 1, 16384)? as usize,
        ),
    };
    let ctx = p.lua().cloned().ok_or_else(|| {
        anyhow!(
            "{}: {path}: Lua angles need a scene loaded by Lustre",
            p.file()
        )
    })?;
    let degrees_at = |sandbox: &Sandbox, f: &mlua::Function, uv: Vec2| -> Result<f32> {
        let r: MultiValue = sandbox.call(f, (uv.x, uv.y))?;
        match r.iter().next() {
            Some(mlua::Value::Number(x)) if x.is_finite() => Ok(*x as f32),
            Some(mlua::Value::Integer(i)) => Ok(*i as f32),
            other => Err(anyhow!(
                "{}: {path}: at (u, v) = ({}, {}): an angle map must return finite degrees, got {}",
                p.file(),
                uv.x,
                uv.y,
                other.map_or("nothing".into(), |v| format!("{v:?}"))
            )),
        }
    };
    if mode == "exact" {
        degrees_at(&ctx.sandbox, &f, Vec2::splat(0.5))?;
        return Ok(Arc::new(Exact {
            func: ThreadFunction::new(ctx.origin_of(&path)),
        }));
    }
    let texels = ctx.bake(&f, &path, res, |sb, f, uv| {
        Ok((
            rotated_tangent(degrees_at(sb, f, uv)?.to_radians()),
            Vec3::Z,
        ))
    })?;
    Ok(Baked::from_texels(res, res, texels).into_ref())
}

impl FrameMap for Rotate {
    fn eval(&self, _uv: Vec2, _p: Vec3) -> (Vec3, Vec3) {
        (self.tangent, Vec3::Z)
    }
}

impl FrameMap for Mapped {
    fn eval(&self, uv: Vec2, _p: Vec3) -> (Vec3, Vec3) {
        let deg = self.map.at(uv).x * self.scale;
        (rotated_tangent(deg.to_radians()), Vec3::Z)
    }
}

impl FrameMap for Exact {
    fn eval(&self, uv: Vec2, _p: Vec3) -> (Vec3, Vec3) {
        let deg = self
            .func
            .with(
                |sb, f| match sb.call::<MultiValue>(f, (uv.x, uv.y)).ok()?.iter().next() {
                    Some(mlua::Value::Number(x)) => Some(*x as f32),
                    Some(mlua::Value::Integer(i)) => Some(*i as f32),
                    _ => None,
                },
            )
            .flatten();
        match deg {
            Some(d) => (rotated_tangent(d.to_radians()), Vec3::Z),
            None => (Vec3::ZERO, Vec3::ZERO), // counted as a fallback by the caller
        }
    }
}
