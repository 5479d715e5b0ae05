//! `lustre plugins`: the listing of every plugin and one plugin's parameters as text.

use super::catalog;
use super::*;
use crate::params::{Default, Info, Kind, Param};
use anyhow::{bail, Result};
use std::fmt::Write;

/// Every documented name: plugins (`name` and `kind.name`) and tables.
pub(super) fn names() -> Vec<String> {
    let mut v: Vec<String> = catalog::plugins()
        .iter()
        .flat_map(|p| [p.name.to_string(), format!("{}.{}", p.kind.slug(), p.name)])
        .collect();
    v.extend(catalog::tables().iter().map(|t| t.name.to_string()));
    v.extend(api::names());
    v.sort();
    v.dedup();
    v
}

/// The `lustre plugins` listing: every plugin by kind, and the plain tables.
pub fn listing() -> String {
    let mut out = String::from(
        "Lustre plugins by kind (`lustre plugins NAME` shows one's parameters and an example;\n\
         `--markdown` writes docs/lua-api.md, `--luals` writes types/lustre.lua):\n",
    );
    for s in catalog::sections() {
        let _ = writeln!(
            out,
            "\n{} ({}):",
            s.kind.plural().to_lowercase(),
            placement(s.kind)
        );
        for p in &s.plugins {
            let _ = writeln!(out, "  {:<14}{}", p.name, p.doc);
        }
    }
    out.push_str("\ntables:\n");
    for t in catalog::tables() {
        let _ = writeln!(out, "  {:<18}{}", t.name, t.doc);
    }
    api::listing(&mut out);
    out
}

pub(super) fn text_params(out: &mut String, params: &[&Param]) {
    let width = params.iter().map(|p| p.name.len()).max().unwrap_or(0) + 2;
    for p in params {
        let default = match &p.default {
            Default::Required => "required".to_string(),
            Default::Absent => "optional".to_string(),
            d => format!("default {}", d.show()),
        };
        let _ = writeln!(
            out,
            "  {:<width$}{}  ({default})\n  {:<width$}{}",
            p.name,
            p.ty.short(),
            "",
            p.doc
        );
    }
}

pub(super) fn text_plugin(out: &mut String, p: &Info) {
    let _ = writeln!(out, "{} {}: {}", p.kind.word(), p.name, p.doc);
    let _ = writeln!(
        out,
        "written as {}; source {}\n",
        placement(p.kind),
        p.source
    );
    let type_default = if p.kind == Kind::Integrator {
        "default \"path\""
    } else {
        "required"
    };
    let _ = writeln!(out, "  type  \"{}\"  ({type_default})", p.name);
    let mut params: Vec<&Param> = p.common.iter().collect();
    params.extend(p.params.iter());
    text_params(out, &params);
    let _ = writeln!(out, "\nexample:\n{}", indent(p.example));
}

pub(super) fn indent(code: &str) -> String {
    code.lines()
        .map(|l| format!("  {l}"))
        .collect::<Vec<_>>()
        .join("\n")
}

/// `lustre plugins NAME`: the parameters (type, default, meaning) and an example of every plugin
/// or table called `NAME` (or `KIND.NAME`, e.g. `color_map.stripes`).
pub fn describe(name: &str) -> Result<String> {
    if let Some(text) = api::describe(name) {
        return Ok(text);
    }
    let (kind, bare) = match name.split_once('.') {
        Some((k, n)) => (Some(k), n),
        None => (None, name),
    };
    let mut parts = Vec::new();
    for p in catalog::plugins() {
        if p.name == bare && kind.is_none_or(|k| k == p.kind.slug()) {
            let mut out = String::new();
            text_plugin(&mut out, &p);
            parts.push(out);
        }
    }
    if kind.is_none() {
        for t in catalog::tables() {
            if t.name == name {
                let mut out = String::new();
                let _ = writeln!(out, "table {}: {}\n", t.name, t.doc);
                text_params(&mut out, &t.params.iter().collect::<Vec<_>>());
                let _ = writeln!(out, "\nexample:\n{}", indent(t.example));
                parts.push(out);
            }
        }
    }
    if parts.is_empty() {
        let all = names();
        let known: Vec<&str> = all.iter().map(String::as_str).collect();
        let hint = crate::params::suggest(name, &known);
        let hint = match hint.split_once(" (known:") {
            Some((near, _)) => near.to_string(),
            None => String::new(),
        };
        bail!("no plugin or table named {name:?}{hint}; `lustre plugins` lists them all");
    }
    Ok(parts.join("\n"))
}
