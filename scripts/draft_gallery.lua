-- Draft gallery: every weaving draft shipped in scenes/drafts/ woven into the cloth swatch of
-- scenes/swatch.lua, in the draft's own colours, and a labelled contact sheet of them: plain
-- weave (chambray), 2/2 twill, 3/1 denim twill, herringbone, an 8-shaft satin on a sinking shed,
-- a point twill from a liftplan, diamonds on a point threading, huckaback, overshot with tabby,
-- a Glen check (colour and weave) and a tartan sett. Each draft gets the repeats that put about
-- `ends` warp ends across the swatch (one repeat at least). The cotton table is tabulated once
-- and shared by every job (and kept by the disk cache for the next run).
--
--   lustre batch scripts/draft_gallery.lua [--arg KEY=VALUE ...]
--
-- Parameters (--arg):
--   width   image width; height is 3/4 of it                  (default 192)
--   spp     samples per pixel                                  (default 16)
--   ends    warp ends across the swatch (at least one repeat)  (default 48)
--   out     output folder                                      (default out/draft_gallery)
local a = batch.args
local width = a.width or 192
local spp = a.spp or 16
local ends = a.ends or 48
local out = a.out or "out/draft_gallery"

-- file (in scenes/drafts/), label, warp ends in one repeat of its drawdown
local drafts = {
  { "plain.wif", "plain weave (chambray)", 2 },
  { "twill_2x2.wif", "2/2 twill", 4 },
  { "denim_3x1_twill.wif", "3/1 twill (denim)", 4 },
  { "herringbone.wif", "herringbone", 32 },
  { "satin8.wif", "8-shaft satin, sinking shed", 16 },
  { "point_twill_liftplan.wif", "point twill (liftplan)", 14 },
  { "diamonds.wif", "diamonds, point threading", 28 },
  { "huck.wif", "huckaback", 10 },
  { "overshot.wif", "overshot with tabby", 24 },
  { "glen_plaid.wif", "Glen check (colour and weave)", 64 },
  { "tartan_twill.wif", "tartan sett", 196 },
}

for _, d in ipairs(drafts) do
  local file, label, repeat_ends = d[1], d[2], d[3]
  local name = file:gsub("%.wif$", "")
  batch.job {
    scene = "../scenes/swatch.lua",
    set = {
      ["shapes[1].frame_map.draft"] = "drafts/" .. file,
      ["shapes[1].frame_map.tiles"] = math.max(1, ends / repeat_ends),
    },
    params = { draft = name },
    width = width, height = math.floor(width * 3 / 4 + 0.5), spp = spp,
    output = out .. "/" .. name .. ".png", label = label,
  }
end
batch.sheet { output = out .. "/sheet.png", columns = 4, title = "drafts from scenes/drafts" }
batch.manifest(out .. "/manifest.json")
