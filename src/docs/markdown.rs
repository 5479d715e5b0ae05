//! The Lua API reference (`docs/lua-api.md`) generated from the declarations.

use super::catalog::{self, Section};
use super::*;
use crate::params::{Default, Kind, Param, Schema, Type};
use std::fmt::Write;

/// A GitHub heading anchor: lower case, punctuation dropped, spaces as hyphens.
pub fn anchor(title: &str) -> String {
    title
        .chars()
        .filter_map(|c| {
            if c == ' ' {
                Some('-')
            } else if c.is_alphanumeric() || c == '-' || c == '_' {
                Some(c.to_lowercase().next().unwrap_or(c))
            } else {
                None
            }
        })
        .collect()
}

pub(super) fn plugin_title(kind: Kind, name: &str) -> String {
    format!("{} `{name}`", kind.word())
}

pub(super) fn kind_link(kind: Kind) -> String {
    format!("[{}](#{})", kind.word(), anchor(kind.plural()))
}

/// The type as a reference-table cell, with links to plugin kinds and tables.
pub(super) fn md_type(t: &Type) -> String {
    let esc = |s: String| s.replace('|', "\\|");
    match t {
        Type::Plugin(k) => format!("{} table", kind_link(*k)),
        Type::Table(s) => {
            let text = if s.name.starts_with("lua_") {
                "`{ fn = … }` table".to_string()
            } else if s.name == "to_world_step" {
                "`to_world` step".to_string()
            } else {
                format!("`{}` table", s.name)
            };
            format!("[{text}](#{})", anchor(s.title))
        }
        Type::Texture(r) => format!(
            "color{} or [color map](#{})",
            r.describe(),
            anchor(Kind::ColorMap.plural())
        ),
        Type::Function(s) => format!("`{}`", s.human),
        Type::Choice(_) | Type::Vec3 | Type::Numbers(..) => format!("`{}`", esc(t.short())),
        Type::List(inner) => format!("list of {}", md_plural(inner)),
        Type::Dict(inner) => format!("table of named {}", md_plural(inner)),
        Type::OneOf(ts) => ts.iter().map(md_type).collect::<Vec<_>>().join(" or "),
        _ => esc(t.short()),
    }
}

/// "numbers in [0, 1]", "[light](#lights) tables", …: a type as the items of a list.
pub(super) fn md_plural(t: &Type) -> String {
    match t {
        Type::Number(r) => format!("numbers{}", r.describe()),
        Type::Integer(r) => format!("integers{}", r.describe()),
        Type::Plugin(k) => format!("{} tables", kind_link(*k)),
        Type::Table(_) => format!("{}s", md_type(t)),
        Type::List(inner) => format!("lists of {}", md_plural(inner)),
        _ => md_type(t),
    }
}

pub(super) fn md_default(d: &Default) -> String {
    match d {
        Default::Required => "required".into(),
        Default::Absent => "—".into(),
        Default::Computed(text) => text.replace('|', "\\|"),
        other => format!("`{}`", other.show()),
    }
}

pub(super) fn md_table(out: &mut String, rows: &[&Param]) {
    md_table_with_type(out, rows, None);
}

/// A reference table; `plugin` adds the `type` row of a plugin (name, whether it is optional).
pub(super) fn md_table_with_type(out: &mut String, rows: &[&Param], plugin: Option<(&str, bool)>) {
    out.push_str("| key | type | default | meaning |\n| --- | --- | --- | --- |\n");
    if let Some((name, optional)) = plugin {
        let default = if optional { "`\"path\"`" } else { "required" };
        let _ = writeln!(out, "| `type` | `\"{name}\"` | {default} | which plugin |");
    }
    for p in rows {
        let _ = writeln!(
            out,
            "| `{}` | {} | {} | {} |",
            p.name,
            md_type(&p.ty),
            md_default(&p.default),
            p.doc.replace('|', "\\|")
        );
    }
}

pub(super) fn md_example(out: &mut String, context: &str, code: &str) {
    let _ = write!(out, "<!-- example: {context} -->\n```lua\n{code}\n```\n");
}

/// Where a plugin of `kind` goes in a scene, for the docs.
pub fn placement(kind: Kind) -> &'static str {
    match kind {
        Kind::Material => "an entry of the scene's `materials` table, or a shape's `material`",
        Kind::Shape => "an entry of the scene's `shapes` list, or an area light's `shape`",
        Kind::Light => "an entry of the scene's `lights` list",
        Kind::Integrator => "the scene's `integrator`, by default `path`",
        Kind::FrameMap => "a shape's `frame_map` or `tangent`",
        Kind::ColorMap => "any color parameter: `reflectance`, `rs`, `rd`, `diffuse`, …",
        Kind::Microsurface => "a `kirchhoff` material's `microsurface`",
    }
}

/// The example context of a plain table (see [`example_scene`]).
pub(super) fn table_context(s: &Schema) -> &'static str {
    match s.name {
        "scene" => "scene_table",
        "film" => "film",
        "camera" => "camera",
        "shape_keys" => "shape",
        "to_world_step" => "to_world",
        "lua_frame_map" => "frame_map",
        "lua_angle" => "angle",
        "lua_color_map" => "color_map",
        "lua_microsurface" => "microsurface",
        "weave_draft" => "weave_draft",
        "weave_yarns" => "weave_yarns",
        _ => "none",
    }
}

pub(super) fn md_section(out: &mut String, s: &Section) {
    let _ = writeln!(out, "## {}\n", s.kind.plural());
    let _ = writeln!(out, "Written as {}.", placement(s.kind));
    if !s.common.is_empty() {
        let _ = writeln!(out, " Every {} also takes:\n", s.kind.word());
        md_table(out, &s.common.iter().collect::<Vec<_>>());
    }
    out.push('\n');
    for p in &s.plugins {
        let _ = writeln!(out, "### {}\n", plugin_title(p.kind, p.name));
        let _ = writeln!(
            out,
            "{}. Source: [`{}`](../{}).\n",
            capitalize(p.doc),
            p.source,
            p.source
        );
        md_table_with_type(
            out,
            &p.params.iter().collect::<Vec<_>>(),
            Some((p.name, p.kind == Kind::Integrator)),
        );
        out.push('\n');
        md_example(out, s.kind.slug(), p.example);
        out.push('\n');
    }
}

pub(super) fn capitalize(s: &str) -> String {
    let mut c = s.chars();
    match c.next() {
        Some(f) => f.to_uppercase().collect::<String>() + c.as_str(),
        None => String::new(),
    }
}

/// `docs/lua-api.md`: the hand-written introduction, every table and plugin with its
/// parameters and example, and the Lua-side API.
pub fn markdown() -> String {
    let mut out = String::new();
    out.push_str(&INTRO.replace("{{COMMAND}}", MARKDOWN_COMMAND));
    out.push_str("\n## Contents\n\n");
    out.push_str("- [Tables](#tables): ");
    let tables = catalog::tables();
    let links: Vec<String> = tables
        .iter()
        .map(|t| format!("[{}](#{})", t.name, anchor(t.title)))
        .collect();
    out.push_str(&links.join(", "));
    out.push('\n');
    for s in catalog::sections() {
        let links: Vec<String> = s
            .plugins
            .iter()
            .map(|p| format!("[`{}`](#{})", p.name, anchor(&plugin_title(p.kind, p.name))))
            .collect();
        let _ = writeln!(
            out,
            "- [{}](#{}): {}",
            s.kind.plural(),
            anchor(s.kind.plural()),
            links.join(", ")
        );
    }
    api::md_contents(&mut out);
    out.push_str("- [The Lua side](#the-lua-side)\n\n## Tables\n\n");
    for t in &tables {
        let _ = writeln!(out, "### {}\n\n{}.\n", t.title, capitalize(t.doc));
        md_table(&mut out, &t.params.iter().collect::<Vec<_>>());
        out.push('\n');
        md_example(&mut out, table_context(t), t.example);
        out.push('\n');
    }
    for s in catalog::sections() {
        md_section(&mut out, &s);
    }
    api::markdown(&mut out);
    out.push_str(LUA_SIDE);
    out
}
