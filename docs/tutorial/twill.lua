--- twill.lua — a twill weave as a Lua frame map (step 4 of the tutorial). A pattern matrix says,
--- cell by cell, which thread is on top; a 2/2 twill puts the warp on top in two of every four
--- columns, one column further in each row, so the floats step diagonally. The thread on top is
--- round across (the normal tilts by up to `bulge`) and rises over the cell and dives at its ends
--- (the tangent and the normal tilt by up to `dive` along it).
local M = { tiles = 5, bulge = math.rad(40), dive = math.rad(14) }   -- tiles: pattern repeats per unit

--- n-harness twill with floats of k: warp on top where (column − row) mod n < k.
function M.pattern(n, k)
  local rows = {}
  for r = 0, n - 1 do
    rows[r] = {}
    for c = 0, n - 1 do rows[r][c] = (c - r) % n < k end
  end
  return rows
end

local pattern, n = M.pattern(4, 2), 4

--- The frame map: tangent and normal in the plain frame.
function M.map(u, v)
  local cells = M.tiles * n                  -- as the built-in map: tiles counts repeats
  local i, j = math.floor(u * cells), math.floor(v * cells)
  local x, y = u * cells - i, v * cells - j
  local warp = pattern[j % n][i % n]
  local along, across = x, y                 -- the weft runs along u
  if warp then along, across = y, x end      -- the warp along v
  local a = (2 * across - 1) * M.bulge       -- round across the thread
  local b = math.cos(math.pi * along) * M.dive   -- rises, then dives under the next crossing
  local ca, sa, cb, sb = math.cos(a), math.sin(a), math.cos(b), math.sin(b)
  if warp then
    return 0, cb, sb, sa, -sb * ca, ca * cb
  end
  return cb, 0, sb, -sb * ca, sa, ca * cb
end

return M
