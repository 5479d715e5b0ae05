//! Documentation generated from the declarations: `docs/lua-api.md` ([`markdown`]), the LuaLS
//! annotations `types/lustre.lua` ([`luals`]), the `lustre plugins` listing ([`listing`],
//! [`describe`]), and the scenes that run each documented example ([`example_scene`]).

mod api;
pub mod catalog;

use crate::params::{Default, Info, Kind, Param, Schema, Type};
use anyhow::{bail, Result};
use catalog::Section;
use std::fmt::Write;

/// The command that regenerates `docs/lua-api.md`.
pub const MARKDOWN_COMMAND: &str = "cargo run --release -- plugins --markdown > docs/lua-api.md";
/// The command that regenerates `types/lustre.lua`.
pub const LUALS_COMMAND: &str = "cargo run --release -- plugins --luals > types/lustre.lua";

const INTRO: &str = include_str!("intro.md");
const LUA_SIDE: &str = include_str!("lua.md");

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

fn plugin_title(kind: Kind, name: &str) -> String {
    format!("{} `{name}`", kind.word())
}

fn kind_link(kind: Kind) -> String {
    format!("[{}](#{})", kind.word(), anchor(kind.plural()))
}

/// The type as a reference-table cell, with links to plugin kinds and tables.
fn md_type(t: &Type) -> String {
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
fn md_plural(t: &Type) -> String {
    match t {
        Type::Number(r) => format!("numbers{}", r.describe()),
        Type::Integer(r) => format!("integers{}", r.describe()),
        Type::Plugin(k) => format!("{} tables", kind_link(*k)),
        Type::Table(_) => format!("{}s", md_type(t)),
        Type::List(inner) => format!("lists of {}", md_plural(inner)),
        _ => md_type(t),
    }
}

fn md_default(d: &Default) -> String {
    match d {
        Default::Required => "required".into(),
        Default::Absent => "—".into(),
        Default::Computed(text) => text.replace('|', "\\|"),
        other => format!("`{}`", other.show()),
    }
}

fn md_table(out: &mut String, rows: &[&Param]) {
    md_table_with_type(out, rows, None);
}

/// A reference table; `plugin` adds the `type` row of a plugin (name, whether it is optional).
fn md_table_with_type(out: &mut String, rows: &[&Param], plugin: Option<(&str, bool)>) {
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

fn md_example(out: &mut String, context: &str, code: &str) {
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
fn table_context(s: &Schema) -> &'static str {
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
        _ => "none",
    }
}

fn md_section(out: &mut String, s: &Section) {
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

fn capitalize(s: &str) -> String {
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

/// The LuaLS class of a plugin.
pub fn class_of(kind: Kind, name: &str) -> String {
    format!("lustre.{}.{name}", kind.slug())
}

fn luals_field(out: &mut String, p: &Param, type_override: Option<String>) {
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

fn luals_class(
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
fn parent_schema(kind: Kind) -> Option<&'static Schema> {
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

/// Every documented name: plugins (`name` and `kind.name`) and tables.
fn names() -> Vec<String> {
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

fn text_params(out: &mut String, params: &[&Param]) {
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

fn text_plugin(out: &mut String, p: &Info) {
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

fn indent(code: &str) -> String {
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

/// The small film every example scene renders with.
const EXAMPLE_FILM: &str = "film = { width = 32, height = 24, spp = 1 }";

fn base_scene(materials: &str, shapes: &str, extra: &str) -> String {
    format!(
        "return {{
  {EXAMPLE_FILM},
  camera = {{ origin = {{0, 1.5, 5}}, target = {{0, 0.5, 0}} }},
  lights = {{ {{ type = \"point\", position = {{2, 4, 3}}, intensity = {{20, 20, 20}} }},
             {{ type = \"constant\", radiance = 0.1 }} }},
  materials = {{
    silk = {{ type = \"phong_aniso\", nu = 200, nv = 10 }},
    steel = {{ type = \"microfacet\", alpha_u = 0.05, alpha_v = 0.3 }},
    {materials}
  }},
  shapes = {{
    {shapes}
  }},
  {extra}
}}
"
    )
}

const SPHERE: &str = "type = \"sphere\", center = {0, 0.5, 0}, radius = 0.5";

/// The Lua that collects a fragment's assignments (`key = value` lines) as `__fields`, in order.
fn collect_fields(code: &str) -> String {
    format!(
        "local __fields, __outer = {{}}, _ENV
do
  local _ENV = setmetatable({{}}, {{ __index = __outer,
    __newindex = function(_, k, v) __fields[#__fields + 1] = {{ k, v }} end }})
{code}
end
"
    )
}

/// A scene that runs a documented example: `context` says what the code is (see the intro of
/// `docs/lua-api.md`): a whole scene (`scene`), a plugin or table expression (`material`,
/// `shape`, `light`, `integrator`, `frame_map`, `color_map`, `microsurface`, `film`, `camera`,
/// `to_world`, `angle`, `scene_table`), or assignments to fields (`fields shape`,
/// `fields materials`, `fields material TYPE`), each assignment tried on its own shape.
pub fn example_scene(context: &str, code: &str) -> Result<String> {
    let expr = |code: &str| format!("local __ex = {code}\n");
    let words: Vec<&str> = context.split_whitespace().collect();
    Ok(match words.as_slice() {
        ["scene"] => code.to_string(),
        ["scene_table"] => format!("return {code}\n"),
        ["material"] => expr(code) + &base_scene("m = __ex,", &format!("{{ {SPHERE}, material = \"m\" }},"), ""),
        ["shape"] => expr(code) + &base_scene("", "__ex,", ""),
        ["light"] => {
            expr(code)
                + &format!(
                    "return {{ {EXAMPLE_FILM}, camera = {{ origin = {{0, 1.5, 5}}, target = {{0, 0.5, 0}} }},
  lights = {{ __ex }}, shapes = {{ {{ {SPHERE} }},
    {{ type = \"rectangle\", to_world = {{ {{scale = 3}}, {{rotate = {{1, 0, 0, -90}}}} }} }} }} }}\n"
                )
        }
        ["integrator"] => expr(code) + &base_scene("", &format!("{{ {SPHERE} }},"), "integrator = __ex,"),
        ["frame_map"] => expr(code)
            + &base_scene("", &format!("{{ {SPHERE}, material = \"silk\", frame_map = __ex }},"), ""),
        ["angle"] => expr(code)
            + &base_scene(
                "",
                &format!(
                    "{{ {SPHERE}, material = \"silk\", frame_map = {{ type = \"rotate\", angle = __ex }} }},"
                ),
                "",
            ),
        ["color_map"] => expr(code)
            + &base_scene(
                "m = { type = \"lambert\", reflectance = __ex },",
                &format!("{{ {SPHERE}, material = \"m\" }},"),
                "",
            ),
        ["microsurface"] => expr(code)
            + &base_scene(
                "m = { type = \"kirchhoff\", cells = {4, 16}, microsurface = __ex },",
                &format!("{{ {SPHERE}, material = \"m\" }},"),
                "",
            ),
        ["film"] => expr(code) + &base_scene("", &format!("{{ {SPHERE} }},"), "").replacen(EXAMPLE_FILM, "film = __ex", 1),
        ["camera"] => expr(code) + &base_scene("", &format!("{{ {SPHERE} }},"), "camera = __ex,").replacen(
            "camera = { origin = {0, 1.5, 5}, target = {0, 0.5, 0} },",
            "",
            1,
        ),
        ["to_world"] => expr(code) + &base_scene("", "{ type = \"sphere\", to_world = __ex },", ""),
        ["fields", rest @ ..] => {
            let make = match rest {
                ["shape"] => "local s = { type = \"sphere\", radius = 0.3, material = \"silk\",
      center = {(i - 1) * 0.7 - 1, 0.5, 0} }
    s[kv[1]] = kv[2]
    shapes[#shapes + 1] = s"
                    .to_string(),
                ["materials"] => "materials[kv[1]] = kv[2]
    shapes[#shapes + 1] = { type = \"sphere\", radius = 0.3, material = kv[1],
      center = {(i - 1) * 0.7 - 1, 0.5, 0} }"
                    .to_string(),
                ["material", ty] => format!(
                    "local m = {{ type = \"{ty}\" }}
    m[kv[1]] = kv[2]
    materials[\"m\" .. i] = m
    shapes[#shapes + 1] = {{ type = \"sphere\", radius = 0.3, material = \"m\" .. i,
      center = {{(i - 1) * 0.7 - 1, 0.5, 0}} }}"
                ),
                _ => bail!("unknown example context {context:?}"),
            };
            format!(
                "{}local materials = {{ silk = {{ type = \"phong_aniso\", nu = 200, nv = 10 }} }}
local shapes = {{}}
for i, kv in ipairs(__fields) do
    {make}
end
assert(#shapes > 0, \"the example assigns nothing\")
return {{ {EXAMPLE_FILM}, camera = {{ origin = {{0, 1.5, 5}}, target = {{0, 0.5, 0}} }},
  lights = {{ {{ type = \"point\", position = {{2, 4, 3}}, intensity = {{20, 20, 20}} }} }},
  materials = materials, shapes = shapes }}
",
                collect_fields(code)
            )
        }
        _ => bail!("unknown example context {context:?}"),
    })
}

/// A ```lua block of a Markdown file with its example context.
#[derive(Clone, Debug)]
pub struct Example {
    /// 1-based line of the opening fence.
    pub line: usize,
    /// The context from a preceding `<!-- example: … -->` comment, or `scene`.
    pub context: String,
    /// The code.
    pub code: String,
}

/// Every ```lua block of a Markdown text. A block is a whole scene unless the line before its
/// fence is `<!-- example: CONTEXT -->` (see [`example_scene`]; `none` marks a block that is not
/// runnable on its own).
pub fn examples(markdown: &str) -> Vec<Example> {
    let lines: Vec<&str> = markdown.lines().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < lines.len() {
        if lines[i].trim_end() == "```lua" {
            let context = i
                .checked_sub(1)
                .and_then(|j| {
                    lines[j]
                        .trim()
                        .strip_prefix("<!-- example:")
                        .and_then(|s| s.strip_suffix("-->"))
                })
                .map(|s| s.trim().to_string())
                .unwrap_or_else(|| "scene".into());
            let start = i + 1;
            let mut end = start;
            while end < lines.len() && lines[end].trim_end() != "```" {
                end += 1;
            }
            out.push(Example {
                line: i + 1,
                context,
                code: lines[start..end].join("\n"),
            });
            i = end;
        }
        i += 1;
    }
    out
}
