-- expect: unknown_key.lua: shapes[1].raduis: unknown key; did you mean "radius"
return { shapes = { { type = "sphere", raduis = 1 } } }
