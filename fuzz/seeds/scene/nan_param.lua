return { shapes = { { type = "sphere", radius = 0/0 } } }
