-- A brushed-metal sphere: anisotropic GGX, rough across the tangent (which runs around the pole),
-- so the highlight stretches from pole to pole. The sphere's pole is turned to +y.
return {
  film = { width = 512, height = 384, spp = 64, filter = "box", output = "metal.png" },
  camera = { type = "perspective", origin = {0, 1.6, 6}, target = {0, 1, 0}, up = {0, 1, 0},
             fov = 40, fov_axis = "x" },
  integrator = { type = "path", max_depth = 6 },
  lights = {
    { type = "area", radiance = {12, 12, 12},
      shape = { type = "rectangle",
                to_world = { {scale = {1.2, 0.3, 1}}, {rotate = {1, 0, 0, 120}}, {translate = {-1, 4, 3}} } } },
    { type = "point", position = {3, 3, 2}, intensity = {12, 12, 12} },
    { type = "constant", radiance = {0.08, 0.08, 0.1} },
  },
  materials = {
    floor = { type = "lambert", reflectance = {0.4, 0.4, 0.4} },
    steel = { type = "microfacet", distribution = "ggx", alpha_u = 0.05, alpha_v = 0.35,
              reflectance = {0.9, 0.9, 0.9} },
  },
  shapes = {
    { type = "rectangle", to_world = { {scale = 6}, {rotate = {1, 0, 0, -90}} }, material = "floor" },
    { type = "sphere", radius = 1, material = "steel",
      to_world = { {rotate = {1, 0, 0, -90}}, {translate = {0, 1, 0}} } },
  },
}
