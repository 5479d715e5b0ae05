-- Denim close up: a 3/1 right-hand twill woven from the draft scenes/drafts/denim_3x1_twill.wif
-- (its indigo warp and undyed weft, 64 ends and 40 picks per inch, finer warp than weft), over
-- the folded sheet of scenes/meshes/cloth.obj. The `weave` frame map reads the draft (threading,
-- tie-up, treadling, colours, spacing and thickness); the yarns are Z-twisted singles. The cotton
-- lighting model is tabulated with the Kirchhoff integral from a rough dielectric fibre surface
-- (random grooves along the fibres) over a diffuse base whose colour is the `yarn` map, which
-- follows the shape's own weave: indigo warp ends and undyed picks in colour orders of their own
-- (the draft's two colours, varied from yarn to yarn), so the diagonal twill lines appear where
-- the warp floats over three picks and the weft shows between.
return {
  film = { width = 512, height = 384, spp = 32, filter = "tent", output = "denim.png" },
  camera = { origin = {0.35, 1.15, 1.35}, target = {0.05, 0.0, 0.1}, up = {0, 1, 0},
             fov = 30, fov_axis = "x" },
  integrator = { type = "path", max_depth = 4 },
  lights = {
    { type = "envmap", file = "envmaps/sky.exr", scale = 0.5, to_world = { {rotate = {0, 1, 0, 200}} } },
    { type = "area", radiance = {9, 8.6, 8},
      shape = { type = "rectangle",
                to_world = { {scale = 0.5}, {look_at = { origin = {-1.5, 2.0, -1.2}, target = {0, 0, 0}, up = {0, 1, 0} }} } } },
  },
  materials = {
    cotton = { type = "kirchhoff", ior = 1.53, realizations = 8,
               -- Colour orders that repeat on their own over all ends and picks (7 and 3 long, over
               -- the draft's 4-end repeat): rope-dyed indigo varies from end to end.
               diffuse = { type = "yarn",
                           warp = { {0.030, 0.050, 0.140}, {0.045, 0.070, 0.190}, {0.025, 0.040, 0.120},
                                    {0.055, 0.085, 0.220}, {0.035, 0.055, 0.160}, {0.070, 0.100, 0.250},
                                    {0.040, 0.060, 0.170} },
                           weft = { {0.62, 0.59, 0.52}, {0.55, 0.52, 0.46}, {0.66, 0.63, 0.56} } },
               microsurface = { type = "gaussian", sigma = 0.5, correlation = {6, 2}, size = 48,
                                resolution = 384, check_spacing = false } },
  },
  shapes = {
    { type = "mesh", file = "meshes/cloth.obj", material = "cotton", to_world = { {scale = 2} },
      frame_map = { type = "weave", draft = "drafts/denim_3x1_twill.wif", tiles = 40,
                    bulge = 50, twist = 25 } },
  },
}
