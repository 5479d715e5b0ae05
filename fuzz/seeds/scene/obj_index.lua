return { shapes = { { type = "mesh", file = "index.obj" } } }
