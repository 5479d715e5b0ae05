//! Name templates: `out/{scene}_{alpha_u}.png`, `α = {alpha_u:.3}`, `{id:03}`.
//!
//! `{key}` is replaced by the value of `key` (see [`super::literal::text`]); `{key:.N}` writes a
//! number with N decimals and `{key:0N}` an integer padded with zeros to N digits; `{{` and `}}`
//! are literal braces. In file names, characters other than letters, digits and `.-_+=,`
//! inside substituted values become `_`, so a value never adds a folder.

use super::literal;
use crate::params::suggest;
use crate::params::value::Value;

/// Expands `template`; `lookup` gives a key's value and `known` the keys there are (for the
/// error's suggestions). `file_name` sanitizes substituted values for use in a path.
pub fn expand(
    template: &str,
    lookup: &dyn Fn(&str) -> Option<Value>,
    known: &[&str],
    file_name: bool,
) -> Result<String, String> {
    let mut out = String::with_capacity(template.len() + 16);
    let mut rest = template;
    while let Some(i) = rest.find(['{', '}']) {
        out.push_str(&rest[..i]);
        let c = rest.as_bytes()[i];
        let after = &rest[i + 1..];
        if after.as_bytes().first() == Some(&c) {
            out.push(c as char);
            rest = &after[1..];
            continue;
        }
        if c == b'}' {
            return Err(format!(
                "unmatched }} in template {template:?} (write }}}} for a brace)"
            ));
        }
        let close = after
            .find('}')
            .ok_or_else(|| format!("unclosed {{ in template {template:?}"))?;
        let field = &after[..close];
        let (key, spec) = match field.split_once(':') {
            Some((k, s)) => (k.trim(), Some(s.trim())),
            None => (field.trim(), None),
        };
        let value = lookup(key).ok_or_else(|| {
            format!(
                "template {template:?}: no value named {key:?}{}",
                suggest(key, known)
            )
        })?;
        let shown = format_value(&value, spec)
            .map_err(|e| format!("template {template:?}: {{{field}}}: {e}"))?;
        if file_name {
            out.extend(shown.chars().map(|c| {
                if c.is_alphanumeric() || ".-_+=,".contains(c) {
                    c
                } else {
                    '_'
                }
            }));
        } else {
            out.push_str(&shown);
        }
        rest = &after[close + 1..];
    }
    out.push_str(rest);
    Ok(out)
}

fn format_value(v: &Value, spec: Option<&str>) -> Result<String, String> {
    let Some(spec) = spec.filter(|s| !s.is_empty()) else {
        return Ok(literal::text(v));
    };
    let Value::Number(x) = v else {
        return Err(format!("a format applies to numbers, got {}", v.show()));
    };
    if let Some(d) = spec.strip_prefix('.') {
        let d: usize = d
            .parse()
            .map_err(|_| format!("bad format {spec:?} (use .N or 0N)"))?;
        return Ok(format!("{x:.d$}"));
    }
    if let Some(w) = spec.strip_prefix('0') {
        let w: usize = w
            .parse()
            .map_err(|_| format!("bad format {spec:?} (use .N or 0N)"))?;
        if *x != x.trunc() {
            return Err(format!("{{:0{w}}} pads whole numbers, got {x}"));
        }
        return Ok(format!("{:0w$}", *x as i64));
    }
    Err(format!(
        "bad format {spec:?} (use .N for decimals or 0N for zero padding)"
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vars(k: &str) -> Option<Value> {
        match k {
            "alpha_u" => Some(Value::Number(0.125)),
            "id" => Some(Value::Number(7.0)),
            "name" => Some(Value::Str("a b/c".into())),
            "cells" => Some(Value::List(vec![Value::Number(16.0), Value::Number(64.0)])),
            _ => None,
        }
    }

    const KNOWN: &[&str] = &["alpha_u", "id", "name", "cells"];

    #[test]
    fn expands_keys_formats_and_braces() {
        let e = |t: &str, f| expand(t, &vars, KNOWN, f).unwrap();
        assert_eq!(e("out/{name}_{alpha_u}.png", true), "out/a_b_c_0.125.png");
        assert_eq!(e("α = {alpha_u:.1}", false), "α = 0.1");
        assert_eq!(e("{id:03}-{cells}", true), "007-16x64");
        assert_eq!(e("{{literal}} {name}", false), "{literal} a b/c");
    }

    #[test]
    fn errors_name_the_key() {
        let e = |t: &str| expand(t, &vars, KNOWN, true).unwrap_err();
        assert!(e("{alpha}").contains("\"alpha_u\""), "{}", e("{alpha}"));
        assert!(e("{alpha_u:x}").contains("bad format"));
        assert!(e("{name:.2}").contains("numbers"));
        assert!(e("{open").contains("unclosed"));
        assert!(e("close}").contains("unmatched"));
        assert!(e("{alpha_u:03}").contains("whole numbers"));
    }
}
