-- expect: obj_index.lua: shapes[1].file: 
return { shapes = { { type = "mesh", file = "index.obj" } } }
