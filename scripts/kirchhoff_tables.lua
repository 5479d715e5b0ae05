-- Kirchhoff table-resolution sweep: renders a scene whose lighting model is a tabulated
-- Kirchhoff table (scenes/grating.lua by default) with the table's lobes at increasing node counts,
-- and a reference at a fine resolution; the report gives each image's error against the
-- reference, with the noise floor (the reference rendered with another seed), the tabulation
-- and the render time. Outputs are EXR, so errors are in linear light without quantization.
--
--   lustre batch scripts/kirchhoff_tables.lua [--arg KEY=VALUE ...]
--
-- Parameters (--arg):
--   scene      scene file, relative to this script            (default ../scenes/grating.lua)
--   material   the Kirchhoff material whose table changes      (default cd)
--   lobe       the lobe node counts swept, comma-separated     (default "16,24,32,48")
--   reference  lobe nodes of the reference                     (default 96)
--   width      image width; height is 3/4 of it               (default 128)
--   spp        samples per pixel                               (default 32)
--   out        output folder                                   (default out/kirchhoff_tables)
-- Tabulation times are those of this run: tables already in the disk cache
-- (LUSTRE_CACHE, see docs/kirchhoff.md) cost nothing; set LUSTRE_CACHE=off to time them all.
local a = batch.args
local scene = a.scene or "../scenes/grating.lua"
local material = a.material or "cd"
local width = a.width or 128
local spp = a.spp or 32
local out = a.out or "out/kirchhoff_tables"
local key = "materials." .. material .. ".lobe"

local sizes = {}
for t in tostring(a.lobe or "16,24,32,48"):gmatch("%d+") do sizes[#sizes + 1] = tonumber(t) end
local reference = a.reference or 96

local function job(n, seed, name)
  return batch.job {
    scene = scene, set = { [key] = n }, params = { lobe = n },
    width = width, height = math.floor(width * 3 / 4 + 0.5), spp = spp, seed = seed,
    name = name, output = out .. "/{name}.exr", label = "lobe {lobe}",
  }
end

local ref = job(reference, 0, "reference_" .. reference)
local noise = job(reference, 1, "reference_" .. reference .. "_seed1")
for _, t in ipairs(sizes) do job(t, 0, "lobe_" .. t) end

batch.report {
  output = out .. "/error.csv",
  columns = { "lobe", "tabulate_s", "render_s", "rmse", "rel_rmse", "noise_floor_rmse" },
  rows = function(results)
    local floor = batch.compare(noise, ref).rmse
    local rows = {}
    for _, r in ipairs(results) do
      if r.seed == 0 and r.id ~= ref.id then
        local e = batch.compare(r, ref)
        rows[#rows + 1] = {
          lobe = r.params.lobe,
          tabulate_s = r.seconds.tabulate, render_s = r.seconds.render,
          rmse = e.rmse, rel_rmse = e.rel_rmse, noise_floor_rmse = floor,
        }
      end
    end
    return rows
  end,
}
batch.manifest(out .. "/manifest.json")
