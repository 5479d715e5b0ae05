-- expect: bad_transform.lua: shapes[1].to_world[1].rotate: rotate about an axis through the origin, a list {ax, ay, az, degrees} of 4 numbers; got {1, 0, 0}
return { shapes = { { type = "rectangle", to_world = { { rotate = {1, 0, 0} } } } } }
