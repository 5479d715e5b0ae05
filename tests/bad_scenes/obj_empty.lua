-- expect: obj_empty.lua: shapes[1].file: 
return { shapes = { { type = "mesh", file = "empty.obj" } } }
