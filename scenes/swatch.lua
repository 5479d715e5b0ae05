-- A cloth swatch to try drafts on: a flat square of cloth seen from above at 40°, lit by the sky
-- of scenes/envmaps/sky.exr and a soft lamp from the left. Its weave is a WIF draft (by default
-- the 2/2 twill of scenes/drafts/twill_2x2.wif) in the draft's own colours (the `yarn` map
-- follows the weave), over a tabulated cotton fibre model (a rough dielectric with random grooves
-- along the fibres). Try another draft:
--   lustre render scenes/swatch.lua --set 'shapes[1].frame_map.draft="drafts/glen_plaid.wif"' \
--     --set shapes[1].frame_map.tiles=1
-- `tiles` is pattern repeats per unit of u; the swatch spans one unit and the view most of it.
-- scripts/draft_gallery.lua renders every shipped draft on it.
return {
  film = { width = 384, height = 288, spp = 32, filter = "tent", output = "swatch.png" },
  camera = { origin = {0, 1.75, 1.6}, target = {0, 0, 0.05}, up = {0, 1, 0}, fov = 34, fov_axis = "x" },
  integrator = { type = "path", max_depth = 4 },
  lights = {
    { type = "envmap", file = "envmaps/sky.exr", scale = 0.5, to_world = { {rotate = {0, 1, 0, 200}} } },
    { type = "area", radiance = {8, 7.7, 7.2},
      shape = { type = "rectangle",
                to_world = { {scale = 0.6}, {look_at = { origin = {-2.2, 2.2, -0.8}, target = {0, 0, 0}, up = {0, 1, 0} }} } } },
  },
  materials = {
    cotton = { type = "kirchhoff", ior = 1.53, realizations = 8,
               diffuse = { type = "yarn" },
               microsurface = { type = "gaussian", sigma = 0.5, correlation = {6, 2}, size = 48,
                                resolution = 384, check_spacing = false } },
  },
  shapes = {
    { type = "rectangle", material = "cotton", to_world = { {rotate = {1, 0, 0, -90}} },
      frame_map = { type = "weave", draft = "drafts/twill_2x2.wif", tiles = 12, bulge = 50, twist = 20 } },
  },
}
