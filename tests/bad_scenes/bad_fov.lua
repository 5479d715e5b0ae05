-- expect: bad_fov.lua: camera.fov: expected degrees in (0, 180)
return { camera = { fov = 0 } }
