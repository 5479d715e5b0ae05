//! The LuaLS annotations (`types/lustre.lua`) generated from the declarations.

use super::catalog;
use super::*;
use crate::params::{Default, Kind, Param, Schema, Type};
use std::fmt::Write;

/// The LuaLS class of a plugin.
pub fn class_of(kind: Kind, name: &str) -> String {
    format!("lustre.{}.{name}", kind.slug())
}

pub(super) fn luals_field(out: &mut String, p: &Param, type_override: Option<String>) {
    let optional = if p.default.is_optional() { "?" } else { "" };
    let ty = type_override.unwrap_or_else(|| p.ty.luals());
    let default = match &p.default {
        Default::Required | Default::Absent => String::new(),
        d => format!(" (default {})", d.show()),
    };
    let range =
        p.ty.alternatives()
            .into_iter()
            .find_map(|t| match t {
                Type::Number(r) | Type::Integer(r) if !r.describe().is_empty() => {
                    Some(format!(";{}", r.describe()))
                }
                Type::Color(r) | Type::Texture(r) => Some(format!("; components{}", r.describe())),
                Type::Numbers(_, form) => Some(format!("; {form}")),
                _ => None,
            })
            .unwrap_or_default();
    let _ = writeln!(
        out,
        "---@field {}{optional} {ty} {}{range}{default}",
        p.name, p.doc
    );
}

pub(super) fn luals_class(
    out: &mut String,
    class: &str,
    parent: Option<&str>,
    doc: &str,
    fields: &[&Param],
    type_field: Option<(&str, bool)>,
) {
    let _ = writeln!(out, "---{}.", capitalize(doc));
    match parent {
        Some(p) => {
            let _ = writeln!(out, "---@class {class}: {p}");
        }
        None => {
            let _ = writeln!(out, "---@class {class}");
        }
    }
    if let Some((name, optional)) = type_field {
        let q = if optional { "?" } else { "" };
        let _ = writeln!(out, "---@field type{q} \"{name}\" which plugin");
    }
    for p in fields {
        luals_field(out, p, None);
    }
    out.push('\n');
}

/// The parent class of a kind's plugin classes (shapes share the scene-level shape keys).
pub(super) fn parent_schema(kind: Kind) -> Option<&'static Schema> {
    match kind {
        Kind::Shape => Some(&crate::load::shapes::SHAPE_KEYS),
        _ => None,
    }
}

/// `types/lustre.lua`: LuaLS annotations for the scene table and every plugin.
pub fn luals() -> String {
    let mut out = String::new();
    let _ = write!(
        out,
        "---@meta lustre
-- LuaLS annotations for Lustre scene tables and the batch API, generated from the parameter declarations:
--   {LUALS_COMMAND}
-- Do not edit (tests/it/docs.rs fails when this file is stale). Put this folder on the language
-- server's `workspace.library` (the repository's .luarc.json does) and annotate a scene:
--   ---@type lustre.Scene
--   local scene = {{ … }}
--   return scene

---A vector {{x, y, z}}.
---@alias lustre.Vec3 number[]
---A color {{r, g, b}} or one grey number.
---@alias lustre.Color number|number[]
---A color or a color map: a built-in map table, a Lua function of (u, v) or a `{{ fn = … }}` table.
---@alias lustre.ColorParam lustre.Color|lustre.ColorMapPlugin|lustre.ColorFunction|lustre.LuaColorMap
---Plain data: a number, string, boolean or a table of them.
---@alias lustre.Data number|string|boolean|table

"
    );
    // Function signatures used anywhere, once each.
    let mut sigs = Vec::new();
    let tables = catalog::tables();
    let sections = catalog::sections();
    for t in &tables {
        t.params.iter().for_each(|p| p.ty.signatures(&mut sigs));
    }
    for s in &sections {
        s.common.iter().for_each(|p| p.ty.signatures(&mut sigs));
        for p in &s.plugins {
            p.params.iter().for_each(|p| p.ty.signatures(&mut sigs));
        }
    }
    sigs.push(&crate::texture::lua::COLOR_FN);
    api::signatures(&mut sigs);
    let mut seen = std::collections::BTreeSet::new();
    for s in sigs {
        if seen.insert(s.alias) {
            let _ = writeln!(
                out,
                "---A Lua {}.\n---@alias {} {}",
                s.human, s.alias, s.luals
            );
        }
    }
    out.push('\n');
    for s in &sections {
        let _ = writeln!(
            out,
            "---Any {} plugin table.\n---@alias {}",
            s.kind.word(),
            s.kind.alias()
        );
        for p in &s.plugins {
            let _ = writeln!(out, "---| {}", class_of(p.kind, p.name));
        }
        out.push('\n');
    }
    for t in &tables {
        let fields: Vec<&Param> = t.params.iter().collect();
        luals_class(&mut out, &t.class(), None, t.doc, &fields, None);
    }
    for s in &sections {
        let parent = parent_schema(s.kind);
        let inherited: Vec<&str> = parent
            .map(|p| p.params.iter().map(|p| p.name).collect())
            .unwrap_or_default();
        for p in &s.plugins {
            let fields: Vec<&Param> = s
                .common
                .iter()
                .chain(p.params.iter())
                .filter(|f| !inherited.contains(&f.name))
                .collect();
            let optional_type = s.kind == Kind::Integrator;
            luals_class(
                &mut out,
                &class_of(p.kind, p.name),
                parent.map(|p| p.class()).as_deref(),
                &format!("{} `{}`: {}", p.kind.word(), p.name, p.doc),
                &fields,
                Some((p.name, optional_type)),
            );
        }
    }
    api::luals(&mut out);
    out
}
