//! Every Lua example in the docs as a scene the tests can load.

use anyhow::{bail, Result};

/// The small film every example scene renders with.
pub(super) const EXAMPLE_FILM: &str = "film = { width = 32, height = 24, spp = 1 }";

pub(super) fn base_scene(materials: &str, shapes: &str, extra: &str) -> String {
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

pub(super) const SPHERE: &str = "type = \"sphere\", center = {0, 0.5, 0}, radius = 0.5";

/// The Lua that collects a fragment's assignments (`key = value` lines) as `__fields`, in order.
pub(super) fn collect_fields(code: &str) -> String {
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
/// `to_world`, `angle`, `weave_draft`, `weave_yarns`, `scene_table`), or assignments to fields (`fields shape`,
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
        ["weave_draft"] => expr(code)
            + &base_scene(
                "",
                &format!("{{ {SPHERE}, material = \"silk\", frame_map = {{ type = \"weave\", draft = __ex }} }},"),
                "",
            ),
        ["weave_yarns"] => expr(code)
            + &base_scene(
                "",
                &format!(
                    "{{ {SPHERE}, material = \"silk\", frame_map = {{ type = \"weave\", draft = {{ threading = {{1, 2, 3}}, liftplan = {{{{1}}, {{2}}, {{3}}}}, warp = __ex }} }} }},"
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
                "m = { type = \"kirchhoff\", incident = {4, 8}, lobe = 16, microsurface = __ex },",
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
