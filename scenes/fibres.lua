-- Fibres and yarns: a twisted bundle of tubes (a two-ply yarn of helical fibres) above three
-- brushed cylinders, with anisotropic GGX whose tangent runs along each fibre (the cylinder's
-- and the tube's shading tangent is its axis). Rough along the fibre and smooth around it, each
-- fibre's highlight stretches along it, and the twist turns those streaks into the bands that
-- run across a yarn.
local function helix(phase, radius, turns, y, z, n)
  local pts = {}
  for i = 0, n do
    local t = i / n
    local a = phase + 2 * math.pi * turns * t
    pts[#pts + 1] = { -2.2 + 4.4 * t, y + radius * math.cos(a), z + radius * math.sin(a) }
  end
  return pts
end

local shapes = {
  { type = "rectangle", to_world = { {scale = 30}, {rotate = {1, 0, 0, -90}} }, material = "floor" },
}
-- The yarn: six fibres around a core, twisted 3 turns over the length.
shapes[#shapes + 1] = { type = "tube", points = helix(0, 0, 0, 1.25, 0, 2), radius = 0.07,
                        material = "fibre_gold" }
for k = 0, 5 do
  shapes[#shapes + 1] = { type = "tube", points = helix(k * math.pi / 3, 0.135, 3, 1.25, 0, 60),
                          radius = 0.065, sides = 20, material = "fibre_gold" }
end
-- A flattened (elliptical) yarn, gently waved, its long axis held horizontal by `up`.
local wave = {}
for i = 0, 16 do
  local t = i / 16
  wave[#wave + 1] = { -2.2 + 4.4 * t, 0.65 + 0.06 * math.sin(4 * math.pi * t), 0.45 }
end
shapes[#shapes + 1] = { type = "tube", points = wave, radius = {0.05, 0.16}, up = {0, 1, 0},
                        material = "fibre_red" }
-- Three brushed rods: open cylinders from p0 to p1.
for k = 0, 2 do
  shapes[#shapes + 1] = { type = "cylinder", p0 = {-2.2, 0.15, 0.95 - 0.4 * k},
                          p1 = {2.2, 0.15, 0.95 - 0.4 * k}, radius = 0.15, material = "rod" }
end

return {
  film = { width = 640, height = 400, spp = 64, filter = "box", output = "fibres.png" },
  camera = { type = "perspective", origin = {0.8, 2.6, 6.4}, target = {0, 0.7, 0.2}, up = {0, 1, 0},
             fov = 42, fov_axis = "x" },
  integrator = { type = "path", max_depth = 5 },
  lights = {
    { type = "area", radiance = {9, 8.5, 8},
      shape = { type = "rectangle",
                to_world = { {scale = {2.5, 0.35, 1}}, {rotate = {1, 0, 0, 60}}, {translate = {0, 4.2, 3.2}} } } },
    { type = "point", position = {-2.5, 3, -1.5}, intensity = {6, 6, 7} },
    { type = "constant", radiance = {0.04, 0.04, 0.05} },
  },
  materials = {
    floor = { type = "lambert", reflectance = {0.25, 0.25, 0.27} },
    fibre_gold = { type = "microfacet", distribution = "ggx", alpha_u = 0.4, alpha_v = 0.04,
                   reflectance = {0.95, 0.7, 0.3} },
    fibre_red = { type = "microfacet", distribution = "ggx", alpha_u = 0.4, alpha_v = 0.05,
                  reflectance = {0.85, 0.2, 0.15} },
    rod = { type = "microfacet", distribution = "ggx", alpha_u = 0.5, alpha_v = 0.03,
            reflectance = {0.9, 0.9, 0.92} },
  },
  shapes = shapes,
}
