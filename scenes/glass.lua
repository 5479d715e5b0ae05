-- Glass: a smooth glass sphere (`dielectric`, Fresnel reflection and refraction) and a brushed,
-- frosted one (`rough_dielectric`, anisotropic GGX: smooth along the tangent, which runs around
-- the pole, rough across it) on a floor under an area light, with coloured spheres behind them
-- to be seen through the glass. The frosted sphere's pole is turned to +y.
return {
  film = { width = 512, height = 320, spp = 64, filter = "box", output = "glass.png" },
  camera = { type = "perspective", origin = {0, 1.5, 6}, target = {0, 0.8, 0}, up = {0, 1, 0},
             fov = 42, fov_axis = "x" },
  integrator = { type = "path", max_depth = 12 },
  lights = {
    { type = "area", radiance = {8, 8, 8},
      shape = { type = "rectangle",
                to_world = { {scale = {1.5, 1, 1}}, {rotate = {1, 0, 0, 90}}, {translate = {0.5, 4, 1.5}} } } },
    { type = "constant", radiance = {0.1, 0.11, 0.13} },
  },
  materials = {
    floor   = { type = "lambert", reflectance = {0.5, 0.5, 0.5} },
    red     = { type = "lambert", reflectance = {0.75, 0.12, 0.08} },
    yellow  = { type = "lambert", reflectance = {0.8, 0.65, 0.1} },
    blue    = { type = "lambert", reflectance = {0.1, 0.25, 0.75} },
    glass   = { type = "dielectric", int_ior = 1.5 },
    frosted = { type = "rough_dielectric", distribution = "ggx", alpha_u = 0.05, alpha_v = 0.3,
                int_ior = 1.5 },
  },
  shapes = {
    { type = "rectangle", to_world = { {scale = 8}, {rotate = {1, 0, 0, -90}} }, material = "floor" },
    { type = "sphere", center = {-1.05, 0.85, 0}, radius = 0.85, material = "glass" },
    { type = "sphere", radius = 0.85, material = "frosted",
      to_world = { {rotate = {1, 0, 0, -90}}, {translate = {1.05, 0.85, 0}} } },
    { type = "sphere", center = {-1.5, 0.4, -2.2}, radius = 0.4, material = "red" },
    { type = "sphere", center = {0, 0.4, -2.6}, radius = 0.4, material = "yellow" },
    { type = "sphere", center = {1.6, 0.4, -2.2}, radius = 0.4, material = "blue" },
  },
}
