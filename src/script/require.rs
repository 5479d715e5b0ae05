//! A safe `require(name)`: `name` (dots → `/`) is looked up as `name.lua`, then `name/init.lua`, in
//! the search-path folders only. Absolute names and `..` are rejected, modules are cached by their
//! resolved path (like `package.loaded`), cycles are reported with the chain of files, chunks are
//! named `@<path>` so messages read `file.lua:3: …`, and every file loaded is recorded as a
//! dependency (for hot reload).

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, MutexGuard};

use mlua::{Lua, Table, Value};

use super::sandbox::{caller_where, display_path};

/// Registry key of the table caching loaded modules by resolved path.
const LOADED_KEY: &str = "lustre.loaded";

/// The module loader's state, shared by the sandbox and the `require` function.
#[derive(Debug, Default)]
pub struct Modules {
    /// Folders searched, in order.
    pub search_path: Vec<PathBuf>,
    /// The current directory when the sandbox was made (for display names).
    pub cwd: PathBuf,
    /// Every file loaded (canonical paths, first-load order).
    pub dependencies: Vec<PathBuf>,
    /// Files being loaded right now, outermost first (for cycle detection).
    pub loading: Vec<PathBuf>,
}

/// Shared handle to [`Modules`].
pub type SharedModules = Arc<Mutex<Modules>>;

/// Locks the state, ignoring poisoning (the state stays consistent between statements).
pub fn lock(m: &SharedModules) -> MutexGuard<'_, Modules> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

impl Modules {
    /// Records `path` as a dependency (once) and returns its canonical form.
    pub fn record(&mut self, path: &Path) -> PathBuf {
        let canon = path.canonicalize().unwrap_or_else(|_| path.to_path_buf());
        if !self.dependencies.contains(&canon) {
            self.dependencies.push(canon.clone());
        }
        canon
    }

    /// The display name of a path (`scenes/stripes.lua`).
    pub fn display(&self, path: &Path) -> String {
        display_path(path, &self.cwd)
    }

    /// The first existing candidate for `rel`, or the list of candidates tried.
    fn find(&self, rel: &str) -> Result<PathBuf, Vec<PathBuf>> {
        let mut tried = Vec::new();
        for dir in &self.search_path {
            for cand in [
                dir.join(format!("{rel}.lua")),
                dir.join(rel).join("init.lua"),
            ] {
                if cand.is_file() {
                    return Ok(cand);
                }
                tried.push(cand);
            }
        }
        Err(tried)
    }
}

/// Turns a module name into a relative path (`a.b` → `a/b`), refusing escapes.
pub fn module_path(name: &str) -> Result<String, String> {
    if name.is_empty() {
        return Err("the module name is empty".into());
    }
    if name.starts_with('/') || name.starts_with('\\') {
        return Err("absolute paths are not allowed; name a module on the search path".into());
    }
    if name.contains('\0') {
        return Err("the module name contains a NUL byte".into());
    }
    let parts: Vec<&str> = name.split(['.', '/', '\\']).collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err(
            "'..' and empty name parts are not allowed; modules must stay on the \
                    search path (write \"dir.module\")"
                .into(),
        );
    }
    Ok(parts.join("/"))
}

/// Installs the global `require` backed by `modules`.
pub fn install(lua: &Lua, modules: SharedModules) -> mlua::Result<()> {
    lua.set_named_registry_value(LOADED_KEY, lua.create_table()?)?;
    let require = lua.create_function(move |lua, name: Value| require(lua, &modules, name))?;
    lua.globals().raw_set("require", require)
}

/// The body of `require(name)`.
fn require(lua: &Lua, modules: &SharedModules, name: Value) -> mlua::Result<Value> {
    let fail = |msg: String| mlua::Error::RuntimeError(format!("{}{msg}", caller_where(lua)));
    let name = match &name {
        Value::String(s) => s.to_string_lossy(),
        other => {
            let kind = other.type_name();
            return Err(fail(format!(
                "require expects a module name (a string), got {kind}"
            )));
        }
    };
    let rel = module_path(&name).map_err(|m| fail(format!("require \"{name}\": {m}")))?;
    let (path, key, shown) = {
        let m = lock(modules);
        let path = m.find(&rel).map_err(|tried| {
            let list: String = tried
                .iter()
                .map(|p| format!("\n\tno file '{}'", m.display(p)))
                .collect();
            let hint = match name.strip_suffix(".lua") {
                Some(base) => format!(" (write require \"{base}\", without .lua)"),
                None => String::new(),
            };
            fail(format!("module '{name}' not found{hint}:{list}"))
        })?;
        let key = path.canonicalize().unwrap_or_else(|_| path.clone());
        let shown = m.display(&path);
        (path, key, shown)
    };
    let loaded: Table = lua.named_registry_value(LOADED_KEY)?;
    let cache_key = key.to_string_lossy().into_owned();
    let cached: Value = loaded.raw_get(cache_key.as_str())?;
    if !cached.is_nil() {
        return Ok(cached);
    }
    {
        let mut m = lock(modules);
        if let Some(i) = m.loading.iter().position(|p| *p == key) {
            let chain: Vec<String> = m.loading[i..]
                .iter()
                .chain(std::iter::once(&key))
                .map(|p| m.display(p))
                .collect();
            return Err(fail(format!("require cycle: {}", chain.join(" → "))));
        }
        m.record(&path);
        m.loading.push(key.clone());
    }
    let result = std::fs::read(&path)
        .map_err(|e| fail(format!("cannot read module '{name}' ({shown}): {e}")))
        .and_then(|src| {
            lua.load(skip_shebang(src))
                .set_name(format!("@{shown}"))
                .into_function()?
                .call::<Value>((name.as_str(), shown.as_str()))
        });
    lock(modules).loading.pop();
    let value = match result? {
        Value::Nil => Value::Boolean(true),
        v => v,
    };
    loaded.raw_set(cache_key, value.clone())?;
    Ok(value)
}

/// Blanks a leading `#!` line (as `lua` does for files), keeping line numbers.
pub fn skip_shebang(mut src: Vec<u8>) -> Vec<u8> {
    if src.starts_with(b"#") {
        let end = src.iter().position(|&b| b == b'\n').unwrap_or(src.len());
        src.drain(..end);
    }
    src
}
