-- Lambert spheres on a floor, lit by a point light, a rectangular area light and a dim sky.
return {
  film = { width = 512, height = 384, spp = 64, filter = "box", output = "spheres.png" },
  camera = { type = "perspective", origin = {0, 2.2, 7}, target = {0, 0.8, 0}, up = {0, 1, 0},
             fov = 45, fov_axis = "x" },
  integrator = { type = "path", max_depth = 6 },
  lights = {
    { type = "point", position = {-3, 5, 3}, intensity = {30, 28, 25} },
    { type = "area", radiance = {6, 6, 6},
      shape = { type = "rectangle",
                to_world = { {scale = 0.8}, {rotate = {1, 0, 0, 90}}, {translate = {1.5, 4, 1}} } } },
    { type = "constant", radiance = {0.05, 0.06, 0.08} },
  },
  materials = {
    floor = { type = "lambert", reflectance = {0.6, 0.6, 0.6} },
    red   = { type = "lambert", reflectance = {0.7, 0.15, 0.1} },
    green = { type = "lambert", reflectance = {0.15, 0.6, 0.2} },
    blue  = { type = "lambert", reflectance = {0.15, 0.25, 0.7} },
  },
  shapes = {
    { type = "rectangle", to_world = { {scale = 6}, {rotate = {1, 0, 0, -90}} }, material = "floor" },
    { type = "sphere", center = {-1.6, 0.8, 0}, radius = 0.8, material = "red" },
    { type = "sphere", center = {0, 0.8, -0.6}, radius = 0.8, material = "green" },
    { type = "sphere", center = {1.6, 0.8, 0}, radius = 0.8, material = "blue" },
  },
}
