-- Weave gallery: the cloth of the paper's Fig. 6 (scenes/fig6_weave.lua) seen close up, for
-- every weave pattern of the frame map (plain, twill, satin) under every thread model of its
-- Kirchhoff lighting model (parallel threads, a plain-woven thread patch, thick tightly packed
-- threads), and a contact sheet with a row per thread model. Each thread model is one table,
-- tabulated once and reused by the three patterns (the disk cache keeps it for the next run).
--
--   lustre batch scripts/weave_gallery.lua [--arg KEY=VALUE ...]
--
-- Parameters (--arg):
--   width   image width; height is 3/4 of it          (default 128)
--   spp     samples per pixel                          (default 16)
--   tiles   weave repeats across the cloth             (default 14)
--   lobe    table lobe nodes per axis (default: the scene's, 48)
--   out     output folder                              (default out/weave_gallery)
local a = batch.args
local width = a.width or 128
local spp = a.spp or 16
local tiles = a.tiles or 14
local lobe = a.lobe
local out = a.out or "out/weave_gallery"

local threads = {
  { name = "parallel", microsurface = { type = "threads", radius = 5, spacing = 10, size = 40 } },
  { name = "woven", microsurface = { type = "threads", radius = 5, spacing = 10, size = 40, woven = true } },
  { name = "thick", microsurface = { type = "threads", radius = 8, spacing = 10, size = 40 } },
}
local patterns = { "plain", "twill", "satin" }

for _, t in ipairs(threads) do
  for _, pattern in ipairs(patterns) do
    local set = {
      ["materials.silk.microsurface"] = t.microsurface,
      ["shapes[1].frame_map.pattern"] = pattern,
      ["shapes[1].frame_map.tiles"] = tiles,
      -- Close up on the cloth, beside the sphere.
      ["camera.origin"] = { 2.2, 1.1, 2.4 },
      ["camera.target"] = { 1.2, 0, 0.8 },
      ["camera.fov"] = 30,
    }
    if lobe then
      set["materials.silk.lobe"] = lobe
      set["materials.steel.lobe"] = lobe
    end
    batch.job {
      scene = "../scenes/fig6_weave.lua", set = set,
      params = { pattern = pattern, thread = t.name },
      width = width, height = math.floor(width * 3 / 4 + 0.5), spp = spp,
      output = out .. "/{thread}_{pattern}.png", label = "{pattern}, {thread}",
    }
  end
end
batch.sheet { output = out .. "/sheet.png", columns = #patterns,
              title = "weave patterns x thread models" }
batch.manifest(out .. "/manifest.json")
