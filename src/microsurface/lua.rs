//! Microsurfaces written in Lua: `function(x, y) return h end`, with x, y and h in µm.
//!
//! As a microsurface parameter: the bare function, or `{ fn = function(x, y) … end, size = …,
//! resolution = …, check_periodic = true }` (optionally with `type = "lua"`); `size`,
//! `resolution` and `check_spacing` are the common parameters of [`super`].
//!
//! Parameters (of the table form):
//! - `fn` (Lua function, required): the height h(x, y) in µm, a finite number.
//! - `check_periodic` (boolean, default `true`): check that the function tiles the patch, i.e.
//!   h(size, y) = h(0, y) and h(x, size) = h(x, 0) along both seams at the grid points (to
//!   10⁻⁹ µm + 10⁻⁶ of the largest |h|); a seam is a step the lighting model would diffract on.
//!
//! The function is evaluated once at the grid points (x, y) = (i, j) · size/resolution through the
//! scene's Lua context, in parallel (one VM per worker thread). The bake helper visits texel
//! centres (u, v) = ((i + ½)/n, (j + ½)/n); the grid indices are recovered from them exactly, so
//! the function sees the grid points themselves, not the half-texel offset.

use super::{num, Grid, HeightField, Microsurface, MicrosurfaceRef};
use crate::math::Vec2;
use crate::params::lua_field::LuaField;
use crate::params::lua_fn::LuaContext;
use crate::params::value::show_number;
use crate::params::Params;
use crate::params::{Param, Schema, Signature, Type};
use crate::script::Sandbox;
use anyhow::{anyhow, Result};
use mlua::Function;
use std::sync::Arc;

/// A height function h(x, y) in Lua.
pub static HEIGHT_FN: Signature = Signature {
    human: "function(x, y) → h (µm)",
    alias: "lustre.HeightFunction",
    luals: "fun(x: number, y: number): number",
};

const FN: Param = Param::required(
    "fn",
    Type::Function(&HEIGHT_FN),
    "the height h(x, y) in µm of a point (x, y) of the patch, in µm",
);
const CHECK_PERIODIC: Param = Param::bool(
    "check_periodic",
    true,
    "check that the function tiles the patch (equal heights on opposite seams)",
);
const TYPE: Param = Param::optional("type", Type::Choice(&["lua"]), "may say \"lua\"");

/// The keys of the table form read here (the common ones are [`super::COMMON`]).
pub static OWN: [Param; 3] = [FN, CHECK_PERIODIC, TYPE];

/// The table form `{ fn = function(x, y) … end, … }`.
pub static TABLE: Schema = Schema {
    name: "lua_microsurface",
    title: "Lua microsurface tables",
    doc: "a height function written in Lua, with its options (a bare function takes the defaults)",
    params: &[
        FN,
        CHECK_PERIODIC,
        TYPE,
        super::SIZE,
        super::RESOLUTION,
        super::CHECK_SPACING,
    ],
    example: r#"{ fn = function(x, y) return 0.05 * math.sin(2 * math.pi * x / 4) end, size = 8 }"#,
};

/// A height function in Lua.
pub struct LuaSurface {
    ctx: Arc<LuaContext>,
    /// The function and its key path (always baked: the table samples the grid).
    field: LuaField,
    /// `"file: key.path"` of the function.
    at: String,
    /// `" (the function at line N)"`, or empty.
    defined: String,
    check_periodic: bool,
}

/// Builds a [`LuaSurface`] from a bag holding `fn` (at key path `fn_path`) and its options.
pub fn from_table(p: &mut Params, fn_path: &str) -> Result<MicrosurfaceRef> {
    p.add_declarations(&OWN);
    let func = p.function("fn")?;
    p.choice_opt("type")?;
    let check_periodic = p.bool("check_periodic")?;
    let ctx = p.lua().cloned().ok_or_else(|| {
        anyhow!(
            "{}: {fn_path}: Lua microsurfaces need a scene loaded by Lustre",
            p.file()
        )
    })?;
    let field = LuaField::new(func, fn_path);
    Ok(Arc::new(LuaSurface {
        ctx,
        at: format!("{}: {fn_path}", p.file()),
        defined: field.defined_at(),
        field,
        check_periodic,
    }))
}

impl LuaSurface {
    /// h(x, y) from `f` run in `sb`, or an error naming the key path and the point.
    fn height(&self, sb: &Sandbox, f: &Function, x: f64, y: f64) -> Result<f64> {
        let v: mlua::Value = sb.call(f, (x, y))?;
        let h = match v {
            mlua::Value::Number(h) => h,
            mlua::Value::Integer(h) => h as f64,
            ref other => {
                return Err(anyhow!(
                    "{}: at (x, y) = ({}, {}) µm: a microsurface function must return a number \
                     (the height in µm), got {}{}",
                    self.at,
                    show_number(x),
                    show_number(y),
                    other.type_name(),
                    self.defined
                ))
            }
        };
        if !h.is_finite() {
            return Err(anyhow!(
                "{}: at (x, y) = ({}, {}) µm: the height must be a finite number, got {}{}",
                self.at,
                show_number(x),
                show_number(y),
                show_number(h),
                self.defined
            ));
        }
        Ok(h)
    }

    fn check_seams(&self, field: &HeightField) -> Result<()> {
        let (n, size, d) = (field.n, field.size, field.spacing());
        let tol = 1e-9 + 1e-6 * field.h.iter().fold(0.0f64, |a, h| a.max(h.abs()));
        let sb = &self.ctx.sandbox;
        for k in 0..n {
            let t = k as f64 * d;
            for (x, y, at0) in [(size, t, field.h[k * n]), (t, size, field.h[k])] {
                let h = self.height(sb, &self.field.function, x, y)?;
                if (h - at0).abs() > tol {
                    let (x0, y0) = if x == size { (0.0, y) } else { (x, 0.0) };
                    return Err(anyhow!(
                        "{}: the function does not tile the patch of {} µm: h({}, {}) = {} but \
                         h({}, {}) = {}{}; make it periodic with period size (e.g. \
                         math.cos(2 * math.pi * x / size)), or give {{ fn = …, check_periodic = \
                         false }}",
                        self.at,
                        show_number(size),
                        show_number(x0),
                        show_number(y0),
                        num(at0),
                        show_number(x),
                        show_number(y),
                        num(h),
                        self.defined
                    ));
                }
            }
        }
        Ok(())
    }
}

impl Microsurface for LuaSurface {
    fn sample(&self, grid: Grid) -> Result<HeightField> {
        let n = grid.n;
        let d = grid.size / n as f64;
        // Texel centre (i + ½)/n → grid index i (exact: the f32 error is far below ½).
        let index = |u: f32| (u as f64 * n as f64 - 0.5).round();
        let h = self.field.bake(&self.ctx, n, |sb, f, uv: Vec2| {
            self.height(sb, f, index(uv.x) * d, index(uv.y) * d)
        })?;
        let field = HeightField {
            n,
            size: grid.size,
            h,
        };
        if self.check_periodic {
            self.check_seams(&field)?;
        }
        Ok(field)
    }
}
