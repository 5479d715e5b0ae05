//! Memory and time limits: `Lua::set_memory_limit` for runaway allocation, and a count hook that
//! checks a deadline every [`HOOK_INTERVAL`] VM instructions so endless loops end cleanly.
//!
//! The hook is installed with `set_global_hook`, so coroutines created by scripts inherit it
//! (a per-thread `set_hook` would silently drop off inside `coroutine.wrap`). Once the deadline
//! has passed, the hook errors at every check, and `pcall`, `xpcall` and `coroutine.resume` re-raise
//! any error they catch, so `while true do pcall(spin) end` cannot swallow the time limit (see
//! [`CATCH_GUARD`] for the two places Lua runs code with hooks off). Long single C calls (a
//! pathological `string.find` pattern) cannot be interrupted: hooks only fire in Lua code, so
//! a [`watchdog`] thread ends the process (status 1, with a message) when one overruns. The
//! deadline is only armed while [`Deadline::arm`]'s guard lives; Lua code run outside it is not
//! time-limited.

use std::fmt;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, Once, Weak};
use std::time::{Duration, Instant};

use mlua::{HookTriggers, Lua, VmState};

/// VM instructions between two deadline checks (a check costs a few nanoseconds).
pub const HOOK_INTERVAL: u32 = 10_000;

/// The error the hook raises when the deadline has passed.
#[derive(Clone, Debug)]
pub struct TimeLimitExceeded {
    /// The full message, e.g. `scene.lua:1: script ran longer than 2 s (time limit; …)`.
    pub message: String,
}

impl fmt::Display for TimeLimitExceeded {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for TimeLimitExceeded {}

/// A shared, lock-free deadline (nanoseconds after `epoch`; 0 = none).
#[derive(Debug)]
pub struct Deadline {
    /// Time origin of `at`.
    epoch: Instant,
    /// Deadline in nanoseconds after `epoch`, or 0 when disarmed.
    at: AtomicU64,
    /// Time allowed per armed run.
    limit: Duration,
}

impl Deadline {
    /// A disarmed deadline that will allow `limit` per armed run (watched by [`watchdog`]).
    pub fn new(limit: Duration) -> Arc<Self> {
        let d = Arc::new(Deadline {
            epoch: Instant::now(),
            at: AtomicU64::new(0),
            limit,
        });
        watch(&d);
        d
    }

    /// How long ago an armed deadline passed, if it has.
    fn overdue(&self) -> Option<Duration> {
        let at = self.at.load(Ordering::Relaxed);
        let now = self.epoch.elapsed().as_nanos();
        (at != 0 && now > u128::from(at)).then(|| Duration::from_nanos((now - at as u128) as u64))
    }

    /// The configured time limit.
    pub fn limit(&self) -> Duration {
        self.limit
    }

    /// Arms the deadline `limit` from now (never later than an already armed one); the
    /// returned guard restores the previous state when dropped, so calls nest.
    pub fn arm(&self) -> DeadlineGuard<'_> {
        let now = self.epoch.elapsed() + self.limit;
        let new = u64::try_from(now.as_nanos()).unwrap_or(u64::MAX).max(1);
        let prev = self.at.load(Ordering::Relaxed);
        let armed = if prev == 0 { new } else { prev.min(new) };
        self.at.store(armed, Ordering::Relaxed);
        DeadlineGuard {
            deadline: self,
            prev,
        }
    }

    /// True if a deadline is armed and has passed.
    fn expired(&self) -> bool {
        let at = self.at.load(Ordering::Relaxed);
        at != 0 && self.epoch.elapsed().as_nanos() >= u128::from(at)
    }
}

/// Deadlines that may be armed, for the [`watchdog`].
static WATCHED: Mutex<Vec<Weak<Deadline>>> = Mutex::new(Vec::new());

fn watch(d: &Arc<Deadline>) {
    let mut w = WATCHED.lock().unwrap_or_else(|e| e.into_inner());
    w.retain(|x| x.strong_count() > 0);
    w.push(Arc::downgrade(d));
    static STARTED: Once = Once::new();
    STARTED.call_once(|| {
        let _ = std::thread::Builder::new()
            .name("lustre-lua-watchdog".into())
            .spawn(watchdog);
    });
}

/// The last resort against a script the hook cannot stop: hooks fire only between VM
/// instructions, so a single library call that runs for ever (`string.find` with a pattern that
/// backtracks exponentially, such as `("a*"):rep(30) .. "b"` on 40 `a`s) would hang the process.
/// When an armed deadline has been overdue for ten times its limit (at least 10 s: the hook
/// checks only every [`HOOK_INTERVAL`] instructions, and instructions that copy megabytes can
/// make that seconds), the process prints a message and exits with status 1.
fn watchdog() {
    loop {
        std::thread::sleep(Duration::from_millis(100));
        let list: Vec<Arc<Deadline>> = WATCHED
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .iter()
            .filter_map(Weak::upgrade)
            .collect();
        for d in list {
            if d.overdue()
                .is_some_and(|o| o > (d.limit * 10).max(Duration::from_secs(10)))
            {
                eprintln!(
                    "lustre: a script ran longer than {} (time limit) inside a single library call that cannot be interrupted (e.g. string.find with a pattern that backtracks without end); exiting",
                    format_duration(d.limit)
                );
                std::process::exit(1);
            }
        }
    }
}

/// Restores the previous deadline when dropped (see [`Deadline::arm`]).
pub struct DeadlineGuard<'a> {
    /// The deadline to restore.
    deadline: &'a Deadline,
    /// Its value before arming.
    prev: u64,
}

impl Drop for DeadlineGuard<'_> {
    fn drop(&mut self) {
        self.deadline.at.store(self.prev, Ordering::Relaxed);
    }
}

/// Wraps the functions that catch errors so they re-raise once the deadline has passed, skips
/// `xpcall` message handlers then (Lua runs them inside the hook, where hooks are off), and
/// refuses `__gc` metamethods (finalizers also run with hooks off, so a loop there is unstoppable).
pub const CATCH_GUARD: &str = r#"
local expired = ...
local pcall_, xpcall_, resume_, setmetatable_ = pcall, xpcall, coroutine.resume, setmetatable
local error, rawget, type, tostring, gsub = error, rawget, type, tostring, string.gsub
local function check(ok, ...)
  if not ok and expired() then error((...), 0) end
  return ok, ...
end
pcall = function(...) return check(pcall_(...)) end
xpcall = function(f, handler, ...)
  local function guarded(e)
    if expired() then return e end
    return handler(e)
  end
  return check(xpcall_(f, guarded, ...))
end
coroutine.resume = function(...) return check(resume_(...)) end
setmetatable = function(t, mt)
  if type(mt) == "table" and rawget(mt, "__gc") ~= nil then
    error("__gc metamethods are not available in Lustre scripts (sandboxed)", 2)
  end
  -- Errors (a protected metatable, a bad argument) name the caller's line, not this wrapper.
  local ok, r = pcall_(setmetatable_, t, mt)
  if not ok then error((gsub(tostring(r), "to '%?'", "to 'setmetatable'")), 2) end
  return r
end
"#;

/// Installs the instruction-count hook that enforces `deadline` on every thread of `lua`, and
/// the guards that keep `pcall` and friends from catching a time-limit error.
pub fn install(lua: &Lua, deadline: Arc<Deadline>) -> mlua::Result<()> {
    let d = deadline.clone();
    let expired = lua.create_function(move |_, ()| Ok(d.expired()))?;
    lua.load(CATCH_GUARD)
        .set_name("=lustre limits")
        .call::<()>(expired)?;
    let triggers = HookTriggers::new().every_nth_instruction(HOOK_INTERVAL);
    lua.set_global_hook(triggers, move |_lua, debug| {
        if !deadline.expired() {
            return Ok(VmState::Continue);
        }
        let src = debug.source().short_src.map(|s| s.into_owned());
        let place = match (src, debug.current_line()) {
            (Some(s), Some(line)) => format!("{s}:{line}: "),
            (Some(s), None) => format!("{s}: "),
            _ => String::new(),
        };
        let message = format!(
            "{place}script ran longer than {} (time limit; an endless loop?)",
            format_duration(deadline.limit())
        );
        Err(mlua::Error::external(TimeLimitExceeded { message }))
    })
}

/// Formats a duration the way a user would write it: `2 s`, `0.5 s`, `150 ms`.
pub fn format_duration(d: Duration) -> String {
    let s = d.as_secs_f64();
    if s >= 1.0 || s == 0.0 {
        format!("{} s", (s * 1000.0).round() / 1000.0)
    } else if s >= 0.1 {
        format!("{} s", (s * 100.0).round() / 100.0)
    } else {
        format!("{} ms", (s * 1e4).round() / 10.0)
    }
}

/// Formats a byte count: `512 MiB`, `1.5 GiB`, `640 KiB`, `100 bytes`.
pub fn format_bytes(n: usize) -> String {
    const UNITS: [(&str, usize); 3] = [("GiB", 1 << 30), ("MiB", 1 << 20), ("KiB", 1 << 10)];
    for (unit, size) in UNITS {
        if n >= size {
            let x = n as f64 / size as f64;
            return if n.is_multiple_of(size) {
                format!("{} {unit}", n / size)
            } else {
                format!("{:.1} {unit}", x)
            };
        }
    }
    format!("{n} bytes")
}
