return { materials = { m = { type = "lambert", reflectance = "red" } } }
