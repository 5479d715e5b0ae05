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
//!
//! So that the watchdog's message can name the file and line, the deadline carries *what* is
//! running (`scene.lua`, or `` `shapes[1].frame_map` bake ``) and the last place Lua code was
//! seen: the hook records it every [`HOOK_INTERVAL`] instructions, and the pattern functions
//! (`string.find`, `match`, `gmatch`, `gsub`, the only library calls that can run for ever on
//! small inputs) record their caller's line before they start ([`PATTERN_GUARD`]).

use std::fmt;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::RwLock;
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
    /// The deadlines armed now (guard id, nanoseconds after `epoch`); `at` is their minimum.
    /// A set rather than a saved previous value: threads that share a Lua state (waiting on
    /// its lock) arm and disarm in any order, and a restored stale value would stay armed.
    active: Mutex<Vec<(u64, u64)>>,
    /// The next guard id.
    next_guard: AtomicU64,
    /// How long the last [`Deadline::arm_until`] run was given, in nanoseconds (for messages).
    span: AtomicU64,
    /// What the armed run is (`scene.lua`, `` `shapes[1].frame_map` bake ``), for messages.
    what: Mutex<String>,
    /// The last place Lua code was seen running (`scene.lua:12`), for the watchdog's message.
    site: Mutex<Option<String>>,
}

impl Deadline {
    /// A disarmed deadline that will allow `limit` per armed run (watched by [`watchdog`]).
    pub fn new(limit: Duration) -> Arc<Self> {
        let d = Arc::new(Deadline {
            epoch: Instant::now(),
            at: AtomicU64::new(0),
            active: Mutex::new(Vec::new()),
            next_guard: AtomicU64::new(0),
            span: AtomicU64::new(0),
            limit,
            what: Mutex::new(String::new()),
            site: Mutex::new(None),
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

    /// How long the last run armed with [`Deadline::arm_until`] was given (rounded up to the
    /// limit's unit, at least the limit).
    pub fn armed_for(&self) -> Duration {
        let span = Duration::from_nanos(self.span.load(Ordering::Relaxed));
        // The span was measured a moment after the bake began: round to the limit's multiple.
        let k = (span.as_secs_f64() / self.limit.as_secs_f64().max(1e-9))
            .ceil()
            .max(1.0);
        self.limit.mul_f64(k)
    }

    /// The configured time limit.
    pub fn limit(&self) -> Duration {
        self.limit
    }

    /// Arms the deadline `limit` from now (never later than an already armed one); the
    /// returned guard restores the previous state when dropped, so calls nest.
    pub fn arm(&self) -> DeadlineGuard<'_> {
        let end = self.epoch.elapsed() + self.limit;
        let id = self.push(u64::try_from(end.as_nanos()).unwrap_or(u64::MAX).max(1));
        DeadlineGuard {
            deadline: self,
            id,
            prev_what: None,
        }
    }

    /// Arms the deadline at `end` (never later than an already armed one), e.g. one deadline
    /// over a whole bake; `what` names the run in messages while it is armed.
    pub fn arm_until(&self, end: Instant, what: &str) -> DeadlineGuard<'_> {
        let at = end.saturating_duration_since(self.epoch);
        let span = end.saturating_duration_since(Instant::now());
        self.span.store(
            u64::try_from(span.as_nanos()).unwrap_or(u64::MAX),
            Ordering::Relaxed,
        );
        let id = self.push(u64::try_from(at.as_nanos()).unwrap_or(u64::MAX).max(1));
        let prev_what = Some(self.what());
        self.set_what(what);
        DeadlineGuard {
            deadline: self,
            id,
            prev_what,
        }
    }

    /// Adds an armed deadline; returns its guard id.
    fn push(&self, at: u64) -> u64 {
        let id = self.next_guard.fetch_add(1, Ordering::Relaxed);
        let mut active = self.active.lock().unwrap_or_else(|e| e.into_inner());
        active.push((id, at));
        let min = active.iter().map(|a| a.1).min().unwrap_or(0);
        self.at.store(min, Ordering::Relaxed);
        id
    }

    /// Removes the armed deadline of guard `id`.
    fn pop(&self, id: u64) {
        let mut active = self.active.lock().unwrap_or_else(|e| e.into_inner());
        active.retain(|a| a.0 != id);
        let min = active.iter().map(|a| a.1).min().unwrap_or(0);
        self.at.store(min, Ordering::Relaxed);
    }

    /// Names what is running (for the watchdog's message).
    pub fn set_what(&self, what: &str) {
        let mut w = self.what.lock().unwrap_or_else(|e| e.into_inner());
        if *w != what {
            *w = what.to_string();
        }
        *self.site.lock().unwrap_or_else(|e| e.into_inner()) = None;
    }

    /// Records where Lua code is running (`file.lua:12`).
    pub fn note_site(&self, site: String) {
        *self.site.lock().unwrap_or_else(|e| e.into_inner()) = Some(site);
    }

    /// The last recorded place (`file.lua:12`), if any.
    pub fn site(&self) -> Option<String> {
        self.site.lock().unwrap_or_else(|e| e.into_inner()).clone()
    }

    /// What is running, as named by [`Deadline::arm_until`] or [`Deadline::set_what`].
    pub fn what(&self) -> String {
        self.what.lock().unwrap_or_else(|e| e.into_inner()).clone()
    }

    /// The watchdog's message for a call that overran this deadline and cannot be interrupted.
    pub fn overrun_message(&self) -> String {
        let what = self.what();
        let place = self.site().unwrap_or_else(|| what.clone());
        let during = if what.is_empty() || place.starts_with(&what) {
            String::new()
        } else {
            format!(" (in {what})")
        };
        format!(
            "{place}: script ran longer than {} (time limit){during} inside a single library call that cannot be interrupted (e.g. string.find with a pattern that backtracks without end)",
            format_duration(self.limit)
        )
    }

    /// True if a deadline is armed and has passed.
    fn expired(&self) -> bool {
        let at = self.at.load(Ordering::Relaxed);
        at != 0 && self.epoch.elapsed().as_nanos() >= u128::from(at)
    }
}

/// Deadlines that may be armed, for the [`watchdog`].
static WATCHED: Mutex<Vec<Weak<Deadline>>> = Mutex::new(Vec::new());

/// How long past a deadline the watchdog waits before it ends the process (`None`: the
/// default, ten times the limit and at least 10 s).
static GRACE: RwLock<Option<Duration>> = RwLock::new(None);

/// Sets how long the watchdog waits past an overdue deadline before it ends the process (at
/// least the deadline's own limit). A worker process that can be restarted sets a short grace
/// (the process is disposable: the script fails either way); `None` restores the default.
pub fn set_watchdog_grace(grace: Option<Duration>) {
    *GRACE.write().unwrap_or_else(|e| e.into_inner()) = grace;
}

/// The grace the watchdog gives a deadline with time limit `limit`.
fn grace_for(limit: Duration) -> Duration {
    GRACE
        .read()
        .unwrap_or_else(|e| e.into_inner())
        .map(|g| g.max(limit))
        .unwrap_or_else(|| (limit * 10).max(Duration::from_secs(10)))
}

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
/// make that seconds; see [`set_watchdog_grace`]), the process prints a message naming the
/// file and line and the limit, and exits with status 1.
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
            if d.overdue().is_some_and(|o| o > grace_for(d.limit)) {
                eprintln!("lustre: {}; exiting", d.overrun_message());
                std::process::exit(1);
            }
        }
    }
}

/// Restores the previous deadline when dropped (see [`Deadline::arm`]).
pub struct DeadlineGuard<'a> {
    /// The deadline to restore.
    deadline: &'a Deadline,
    /// Its entry among the armed deadlines.
    id: u64,
    /// What was running before [`Deadline::arm_until`] named another run.
    prev_what: Option<String>,
}

impl Drop for DeadlineGuard<'_> {
    fn drop(&mut self) {
        self.deadline.pop(self.id);
        if let Some(w) = self.prev_what.take() {
            *self.deadline.what.lock().unwrap_or_else(|e| e.into_inner()) = w;
        }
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

/// The chunk name of [`PATTERN_GUARD`]: errors the pattern functions raise carry it as their
/// position, which [`fix_pattern_position`] replaces by the caller's.
pub const PATTERN_CHUNK: &str = "lustre strings";

/// Wraps the pattern functions so that each records its caller's line (through `note`) before
/// the one C call that no hook can interrupt.
pub const PATTERN_GUARD: &str = r#"
local note = ...
local find, match, gmatch, gsub = string.find, string.match, string.gmatch, string.gsub
string.find = function(...) note() return find(...) end
string.match = function(...) note() return match(...) end
string.gmatch = function(...) note() return gmatch(...) end
string.gsub = function(...) note() return gsub(...) end
"#;

/// Replaces the position of [`PATTERN_GUARD`] at the start of an error message
/// (`lustre strings:4: malformed pattern`) by the caller's line recorded in `deadline`.
pub fn fix_pattern_position(message: &str, deadline: &Deadline) -> Option<String> {
    let rest = message.strip_prefix(PATTERN_CHUNK)?.strip_prefix(':')?;
    let (line, tail) = rest.split_once(':')?;
    line.parse::<u32>().ok()?;
    // A tail call (`return s:find(p)`) leaves no caller frame: then the file alone.
    let place = deadline.site().unwrap_or_else(|| deadline.what());
    (!place.is_empty()).then(|| format!("{place}:{tail}"))
}

/// Installs the instruction-count hook that enforces `deadline` on every thread of `lua`, and
/// the guards that keep `pcall` and friends from catching a time-limit error.
pub fn install(lua: &Lua, deadline: Arc<Deadline>) -> mlua::Result<()> {
    let d = deadline.clone();
    let expired = lua.create_function(move |_, ()| Ok(d.expired()))?;
    lua.load(CATCH_GUARD)
        .set_name("=lustre limits")
        .call::<()>(expired)?;
    let d = deadline.clone();
    let note = lua.create_function(move |lua, ()| {
        // Level 1 is the wrapper in PATTERN_GUARD; level 2 its caller.
        let site = lua.inspect_stack(2, |dbg| {
            let src = dbg.source().short_src.map(|s| s.into_owned())?;
            Some(match dbg.current_line() {
                Some(l) => format!("{src}:{l}"),
                None => src,
            })
        });
        if let Some(Some(site)) = site {
            d.note_site(site);
        }
        Ok(())
    })?;
    lua.load(PATTERN_GUARD)
        .set_name(format!("={PATTERN_CHUNK}"))
        .call::<()>(note)?;
    let triggers = HookTriggers::new().every_nth_instruction(HOOK_INTERVAL);
    lua.set_global_hook(triggers, move |_lua, debug| {
        let src = debug.source().short_src.map(|s| s.into_owned());
        let line = debug.current_line();
        if !deadline.expired() {
            if let Some(s) = src.filter(|s| !s.starts_with("lustre ")) {
                deadline.note_site(match line {
                    Some(l) => format!("{s}:{l}"),
                    None => s,
                });
            }
            return Ok(VmState::Continue);
        }
        let place = match (src, line) {
            (Some(s), Some(line)) => format!("{s}:{line}: "),
            (Some(s), None) => format!("{s}: "),
            _ => String::new(),
        };
        let what = deadline.what();
        let message = if what.contains("` bake") {
            format!(
                "{place}script ran longer than {} in all (the time limit of {what}, over all its calls: the limit per 256² texels; an endless loop or too slow a map?)",
                format_duration(deadline.armed_for())
            )
        } else {
            format!(
                "{place}script ran longer than {} (time limit; an endless loop?)",
                format_duration(deadline.limit())
            )
        };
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_deadline_over_many_calls_keeps_the_earlier_end_and_restores_what_ran() {
        let d = Deadline::new(Duration::from_secs(5));
        d.set_what("scene.lua");
        {
            let _bake = d.arm_until(Instant::now(), "the `m` bake");
            assert_eq!(d.what(), "the `m` bake");
            {
                // A call inside the bake arms its own limit but cannot extend the bake's.
                let _call = d.arm();
                assert!(d.expired(), "the bake's end stays");
            }
            assert!(d.expired());
        }
        assert!(!d.expired(), "disarmed");
        assert_eq!(d.what(), "scene.lua");
    }

    #[test]
    fn the_overrun_message_names_the_place_and_the_limit() {
        let d = Deadline::new(Duration::from_millis(300));
        d.set_what("scene.lua");
        assert!(d
            .overrun_message()
            .starts_with("scene.lua: script ran longer than 0.3 s"));
        d.note_site("scene.lua:2".into());
        let m = d.overrun_message();
        assert!(
            m.starts_with("scene.lua:2: script ran longer than 0.3 s (time limit) inside"),
            "{m}"
        );
        let _g = d.arm_until(
            Instant::now() + Duration::from_secs(1),
            "the `shapes[1].frame_map.fn` bake",
        );
        d.note_site("scene.lua:9".into());
        let m = d.overrun_message();
        assert!(
            m.starts_with("scene.lua:9:") && m.contains("(in the `shapes[1].frame_map.fn` bake)"),
            "{m}"
        );
    }

    #[test]
    fn pattern_errors_get_the_callers_line() {
        let d = Deadline::new(Duration::from_secs(1));
        d.note_site("scene.lua:4".into());
        assert_eq!(
            fix_pattern_position("lustre strings:6: malformed pattern (ends with '%')", &d)
                .as_deref(),
            Some("scene.lua:4: malformed pattern (ends with '%')")
        );
        assert_eq!(fix_pattern_position("scene.lua:3: other", &d), None);
    }
}

#[cfg(test)]
mod concurrency {
    use super::*;

    #[test]
    fn guards_dropped_out_of_order_leave_nothing_armed() {
        // Two threads that share a Lua state arm its deadline and drop their guards in the
        // other order: nothing may stay armed (a stale deadline would make the watchdog end an
        // idle process).
        let d = Deadline::new(Duration::from_secs(1));
        let a = d.arm();
        let b = d.arm_until(Instant::now() + Duration::from_millis(500), "the `m` bake");
        drop(a);
        assert!(d.at.load(Ordering::Relaxed) != 0, "b is still armed");
        drop(b);
        assert_eq!(d.at.load(Ordering::Relaxed), 0);
        assert!(d.overdue().is_none());
    }
}
