-- expect: missing_obj.lua: shapes[1].file: file "nothere.obj" not found
return { shapes = { { type = "mesh", file = "nothere.obj" } } }
