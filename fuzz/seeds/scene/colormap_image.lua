return {
  materials = { m = { type = "lambert", reflectance = { type = "image", file = "missing.png" } } },
  shapes = { { type = "sphere", material = "m" } },
}
