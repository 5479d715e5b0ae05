--- yarn_tile.lua — tiles of finer geometry for `microgeometry` materials (the paper's hierarchy
--- of scale): a yarn as a bundle of fibres, and a weave as yarns following their over/under
--- paths. Each function returns a `tile` table ({ size, materials, shapes }); the tile's x axis is
--- the macro tangent and z the macro normal.
---
--- yarn_tile.fibres(opts) — a yarn's surface: parallel fibres along x (the yarn's axis), in
--- staggered layers, optionally over a floor. Parameters (all optional):
---   fibres     (integer ≥ 1, default 4)        fibres across the tile (the period along y)
---   radius     (number > 0, default 1)         fibre radius (the tile is 2·radius·fibres wide)
---   layers     (integer ≥ 1, default 2)        layers of fibres, each shifted half a fibre
---   packing    (number in (0, 1], default 0.9) layer spacing as a share of a fibre diameter
---   length     (number > 0, default 2·radius)  the period along x (the fibres are straight)
---   material   (material table or name, default a grey lambert)  the fibres' material
---   floor      (material table or name, or false, default false)  a floor under the fibres
---              (false: light passing between fibres leaves below)
---
--- yarn_tile.woven(opts) — one repeat of a weave as tubes: warp yarns along y, weft yarns along
--- x, each rising over and diving under the other as the pattern says (crimp), with an
--- elliptical section and the fibres turned by the twist. Parameters (all optional):
---   pattern    (matrix or name, default "plain")  as weave.map takes it (1 = warp on top;
---                                               row j = pick j, along y; column i = end i)
---   spacing    (number > 0, default 1)          distance between neighbouring yarns
---   width      (number in (0, 1], default 0.9)  yarn width as a share of the spacing
---   thickness  (number in (0, 1], default 0.35) yarn thickness as a share of the spacing
---   crimp      (number ≥ 0, default 0.5)        height of a crossing, in yarn thicknesses
---   twist      (degrees, default 0)             fibre angle to the yarn axis (the tangent)
---   warp, weft (material table or name, default a grey lambert)  the yarns' materials
---   floor      (material table or name, or false, default false)  a floor under the cloth
---   sides      (integer, default 24), steps (integer, default 4)  tube resolution (coarser
---              tubes lose light where their smooth normals send it below the facets)
local weave = require("weave")
local M = {}

local function material_or_grey(m)
  if m == nil then return { type = "lambert", reflectance = 0.5 } end
  return m
end

---@param opts table|nil
---@return table tile
function M.fibres(opts)
  opts = opts or {}
  local n = opts.fibres or 4
  local r = opts.radius or 1
  local layers = opts.layers or 2
  local packing = opts.packing or 0.9
  local length = opts.length or 2 * r
  local mat = material_or_grey(opts.material)
  local sy = 2 * r * n
  local shapes = {}
  -- The top layer's tops at z = 0; each layer below is shifted half a fibre across.
  for l = 0, layers - 1 do
    local z = -(r + l * 2 * r * packing)
    local shift = (l % 2) * r
    for k = 0, n - 1 do
      local y = (2 * k + 1) * r + shift
      -- A little past both ends of the period, so neighbouring tiles' fibres overlap.
      shapes[#shapes + 1] = { type = "cylinder", radius = r, material = "fibre",
                              p0 = { -0.25 * length, y, z }, p1 = { 1.25 * length, y, z } }
    end
  end
  local materials = { fibre = mat }
  if opts.floor then
    materials.floor = opts.floor
    local bottom = -(2 * r + (layers - 1) * 2 * r * packing)
    shapes[#shapes + 1] = { type = "rectangle", material = "floor",
      to_world = { { scale = { 0.5 * length, 0.5 * sy, 1 } }, { translate = { 0.5 * length, 0.5 * sy, bottom } } } }
  end
  return { size = { length, sy }, materials = materials, shapes = shapes }
end

--- The pattern's matrix, from a name or a matrix.
local function matrix(p)
  if p == nil then p = "plain" end
  if type(p) == "string" then
    local m = weave.patterns[p]
    if m == nil then error("yarn_tile.woven: unknown pattern " .. p, 3) end
    return m
  end
  return p
end

--- Smooth step between two crossing heights.
local function ease(a, b, t)
  local s = t * t * (3 - 2 * t)
  return a + (b - a) * s
end

--- Points along a yarn crossing `count` yarns, with heights `h(k)` at the crossings, sampled
--- `per` times between crossings, one crossing past each end of the period.
local function path(count, spacing, per, h, along)
  local pts = {}
  for k = -1, count do
    local z0, z1 = h(k), h(k + 1)
    for q = 0, per - 1 do
      local t = q / per
      pts[#pts + 1] = along((k + 0.5 + t) * spacing, ease(z0, z1, t))
    end
  end
  pts[#pts + 1] = along((count + 1.5) * spacing, h(count + 1))
  return pts
end

---@param opts table|nil
---@return table tile
function M.woven(opts)
  opts = opts or {}
  local m = matrix(opts.pattern)
  local picks, ends = #m, #m[1]
  local s = opts.spacing or 1
  local a = 0.5 * (opts.width or 0.9) * s
  local b = 0.5 * (opts.thickness or 0.35) * s
  local c = (opts.crimp or 0.5) * b
  local twist = opts.twist or 0
  local per = 4
  local function up(i, j) -- warp end i on top at pick j (0-based, periodic)
    return m[(j % picks) + 1][(i % ends) + 1] == 1
  end
  local shapes = {}
  local common = { sides = opts.sides or 24, steps = opts.steps or 4, radius = { b, a }, up = { 0, 0, 1 } }
  local function tube(points, material)
    local t = { type = "tube", points = points, material = material, tangent = twist ~= 0 and twist or nil }
    for k, v in pairs(common) do t[k] = v end
    return t
  end
  for i = 0, ends - 1 do
    local x = (i + 0.5) * s
    local h = function(j) return up(i, j) and c or -c end
    shapes[#shapes + 1] = tube(path(picks, s, per, h, function(y, z) return { x, y, z } end), "warp")
  end
  for j = 0, picks - 1 do
    local y = (j + 0.5) * s
    local h = function(i) return up(i, j) and -c or c end
    shapes[#shapes + 1] = tube(path(ends, s, per, h, function(x, z) return { x, y, z } end), "weft")
  end
  local materials = { warp = material_or_grey(opts.warp), weft = material_or_grey(opts.weft) }
  if opts.floor then
    materials.floor = opts.floor
    shapes[#shapes + 1] = { type = "rectangle", material = "floor",
      to_world = { { scale = { 0.5 * ends * s, 0.5 * picks * s, 1 } },
                   { translate = { 0.5 * ends * s, 0.5 * picks * s, -c - b } } } }
  end
  return { size = { ends * s, picks * s }, materials = materials, shapes = shapes }
end

return M
