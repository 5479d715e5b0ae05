return { shapes = { { type = "spere" } } }
