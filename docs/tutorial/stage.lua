--- stage.lua — the set every step of the tutorial shares: a square of cloth on the floor and a
--- sphere on it, under an area light. stage.scene(t) returns the scene table, with
---   t.ball, t.ball_frame    the sphere's material and frame map (default: grey plastic, none)
---   t.cloth, t.cloth_frame  the cloth's material and frame map (default: grey felt, none)
--- The cloth's (u, v) run from 0 to 1 across it; the sphere's pole points up, so its plain
--- tangent (∂p/∂u) runs around it horizontally.
local M = {}

function M.scene(t)
  return {
    film = { width = 320, height = 240, spp = 16 },
    camera = { origin = {0, 1.5, 3.2}, target = {0, 0.3, 0}, fov = 42 },
    lights = {
      { type = "area", radiance = {9, 9, 9},
        shape = { type = "rectangle",
                  to_world = { {scale = {1.2, 0.5, 1}}, {rotate = {1, 0, 0, 120}},
                               {translate = {-1.2, 3, 1.2}} } } },
      { type = "point", position = {2, 2.5, 2}, intensity = {5, 5, 5} },
      { type = "constant", radiance = {0.06, 0.06, 0.07} },
    },
    materials = {
      ball = t.ball or { type = "phong_aniso", nu = 100, nv = 100, rs = 0.2, rd = 0.3 },
      cloth = t.cloth or { type = "lambert", reflectance = 0.4 },
    },
    shapes = {
      { type = "rectangle", material = "cloth", frame_map = t.cloth_frame,
        to_world = { {scale = 1.6}, {rotate = {1, 0, 0, -90}} } },
      { type = "sphere", radius = 0.45, material = "ball", frame_map = t.ball_frame,
        to_world = { {rotate = {1, 0, 0, -90}}, {translate = {0, 0.45, 0}} } },
    },
  }
end

return M
