//! Content hashes of scene values, Lua functions included, so a reload can tell which parts of
//! a scene changed.
//!
//! A Lua function is hashed by its bytecode (without debug info, so moving it to other lines
//! changes nothing) and, recursively, by the values of its upvalues — locals it captured and
//! `_ENV`, the globals — so editing a constant a map reads is a change. Tables hash by sorted
//! contents (Lua's iteration order is not stable between VMs); standard-library C functions
//! hash by name. Anything that cannot be hashed faithfully (userdata, threads, unknown C
//! functions, or values too large to walk) makes the digest `None`: "always rebuild".

use crate::params::value::Value;
use mlua::{Function, Lua, Table};
use sha2::{Digest as _, Sha256};
use std::collections::HashMap;
use std::ffi::c_void;

/// A SHA-256 content hash.
pub type Digest = [u8; 32];

/// Most Lua values visited for one digest before it gives up (`None`).
const BUDGET: usize = 200_000;

/// Hashes values of one Lua state; memoizes tables and functions it has seen.
pub struct Digester<'a> {
    lua: &'a Lua,
    memo: HashMap<*const c_void, Digest>,
    stack: Vec<*const c_void>,
    c_names: Option<HashMap<*const c_void, String>>,
    visited: usize,
}

fn sha(parts: &[&[u8]]) -> Digest {
    let mut h = Sha256::new();
    for p in parts {
        h.update((p.len() as u64).to_le_bytes());
        h.update(p);
    }
    h.finalize().into()
}

/// The hash of a byte string with a tag.
pub fn of_bytes(tag: &str, bytes: &[u8]) -> Digest {
    sha(&[tag.as_bytes(), bytes])
}

/// Combines digests (in order) under a tag.
pub fn combine(tag: &str, parts: &[Digest]) -> Digest {
    let mut v: Vec<&[u8]> = vec![tag.as_bytes()];
    v.extend(parts.iter().map(|d| d.as_slice()));
    sha(&v)
}

impl<'a> Digester<'a> {
    /// A digester for values that live in `lua`.
    pub fn new(lua: &'a Lua) -> Digester<'a> {
        Digester {
            lua,
            memo: HashMap::new(),
            stack: vec![],
            c_names: None,
            visited: 0,
        }
    }

    /// The digest of a scene value, or `None` when it cannot be hashed faithfully.
    pub fn value(&mut self, v: &Value) -> Option<Digest> {
        self.visited = 0;
        self.scene_value(v)
    }

    fn scene_value(&mut self, v: &Value) -> Option<Digest> {
        self.tick()?;
        Some(match v {
            Value::Bool(b) => sha(&[b"bool", &[*b as u8]]),
            Value::Number(x) => sha(&[b"num", &x.to_bits().to_le_bytes()]),
            Value::Str(s) => sha(&[b"str", s.as_bytes()]),
            Value::List(l) => {
                let parts = l
                    .iter()
                    .map(|x| self.scene_value(x))
                    .collect::<Option<Vec<_>>>()?;
                combine("list", &parts)
            }
            Value::Table(m) => {
                let mut parts = Vec::with_capacity(2 * m.len());
                for (k, x) in m {
                    parts.push(sha(&[b"str", k.as_bytes()]));
                    parts.push(self.scene_value(x)?);
                }
                combine("table", &parts)
            }
            Value::Function(f) => self.function(f)?,
        })
    }

    fn tick(&mut self) -> Option<()> {
        self.visited += 1;
        (self.visited <= BUDGET).then_some(())
    }

    fn lua_value(&mut self, v: &mlua::Value) -> Option<Digest> {
        self.tick()?;
        Some(match v {
            mlua::Value::Nil => sha(&[b"nil"]),
            mlua::Value::Boolean(b) => sha(&[b"bool", &[*b as u8]]),
            mlua::Value::Integer(i) => sha(&[b"num", &(*i as f64).to_bits().to_le_bytes()]),
            mlua::Value::Number(x) => sha(&[b"num", &x.to_bits().to_le_bytes()]),
            mlua::Value::String(s) => sha(&[b"str", &s.as_bytes()]),
            mlua::Value::Table(t) => self.table(t)?,
            mlua::Value::Function(f) => self.function(f)?,
            _ => return None,
        })
    }

    /// Runs `f` for a table or function identified by `ptr`, with memoization and cycle marks.
    fn node(
        &mut self,
        ptr: *const c_void,
        f: impl FnOnce(&mut Self) -> Option<Digest>,
    ) -> Option<Digest> {
        if let Some(d) = self.memo.get(&ptr) {
            return Some(*d);
        }
        if let Some(pos) = self.stack.iter().rposition(|p| *p == ptr) {
            let back = (self.stack.len() - pos) as u64;
            return Some(sha(&[b"cycle", &back.to_le_bytes()]));
        }
        self.stack.push(ptr);
        let d = f(self);
        self.stack.pop();
        let d = d?;
        self.memo.insert(ptr, d);
        Some(d)
    }

    fn table(&mut self, t: &Table) -> Option<Digest> {
        self.node(t.to_pointer(), |me| {
            let mut pairs = Vec::new();
            for pair in t.clone().pairs::<mlua::Value, mlua::Value>() {
                let (k, v) = pair.ok()?;
                pairs.push((me.lua_value(&k)?, me.lua_value(&v)?));
            }
            pairs.sort();
            let mut parts = Vec::with_capacity(2 * pairs.len() + 1);
            for (k, v) in pairs {
                parts.push(k);
                parts.push(v);
            }
            if let Some(mt) = t.metatable() {
                parts.push(me.table(&mt)?);
            }
            Some(combine("ltable", &parts))
        })
    }

    fn function(&mut self, f: &Function) -> Option<Digest> {
        self.node(f.to_pointer(), |me| {
            if f.info().what == "C" {
                let name = me.c_name(f)?;
                return Some(sha(&[b"cfn", name.as_bytes()]));
            }
            let code = f.dump(true);
            let mut parts = vec![of_bytes("code", &code)];
            for up in upvalues(me.lua, f)? {
                parts.push(me.lua_value(&up)?);
            }
            Some(combine("lfn", &parts))
        })
    }

    /// A name for a C function that is the same in every VM of this process: plain C
    /// functions (the standard library) by their code address; closures (Lustre's Rust
    /// functions, whose code address is shared) by where they are reachable from the globals
    /// (`string.format`, `pcall^1`: first upvalue of `pcall`, `<mt>.__index`, …).
    fn c_name(&mut self, f: &Function) -> Option<String> {
        if f.info().num_upvalues == 0 {
            return c_address(self.lua, f).map(|a| format!("@{a:x}"));
        }
        if self.c_names.is_none() {
            let mut walk = Walk {
                lua: self.lua,
                names: HashMap::new(),
                seen: std::collections::HashSet::new(),
            };
            walk.value(&mlua::Value::Table(self.lua.globals()), "", 0);
            self.c_names = Some(walk.names);
        }
        self.c_names.as_ref()?.get(&f.to_pointer()).cloned()
    }
}

/// Names the C closures reachable from the globals (through tables, metatables and upvalues).
struct Walk<'a> {
    lua: &'a Lua,
    names: HashMap<*const c_void, String>,
    seen: std::collections::HashSet<*const c_void>,
}

impl Walk<'_> {
    fn value(&mut self, v: &mlua::Value, name: &str, depth: usize) {
        if depth > 5 {
            return;
        }
        match v {
            mlua::Value::Table(t) => {
                if !self.seen.insert(t.to_pointer()) {
                    return;
                }
                let mut pairs: Vec<(String, mlua::Value)> = t
                    .clone()
                    .pairs::<mlua::Value, mlua::Value>()
                    .filter_map(|p| p.ok())
                    .map(|(k, v)| match k {
                        mlua::Value::String(s) => (s.to_string_lossy(), v),
                        other => (format!("[{other:?}]"), v),
                    })
                    .collect();
                pairs.sort_by(|a, b| a.0.cmp(&b.0));
                for (k, v) in &pairs {
                    self.value(v, &format!("{name}.{k}"), depth + 1);
                }
                if let Some(mt) = t.metatable() {
                    self.value(&mlua::Value::Table(mt), &format!("{name}<mt>"), depth + 1);
                }
            }
            mlua::Value::Function(f) => {
                if !self.seen.insert(f.to_pointer()) {
                    return;
                }
                if f.info().what == "C" {
                    self.names.insert(f.to_pointer(), name.to_string());
                } else if let Some(ups) = upvalues(self.lua, f) {
                    for (i, up) in ups.iter().enumerate() {
                        self.value(up, &format!("{name}^{}", i + 1), depth + 1);
                    }
                }
            }
            _ => {}
        }
    }
}

/// The code address of a C function.
fn c_address(lua: &Lua, f: &Function) -> Option<usize> {
    // SAFETY: reads the C function pointer of the one argument (stack index 1) and pushes it
    // as an integer; stack space for one value is guaranteed by `exec_raw`.
    let (_, a): (mlua::Value, i64) = unsafe {
        lua.exec_raw(f.clone(), |state| {
            let p = mlua::ffi::lua_tocfunction(state, 1);
            mlua::ffi::lua_pushinteger(state, p.map_or(0, |p| p as usize as i64));
        })
    }
    .ok()?;
    (a != 0).then_some(a as usize)
}

/// The values of a Lua function's upvalues, in order.
fn upvalues(lua: &Lua, f: &Function) -> Option<Vec<mlua::Value>> {
    // SAFETY: the closure only reads upvalues of the function passed as its one argument
    // (stack index 1) and leaves them on the stack, checking stack space before each push.
    let values: mlua::MultiValue = unsafe {
        lua.exec_raw(f.clone(), |state| {
            let mut i = 1;
            loop {
                mlua::ffi::luaL_checkstack(state, 2, std::ptr::null());
                if mlua::ffi::lua_getupvalue(state, 1, i).is_null() {
                    break;
                }
                i += 1;
            }
        })
    }
    .ok()?;
    Some(values.into_iter().skip(1).collect())
}

/// Whether a value holds a map evaluated by Lua while rendering (`mode = "exact"`, or a frame
/// map that asks for the point): such parts hold a live VM and are never reused.
pub fn needs_live_lua(v: &Value) -> bool {
    match v {
        Value::Table(m) => {
            matches!(m.get("mode"), Some(Value::Str(s)) if s == "exact")
                || matches!(m.get("point"), Some(Value::Bool(true)))
                || m.values().any(needs_live_lua)
        }
        Value::List(l) => l.iter().any(needs_live_lua),
        _ => false,
    }
}
