return { materials = { steel = { type = "mirror" } }, shapes = { { type = "sphere", material = "stel" } } }
