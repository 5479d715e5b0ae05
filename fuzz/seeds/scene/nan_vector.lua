return { shapes = { { type = "sphere", center = {0 / 0, 0, 0} } } }
