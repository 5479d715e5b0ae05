-- expect: nan_param.lua: shapes[1].radius: the sphere's radius, a number > 0; got nan
return { shapes = { { type = "sphere", radius = 0/0 } } }
