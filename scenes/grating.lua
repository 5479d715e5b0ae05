-- Diffraction colours from a Kirchhoff lighting model: an aluminium disc with concentric grooves
-- 1.6 µm apart (a compact disc), tabulated from a sinusoidal grating microsurface over 16
-- wavelengths through the CIE 1931 functions. A Lua frame map turns the tangent around the
-- centre of the disc, so the grooves run in circles and the spectrum fans out radially.
return {
  film = { width = 512, height = 384, spp = 32, filter = "box", output = "grating.png" },
  camera = { origin = {0, 3.2, 4.2}, target = {0, 0.05, 0}, up = {0, 1, 0}, fov = 42, fov_axis = "x" },
  integrator = { type = "path", max_depth = 4 },
  lights = {
    { type = "area", radiance = {30, 30, 30},
      shape = { type = "sphere", radius = 0.12, center = {-0.3, 2.5, -2.2} } },
    { type = "constant", radiance = {0.03, 0.03, 0.035} },
  },
  materials = {
    floor = { type = "lambert", reflectance = {0.15, 0.15, 0.16} },
    cd = { type = "kirchhoff",
           microsurface = { type = "grating", amplitude = 0.06, period = 1.6, angle = 90, size = 16 },
           ior = {1.2, 7.0},              -- aluminium-like complex index
           spectral = 16, lobe = 64 },
  },
  shapes = {
    { type = "rectangle", to_world = { {scale = 10}, {rotate = {1, 0, 0, -90}} }, material = "floor" },
    { type = "rectangle", material = "cd",
      to_world = { {scale = 1.6}, {rotate = {1, 0, 0, -90}}, {translate = {0, 0.01, 0}} },
      -- Rectangle uvs span [0, 1]²; the tangent runs around (0.5, 0.5): grooves along circles.
      frame_map = { fn = function(u, v)
        local x, y = u - 0.5, v - 0.5
        local r = math.sqrt(x * x + y * y)
        if r < 1e-6 then return 1, 0, 0, 0, 0, 1 end
        return -y / r, x / r, 0, 0, 0, 1
      end, resolution = 1024 } },
  },
}
