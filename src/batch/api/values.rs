//! `batch.range(a, b, n)` and `batch.logrange(a, b, n)`: n evenly (or geometrically) spaced
//! values from a to b, ends included.

use super::{args_bag, fail};
use crate::params::{Function, Param, Range, Type};
use mlua::{Lua, Table};

const COUNT: Param = Param::required(
    "n",
    Type::Integer(Range::closed(1.0, 100000.0)),
    "how many values",
);

/// `batch.range(a, b, n)`.
pub static RANGE: Function = Function {
    name: "batch.range",
    doc: "n evenly spaced values from a to b, ends included",
    args: &[
        Param::required("a", Type::Number(Range::ANY), "the first value"),
        Param::required("b", Type::Number(Range::ANY), "the last value"),
        COUNT,
    ],
    returns: &[Param::required(
        "values",
        Type::List(&Type::Number(Range::ANY)),
        "the values",
    )],
    example: "batch.range(30, 50, 3) -- {30, 40, 50}",
};

/// `batch.logrange(a, b, n)`.
pub static LOGRANGE: Function = Function {
    name: "batch.logrange",
    doc: "n geometrically spaced values from a to b, ends included",
    args: &[
        Param::required("a", Type::Number(Range::POSITIVE), "the first value"),
        Param::required("b", Type::Number(Range::POSITIVE), "the last value"),
        COUNT,
    ],
    returns: &[Param::required(
        "values",
        Type::List(&Type::Number(Range::ANY)),
        "the values",
    )],
    example: "batch.logrange(0.01, 1, 3) -- {0.01, 0.1, 1}",
};

/// The `n` values from `a` to `b` (the last exactly `b`).
pub fn spaced(a: f64, b: f64, n: usize, geometric: bool) -> Vec<f64> {
    (0..n)
        .map(|i| {
            let t = if n == 1 {
                0.0
            } else {
                i as f64 / (n - 1) as f64
            };
            if i == n - 1 && n > 1 {
                b
            } else if geometric {
                a * (b / a).powf(t)
            } else {
                a + (b - a) * t
            }
        })
        .collect()
}

/// Reads `(a, b, n)` of `f` and returns the values.
fn call(f: &'static Function, args: mlua::MultiValue, geometric: bool) -> Result<Vec<f64>, String> {
    let s = |e: anyhow::Error| e.to_string();
    let mut p = args_bag(f, args)?;
    let a = p.number("a").map_err(s)?;
    let b = p.number("b").map_err(s)?;
    let n = p.integer("n").map_err(s)? as usize;
    p.finish().map_err(s)?;
    Ok(spaced(a, b, n, geometric))
}

/// Installs `batch.range` and `batch.logrange`.
pub fn install(lua: &Lua, batch: &Table) -> mlua::Result<()> {
    for (key, f, geometric) in [("range", &RANGE, false), ("logrange", &LOGRANGE, true)] {
        let g = lua.create_function(move |lua, args: mlua::MultiValue| {
            call(f, args, geometric).map_err(|e| fail(lua, &e))
        })?;
        batch.set(key, g)?;
    }
    Ok(())
}
