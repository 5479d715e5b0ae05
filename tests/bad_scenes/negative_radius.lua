-- expect: negative_radius.lua: shapes[1].radius: the sphere's radius, a number > 0; got -1
return { shapes = { { type = "sphere", radius = -1 } } }
