//! Frame maps written in Lua: `function(u, v [, x, y, z])` returning the perturbed tangent and
//! normal in plain-frame coordinates, either as six numbers `tx, ty, tz, nx, ny, nz` (fastest)
//! or as two tables `{tx, ty, tz}, {nx, ny, nz}` (a single table sets the tangent only).
//!
//! Baked maps (the default) are sampled once at load through the scene's own VM. Exact maps
//! evaluate Lua at every shading point, in one VM per worker thread: each thread re-runs the
//! scene script in a fresh sandbox and finds the function at the same key path.

use super::FrameMap;
use crate::math::{Vec2, Vec3};
use crate::params::lua_fn::ThreadFunction;
use crate::params::Params;
use crate::params::{Param, Schema, Signature, Type};
use crate::script::Sandbox;
use anyhow::Result;
use mlua::{Function, MultiValue};

/// A frame map written in Lua.
pub static FRAME_FN: Signature = Signature {
    human: "function(u, v) → tx, ty, tz, nx, ny, nz",
    alias: "lustre.FrameFunction",
    luals: "fun(u: number, v: number, x?: number, y?: number, z?: number): number|number[], number|number[]?, number?, number?, number?, number?",
};

const POINT: Param = Param::bool(
    "point",
    false,
    "the function also receives the hit point (x, y, z); such maps are always exact",
);
const TYPE: Param = Param::optional("type", Type::Choice(&["lua"]), "may say \"lua\"");

/// The keys only the `{ fn = … }` table form takes (besides [`super::MAP_KEYS`]).
pub static OWN: [Param; 2] = [POINT, TYPE];

/// The table form `{ fn = function(u, v) … end, … }`.
pub static TABLE: Schema = Schema {
    name: "lua_frame_map",
    title: "Lua frame map tables",
    doc: "a frame map written in Lua, with its options (a bare function takes the defaults)",
    params: &[super::FN, POINT, super::MODE, super::RESOLUTION, TYPE],
    example: r#"{ fn = function(u, v)
    local a = math.rad(30 * math.sin(2 * math.pi * v))
    return math.cos(a), math.sin(a), 0, 0, 0, 1
  end, resolution = 256 }"#,
};

/// Reads the options of the `{ fn = … }` form besides `mode` and `resolution`: `type` (which may
/// only say `"lua"`) and `point` (returned).
pub fn options(p: &mut Params) -> Result<bool> {
    p.add_declarations(&OWN);
    p.choice_opt("type")?;
    p.bool("point")
}

/// Reads a Lua frame-map result; `None` if it is not one of the accepted shapes.
pub fn parse_result(values: &MultiValue) -> Option<(Vec3, Vec3)> {
    let num = |v: &mlua::Value| match v {
        mlua::Value::Number(x) => Some(*x as f32),
        mlua::Value::Integer(i) => Some(*i as f32),
        _ => None,
    };
    let vec = |v: &mlua::Value| match v {
        mlua::Value::Table(t) => {
            let c: Vec<f32> = (1..=3)
                .filter_map(|i| t.raw_get::<mlua::Value>(i).ok().as_ref().and_then(num))
                .collect();
            (c.len() == 3).then(|| Vec3::new(c[0], c[1], c[2]))
        }
        _ => None,
    };
    let v: Vec<&mlua::Value> = values.iter().collect();
    match v.len() {
        n if n >= 6 && num(v[0]).is_some() => {
            let c: Vec<f32> = v[..6].iter().filter_map(|x| num(x)).collect();
            (c.len() == 6).then(|| (Vec3::new(c[0], c[1], c[2]), Vec3::new(c[3], c[4], c[5])))
        }
        1 => vec(v[0]).map(|t| (t, Vec3::Z)),
        n if n >= 2 => Some((vec(v[0])?, vec(v[1])?)),
        _ => None,
    }
}

/// Calls a Lua frame map once through `sandbox` (time-limited).
pub fn call(
    sandbox: &Sandbox,
    f: &Function,
    uv: Vec2,
    p: Vec3,
    with_point: bool,
) -> Result<Option<(Vec3, Vec3)>, crate::script::ScriptError> {
    let r: MultiValue = if with_point {
        sandbox.call(f, (uv.x, uv.y, p.x, p.y, p.z))?
    } else {
        sandbox.call(f, (uv.x, uv.y))?
    };
    Ok(parse_result(&r))
}

/// A Lua frame map evaluated at every shading point (`mode = "exact"`).
pub struct Exact {
    func: ThreadFunction,
    with_point: bool,
}

impl Exact {
    /// A map that calls `func`; `with_point` passes the point too.
    pub fn new(func: ThreadFunction, with_point: bool) -> Exact {
        Exact { func, with_point }
    }
}

impl FrameMap for Exact {
    fn eval(&self, uv: Vec2, p: Vec3) -> (Vec3, Vec3) {
        self.func
            .with(|sb, f| call(sb, f, uv, p, self.with_point).ok().flatten())
            .flatten()
            .unwrap_or((Vec3::ZERO, Vec3::ZERO))
    }

    fn needs_point(&self) -> bool {
        self.with_point
    }
}
