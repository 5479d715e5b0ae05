-- A 1024² Lua colour map (a million Lua calls of a few trigonometric terms per bake) on a
-- sphere over a floor: the scene of benches/preview/bake_latency.sh, which edits FREQ.
local FREQ = 40
return {
  film = { width = 256, height = 192, spp = 8 },
  camera = { origin = {0, 1.2, 3.2}, target = {0, 0.5, 0}, fov = 40 },
  lights = { { type = "point", position = {2, 4, 3}, intensity = {30, 30, 30} } },
  materials = {
    floor = { type = "lambert", reflectance = {0.3, 0.3, 0.3} },
    paint = { type = "lambert", reflectance = { resolution = 1024, fn = function(u, v)
      local a = math.sin(FREQ * u) * math.cos(FREQ * v)
      local b = math.sin(7 * u + 3 * v)
      return 0.4 + 0.3 * a, 0.3 + 0.2 * b, 0.5 - 0.2 * a * b
    end } },
  },
  shapes = {
    { type = "sphere", center = {0, 0.5, 0}, radius = 0.5, material = "paint" },
    { type = "rectangle", to_world = { {scale = 4}, {rotate = {1, 0, 0, -90}} }, material = "floor" },
  },
}
