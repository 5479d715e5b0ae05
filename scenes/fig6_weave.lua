-- Kajiya 1985, Fig. 6: a single sphere resting on a plane of cloth. The plane's frame map is a
-- weave that maps both the tangent (the thread direction, warp or weft) and the normal (threads
-- bulge and cross over and under each other); its lighting model is tabulated from a thread
-- microsurface (parallel dielectric cylinders) with the Kirchhoff integral, over a dyed diffuse
-- base. The sphere is brushed metal: the same kind of table, from a conductor with fine grooves.
-- Tables use the default layout (12 × 24 incident directions, lobes of 48 × 48 nodes; see
-- docs/kirchhoff.md) and are cached: the first render tabulates, the next ones read them back.
-- 512 × 512, 16 samples per pixel (a stratified 4 × 4 pattern), box filter, as the paper.
return {
  film = { width = 512, height = 512, spp = 16, filter = "box", output = "fig6_weave.png" },
  camera = { origin = {0, 2.2, 5.2}, target = {0, 0.55, 0}, up = {0, 1, 0}, fov = 40, fov_axis = "x" },
  integrator = { type = "path", max_depth = 5 },
  lights = {
    { type = "area", radiance = {7, 7, 7},
      shape = { type = "rectangle",
                to_world = { {scale = {1.5, 0.6, 1}}, {rotate = {1, 0, 0, 120}}, {translate = {-1.5, 4.5, 2.5}} } } },
    { type = "point", position = {3, 3.5, 3}, intensity = {25, 25, 25} },
    { type = "constant", radiance = {0.05, 0.05, 0.06} },
  },
  materials = {
    -- Thread: parallel dielectric cylinders (radius 5 µm, 10 µm apart) along the tangent.
    silk = { type = "kirchhoff", ior = 1.55, diffuse = {0.45, 0.06, 0.08},
             microsurface = { type = "threads", radius = 5, spacing = 10, size = 40 } },
    -- Brushed metal: a perfect conductor with shallow grooves along the tangent.
    steel = { type = "kirchhoff", conductor = true,
              microsurface = { type = "threads", radius = 8, spacing = 8, size = 40 } },
  },
  shapes = {
    { type = "rectangle", material = "silk",
      to_world = { {scale = 5}, {rotate = {1, 0, 0, -90}} },
      -- The built-in weave, evaluated exactly per hit; require("weave").map { pattern = "twill",
      -- tiles = 40 } is the same map in Lua (plugins/weave.lua), baked at load.
      frame_map = { type = "weave", pattern = "twill", tiles = 40 } },
    { type = "sphere", radius = 0.55, material = "steel",
      to_world = { {rotate = {1, 0, 0, -90}}, {translate = {0, 0.55, 0}} } },
  },
}
