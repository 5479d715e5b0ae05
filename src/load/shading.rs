//! Reading per-shape shading-frame settings: the `tangent` override and the `frame_map`.
//!
//! - `tangent`: a number (degrees: rotate the plain tangent about the normal), a direction
//!   `{x, y, z}` (world space; projected onto the tangent plane), or a frame map.
//! - `frame_map`: a built-in map table (`{ type = "stripes", … }`), a Lua function
//!   `function(u, v) … end`, or a table `{ fn = function(u, v) … end, point = false }`; any of
//!   them may carry `mode` (`"bake"` or `"exact"`) and `resolution` (texels per side of the bake,
//!   default 512). Lua maps are baked by default (no Lua runs while rendering); built-in maps are
//!   exact by default (they are cheap and baking only loses detail) unless `mode = "bake"`.

use super::digest::{self, Digester};
use super::reuse::{RebuildReport, Reuse};
use crate::framemap::baked::Baked;
use crate::framemap::lua::{self, Exact};
use crate::framemap::{FrameMapRef, FRAME_MAPS};
use crate::math::{Vec2, Vec3};
use crate::params::lua_field::{Evaluation, LuaField};
use crate::params::lua_fn::LuaContext;
use crate::params::value::Value;
use crate::params::Params;
use crate::scene::shading::{ShapeShading, Tangent};
use crate::script::Sandbox;
use anyhow::{anyhow, Result};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// What building shading settings needs: the scene's VM and where the scene came from.
pub struct ShadingContext<'a> {
    /// The VM that ran the scene (validation calls go through it).
    pub sandbox: &'a Sandbox,
    /// The scene's Lua context (bakes run through it, in parallel).
    pub lua: Arc<LuaContext>,
    /// Seconds spent baking maps.
    pub bake_seconds: f64,
    /// Maps built by earlier loads.
    pub reuse: &'a Reuse,
    /// What this load built and reused.
    pub report: RebuildReport,
}

impl ShadingContext<'_> {
    /// Reads `tangent` and `frame_map` from a shape's bag.
    pub fn read(&mut self, p: &mut Params) -> Result<ShapeShading> {
        let mut out = ShapeShading::default();
        if let Some(v) = p.take("tangent") {
            match v {
                Value::Number(deg) if deg.is_finite() => {
                    out.tangent = Tangent::Angle((deg as f32).to_radians())
                }
                Value::List(ref l) if l.len() == 3 => {
                    let c: Vec<f32> = l
                        .iter()
                        .filter_map(|x| {
                            if let Value::Number(x) = x {
                                Some(*x as f32)
                            } else {
                                None
                            }
                        })
                        .collect();
                    let t = (c.len() == 3)
                        .then(|| Vec3::new(c[0], c[1], c[2]))
                        .and_then(Vec3::try_normalize);
                    out.tangent = Tangent::Fixed(t.ok_or_else(|| {
                        p.error_at(
                            "tangent",
                            &format!("expected a non-zero direction, got {}", v.show()),
                        )
                    })?);
                }
                v @ (Value::Table(_) | Value::Function(_)) => {
                    out.frame_map = Some(self.frame_map(p, "tangent", v)?)
                }
                v => {
                    return Err(p.error_at(
                        "tangent",
                        &format!(
                            "expected degrees, a direction {{x, y, z}} or a frame map, got {}",
                            v.show()
                        ),
                    ))
                }
            }
        }
        if let Some(v) = p.take("frame_map") {
            if out.frame_map.is_some() {
                return Err(p.error_at(
                    "frame_map",
                    "give either a frame map or a tangent frame map, not both",
                ));
            }
            out.frame_map = Some(self.frame_map(p, "frame_map", v)?);
        }
        Ok(out)
    }

    /// Builds a frame map, or reuses it when an earlier load built the same one.
    fn frame_map(&mut self, parent: &Params, key: &str, v: Value) -> Result<FrameMapRef> {
        let path = parent.key_path(key);
        let digest = (!digest::needs_live_lua(&v))
            .then(|| Digester::new(self.sandbox.lua()).value(&v))
            .flatten()
            .map(|d| {
                let dir = digest::of_bytes("dir", parent.dir().to_string_lossy().as_bytes());
                digest::combine("frame_map", &[d, dir])
            });
        let reuse = self.reuse;
        let lua = self.lua.clone();
        let mut report = std::mem::take(&mut self.report);
        let out = reuse.part("map", digest, &path, Some(&lua), &mut report, || {
            self.build_frame_map(parent, &path, v)
        });
        self.report = report;
        out
    }

    fn build_frame_map(&mut self, parent: &Params, path: &str, v: Value) -> Result<FrameMapRef> {
        let path = path.to_string();
        let (mut p, func, func_path) = match v {
            Value::Function(f) => (
                Params::new(parent.file(), &path, Default::default()),
                Some(f),
                path.clone(),
            ),
            v => {
                let mut p = Params::from_value(parent.file(), &path, v)?.inherit(parent);
                let f = match p.take("fn") {
                    None => None,
                    Some(Value::Function(f)) => Some(f),
                    Some(other) => {
                        return Err(p.error_at(
                            "fn",
                            &format!("expected a Lua function, got {}", other.show()),
                        ))
                    }
                };
                (p, f, format!("{path}.fn"))
            }
        };
        p.add_declarations(&crate::framemap::MAP_KEYS);
        let (evaluation, res) = Evaluation::read(&mut p)?;
        match func {
            Some(f) => {
                let with_point = crate::framemap::lua::options(&mut p)?;
                p.finish()?;
                if evaluation == Some(Evaluation::Exact) || with_point {
                    // Validate once now, so a broken map fails at load with its line.
                    lua::call(self.sandbox, &f, Vec2::splat(0.5), Vec3::ZERO, with_point)?
                        .ok_or_else(|| {
                            anyhow!(
                                "{}: {func_path}: a frame map must return a tangent and a normal",
                                p.file()
                            )
                        })?;
                    let func = self.lua.function(&func_path);
                    Ok(std::sync::Arc::new(Exact::new(func, with_point)))
                } else {
                    self.bake_lua(&p, &LuaField::new(f, &func_path), res)
                }
            }
            None => {
                let map = FRAME_MAPS.build(&mut p, None)?;
                if let Some(Evaluation::Bake(res)) = evaluation {
                    let t0 = Instant::now();
                    let baked = Baked::from_map(&*map, res, res).into_ref();
                    self.bake_seconds += t0.elapsed().as_secs_f64();
                    Ok(baked)
                } else {
                    Ok(map)
                }
            }
        }
    }

    fn bake_lua(&mut self, p: &Params, field: &LuaField, res: usize) -> Result<FrameMapRef> {
        let path = &field.key_path;
        let (res, texels) = field.bake_grid(&self.lua, res, |sb, f, uv| {
            lua::call(sb, f, uv, Vec3::ZERO, false)?.ok_or_else(|| {
                anyhow!(
                    "{}: {path}: at (u, v) = ({}, {}): a frame map must return a tangent and a normal",
                    p.file(),
                    uv.x,
                    uv.y
                )
            })
        })?;
        Ok(Baked::from_texels(res, res, texels).into_ref())
    }
}

/// The default per-call time limit for map functions.
pub const MAP_TIME_LIMIT: Duration = Duration::from_secs(2);
