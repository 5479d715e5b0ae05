return {
  materials = { m = { type = "lambert", reflectance = { type = "chekcer" } } },
  shapes = { { type = "sphere", material = "m" } },
}
