//! Color maps written in Lua: `function(u, v)` returning `r, g, b` (fastest), a table
//! `{r, g, b}`, or one grey number.
//!
//! As a color parameter: the bare function, or `{ fn = function(u, v) … end, mode = "bake",
//! resolution = 512 }`. Baked maps (the default) are sampled once at load on the texel centres
//! of a `resolution`² grid through the scene's VM and filtered bilinearly with wrap-around, so no
//! Lua runs while rendering; exact maps call Lua at every shading point, one VM per worker thread.

use super::texels::Texels;
use super::{ColorMap, ColorMapRef};
use crate::math::{Rgb, Vec2};
use crate::params::lua_field::{Evaluation, LuaField, MODE, RESOLUTION};
use crate::params::lua_fn::ThreadFunction;
use crate::params::Params;
use crate::params::{Param, Schema, Signature, Type};
use crate::script::Sandbox;
use anyhow::{anyhow, Result};
use mlua::{Function, MultiValue};
use std::sync::Arc;

/// Reads a Lua color-map result; `None` if it is not one of the accepted shapes.
pub fn parse_result(values: &MultiValue) -> Option<Rgb> {
    let num = |v: &mlua::Value| match v {
        mlua::Value::Number(x) => Some(*x as f32),
        mlua::Value::Integer(i) => Some(*i as f32),
        _ => None,
    };
    let v: Vec<&mlua::Value> = values.iter().collect();
    match v.as_slice() {
        [r, g, b, ..] if num(r).is_some() => Some(Rgb::new(num(r)?, num(g)?, num(b)?)),
        [mlua::Value::Table(t), ..] => {
            let c: Vec<f32> = (1..=3)
                .filter_map(|i| t.raw_get::<mlua::Value>(i).ok().as_ref().and_then(num))
                .collect();
            (c.len() == 3).then(|| Rgb::new(c[0], c[1], c[2]))
        }
        [x, ..] => num(x).map(Rgb::splat),
        [] => None,
    }
}

/// A color map written in Lua.
pub static COLOR_FN: Signature = Signature {
    human: "function(u, v) → r, g, b",
    alias: "lustre.ColorFunction",
    luals: "fun(u: number, v: number): number|number[], number?, number?",
};

/// The table form `{ fn = function(u, v) … end, … }`.
pub static TABLE: Schema = Schema {
    name: "lua_color_map",
    title: "Lua color map tables",
    doc: "a color map written in Lua, with its options (a bare function takes the defaults)",
    params: &[
        Param::required(
            "fn",
            Type::Function(&COLOR_FN),
            "the color at (u, v): r, g, b, a table {r, g, b} or one grey number",
        ),
        MODE,
        RESOLUTION,
        Param::optional("type", Type::Choice(&["lua"]), "may say \"lua\""),
    ],
    example: r#"{ fn = function(u, v) return 0.5 + 0.4 * math.sin(40 * u), 0.2, 0.3 end, resolution = 256 }"#,
};

/// Builds a Lua color map from a `{ fn = …, mode = …, resolution = … }` bag.
pub fn from_table(p: &mut Params, hi: f32) -> Result<ColorMapRef> {
    let f = p.function("fn")?;
    p.choice_opt("type")?;
    let evaluation = Evaluation::read_or_bake(p)?;
    let path = p.key_path("fn");
    build(p, &path, f, Some(evaluation), hi)
}

/// Builds the Lua color map `f` found at key path `path` (default mode: bake at 512²).
pub fn build(
    p: &Params,
    path: &str,
    f: Function,
    evaluation: Option<Evaluation>,
    hi: f32,
) -> Result<ColorMapRef> {
    let ctx = p.lua().ok_or_else(|| {
        anyhow!(
            "{}: {path}: Lua color maps need a scene loaded by Lustre",
            p.file()
        )
    })?;
    let field = LuaField::new(f, path);
    let defined = field.defined_at();
    let value_at = |sandbox: &Sandbox, f: &Function, uv: Vec2| -> Result<Rgb> {
        let r: MultiValue = sandbox.call(f, (uv.x, uv.y))?;
        match parse_result(&r) {
            Some(c) if c.is_finite() && c.min_element() >= 0.0 => Ok(c),
            Some(c) => Err(anyhow!(
                "{}: {path}: at (u, v) = ({}, {}): a color must be finite and non-negative, got {c}{defined}",
                p.file(),
                uv.x,
                uv.y
            )),
            None => Err(anyhow!(
                "{}: {path}: at (u, v) = ({}, {}): a color map must return r, g, b (or {{r, g, b}} or one grey number){defined}",
                p.file(),
                uv.x,
                uv.y
            )),
        }
    };
    match evaluation.unwrap_or(Evaluation::Bake(512)) {
        Evaluation::Exact => {
            // Validate once now, so a broken map fails at load with its line.
            value_at(&ctx.sandbox, &field.function, Vec2::splat(0.5))?;
            Ok(Arc::new(Exact {
                func: field.exact(ctx),
                hi,
            }))
        }
        Evaluation::Bake(res) => {
            // A watch may bake a big map coarsely first (its full bake replaces it).
            let (res, data) = field.bake_grid(ctx, res, value_at)?;
            Ok(Arc::new(super::image::ImageTexture::new(
                Texels::new(res, res, data),
                Vec2::ONE,
            )))
        }
    }
}

/// A Lua color map evaluated at every shading point (`mode = "exact"`); values are clamped to
/// [0, `hi`] and anything that is not a finite color gives black.
pub struct Exact {
    func: ThreadFunction,
    hi: f32,
}

impl ColorMap for Exact {
    fn eval(&self, uv: Vec2) -> Rgb {
        let c = self
            .func
            .with(|sb, f| {
                sb.call::<MultiValue>(f, (uv.x, uv.y))
                    .ok()
                    .and_then(|r| parse_result(&r))
            })
            .flatten()
            .unwrap_or(Rgb::ZERO);
        if c.is_finite() {
            c.clamp(Rgb::ZERO, Rgb::splat(self.hi))
        } else {
            Rgb::ZERO
        }
    }

    fn max_value(&self) -> Option<Rgb> {
        None
    }
}
