-- Microfacet roughness sweep: the brushed sphere of scenes/metal.lua over a grid of roughness
-- along the tangent (alpha_u, across the sheet) and along the binormal (alpha_v, down it), on a
-- log scale, and a contact sheet of the grid. The diagonal is isotropic; off it the highlight
-- stretches along or around the pole.
--
--   lustre batch scripts/roughness_sweep.lua [--arg KEY=VALUE ...]
--
-- Parameters (--arg):
--   n             values per axis                      (default 4)
--   lo, hi        smallest and largest alpha           (default 0.02, 0.5)
--   distribution  "ggx" or "beckmann"                  (default ggx)
--   width         image width; height is 3/4 of it     (default 128)
--   spp           samples per pixel                    (default 16)
--   out           output folder                        (default out/roughness_sweep)
local a = batch.args
local n = a.n or 4
local alphas = batch.logrange(a.lo or 0.02, a.hi or 0.5, n)
local width = a.width or 128
local out = a.out or "out/roughness_sweep"
local distribution = a.distribution or "ggx"

local base = {
  scene = "../scenes/metal.lua",
  set = { ["materials.steel.distribution"] = distribution },
  width = width, height = math.floor(width * 3 / 4 + 0.5), spp = a.spp or 16,
  output = out .. "/metal_u{alpha_u:.3}_v{alpha_v:.3}.png",
  label = "u {alpha_u:.3} v {alpha_v:.3}",
}
-- First axis slowest: one row of the sheet per alpha_v.
batch.grid(base, {
  { "materials.steel.alpha_v", alphas },
  { "materials.steel.alpha_u", alphas },
})
batch.sheet { output = out .. "/sheet.png", columns = n,
              title = distribution .. ": alpha_u (across) x alpha_v (down)" }
batch.manifest(out .. "/manifest.json")
