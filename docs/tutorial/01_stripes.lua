-- Step 1: a built-in stripes frame map on a brushed sphere.
local stage = require "stage"
return stage.scene {
  -- Sharp along the tangent (nu), broad along the binormal (nv): brushed along the tangent.
  ball = { type = "phong_aniso", nu = 400, nv = 6, rs = 0.5, rd = {0.12, 0.04, 0.04} },
  -- On every other of 12 stripes around the pole the tangent turns by 90°.
  ball_frame = { type = "stripes", count = 12, angles = {0, 90} },
}
