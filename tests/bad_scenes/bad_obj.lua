-- expect: bad_obj.lua: shapes[1].file: 
return { shapes = { { type = "mesh", file = "bad.obj" } } }
