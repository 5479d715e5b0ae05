-- Step 5: a thread lighting model. The cloth keeps the twill; its material is now tabulated from
-- a microsurface of parallel dielectric cylinders (threads of radius 5 µm, 10 µm apart) with the
-- Kirchhoff integral, over a dyed diffuse base. The threads run along the tangent, so the frame
-- map turns them with the weave. The table is computed once and cached.
local stage = require "stage"
local twill = require "twill"
return stage.scene {
  cloth = { type = "kirchhoff", ior = 1.55, diffuse = {0.45, 0.06, 0.08}, incident = {8, 16}, lobe = 32,
            microsurface = { type = "threads", radius = 5, spacing = 10, size = 40 } },
  cloth_frame = { fn = twill.map, resolution = 1024 },
}
