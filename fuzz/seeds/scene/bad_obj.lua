return { shapes = { { type = "mesh", file = "bad.obj" } } }
