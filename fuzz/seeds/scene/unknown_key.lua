return { shapes = { { type = "sphere", raduis = 1 } } }
