-- expect: negative_radius.lua: shapes[1].radius: expected a number > 0, got -1
return { shapes = { { type = "sphere", radius = -1 } } }
