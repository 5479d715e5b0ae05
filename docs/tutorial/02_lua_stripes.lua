-- Step 2: the same stripes written in Lua, with a color map that follows them.
local stage = require "stage"

local count = 12
local function odd(u) return math.floor(u * count) % 2 == 1 end

return stage.scene {
  ball = { type = "phong_aniso", nu = 400, nv = 6, rs = 0.5,
           rd = function(u, v)                      -- a color map: r, g, b at (u, v)
             if odd(u) then return 0.04, 0.06, 0.16 end
             return 0.12, 0.04, 0.04
           end },
  -- A frame map: the tangent and the normal in the plain frame (x = ∂p/∂u, y = binormal,
  -- z = normal), as six numbers.
  ball_frame = function(u, v)
    if odd(u) then return 0, 1, 0, 0, 0, 1 end   -- turned by 90°: along the binormal
    return 1, 0, 0, 0, 0, 1                      -- the plain tangent
  end,
}
