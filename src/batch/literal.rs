//! Plain values declared in a batch script (`set`, `params`) written three ways: as a Lua literal
//! for a `key.path=value` override (read back exactly by the scene's sandbox), as JSON for the
//! manifest and the dry-run lines, and as text for output-name and label templates.

use crate::params::value::{show_number, Value};
use anyhow::{bail, Result};

/// `v` as Lua source that evaluates to the same value. Numbers keep every bit (shortest
/// round-trip form); functions and non-finite numbers other than ±inf cannot be written.
pub fn lua(v: &Value) -> Result<String> {
    Ok(match v {
        Value::Bool(b) => b.to_string(),
        Value::Number(x) if x.is_nan() => bail!("NaN cannot be passed to a scene"),
        Value::Number(x) if x.is_infinite() => {
            if *x > 0.0 { "math.huge" } else { "-math.huge" }.to_string()
        }
        Value::Number(x) => number(*x),
        Value::Str(s) => string(s),
        Value::List(items) => {
            let parts = items.iter().map(lua).collect::<Result<Vec<_>>>()?;
            format!("{{{}}}", parts.join(", "))
        }
        Value::Table(map) => {
            let parts = map
                .iter()
                .map(|(k, v)| Ok(format!("[{}] = {}", string(k), lua(v)?)))
                .collect::<Result<Vec<_>>>()?;
            format!("{{{}}}", parts.join(", "))
        }
        Value::Function(_) => {
            bail!("a function cannot be passed to a scene (only numbers, strings, booleans and tables)")
        }
    })
}

/// A finite number in the shortest form that reads back to the same bits.
fn number(x: f64) -> String {
    if x == x.trunc() && x.abs() < 1e15 {
        format!("{}", x as i64)
    } else {
        format!("{x:?}")
    }
}

/// A Lua string literal (double-quoted; quotes, backslashes and control bytes escaped).
fn string(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            c if (c as u32) < 0x20 || c as u32 == 0x7f => {
                out.push_str(&format!("\\{:03}", c as u32))
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// `v` as JSON (functions as the string `"<function>"`, non-finite numbers as strings).
pub fn json(v: &Value) -> serde_json::Value {
    use serde_json::Value as J;
    match v {
        Value::Bool(b) => J::Bool(*b),
        Value::Number(x) if x.is_finite() => {
            if *x == x.trunc() && x.abs() < 9e15 {
                J::from(*x as i64)
            } else {
                J::from(*x)
            }
        }
        Value::Number(x) => J::String(show_number(*x)),
        Value::Str(s) => J::String(s.clone()),
        Value::List(items) => J::Array(items.iter().map(json).collect()),
        Value::Table(map) => J::Object(map.iter().map(|(k, v)| (k.clone(), json(v))).collect()),
        Value::Function(_) => J::String("<function>".into()),
    }
}

/// `v` as template text: numbers as a user writes them (`0.1`, `16`), lists joined by `x`
/// (`{16, 64}` → `16x64`), tables as `k=v` pairs joined by `,`.
pub fn text(v: &Value) -> String {
    match v {
        Value::Bool(b) => b.to_string(),
        Value::Number(x) => show_number(*x),
        Value::Str(s) => s.clone(),
        Value::List(items) => items.iter().map(text).collect::<Vec<_>>().join("x"),
        Value::Table(map) => map
            .iter()
            .map(|(k, v)| format!("{k}={}", text(v)))
            .collect::<Vec<_>>()
            .join(","),
        Value::Function(_) => "function".into(),
    }
}

/// `v` as a short label: like [`text`], with numbers to 3 significant digits (`0.0317`).
pub fn short(v: &Value) -> String {
    match v {
        Value::Number(x) if x.is_finite() && *x != x.trunc() => {
            let digits = (2 - x.abs().log10().floor() as i32).clamp(0, 12) as usize;
            let s = format!("{x:.digits$}");
            let s = s.trim_end_matches('0').trim_end_matches('.');
            s.to_string()
        }
        Value::List(items) => items.iter().map(short).collect::<Vec<_>>().join("x"),
        other => text(other),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeMap;

    #[test]
    fn short_labels_keep_three_significant_digits() {
        let n = |x: f64| short(&Value::Number(x));
        assert_eq!(n(0.031676392175), "0.0317");
        assert_eq!(n(0.5), "0.5");
        assert_eq!(n(123.456), "123");
        assert_eq!(n(16.0), "16");
        assert_eq!(n(-2.71), "-2.71");
    }

    /// Evaluates a literal in a plain sandbox and converts it back.
    fn read_back(src: &str) -> Value {
        let sb = crate::script::Sandbox::new(Default::default()).unwrap();
        let v: mlua::Value = sb.lua().load(format!("return {src}")).eval().unwrap();
        Value::from_lua(v, "").unwrap().unwrap()
    }

    #[test]
    fn literals_read_back_exactly() {
        let v = Value::Table(BTreeMap::from([
            ("a".into(), Value::Number(0.1)),
            ("tiny".into(), Value::Number(1e-300)),
            ("third".into(), Value::Number(1.0 / 3.0)),
            ("big".into(), Value::Number(-1e300)),
            ("n".into(), Value::Number(42.0)),
            ("inf".into(), Value::Number(f64::INFINITY)),
            ("s".into(), Value::Str("he said \"hi\"\\\n\tα".into())),
            ("key with space".into(), Value::Bool(true)),
            (
                "l".into(),
                Value::List(vec![Value::Number(16.0), Value::Number(64.0)]),
            ),
        ]));
        let src = lua(&v).unwrap();
        let back = read_back(&src);
        assert_eq!(format!("{back:?}"), format!("{v:?}"), "{src}");
        let Value::Table(m) = back else { panic!() };
        let Value::Number(t) = m["third"] else {
            panic!()
        };
        assert_eq!(t.to_bits(), (1.0f64 / 3.0).to_bits());
    }

    #[test]
    fn nan_is_refused_and_text_is_short() {
        assert!(lua(&Value::Number(f64::NAN)).is_err());
        let cells = Value::List(vec![Value::Number(16.0), Value::Number(64.0)]);
        assert_eq!(text(&cells), "16x64");
        assert_eq!(text(&Value::Number(0.25)), "0.25");
        assert_eq!(json(&cells), serde_json::json!([16, 64]));
    }
}
