return { shapes = { { type = "mesh", file = "empty.obj" } } }
