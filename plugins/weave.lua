--- weave.lua — woven cloth as a Lua frame map, equal to the built-in `{ type = "weave" }` (the
--- tests check this). A pattern matrix says, cell by cell, whether the warp thread (along v) or
--- the weft thread (along u) lies on top; threads are round across (the normal tilts) and rise
--- over and dive under their crossings along their length (tangent and normal tilt), so both the
--- tangent and the normal are mapped, as in the paper's Fig. 6.
---
--- weave.map(opts) returns a frame-map table for a shape's `frame_map` key.
--- Parameters (all optional):
---   pattern    (string or matrix, default "plain")  "plain", "twill", "satin", or rows of 0/1
---                                                   (1 = warp on top; rows along v, columns along u)
---   tiles      (number or {u, v}, default {8, 8})   pattern repeats per unit of u and v
---   width      (number in (0, 1], default 0.85)     thread width as a fraction of a cell
---   bulge      (degrees, default 35)                normal tilt at a thread's edge
---   crossing   (degrees, default 12)                tilt of a thread where it dives under
---   mode       ("bake" | "exact", default "bake"), resolution (number, default 512)
---
--- weave.patterns holds the named matrices; weave.twill(n, k) builds an n-harness twill with
--- floats of length k, weave.satin(n, step) an n-harness satin.
local M = {}

---@param n integer harnesses
---@param k integer float length
---@return integer[][]
function M.twill(n, k)
  local rows = {}
  for r = 0, n - 1 do
    local row = {}
    for c = 0, n - 1 do row[c + 1] = ((c + n - r) % n < k) and 1 or 0 end
    rows[r + 1] = row
  end
  return rows
end

---@param n integer harnesses
---@param step integer
---@return integer[][]
function M.satin(n, step)
  local rows = {}
  for r = 0, n - 1 do
    local row = {}
    for c = 0, n - 1 do row[c + 1] = (c ~= (step * r) % n) and 1 or 0 end
    rows[r + 1] = row
  end
  return rows
end

M.patterns = { plain = { { 1, 0 }, { 0, 1 } }, twill = M.twill(4, 2), satin = M.satin(5, 2) }

local function clamp(x, lo, hi) return math.max(lo, math.min(hi, x)) end

-- Tangent and normal of a thread running along (ax, ay, 0), across (cx, cy, 0), at
-- across-coordinate x in [-1, 1] and along-coordinate s in [0, 1].
local function thread(ax, ay, cx, cy, x, s, over, sin_bulge, crossing)
  local alpha = math.asin(clamp(x * sin_bulge, -1, 1))
  local slope = math.cos(math.pi * s) * crossing
  local beta = over and slope or -slope
  local sb, cb = math.sin(beta), math.cos(beta)
  local tx, ty, tz = ax * cb, ay * cb, sb
  local ux, uy, uz = cy * tz, -cx * tz, cx * ty - cy * tx -- across × t
  if uz < 0 then ux, uy, uz = -ux, -uy, -uz end
  local sa, ca = math.sin(alpha), math.cos(alpha)
  return tx, ty, tz, cx * sa + ux * ca, cy * sa + uy * ca, uz * ca
end

---@param opts? { pattern?: "plain"|"twill"|"satin"|integer[][], tiles?: number|number[], width?: number, bulge?: number, crossing?: number, mode?: "bake"|"exact", resolution?: integer }
---@return lustre.LuaFrameMap
function M.map(opts)
  opts = opts or {}
  local pattern = opts.pattern or "plain"
  if type(pattern) == "string" then
    pattern = M.patterns[pattern] or error("weave.map: unknown pattern '" .. pattern .. "'", 2)
  end
  local rows, cols = #pattern, #pattern[1]
  local tiles = opts.tiles or { 8, 8 }
  if type(tiles) == "number" then tiles = { tiles, tiles } end
  local width = opts.width or 0.85
  local sin_bulge = math.sin(math.rad(opts.bulge or 35))
  local crossing = math.rad(opts.crossing or 12)
  local function fn(u, v)
    local gu, gv = u * tiles[1] * cols, v * tiles[2] * rows
    local ci, cj = math.floor(gu), math.floor(gv)
    local su, sv = gu - ci, gv - cj
    local warp_on_top = pattern[cj % rows + 1][ci % cols + 1] == 1
    local xw, xf = (su - 0.5) * 2 / width, (sv - 0.5) * 2 / width
    local in_warp, in_weft = math.abs(xw) <= 1, math.abs(xf) <= 1
    if warp_on_top and in_warp then return thread(0, 1, 1, 0, xw, sv, true, sin_bulge, crossing) end
    if not warp_on_top and in_weft then return thread(1, 0, 0, 1, xf, su, true, sin_bulge, crossing) end
    if warp_on_top and in_weft then return thread(1, 0, 0, 1, xf, su, false, sin_bulge, crossing) end
    if not warp_on_top and in_warp then return thread(0, 1, 1, 0, xw, sv, false, sin_bulge, crossing) end
    if warp_on_top then return 0, 1, 0, 0, 0, 1 end -- a gap between threads
    return 1, 0, 0, 0, 0, 1
  end
  return { fn = fn, mode = opts.mode, resolution = opts.resolution }
end

return M
