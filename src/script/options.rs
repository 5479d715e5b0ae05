//! `SandboxOptions`: where `require` looks for modules and how much memory and time a script gets.

use std::path::{Path, PathBuf};
use std::time::Duration;

/// The default memory limit: 512 MiB.
pub const DEFAULT_MEMORY_LIMIT: usize = 512 << 20;

/// The default time limit per script run or per armed call: 2 s.
pub const DEFAULT_TIME_LIMIT: Duration = Duration::from_secs(2);

/// How a [`Sandbox`](super::Sandbox) is set up.
#[derive(Clone, Debug)]
pub struct SandboxOptions {
    /// The scene's folder (relative file names in scenes resolve against it).
    pub root: PathBuf,
    /// Folders `require` searches, in order (`name.lua`, then `name/init.lua` in each).
    pub search_path: Vec<PathBuf>,
    /// Memory limit for the whole Lua state, in bytes.
    pub memory_limit: usize,
    /// Time limit for one script run or one armed call (see `Sandbox::with_time_limit`).
    pub time_limit: Duration,
    /// Values given for the scene's parameters (`lustre.params`).
    pub params: Vec<super::scene_params::Given>,
}

impl Default for SandboxOptions {
    fn default() -> Self {
        SandboxOptions {
            root: PathBuf::from("."),
            search_path: vec![PathBuf::from(".")],
            memory_limit: DEFAULT_MEMORY_LIMIT,
            time_limit: DEFAULT_TIME_LIMIT,
            params: Vec::new(),
        }
    }
}

impl SandboxOptions {
    /// Options for a scene file: root = the scene's folder; search path = that folder,
    /// `./plugins` (from the current directory), then each entry of `$LUSTRE_PATH` (split by `:`),
    /// then the `plugins/` folder of the scene's project (the nearest folder above the scene's
    /// that has one), so shipped scenes find the library from any working directory.
    pub fn for_scene(scene: &Path) -> Self {
        let root = match scene.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let lustre_path = std::env::var_os("LUSTRE_PATH").unwrap_or_default();
        let mut opts = Self::with_search_path(root.clone(), &lustre_path.to_string_lossy());
        let abs = std::path::absolute(&root).unwrap_or(root);
        if let Some(project) = abs
            .ancestors()
            .skip(1)
            .map(|d| d.join("plugins"))
            .find(|d| d.is_dir())
        {
            if !opts.search_path.contains(&project) {
                opts.search_path.push(project);
            }
        }
        opts
    }

    /// Like [`for_scene`](Self::for_scene) with an explicit `$LUSTRE_PATH`-style list.
    pub fn with_search_path(root: PathBuf, lustre_path: &str) -> Self {
        let plugins = match std::env::current_dir() {
            Ok(cwd) => cwd.join("plugins"),
            Err(_) => PathBuf::from("plugins"),
        };
        let mut search_path = vec![root.clone(), plugins];
        search_path.extend(
            lustre_path
                .split(':')
                .filter(|s| !s.is_empty())
                .map(PathBuf::from),
        );
        SandboxOptions {
            root,
            search_path,
            ..Self::default()
        }
    }
}
