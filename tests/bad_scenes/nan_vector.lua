-- expect: nan_vector.lua: shapes[1].center
return { shapes = { { type = "sphere", center = {0 / 0, 0, 0} } } }
