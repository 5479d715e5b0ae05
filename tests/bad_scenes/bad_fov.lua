-- expect: bad_fov.lua: camera.fov: the field of view in degrees along fov_axis, a number in (0, 180); got 0
return { camera = { fov = 0 } }
