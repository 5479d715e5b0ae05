-- The hierarchy of scale (Kajiya 1985, §5 and Fig. 2) in three levels, beside the single-level
-- thread model it refines.
--   1. fibre: a Kirchhoff table of a silk fibre's surface (a dielectric, n = 1.55, with random
--      grooves along the fibre), over the yarn's dye;
--   2. yarn: a `microgeometry` table ray-traced from a tile of such fibres (plugins/yarn_tile.lua:
--      two staggered layers of round fibres along the yarn), so the yarn's lobe carries the
--      fibres' shadowing, masking and interreflection;
--   3. cloth: a 2/2 twill frame map turns that yarn model along the warp and the weft, and the
--      `yarns` material gives the red warp and the gold weft their own yarn tables.
-- Right: the same cloth with the fibre table used directly as the thread model (one level, as
-- scenes/fig6_weave.lua). The key light is behind the bolts, so their sheen is in the frame.
local yt = require("yarn_tile")
local P = lustre.params {
  tiles = { default = 10, min = 2, max = 60, doc = "weave repeats around each bolt" },
}

local function fibre(dye)
  return { type = "kirchhoff", ior = 1.55, realizations = 4, diffuse = dye,
           incident = {8, 16}, lobe = 32,
           microsurface = { type = "gaussian", sigma = 0.4, correlation = {8, 2}, size = 64,
                            resolution = 128, check_spacing = false } }
end

local red, gold = {0.32, 0.025, 0.04}, {0.42, 0.28, 0.05}

local function yarn(dye)
  return { type = "microgeometry", incident = {8, 16}, lobe = 32, samples = 8192, max_depth = 8,
           tile = yt.fibres { fibres = 4, layers = 2, material = fibre(dye),
                              floor = { type = "lambert", reflectance = dye } } }
end

local twill = { type = "weave", pattern = "twill", tiles = P.tiles, bulge = 40, twist = 25 }

return {
  film = { width = 640, height = 360, spp = 32, output = "three_levels.png" },
  camera = { origin = {0, 2.4, 4.4}, target = {0, 0.35, 0}, fov = 44, fov_axis = "x" },
  integrator = { type = "path", max_depth = 5 },
  lights = {
    { type = "point", position = {0.5, 3.0, -3.5}, intensity = {60, 57, 52} },
    { type = "point", position = {-3, 3, 3}, intensity = {14, 14, 15} },
    { type = "constant", radiance = {0.05, 0.05, 0.06} },
  },
  materials = {
    three = { type = "yarns", warp = yarn(red), weft = yarn(gold) },
    one = { type = "yarns", warp = fibre(red), weft = fibre(gold) },
    floor = { type = "lambert", reflectance = 0.25 },
  },
  shapes = {
    { type = "rectangle", material = "floor", to_world = { {scale = 6}, {rotate = {1, 0, 0, -90}} } },
    -- Two bolts of cloth lying along x: cylinders (u around, v along the axis).
    { type = "cylinder", radius = 0.45, p0 = {-2.05, 0.45, 0}, p1 = {-0.15, 0.45, 0},
      material = "three", frame_map = twill },
    { type = "cylinder", radius = 0.45, p0 = {0.15, 0.45, 0}, p1 = {2.05, 0.45, 0},
      material = "one", frame_map = twill },
  },
}
