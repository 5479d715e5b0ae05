//! The sandboxed globals: which standard libraries load, what is removed, a `print` that writes to
//! stderr with the script's name, and a guard on `_G` that explains why `io`, `os`, … are missing.
//!
//! Loaded libraries: base, `math`, `string`, `table`, `utf8`, `coroutine` (no `io`, `os`,
//! `package`, `debug`). Removed from base: `dofile`, `loadfile`, `load` (no code from strings or
//! files except through `require`). `collectgarbage` keeps only `"collect"`, `"count"` and `"step"`.
//! Reading one of the removed names raises `file.lua:LINE: 'io' is not available in Lustre scripts
//! (sandboxed)`; other undefined globals stay `nil`, as in plain Lua. The metatable of `_G` is
//! protected (`getmetatable(_G)` is `false`), so scripts cannot remove the guard.

use std::path::{Component, Path, PathBuf};

use mlua::{Lua, LuaOptions, MultiValue, StdLib};

/// The standard libraries a sandboxed state loads.
pub fn libs() -> StdLib {
    StdLib::MATH | StdLib::STRING | StdLib::TABLE | StdLib::UTF8 | StdLib::COROUTINE
}

/// Globals that are removed, with the hint given when a script reads them.
const BLOCKED: [(&str, &str); 8] = [
    ("io", ""),
    ("os", ""),
    ("debug", ""),
    ("package", "; use require"),
    ("dofile", "; use require"),
    ("loadfile", "; use require"),
    ("load", ""),
    ("loadstring", ""),
];

/// Lua run once at start-up with the blocked-name table as its argument.
const PRELUDE: &str = r#"
local blocked = ...
local error, tostring, collect = error, tostring, collectgarbage
collectgarbage = function(opt, ...)
  if opt == nil or opt == "collect" or opt == "count" or opt == "step" then
    return collect(opt, ...)
  end
  error("collectgarbage(\"" .. tostring(opt) .. "\") is not available in Lustre scripts (sandboxed)", 2)
end
for name in pairs(blocked) do _G[name] = nil end
setmetatable(_G, {
  __index = function(_, key)
    local why = blocked[key]
    if why then error(why, 2) end
  end,
  __metatable = false,
})
"#;

/// Creates a Lua state with the sandboxed globals (without `require`, see `require.rs`).
pub fn new_state() -> mlua::Result<Lua> {
    let lua = Lua::new_with(libs(), LuaOptions::default())?;
    let blocked = lua.create_table()?;
    for (name, hint) in BLOCKED {
        let msg = format!("'{name}' is not available in Lustre scripts (sandboxed{hint})");
        blocked.raw_set(name, msg)?;
    }
    let print = lua.create_function(|lua, args: MultiValue| {
        let name = caller(lua)
            .map(|(src, _)| src)
            .unwrap_or_else(|| "lua".into());
        let parts = args
            .iter()
            .map(|v| show(lua, v))
            .collect::<mlua::Result<Vec<_>>>()?;
        eprintln!("[{name}] {}", parts.join("\t"));
        Ok(())
    })?;
    lua.globals().raw_set("print", print)?;
    lua.load(PRELUDE)
        .set_name("=lustre sandbox")
        .call::<()>(blocked)?;
    // Same scene, same numbers: every VM (also each worker's) starts math.random alike.
    lua.load("math.randomseed(0)")
        .set_name("=lustre sandbox")
        .exec()?;
    Ok(lua)
}

/// A value as Lua's `tostring` shows it (numbers as `%.14g`, `__tostring` honoured).
fn show(lua: &Lua, v: &mlua::Value) -> mlua::Result<String> {
    match v {
        mlua::Value::Number(_) => match lua.coerce_string(v.clone())? {
            Some(s) => Ok(s.to_string_lossy()),
            None => v.to_string(),
        },
        mlua::Value::String(s) => Ok(s.to_string_lossy()),
        _ => v.to_string(),
    }
}

/// The source name and line of the Lua code that called the running Rust function.
pub fn caller(lua: &Lua) -> Option<(String, Option<usize>)> {
    lua.inspect_stack(1, |d| {
        let src = d.source().short_src.map(|s| s.into_owned())?;
        Some((src, d.current_line()))
    })
    .flatten()
}

/// `file.lua:LINE: ` for the Lua code that called the running Rust function (or "").
pub fn caller_where(lua: &Lua) -> String {
    match caller(lua) {
        Some((src, Some(line))) => format!("{src}:{line}: "),
        Some((src, None)) => format!("{src}: "),
        None => String::new(),
    }
}

/// A path as the user would write it: relative to `cwd` when inside it, without `./`.
pub fn display_path(path: &Path, cwd: &Path) -> String {
    let rel = if path.is_absolute() {
        path.strip_prefix(cwd).unwrap_or(path)
    } else {
        path
    };
    let clean: PathBuf = rel
        .components()
        .filter(|c| !matches!(c, Component::CurDir))
        .collect();
    if clean.as_os_str().is_empty() {
        ".".into()
    } else {
        clean.to_string_lossy().into_owned()
    }
}
