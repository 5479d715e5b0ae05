-- expect: nan_param.lua: shapes[1].radius: expected a finite number, got nan
return { shapes = { { type = "sphere", radius = 0/0 } } }
