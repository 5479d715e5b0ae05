-- Step 6: the thread model in Lua. The microsurface is now a height function h(x, y) in µm:
-- threads 10 µm apart along x (the tangent), each made of fibres twisted around it, so the
-- surface ripples along the thread. It must tile the 40 µm patch, which Lustre checks.
local stage = require "stage"
local twill = require "twill"

local spacing, radius, twist = 10, 5, 0.6
local function fibres(x, y)
  local d = (y % spacing) - spacing / 2                 -- across the nearest thread's axis
  local core = math.sqrt(math.max(0, radius * radius - d * d))
  local ripple = twist * math.cos(2 * math.pi * (x + 2 * d) / spacing)   -- twisted fibres
  return math.max(0, core + ripple)
end

return stage.scene {
  ball = { type = "phong_aniso", nu = 400, nv = 6, rs = 0.5, rd = {0.12, 0.04, 0.04} },
  ball_frame = { type = "stripes", count = 12, angles = {0, 90} },
  cloth = { type = "kirchhoff", ior = 1.55, diffuse = {0.45, 0.06, 0.08}, incident = {8, 16}, lobe = 32,
            microsurface = { fn = fibres, size = 40 } },
  cloth_frame = { fn = twill.map, resolution = 1024 },
}
