-- Kirchhoff table-resolution sweep: renders a scene whose lighting model is a tabulated
-- Kirchhoff table (scenes/grating.lua by default) with the table at increasing cell counts,
-- and a reference at a fine resolution; the report gives each image's error against the
-- reference, with the noise floor (the reference rendered with another seed), the tabulation
-- and the render time. Outputs are EXR, so errors are in linear light without quantization.
--
--   lustre batch scripts/kirchhoff_tables.lua [--arg KEY=VALUE ...]
--
-- Parameters (--arg):
--   scene      scene file, relative to this script            (default ../scenes/grating.lua)
--   material   the Kirchhoff material whose cells change       (default cd)
--   cells      the theta cell counts swept, comma-separated; phi gets 3x as many
--                                                              (default "6,8,12,16,24")
--   reference  theta cells of the reference                    (default 32)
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
local key = "materials." .. material .. ".cells"

local thetas = {}
for t in tostring(a.cells or "6,8,12,16,24"):gmatch("%d+") do thetas[#thetas + 1] = tonumber(t) end
local reference = a.reference or 32

local function job(theta, seed, name)
  return batch.job {
    scene = scene, set = { [key] = { theta, 3 * theta } }, params = { theta = theta },
    width = width, height = math.floor(width * 3 / 4 + 0.5), spp = spp, seed = seed,
    name = name, output = out .. "/{name}.exr", label = "{theta}x" .. 3 * theta .. " cells",
  }
end

local ref = job(reference, 0, "reference_" .. reference)
local noise = job(reference, 1, "reference_" .. reference .. "_seed1")
for _, t in ipairs(thetas) do job(t, 0, "cells_" .. t) end

batch.report {
  output = out .. "/error.csv",
  columns = { "cells", "tabulate_s", "render_s", "rmse", "rel_rmse", "noise_floor_rmse" },
  rows = function(results)
    local floor = batch.compare(noise, ref).rmse
    local rows = {}
    for _, r in ipairs(results) do
      if r.seed == 0 and r.id ~= ref.id then
        local e = batch.compare(r, ref)
        rows[#rows + 1] = {
          cells = r.params.theta .. "x" .. 3 * r.params.theta,
          tabulate_s = r.seconds.tabulate, render_s = r.seconds.render,
          rmse = e.rmse, rel_rmse = e.rel_rmse, noise_floor_rmse = floor,
        }
      end
    end
    return rows
  end,
}
batch.manifest(out .. "/manifest.json")
