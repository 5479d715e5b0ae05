//! "A Lua function, baked or exact": the one field type behind Lua frame maps, color maps and
//! microsurface heights. A field is the function, the key path it was found at (for errors and
//! for finding it again in each worker's VM) and how it is evaluated: sampled once at load on a
//! grid ([`Evaluation::Bake`]) or called at every shading point ([`Evaluation::Exact`]).
//! `mode` and `resolution` are declared here once for every kind that offers them.

use super::decl::{Default, Param, Range, Type};
use super::lua_fn::{LuaContext, ThreadFunction};
use super::Params;
use crate::math::Vec2;
use crate::script::Sandbox;
use anyhow::Result;
use mlua::Function;

/// `mode`: bake the function into a texture at load, or call it at every shading point.
pub const MODE: Param = Param::new(
    "mode",
    Type::Choice(&["exact", "bake"]),
    Default::Computed("\"bake\" for Lua functions, \"exact\" for built-in maps"),
    "evaluate at every shading point, or sample once at load into a texture",
);

/// `resolution`: texels per side of a bake.
pub const RESOLUTION: Param = Param::integer(
    "resolution",
    Range::closed(1.0, 16384.0),
    512,
    "texels per side when the map is baked",
);

/// How a Lua field is evaluated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Evaluation {
    /// Sampled once at load on `resolution`² texel centres.
    Bake(usize),
    /// Called at every shading point, in one VM per worker thread.
    Exact,
}

impl Evaluation {
    /// Reads `mode` and `resolution` from a bag that declares them ([`MODE`], [`RESOLUTION`]):
    /// the evaluation asked for (`None` when `mode` is not given: each kind has its own
    /// default) and the resolution (each key is read once: a bag hands a value out once).
    pub fn read(p: &mut Params) -> Result<(Option<Evaluation>, usize)> {
        let res = p.integer("resolution")? as usize;
        let mode = p.choice_opt("mode")?.map(|m| match m.as_str() {
            "exact" => Evaluation::Exact,
            _ => Evaluation::Bake(res),
        });
        Ok((mode, res))
    }

    /// Reads `mode` and `resolution`, defaulting to a bake at the given resolution.
    pub fn read_or_bake(p: &mut Params) -> Result<Evaluation> {
        let (mode, res) = Evaluation::read(p)?;
        Ok(mode.unwrap_or(Evaluation::Bake(res)))
    }
}

/// A Lua function found at a key path of the scene.
pub struct LuaField {
    /// The function (on the scene's VM).
    pub function: Function,
    /// Where it was found, e.g. `shapes[1].frame_map.fn`.
    pub key_path: String,
}

impl LuaField {
    /// The field `function` found at `key_path`.
    pub fn new(function: Function, key_path: &str) -> LuaField {
        LuaField {
            function,
            key_path: key_path.to_string(),
        }
    }

    /// Samples the function at the texel centres of a `res`² grid through the scene's Lua
    /// context (in parallel); errors name the field's key path.
    pub fn bake<T: Send>(
        &self,
        ctx: &LuaContext,
        res: usize,
        eval: impl Fn(&Sandbox, &Function, Vec2) -> Result<T> + Sync,
    ) -> Result<Vec<T>> {
        ctx.bake(&self.function, &self.key_path, res, eval)
            .map_err(|e| self.context(ctx, e))
    }

    /// Like [`LuaField::bake`], at the resolution the context chooses
    /// ([`LuaContext::bake_grid`]: a coarse one first in a watch): the resolution and texels.
    pub fn bake_grid<T: Send>(
        &self,
        ctx: &LuaContext,
        res: usize,
        eval: impl Fn(&Sandbox, &Function, Vec2) -> Result<T> + Sync,
    ) -> Result<(usize, Vec<T>)> {
        ctx.bake_grid(&self.function, &self.key_path, res, eval)
            .map_err(|e| self.context(ctx, e))
    }

    fn context(&self, ctx: &LuaContext, e: anyhow::Error) -> anyhow::Error {
        // Errors of the function itself (`scene.lua:8: …`) do not say which field they came
        // from; those the caller worded already do.
        if e.to_string().contains(&self.key_path) {
            e
        } else {
            let scene = ctx.origin.scene.display();
            e.context(format!(
                "{scene}: {}: baking the Lua function",
                self.key_path
            ))
        }
    }

    /// A handle that finds the function again in each worker thread's VM (exact evaluation).
    pub fn exact(&self, ctx: &LuaContext) -> ThreadFunction {
        ctx.function(&self.key_path)
    }

    /// The line the function was defined at, as ` (the function at line N)`, or nothing.
    pub fn defined_at(&self) -> String {
        match self.function.info().line_defined {
            Some(n) => format!(" (the function at line {n})"),
            None => String::new(),
        }
    }
}
