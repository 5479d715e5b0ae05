//! `ScriptError`: a user-facing message (`scene.lua:12: attempt to call a nil value`) for any
//! failure of a sandboxed script, made from an `mlua::Error` by [`ScriptError::from_lua`].

use std::fmt;

use super::limits::{format_bytes, TimeLimitExceeded};

/// What kind of failure a [`ScriptError`] reports.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ErrorKind {
    /// The file could not be read.
    Io,
    /// Lua could not parse the file.
    Syntax,
    /// A Lua error at run time (including sandbox and `require` errors).
    Runtime,
    /// The script went over the memory limit.
    Memory,
    /// The script went over the time limit.
    TimeLimit,
}

/// An error from a sandboxed script, with a message ready to show the user.
#[derive(Clone, Debug)]
pub struct ScriptError {
    /// What failed.
    kind: ErrorKind,
    /// The user-facing message.
    message: String,
    /// The original Lua error, if there was one.
    lua: Option<mlua::Error>,
}

impl ScriptError {
    /// An error with the given kind and message (no underlying Lua error).
    pub fn new(kind: ErrorKind, message: impl Into<String>) -> Self {
        ScriptError {
            kind,
            message: message.into(),
            lua: None,
        }
    }

    /// Converts a Lua error; `script` names the running script for errors that carry no position
    /// (memory), and `memory_limit` is quoted in memory messages.
    pub fn from_lua(err: mlua::Error, script: &str, memory_limit: usize) -> Self {
        let (kind, message) = if let Some(t) = err.downcast_ref::<TimeLimitExceeded>() {
            (ErrorKind::TimeLimit, t.to_string())
        } else {
            match innermost(&err) {
                mlua::Error::MemoryError(_) => (
                    ErrorKind::Memory,
                    format!(
                        "{script}: script exceeded the memory limit of {}",
                        format_bytes(memory_limit)
                    ),
                ),
                mlua::Error::SyntaxError { message, .. } => {
                    (ErrorKind::Syntax, strip_traceback(message))
                }
                mlua::Error::RuntimeError(m) => (ErrorKind::Runtime, strip_traceback(m)),
                other => (ErrorKind::Runtime, strip_traceback(&other.to_string())),
            }
        };
        ScriptError {
            kind,
            message,
            lua: Some(err),
        }
    }

    /// The same error with another message (e.g. a corrected position).
    pub fn with_message(mut self, message: String) -> Self {
        self.message = message;
        self
    }

    /// The kind of failure.
    pub fn kind(&self) -> ErrorKind {
        self.kind
    }

    /// The user-facing message, e.g. `scene.lua:12: attempt to call a nil value (global 'f')`.
    pub fn message(&self) -> &str {
        &self.message
    }

    /// The underlying Lua error, if any (with mlua's traceback, for debugging).
    pub fn lua_error(&self) -> Option<&mlua::Error> {
        self.lua.as_ref()
    }
}

impl fmt::Display for ScriptError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for ScriptError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        self.lua
            .as_ref()
            .map(|e| e as &(dyn std::error::Error + 'static))
    }
}

/// Descends through the wrappers mlua puts around errors raised in Rust callbacks.
fn innermost(err: &mlua::Error) -> &mlua::Error {
    match err {
        mlua::Error::CallbackError { cause, .. } | mlua::Error::WithContext { cause, .. } => {
            innermost(cause)
        }
        other => other,
    }
}

/// Drops the `stack traceback:` mlua appends to Lua error messages.
fn strip_traceback(message: &str) -> String {
    let end = message.find("\nstack traceback:").unwrap_or(message.len());
    message[..end].trim_end().to_string()
}

/// ", did you mean \"x\" or \"y\"?" for the names within a small edit distance, or the full list.
pub fn suggest(name: &str, known: &[&str]) -> String {
    let mut scored: Vec<(f64, &str)> = known
        .iter()
        .map(|k| (strsim::jaro_winkler(name, k), *k))
        .filter(|(s, k)| *s > 0.7 || strsim::levenshtein(name, k) <= 2)
        .collect();
    scored.sort_by(|a, b| b.0.total_cmp(&a.0));
    let near: Vec<String> = scored
        .iter()
        .take(3)
        .map(|(_, k)| format!("{k:?}"))
        .collect();
    if near.is_empty() {
        format!("; known: {}", known.join(", "))
    } else {
        format!(
            "; did you mean {}? (known: {})",
            near.join(" or "),
            known.join(", ")
        )
    }
}
