-- Kajiya 1985, Fig. 6: a single sphere resting on a plane of cloth. The plane's frame map is a
-- 2/2 twill weave that maps both the tangent (the fibre direction: along the warp or the weft,
-- turned by the yarns' twist) and the normal (yarns bulge, their two plies bulge, and they rise
-- over and dive under each other), so the highlight switches between warp and weft as the
-- threads turn. The cloth's lighting model is tabulated from a fibre microsurface with the
-- Kirchhoff integral: a dielectric (silk, n = 1.55) with random grooves along the tangent
-- (correlation 8 µm along the fibres, 2 µm across), over a dyed diffuse base whose colour is the
-- yarn on top (a red warp, a gold weft: the `yarn` color map follows the plane's own weave).
-- The sphere is brushed metal: the same kind of table, from a metal (n = 2.9 + 3.0i) with random
-- grooves (25 µm along, 2.5 µm across) — brushed, not a grating, so no diffraction colours.
-- Both surfaces are rough enough ((2kσ)² ≥ 30 at every wavelength) that `auto` takes the
-- integral's geometric-optics limit, pooled over 8 surface realizations. Tables use the
-- default layout (12 × 24 incident directions, lobes of 48 × 48 nodes; see docs/kirchhoff.md)
-- and are cached: the first render tabulates, the next ones read them back.
-- The key light is behind the sphere, so its mirror image on the cloth lies in the frame (the
-- sheen); a fill light from the front right shows the colours.
-- 512 × 512, 16 samples per pixel (a stratified 4 × 4 pattern), box filter, as the paper.
return {
  film = { width = 512, height = 512, spp = 16, filter = "box", output = "fig6_weave.png" },
  camera = { origin = {0, 1.6, 4.2}, target = {0, 0.4, 0}, up = {0, 1, 0}, fov = 40, fov_axis = "x" },
  integrator = { type = "path", max_depth = 5 },
  lights = {
    { type = "point", position = {-1.5, 3.5, -4}, intensity = {70, 66, 60} },
    { type = "point", position = {3, 3.5, 3}, intensity = {18, 18, 18} },
    { type = "constant", radiance = {0.06, 0.06, 0.07} },
  },
  materials = {
    silk = { type = "kirchhoff", ior = 1.55, realizations = 8,
             diffuse = { type = "yarn", warp = {0.32, 0.025, 0.04}, weft = {0.42, 0.28, 0.05} },
             microsurface = { type = "gaussian", sigma = 0.4, correlation = {8, 2}, size = 64,
                              resolution = 256, check_spacing = false } },
    steel = { type = "kirchhoff", ior = {2.9, 3.0}, realizations = 8,
              microsurface = { type = "gaussian", sigma = 0.4, correlation = {25, 2.5}, size = 200,
                               resolution = 512, check_spacing = false } },
  },
  shapes = {
    { type = "rectangle", material = "silk",
      to_world = { {scale = 5}, {rotate = {1, 0, 0, -90}} },
      -- The built-in weave, evaluated exactly per hit; require("weave").map { pattern = "twill",
      -- tiles = 24, ... } is the same map in Lua (plugins/weave.lua), baked at load.
      frame_map = { type = "weave", pattern = "twill", tiles = 24, bulge = 45, twist = 30, plies = 2 } },
    { type = "sphere", radius = 0.55, material = "steel",
      to_world = { {rotate = {1, 0, 0, -90}}, {translate = {0, 0.55, 0}} } },
  },
}
