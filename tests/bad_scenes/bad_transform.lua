-- expect: bad_transform.lua: shapes[1].to_world[1].rotate: expected a list of 4 finite numbers
return { shapes = { { type = "rectangle", to_world = { { rotate = {1, 0, 0} } } } } }
