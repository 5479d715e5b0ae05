-- Camera sweep: orbits the camera around a scene's centre and renders one image per angle, plus
-- a contact sheet. Every job shares one build (BVH, baked maps, Kirchhoff tables): only the
-- camera changes, so the scene is built and its tables tabulated once.
--
--   lustre batch scripts/camera_sweep.lua [--arg KEY=VALUE ...]
--
-- Parameters (--arg):
--   scene   scene file, relative to this script        (default ../scenes/grating.lua)
--   n       number of camera positions                  (default 16)
--   arc     degrees covered by the orbit; a full 360 does not repeat the first angle (default 360)
--   radius  horizontal distance from the target         (default 4.2)
--   height  camera height above the target              (default 3.15)
--   ty      target height                               (default 0.05)
--   width   image width; height is 3/4 of it            (default 128)
--   spp     samples per pixel                           (default 8)
--   out     output folder                               (default out/camera_sweep)
local a = batch.args
local scene = a.scene or "../scenes/grating.lua"
local n = a.n or 16
local arc = a.arc or 360
local radius, height, ty = a.radius or 4.2, a.height or 3.15, a.ty or 0.05
local width = a.width or 128
local spp = a.spp or 8
local out = a.out or "out/camera_sweep"

local jobs = {}
local steps = (arc >= 360) and n or math.max(n - 1, 1)
for i = 0, n - 1 do
  local angle = -arc / 2 + arc * i / steps
  local t = math.rad(angle)
  jobs[#jobs + 1] = batch.job {
    scene = scene,
    set = {
      ["camera.origin"] = { radius * math.sin(t), ty + height, radius * math.cos(t) },
      ["camera.target"] = { 0, ty, 0 },
    },
    params = { angle = angle },
    width = width, height = math.floor(width * 3 / 4 + 0.5), spp = spp,
    output = out .. "/{scene}_{id:02}.png",
    label = "{angle:.1}°",
  }
end
batch.sheet { jobs = jobs, columns = 4, output = out .. "/sheet.png",
              title = "camera sweep: " .. scene }
batch.manifest(out .. "/manifest.json")
