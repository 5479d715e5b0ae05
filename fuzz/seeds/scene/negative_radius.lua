return { shapes = { { type = "sphere", radius = -1 } } }
