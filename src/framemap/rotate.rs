//! `rotate`: turns the tangent about the normal by a constant or a mapped angle (an anisotropy
//! rotation map).
//!
//! Parameters:
//! - `angle` (default 0): the rotation of the tangent towards the binormal, in degrees — a number;
//!   a Lua function `function(u, v) return degrees end` (baked at load on 512² texels,
//!   interpolated as unit vectors so 359° and 1° blend through 0°); a table
//!   `{ fn = function(u, v) … end, mode = "bake" | "exact", resolution = 512 }` to choose how the
//!   Lua angle is evaluated (`"exact"`: Lua at every shading point); or a color map (e.g.
//!   `{ type = "image", file = "aniso.png" }`) whose red channel times `scale` gives the degrees.
//! - `scale` (number, default 360): degrees per unit of a color map's red channel.

use super::baked::Baked;
use super::{rotated_tangent, FrameMap, FrameMapRef};
use crate::math::{Vec2, Vec3};
use crate::params::lua_fn::ThreadFunction;
use crate::params::value::Value;
use crate::params::Params;
use crate::params::{Default, Entry, Param, Range, Schema, Signature, Type};
use crate::script::Sandbox;
use crate::texture::Texture;
use crate::texture::TextureParams;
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

/// An angle map written in Lua.
pub static ANGLE_FN: Signature = Signature {
    human: "function(u, v) → degrees",
    alias: "lustre.AngleFunction",
    luals: "fun(u: number, v: number): number",
};

/// The `{ fn = … }` form of a Lua angle.
pub static ANGLE_TABLE: Schema = Schema {
    name: "lua_angle",
    title: "Lua angle tables",
    doc: "a rotation angle written in Lua, for `rotate`'s `angle`, with its options",
    params: &[
        Param::required(
            "fn",
            Type::Function(&ANGLE_FN),
            "the tangent's rotation in degrees at (u, v)",
        ),
        Param::choice(
            "mode",
            &["bake", "exact"],
            "sample once at load into a texture, or call Lua at every shading point",
        ),
        Param::integer(
            "resolution",
            Range::closed(1.0, 16384.0),
            512,
            "texels per side when baked",
        ),
    ],
    example: r#"{ fn = function(u, v) return 45 * math.sin(6.283 * u) end, mode = "exact" }"#,
};

static ANGLE_TYPES: [Type; 4] = [
    Type::Number(Range::ANY),
    Type::Function(&ANGLE_FN),
    Type::Table(&ANGLE_TABLE),
    Type::Texture(Range::NON_NEGATIVE),
];

/// The registered plugin and its parameters.
pub const ENTRY: Entry<FrameMapRef> = Entry {
    name: "rotate",
    doc: "rotates the tangent by a constant or a mapped angle (an anisotropy-rotation map)",
    params: &[
        Param::new(
            "angle",
            Type::OneOf(&ANGLE_TYPES),
            Default::Number(0.0),
            "rotation of the tangent towards the binormal, in degrees (a color map: red × scale)",
        ),
        Param::number(
            "scale",
            Range::ANY,
            360.0,
            "degrees per unit of a color map's red channel",
        ),
    ],
    example: r#"{ type = "rotate", angle = function(u, v) return 90 * v end }"#,
    source: file!(),
    build,
};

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
        let map = p.texture("angle")?;
        let scale = p.number("scale")? as f32;
        return Ok(Arc::new(Mapped { map, scale }));
    }
    let angle = p.number("angle")? as f32;
    Ok(Arc::new(Rotate {
        tangent: rotated_tangent(angle.to_radians()),
    }))
}

/// A Lua angle: the bare function, or `{ fn = …, mode = …, resolution = … }` at `angle`.
fn lua_angle(p: &mut Params) -> Result<FrameMapRef> {
    let (f, mut opts, path) = match p.take("angle").expect("peeked") {
        Value::Function(f) => (f, None, p.key_path("angle")),
        Value::Table(t) => {
            let mut o = Params::new(p.file(), &p.key_path("angle"), t)
                .inherit(p)
                .declare(ANGLE_TABLE.params);
            let path = o.key_path("fn");
            let f = o.function("fn")?;
            (f, Some(o), path)
        }
        _ => unreachable!("peeked a function or a table"),
    };
    let (mode, res) = match opts.as_mut() {
        Some(o) => {
            let mode = o.choice("mode")?;
            let res = o.integer("resolution")? as usize;
            o.finish()?;
            (mode, res)
        }
        // A bare function: the frame map's own `mode` and `resolution` if the caller left them
        // (the scene loader reads them first, so there they are the defaults: bake at 512²).
        None => (
            p.choice_opt("mode")?.unwrap_or_else(|| "bake".into()),
            p.integer_opt("resolution")?.unwrap_or(512) as usize,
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
            func: ctx.function(&path),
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
