-- Step 3: a plain weave in Lua. As in the built-in weave map, `tiles` counts repeats of the
-- pattern per unit of u and v; a plain weave repeats every 2 × 2 cells, so the cloth's (u, v)
-- square is cut into 2·tiles × 2·tiles cells. In each cell one thread lies on top: the weft
-- (running along u) where column + row is even, the warp (along v) elsewhere. The map gives that thread's direction as the tangent and tilts the normal
-- across it, so the thread looks round.
local stage = require "stage"

local tiles, bulge = 8, math.rad(40)
local cells = 2 * tiles                         -- cells per unit of u and v

local function weave(u, v)
  local i, j = math.floor(u * cells), math.floor(v * cells)
  local x, y = u * cells - i, v * cells - j     -- where in the cell, 0 to 1
  if (i + j) % 2 == 0 then                      -- weft: along u, round across v
    local a = (2 * y - 1) * bulge
    return 1, 0, 0, 0, math.sin(a), math.cos(a)
  end
  local a = (2 * x - 1) * bulge                 -- warp: along v, round across u
  return 0, 1, 0, math.sin(a), 0, math.cos(a)
end

return stage.scene {
  cloth = { type = "phong_aniso", nu = 300, nv = 4, rs = 0.12, rd = {0.35, 0.05, 0.07} },
  cloth_frame = { fn = weave, resolution = 1024 },   -- baked once at load on 1024² texels
}
