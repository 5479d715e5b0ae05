//! `batch.sweep(base, key, values [, param])` and `batch.grid(base, axes)`: one job per value,
//! or per combination of values, each a copy of the base job with the value set at a key path
//! and recorded as a parameter.

use super::job::{self, Spec, HANDLE, JOB};
use super::vars::last_name;
use super::{args_bag, fail, table_arg, Shared};
use crate::params::Params;
use crate::params::Value;
use crate::params::{Default, Function, Param, Type};
use mlua::{Lua, Table};

static VALUES: Type = Type::List(&Type::Data);
static AXES: [Type; 2] = [Type::List(&VALUES), Type::Dict(&VALUES)];

/// `batch.sweep(base, key, values [, param])`.
pub static SWEEP: Function = Function {
    name: "batch.sweep",
    doc: "one job per value: the base job with the value set at the key path and recorded as a parameter",
    args: &[
        Param::required("base", Type::Table(&JOB), "the job every value starts from"),
        Param::required(
            "key",
            Type::Str,
            "the key path to set, as in a job's set (materials.steel.alpha_u)",
        ),
        Param::required(
            "values",
            Type::List(&Type::Data),
            "the values, one job each (a non-empty list)",
        ),
        Param::new(
            "param",
            Type::Str,
            Default::Computed("the key path's last name"),
            "the parameter the value is recorded as (templates, labels, reports)",
        ),
    ],
    returns: &[Param::required(
        "handles",
        Type::List(&Type::Table(&HANDLE)),
        "the jobs' handles, in order")],
    example: r#"batch.sweep({ scene = "../scenes/metal.lua", output = "out/metal_{alpha_u:.3}.png" },
            "materials.steel.alpha_u", batch.logrange(0.02, 0.5, 8))"#,
};

/// `batch.grid(base, axes)`.
pub static GRID: Function = Function {
    name: "batch.grid",
    doc: "one job per combination of values, the first axis slowest",
    args: &[
        Param::required("base", Type::Table(&JOB), "the job every combination starts from"),
        Param::required(
            "axes",
            Type::OneOf(&AXES),
            "the axes: { {\"key.path\", values [, param]}, … }, or { [\"key.path\"] = values } taken in key order",
        ),
    ],
    returns: &[Param::required(
        "handles",
        Type::List(&Type::Table(&HANDLE)),
        "the jobs' handles, in order")],
    example: r#"batch.grid({ scene = "../scenes/metal.lua", output = "out/{alpha_u}_{alpha_v}.png" },
           { {"materials.steel.alpha_u", {0.05, 0.2}}, {"materials.steel.alpha_v", {0.1, 0.4}} })"#,
};

/// One axis: the key path, its values and the parameter name.
type Axis = (String, Vec<Value>, String);

fn err(e: anyhow::Error) -> String {
    e.to_string()
}

/// A non-empty list of values.
fn value_list(p: &Params, key: &str, v: Option<Value>) -> Result<Vec<Value>, String> {
    match v {
        Some(Value::List(l)) if !l.is_empty() => Ok(l),
        Some(Value::Table(t)) if t.is_empty() => Err(p.invalid(key, "{}").to_string()),
        Some(v) => Err(p.invalid(key, &v.show()).to_string()),
        None => Err(p.missing(key).to_string()),
    }
}

/// The arguments of `batch.sweep`.
fn sweep_args(args: mlua::MultiValue) -> Result<(Spec, Axis), String> {
    let mut p = args_bag(&SWEEP, args)?;
    let base = job::spec(table_arg(&mut p, "base", JOB.params)?)?;
    let key = p.string("key").map_err(err)?;
    let values = p.take("values");
    let values = value_list(&p, "values", values)?;
    let name = p.string_opt("param").map_err(err)?;
    p.finish().map_err(err)?;
    let name = name.unwrap_or_else(|| last_name(&key));
    Ok((base, (key, values, name)))
}

/// One `{"key.path", values [, param]}` axis of `batch.grid`, the `i`-th (1-based).
fn axis(p: &Params, i: usize, a: Value) -> Result<Axis, String> {
    let at = format!("axes[{i}]");
    let bad = |v: &Value| {
        p.error_at(
            &at,
            &format!(
                "expected {{\"key.path\", values [, param]}}; got {}",
                v.show()
            ),
        )
        .to_string()
    };
    let Value::List(items) = &a else {
        return Err(bad(&a));
    };
    let key = match items.first() {
        Some(Value::Str(k)) => k.clone(),
        _ => return Err(bad(&a)),
    };
    let values = value_list(p, &format!("{at}[2]"), items.get(1).cloned())?;
    let name = match items.get(2) {
        None => last_name(&key),
        Some(Value::Str(n)) => n.clone(),
        Some(_) => return Err(bad(&a)),
    };
    if items.len() > 3 {
        return Err(bad(&a));
    }
    Ok((key, values, name))
}

/// The arguments of `batch.grid`.
fn grid_args(args: mlua::MultiValue) -> Result<(Spec, Vec<Axis>), String> {
    let mut p = args_bag(&GRID, args)?;
    let base = job::spec(table_arg(&mut p, "base", JOB.params)?)?;
    let axes = match p.take("axes") {
        Some(Value::List(l)) => l
            .into_iter()
            .enumerate()
            .map(|(i, a)| axis(&p, i + 1, a))
            .collect::<Result<Vec<_>, _>>()?,
        Some(Value::Table(m)) => m
            .into_iter()
            .map(|(key, v)| {
                let values = value_list(&p, &format!("axes[{key:?}]"), Some(v))?;
                Ok((key.clone(), values, last_name(&key)))
            })
            .collect::<Result<Vec<_>, String>>()?,
        Some(v) => return Err(p.invalid("axes", &v.show()).to_string()),
        None => return Err(p.missing("axes").to_string()),
    };
    if axes.is_empty() {
        return Err(p
            .error_at("axes", "no axes (give { {\"key.path\", values}, … })")
            .to_string());
    }
    p.finish().map_err(err)?;
    Ok((base, axes))
}

/// The `n`-th combination of the axes' values (the first axis slowest) applied to `base`.
fn combination(base: &Spec, axes: &[Axis], n: usize) -> Spec {
    let mut sp = base.clone();
    let mut rest = n;
    let mut picks = Vec::with_capacity(axes.len());
    for (key, values, name) in axes.iter().rev() {
        picks.push((key, &values[rest % values.len()], name));
        rest /= values.len();
    }
    for (key, v, name) in picks.into_iter().rev() {
        sp.set.insert(key.clone(), v.clone());
        sp.params.insert(name.clone(), v.clone());
    }
    sp
}

/// Installs `batch.sweep` and `batch.grid`.
pub fn install(lua: &Lua, batch: &Table, state: &Shared) -> mlua::Result<()> {
    let s = state.clone();
    let sweep = lua.create_function(move |lua, args: mlua::MultiValue| {
        let (base, (key, values, name)) = sweep_args(args).map_err(|e| fail(lua, &e))?;
        let what = format!("{}({key:?})", SWEEP.name);
        let out = lua.create_table()?;
        for v in values {
            let mut sp = base.clone();
            sp.set.insert(key.clone(), v.clone());
            sp.params.insert(name.clone(), v);
            out.push(job::add(lua, &s, sp, &what)?)?;
        }
        Ok(out)
    })?;
    batch.set("sweep", sweep)?;
    let s = state.clone();
    let grid = lua.create_function(move |lua, args: mlua::MultiValue| {
        let (base, axes) = grid_args(args).map_err(|e| fail(lua, &e))?;
        let total: usize = axes.iter().map(|a| a.1.len()).product();
        let out = lua.create_table()?;
        for n in 0..total {
            out.push(job::add(lua, &s, combination(&base, &axes, n), GRID.name)?)?;
        }
        Ok(out)
    })?;
    batch.set("grid", grid)
}
