//! TEMPORARY shim for the sandboxed VM (replaced by the real sandbox on merge).

use std::path::{Path, PathBuf};
use std::time::Duration;

/// Sandbox settings.
pub struct SandboxOptions {
    /// Scene folder.
    pub root: PathBuf,
    /// Module search path.
    pub search_path: Vec<PathBuf>,
    /// Bytes.
    pub memory_limit: usize,
    /// Wall time.
    pub time_limit: Duration,
}

impl SandboxOptions {
    /// Defaults for a scene.
    pub fn for_scene(scene: &Path) -> Self {
        let root = scene.parent().unwrap_or(Path::new(".")).to_path_buf();
        SandboxOptions {
            root: root.clone(),
            search_path: vec![root],
            memory_limit: 512 << 20,
            time_limit: Duration::from_secs(2),
        }
    }
}

/// A script error with a user-facing message.
#[derive(Debug)]
pub struct ScriptError(pub String);
impl std::fmt::Display for ScriptError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}
impl std::error::Error for ScriptError {}

/// The VM.
pub struct Sandbox {
    lua: mlua::Lua,
}

impl Sandbox {
    /// New VM.
    pub fn new(_opts: SandboxOptions) -> Result<Sandbox, ScriptError> {
        Ok(Sandbox {
            lua: mlua::Lua::new(),
        })
    }
    /// Runs a file.
    pub fn run_file(&self, path: &Path) -> Result<mlua::Value, ScriptError> {
        let src = std::fs::read_to_string(path)
            .map_err(|e| ScriptError(format!("{}: {e}", path.display())))?;
        self.lua
            .load(src)
            .set_name(format!("@{}", path.display()))
            .eval()
            .map_err(|e| ScriptError(e.to_string()))
    }
    /// Calls a function.
    pub fn call<R: mlua::FromLuaMulti>(
        &self,
        f: &mlua::Function,
        args: impl mlua::IntoLuaMulti,
    ) -> Result<R, ScriptError> {
        f.call::<R>(args).map_err(|e| ScriptError(e.to_string()))
    }
    /// The VM.
    pub fn lua(&self) -> &mlua::Lua {
        &self.lua
    }
    /// Files loaded.
    pub fn dependencies(&self) -> Vec<PathBuf> {
        vec![]
    }
}
