-- Step 4: a 2/2 twill from twill.lua, on the same cloth.
local stage = require "stage"
local twill = require "twill"
return stage.scene {
  cloth = { type = "phong_aniso", nu = 300, nv = 4, rs = 0.12, rd = {0.35, 0.05, 0.07} },
  cloth_frame = { fn = twill.map, resolution = 1024 },
}
