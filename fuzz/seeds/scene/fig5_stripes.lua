-- Kajiya 1985, Fig. 5: four spheres resting on a plane, all Ashikhmin–Shirley anisotropic Phong.
-- The left pair is color mapped with a stripe pattern (the tangent field is the plain one, so
-- each highlight is a single smooth streak). The right pair is frame mapped: the tangent points in
-- orthogonal directions on alternating stripes, so the highlight follows the stripes on one set
-- and crosses them on the other. Only tangents are mapped; the normals stay unperturbed.
-- Both patterns come from plugins/stripes.lua (Lua, baked at load: no Lua runs while rendering;
-- try --set 'shapes[4].frame_map.mode="exact"' or --set materials.red_stripes.rd.resolution=64).
-- 512 × 512, 16 samples per pixel (a stratified 4 × 4 pattern per pixel), box filter, as the paper.
local stripes = require("stripes")

-- Spheres have their pole turned to +y, so u runs around the vertical axis and v from top to bottom.
local function sphere(x, material, extra)
  local s = { type = "sphere", radius = 0.8, material = material,
              to_world = { {rotate = {1, 0, 0, -90}}, {translate = {x, 0.8, 0}} } }
  for k, v in pairs(extra or {}) do s[k] = v end
  return s
end

local satin = { nu = 400, nv = 12, rs = {0.4, 0.4, 0.4} }
local function phong(rd)
  return { type = "phong_aniso", nu = satin.nu, nv = satin.nv, rs = satin.rs, rd = rd }
end

return {
  film = { width = 512, height = 512, spp = 16, filter = "box", output = "fig5_stripes.png" },
  camera = { origin = {0, 2.4, 9.2}, target = {0, 0.8, 0}, up = {0, 1, 0}, fov = 45, fov_axis = "x" },
  integrator = { type = "path", max_depth = 5 },
  lights = {
    { type = "area", radiance = {5, 5, 5},
      shape = { type = "rectangle",
                to_world = { {scale = {1.6, 0.5, 1}}, {rotate = {1, 0, 0, 115}}, {translate = {-1.5, 5, 3.5}} } } },
    { type = "point", position = {2.5, 5, 7}, intensity = {60, 60, 60} },
    { type = "constant", radiance = {0.06, 0.06, 0.08} },
  },
  materials = {
    floor = { type = "lambert", reflectance = { type = "checker", count = 40, a = {0.45, 0.45, 0.42}, b = {0.3, 0.3, 0.28} } },
    -- Left pair: color maps (meridian stripes, then latitude bands).
    red_stripes  = phong({ fn = stripes.colors { count = 12, direction = "u", a = {0.6, 0.08, 0.05}, b = {0.85, 0.75, 0.5} } }),
    blue_bands   = phong({ fn = stripes.colors { count = 8, direction = "v", a = {0.08, 0.15, 0.55}, b = {0.7, 0.72, 0.75} } }),
    -- Right pair: one color, the stripes live in the frame.
    gold = phong({0.45, 0.3, 0.08}),
    jade = phong({0.1, 0.4, 0.25}),
  },
  shapes = {
    { type = "rectangle", to_world = { {scale = 40}, {rotate = {1, 0, 0, -90}} }, material = "floor" },
    sphere(-2.7, "red_stripes"),
    sphere(-0.9, "blue_bands"),
    sphere(0.9, "gold", { frame_map = stripes.alternating { count = 12, direction = "u", angles = {0, 90} } }),
    sphere(2.7, "jade", { frame_map = stripes.alternating { count = 8, direction = "v", angles = {0, 90} } }),
  },
}
