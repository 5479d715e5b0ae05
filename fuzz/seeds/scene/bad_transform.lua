return { shapes = { { type = "rectangle", to_world = { { rotate = {1, 0, 0} } } } } }
