-- expect: colormap_alloc.lua: script exceeded the memory limit of 512 MiB
local t = {}
return {
  materials = { m = { type = "lambert", reflectance = function(u, v)
    for i = 1, 1e12 do t[#t + 1] = string.rep("x", 1 << 20) .. i end
  end } },
  shapes = { { type = "sphere", material = "m" } },
}
