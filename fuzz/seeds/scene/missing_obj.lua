return { shapes = { { type = "mesh", file = "nothere.obj" } } }
