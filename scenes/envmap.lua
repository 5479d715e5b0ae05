-- Look-development under an HDR sky (scenes/envmaps/sky.exr, written by
-- `cargo run --release --example sky_envmap -- scenes/envmaps/sky.exr`): a brushed-metal sphere
-- (anisotropic GGX, smooth along the tangent that runs around its pole), a matte sphere and a grey
-- floor, lit only by the environment map — a small bright sun 35° up (turned to the left, so its
-- glint on the metal is a streak from pole to pole), a blue sky, a brown ground.
-- The map is importance-sampled (its sun is a few pixels wide) and weighed by MIS against BRDF
-- sampling. `to_world` turns the sky about +y (Mitsuba 3's envmap orientation: +y up).
return {
  film = { width = 512, height = 320, spp = 64, filter = "box", output = "envmap.png" },
  camera = { origin = {0, 1.4, 6}, target = {0, 0.8, 0}, up = {0, 1, 0}, fov = 42, fov_axis = "x" },
  integrator = { type = "path", max_depth = 6 },
  lights = {
    { type = "envmap", file = "envmaps/sky.exr", scale = 1,
      to_world = { {rotate = {0, 1, 0, 270}} } },
  },
  materials = {
    floor = { type = "lambert", reflectance = {0.45, 0.45, 0.45} },
    matte = { type = "lambert", reflectance = {0.7, 0.25, 0.15} },
    steel = { type = "microfacet", distribution = "ggx", alpha_u = 0.04, alpha_v = 0.3,
              reflectance = {0.92, 0.9, 0.88} },
  },
  shapes = {
    { type = "rectangle", to_world = { {scale = 8}, {rotate = {1, 0, 0, -90}} }, material = "floor" },
    { type = "sphere", radius = 0.9, material = "steel",
      to_world = { {rotate = {1, 0, 0, -90}}, {translate = {-1.05, 0.9, 0}} } },
    { type = "sphere", radius = 0.7, material = "matte",
      to_world = { {translate = {1.15, 0.7, 0.3}} } },
  },
}
