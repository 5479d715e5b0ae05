--- stripes.lua — the paper's Fig. 5 frame map in Lua: the tangent takes one of two directions on
--- alternating stripes. It equals the built-in `{ type = "stripes" }` (the tests check this); copy
--- it as the starting point for your own maps.
---
--- stripes.alternating(opts) returns a frame-map table for a shape's `frame_map` key.
--- Parameters (all optional):
---   count      (number, default 8)        stripes per unit of the parameter
---   direction  (string, default "u")      "u": stripes alternate along u; "v": along v
---   angles     ({a, b}, default {0, 90})  tangent angle in degrees on even and odd stripes
---   mode       ("bake" | "exact", default "bake")   how Lustre evaluates the map
---   resolution (number, default 512)      texels per side when baked
---
--- A frame map is a function of (u, v) returning the perturbed tangent and normal in the plain
--- frame (x = plain tangent, y = binormal, z = normal), here as six numbers.
local M = {}

---@param opts? { count?: number, direction?: "u"|"v", angles?: number[], mode?: "bake"|"exact", resolution?: integer }
---@return lustre.LuaFrameMap
function M.alternating(opts)
  opts = opts or {}
  local count = opts.count or 8
  local along_v = (opts.direction or "u") == "v"
  local angles = opts.angles or { 0, 90 }
  local a0, a1 = math.rad(angles[1]), math.rad(angles[2])
  local c0, s0, c1, s1 = math.cos(a0), math.sin(a0), math.cos(a1), math.sin(a1)
  local function fn(u, v)
    local x = along_v and v or u
    if math.floor(x * count) % 2 == 0 then
      return c0, s0, 0, 0, 0, 1
    end
    return c1, s1, 0, 0, 0, 1
  end
  return { fn = fn, mode = opts.mode, resolution = opts.resolution }
end

--- stripes.colors(opts) returns a color map: `a` and `b` (colors) on alternating stripes, with
--- the same `count` and `direction` as above.
---@param opts? { count?: number, direction?: "u"|"v", a?: number[], b?: number[] }
---@return lustre.ColorFunction
function M.colors(opts)
  opts = opts or {}
  local count = opts.count or 8
  local along_v = (opts.direction or "u") == "v"
  local a, b = opts.a or { 0.8, 0.8, 0.8 }, opts.b or { 0.1, 0.1, 0.1 }
  return function(u, v)
    local x = along_v and v or u
    local c = (math.floor(x * count) % 2 == 0) and a or b
    return c[1], c[2], c[3]
  end
end

return M
