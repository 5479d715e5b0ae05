//! A sandboxed Lua 5.4 VM for scene, frame-map, microsurface and batch scripts.
//!
//! [`Sandbox`] owns an `mlua::Lua` with only the safe libraries (see [`sandbox`]), a file-based
//! `require` restricted to the search path ([`require`]), and memory and time limits ([`limits`]).
//! Every failure comes back as a [`ScriptError`] whose message names the file and line the way the
//! user would write them: `scene.lua:12: attempt to call a nil value (global 'f')`.
//!
//! ```no_run
//! # use lustre::script::{Sandbox, SandboxOptions};
//! # use std::path::Path;
//! let scene = Path::new("scenes/fig5.lua");
//! let sb = Sandbox::new(SandboxOptions::for_scene(scene))?;
//! let value = sb.run_file(scene)?;                 // the table the scene returns
//! let deps = sb.dependencies();                    // scene + every module it required
//! # Ok::<(), lustre::script::ScriptError>(())
//! ```

pub mod error;
pub mod limits;
pub mod options;
pub mod require;
pub mod sandbox;
pub mod scene_params;

#[cfg(test)]
mod tests;

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use mlua::{FromLuaMulti, Function, IntoLuaMulti, Lua};

pub use error::{ErrorKind, ScriptError};
pub use options::{SandboxOptions, DEFAULT_MEMORY_LIMIT, DEFAULT_TIME_LIMIT};

use limits::Deadline;
use require::{lock, Modules, SharedModules};

/// A sandboxed Lua state with a module loader, a memory limit and a time limit. Clones share
/// the same state.
#[derive(Clone)]
pub struct Sandbox {
    /// The Lua state.
    lua: Lua,
    /// The options it was made with.
    opts: SandboxOptions,
    /// The time limit shared with the hook.
    deadline: Arc<Deadline>,
    /// The module loader's state shared with `require`.
    modules: SharedModules,
    /// The last time or memory limit error of [`Sandbox::call`], for callers that turn errors
    /// into a fallback value (exact-mode maps) but must not ignore a runaway script.
    limit_error: Arc<Mutex<Option<ScriptError>>>,
    /// The scene's parameters: the values given and the declarations seen.
    params: scene_params::SharedParams,
}

impl Sandbox {
    /// Creates the Lua state, installs the sandboxed globals, `require`, and both limits.
    pub fn new(opts: SandboxOptions) -> Result<Sandbox, ScriptError> {
        let internal = |e: mlua::Error| {
            ScriptError::new(
                ErrorKind::Runtime,
                format!("cannot set up the Lua sandbox: {e}"),
            )
        };
        let lua = sandbox::new_state().map_err(internal)?;
        let cwd = std::env::current_dir().unwrap_or_default();
        let modules = Arc::new(Mutex::new(Modules {
            search_path: opts.search_path.clone(),
            cwd,
            ..Modules::default()
        }));
        require::install(&lua, modules.clone()).map_err(internal)?;
        let deadline = Deadline::new(opts.time_limit);
        limits::install(&lua, deadline.clone()).map_err(internal)?;
        lua.set_memory_limit(opts.memory_limit).map_err(internal)?;
        let params = scene_params::shared(opts.params.clone());
        scene_params::install(&lua, params.clone()).map_err(internal)?;
        Ok(Sandbox {
            lua,
            opts,
            deadline,
            modules,
            limit_error: Arc::default(),
            params,
        })
    }

    /// Runs a script file under the time limit and returns its return value.
    pub fn run_file(&self, path: &Path) -> Result<mlua::Value, ScriptError> {
        let (shown, canon) = {
            let mut m = lock(&self.modules);
            (m.display(path), m.record(path))
        };
        let src = std::fs::read(path).map_err(|e| {
            ScriptError::new(
                ErrorKind::Io,
                format!("{shown}: cannot read the script: {e}"),
            )
        })?;
        lock(&self.modules).loading.push(canon);
        self.deadline.set_what(&shown);
        let result = self.with_time_limit(|| {
            self.lua
                .load(require::skip_shebang(src))
                .set_name(format!("@{shown}"))
                .call(())
        });
        lock(&self.modules).loading.pop();
        result.map_err(|e| self.error(e, &shown))
    }

    /// Calls a Lua function (e.g. a frame map the script returned) under the time limit.
    pub fn call<R: FromLuaMulti>(
        &self,
        f: &Function,
        args: impl IntoLuaMulti,
    ) -> Result<R, ScriptError> {
        self.with_time_limit(|| f.call::<R>(args)).map_err(|e| {
            let info = f.info();
            let e = self.error(e, info.short_src.as_deref().unwrap_or("lua"));
            if matches!(e.kind(), ErrorKind::TimeLimit | ErrorKind::Memory) {
                *self.limit_error.lock().unwrap_or_else(|p| p.into_inner()) = Some(e.clone());
            }
            e
        })
    }

    /// Takes the last time or memory limit error raised by [`Sandbox::call`], if any.
    pub fn take_limit_error(&self) -> Option<ScriptError> {
        self.limit_error
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .take()
    }

    /// Runs `f` with the deadline armed `time_limit` from now (nested calls keep the earlier
    /// deadline). Lua code run by `f` that passes it fails with a time-limit error.
    pub fn with_time_limit<R>(&self, f: impl FnOnce() -> R) -> R {
        let _armed = self.deadline.arm();
        f()
    }

    /// Runs `f` with the deadline armed at `end` at the latest (one deadline over many calls,
    /// e.g. a whole bake); `what` names the run in time-limit messages.
    pub fn with_deadline<R>(
        &self,
        end: std::time::Instant,
        what: &str,
        f: impl FnOnce() -> R,
    ) -> R {
        let _armed = self.deadline.arm_until(end, what);
        f()
    }

    /// Converts a Lua error raised while running `script` into a user-facing [`ScriptError`].
    pub fn error(&self, err: mlua::Error, script: &str) -> ScriptError {
        let e = ScriptError::from_lua(err, script, self.opts.memory_limit);
        match limits::fix_pattern_position(e.message(), &self.deadline) {
            Some(m) => e.with_message(m),
            None => e,
        }
    }

    /// The underlying Lua state.
    pub fn lua(&self) -> &Lua {
        &self.lua
    }

    /// The scene parameters declared so far (`lustre.params`), with the values used.
    pub fn scene_params(&self) -> Vec<scene_params::Declared> {
        scene_params::declared(&self.params)
    }

    /// An error for a `--param` that the scene, now run, did not declare.
    pub fn check_params(&self, scene: &str) -> Result<(), String> {
        scene_params::check_given(&self.params, scene)
    }

    /// The options the sandbox was made with.
    pub fn options(&self) -> &SandboxOptions {
        &self.opts
    }

    /// Every file loaded so far (scripts run and modules required, transitively), canonical paths
    /// in first-load order; files that failed to parse are included, so a watcher sees fixes.
    pub fn dependencies(&self) -> Vec<PathBuf> {
        lock(&self.modules).dependencies.clone()
    }
}
