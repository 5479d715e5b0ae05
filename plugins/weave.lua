--- weave.lua — woven cloth as a Lua frame map, equal to the built-in `{ type = "weave" }` (the
--- tests check this). A pattern matrix says, cell by cell, whether the warp thread (along v) or
--- the weft thread (along u) lies on top; threads are round across (the normal tilts) and rise
--- over and dive under their crossings along their length (tangent and normal tilt; flat along
--- a float), so both the tangent and the normal are mapped, as in the paper's Fig. 6.
---
--- weave.map(opts) returns a frame-map table for a shape's `frame_map` key.
--- Parameters (all optional):
---   pattern    (string or matrix, default "plain")  "plain", "twill", "satin", or rows of 0/1
---                                                   (1 = warp on top; row j = pick j, along v;
---                                                   column i = end i, along u)
---   draft      (table, instead of pattern)          a weaving draft, as weave.draft takes it; its
---                                                   warp/weft spacing and thickness set the cells
---   tiles      (number or {u, v}, default 8)        pattern repeats per unit of u; a number lets v
---                                                   follow so cells keep their shape
---   width      (number in (0, 1], default 0.85 or thickness / spacing)  thread width in its cell
---   bulge      (degrees, default 35)                normal tilt at a thread's edge
---   crossing   (degrees, default 12)                tilt of a thread where it dives under
---   twist      (degrees in [-60, 60], default 0)    fibre angle to the yarn's axis (+: Z twist)
---   plies      (integer in [1, 8], default 1)       strands per yarn (2+: ridges at the twist)
---   mode       ("bake" | "exact", default "bake"), resolution (number, default 512)
---
--- weave.draft(d) returns the drawdown of a draft as a pattern matrix (rows = picks, columns =
--- ends, 1 = warp on top), by the weaving rule: on pick j the shafts of liftplan row j (or of the
--- tie-up of the treadles of pick j) move; with shed "rising" an end is up when one of its shafts
--- moves, with "sinking" when none does; an end on no shaft is never up. Parameters:
---   threading  (list, required)     per end: a shaft, a list of shafts, or 0 (no shaft)
---   tieup      (list of lists)      per treadle: the shafts it moves (with treadling)
---   treadling  (list)               per pick: a treadle, a list of treadles, or 0 (with tieup)
---   liftplan   (list of lists)      per pick: the shafts moved (instead of tieup and treadling)
---   shed       ("rising" | "sinking", default "rising")
---   warp, weft (tables, optional)   { spacing = n | {per thread}, thickness = n | {per thread} }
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

-- A list of whole numbers from a number or a list (zeros dropped: they mean none).
local function numbers(v, what, list_only)
  if type(v) == "number" and not list_only then v = { v } end
  if type(v) ~= "table" then error("weave.draft: " .. what .. ": expected numbers, got " .. tostring(v), 3) end
  local out = {}
  for _, n in ipairs(v) do
    if type(n) ~= "number" or n < 0 or n % 1 ~= 0 then
      error("weave.draft: " .. what .. ": expected whole numbers >= 0, got " .. tostring(n), 3)
    end
    if n > 0 then out[#out + 1] = n end
  end
  return out
end

local function rows_of(d, key, list_only)
  local v = d[key]
  if v == nil then return nil end
  local out = {}
  for k, row in ipairs(v) do out[k] = numbers(row, key .. "[" .. k .. "]", list_only) end
  return out
end

---@param d { threading: (integer|integer[])[], tieup?: integer[][], treadling?: (integer|integer[])[], liftplan?: integer[][], shed?: "rising"|"sinking", warp?: table, weft?: table }
---@return integer[][]
function M.draft(d)
  local threading = rows_of(d, "threading") or error("weave.draft: threading is required", 2)
  local tieup, treadling, liftplan = rows_of(d, "tieup", true), rows_of(d, "treadling"), rows_of(d, "liftplan", true)
  local shed = d.shed or "rising"
  if shed ~= "rising" and shed ~= "sinking" then error("weave.draft: shed must be 'rising' or 'sinking'", 2) end
  local lifts = {}
  if liftplan and not tieup and not treadling then
    lifts = liftplan
  elseif tieup and treadling and not liftplan then
    for j, pressed in ipairs(treadling) do
      local moved = {}
      for _, t in ipairs(pressed) do
        local shafts = tieup[t] or error("weave.draft: treadling[" .. j .. "]: treadle " .. t ..
          " does not exist (the tie-up has " .. #tieup .. " treadles)", 2)
        for _, s in ipairs(shafts) do moved[#moved + 1] = s end
      end
      lifts[j] = moved
    end
  else
    error("weave.draft: give tieup and treadling, or a liftplan", 2)
  end
  local rows = {}
  for j, moved in ipairs(lifts) do
    local up = {}
    for _, s in ipairs(moved) do up[s] = true end
    local row = {}
    for i, shafts in ipairs(threading) do
      local any = false
      for _, s in ipairs(shafts) do if up[s] then any = true end end
      local on_top = #shafts > 0 and (any == (shed == "rising"))
      row[i] = on_top and 1 or 0
    end
    rows[j] = row
  end
  return rows
end

-- One direction of the cloth: n cells (equal, or as wide as the spacings) and yarn widths.
local function axis(n, yarns, other, width)
  local function per_thread(v, m)
    if v == nil then return nil end
    if type(v) == "number" then
      local t = {}
      for k = 1, m do t[k] = v end
      return t
    end
    return v
  end
  local y = yarns or {}
  local spacing = per_thread(y.spacing, n) or per_thread(y.thickness, n)
  local o = other or {}
  local ospacing = o.spacing or o.thickness
  local fixed = width or 0.85
  local a = { n = n, widths = {}, length = n }
  if spacing == nil and ospacing ~= nil then
    local os = per_thread(ospacing, 1)
    local sum = 0
    for _, x in ipairs(os) do sum = sum + x end
    local m = sum / #os
    spacing = per_thread(m, n)
  end
  for k = 1, n do a.widths[k] = clamp(fixed, 1e-3, 1) end
  if spacing then
    local thick = per_thread(y.thickness, n)
    local length = 0
    for k = 1, n do length = length + spacing[k] end
    a.length, a.starts = length, { [0] = 0 }
    local at = 0
    for k = 1, n do
      at = at + spacing[k]
      a.starts[k] = at / length
      if thick and width == nil then a.widths[k] = clamp(thick[k] / spacing[k], 1e-3, 1) end
    end
  end
  return a
end

-- The thread at x (in repeats) and where in its cell x lies, in [0, 1].
local function locate(a, x)
  if not a.starts then
    local g = x * a.n
    local c = math.floor(g)
    return c % a.n + 1, g - c
  end
  local f = x - math.floor(x)
  local lo, hi = 0, a.n - 1 -- the cell k (0-based) with starts[k] <= f < starts[k + 1]
  while lo < hi do
    local mid = (lo + hi + 1) // 2
    if a.starts[mid] <= f then lo = mid else hi = mid - 1 end
  end
  local s0, s1 = a.starts[lo], a.starts[lo + 1]
  return lo + 1, clamp((f - s0) / (s1 - s0), 0, 1)
end

-- Tangent and normal of a thread running along (ax, ay, 0), across (cx, cy, 0), at
-- across-coordinate x in [-1, 1], along-coordinate s in [0, 1] and a yarn widths along it;
-- bend_before / bend_after: the yarn changes sides at the cell's start / end (else it floats on
-- flat); y holds the yarn's shape: sin_bulge, crossing, the twist's cos and sin (ct, st), plies.
local function thread(ax, ay, cx, cy, x, s, a, over, bend_before, bend_after, y)
  local alpha = math.asin(clamp(x * y.sin_bulge, -1, 1))
  -- flat along a float; bending over (or under) the crossing yarn where it changes sides
  local bends = (s < 0.5 and bend_before) or (s >= 0.5 and bend_after)
  local slope = bends and math.cos(math.pi * s) * y.crossing or 0
  local beta = over and slope or -slope
  local sb, cb = math.sin(beta), math.cos(beta)
  local tx, ty, tz = ax * cb, ay * cb, sb
  local ux, uy, uz = cy * tz, -cx * tz, cx * ty - cy * tx -- across × t
  if uz < 0 then ux, uy, uz = -ux, -uy, -uz end
  local sa, ca = math.sin(alpha), math.cos(alpha)
  local nx, ny, nz = cx * sa + ux * ca, cy * sa + uy * ca, uz * ca
  local ct, st = y.ct, y.st
  if st == 0 and y.plies < 2 then return tx, ty, tz, nx, ny, nz end
  -- b = n × t, turned to the side of `across`; the fibres turn from t towards b by the twist.
  local bx, by, bz = ny * tz - nz * ty, nz * tx - nx * tz, nx * ty - ny * tx
  if bx * cx + by * cy < 0 then bx, by, bz = -bx, -by, -bz end
  local fx, fy, fz = tx * ct + bx * st, ty * ct + by * st, tz * ct + bz * st
  if y.plies < 2 then return fx, fy, fz, nx, ny, nz end
  local ex, ey, ez = bx * ct - tx * st, by * ct - ty * st, bz * ct - tz * st
  local c = y.plies * (0.5 * x - a * st / ct)
  local g = math.asin(clamp((2 * (c - math.floor(c)) - 1) * y.sin_bulge, -1, 1))
  local sg, cg = math.sin(g), math.cos(g)
  return fx, fy, fz, nx * cg + ex * sg, ny * cg + ey * sg, nz * cg + ez * sg
end

-- The yarn width of thread k of axis `a` in units of the surface parameter, for `tiles` repeats.
local function yarn_width(a, k, tiles)
  local cell = a.starts and (a.starts[k] - a.starts[k - 1]) * a.length or 1
  return a.widths[k] * cell / (tiles * a.length)
end

---@param opts? { pattern?: "plain"|"twill"|"satin"|integer[][], draft?: table, tiles?: number|number[], width?: number, bulge?: number, crossing?: number, twist?: number, plies?: integer, mode?: "bake"|"exact", resolution?: integer }
---@return lustre.LuaFrameMap
function M.map(opts)
  opts = opts or {}
  local pattern = opts.pattern or "plain"
  local d = opts.draft
  if d then
    if opts.pattern then error("weave.map: give a pattern or a draft, not both", 2) end
    pattern = M.draft(d)
  elseif type(pattern) == "string" then
    pattern = M.patterns[pattern] or error("weave.map: unknown pattern '" .. pattern .. "'", 2)
  end
  local rows, cols = #pattern, #pattern[1]
  local warp, weft
  if d then
    warp, weft = axis(cols, d.warp, d.weft, opts.width), axis(rows, d.weft, d.warp, opts.width)
  else
    warp, weft = axis(cols, nil, nil, opts.width), axis(rows, nil, nil, opts.width)
  end
  local tiles = opts.tiles or 8
  if type(tiles) == "number" then tiles = { tiles, tiles * warp.length / weft.length } end
  local twist = math.rad(opts.twist or 0)
  local y = {
    sin_bulge = math.sin(math.rad(opts.bulge or 35)),
    crossing = math.rad(opts.crossing or 12),
    ct = math.cos(twist),
    st = math.sin(twist),
    plies = opts.plies or 1,
  }
  local function fn(u, v)
    local i, su = locate(warp, u * tiles[1])
    local j, sv = locate(weft, v * tiles[2])
    local warp_on_top = pattern[j][i] == 1
    local xw, xf = (su - 0.5) * 2 / warp.widths[i], (sv - 0.5) * 2 / weft.widths[j]
    local in_warp, in_weft = math.abs(xw) <= 1, math.abs(xf) <= 1
    local here = pattern[j][i]
    if in_warp and (warp_on_top or not in_weft) then
      local a = v / yarn_width(warp, i, tiles[1])
      local before, after = pattern[(j - 2) % rows + 1][i], pattern[j % rows + 1][i]
      return thread(0, 1, 1, 0, xw, sv, a, warp_on_top, before ~= here, after ~= here, y)
    end
    if in_weft then
      local a = u / yarn_width(weft, j, tiles[2])
      local before, after = pattern[j][(i - 2) % cols + 1], pattern[j][i % cols + 1]
      return thread(1, 0, 0, 1, xf, su, a, not warp_on_top, before ~= here, after ~= here, y)
    end
    if warp_on_top then return 0, 1, 0, 0, 0, 1 end -- a gap between threads
    return 1, 0, 0, 0, 0, 1
  end
  return { fn = fn, mode = opts.mode, resolution = opts.resolution }
end

return M
