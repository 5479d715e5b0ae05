return {
  materials = { m = { type = "lambert", reflectance = { type = "checker", a = {2, 0, 0} } } },
  shapes = { { type = "sphere", material = "m" } },
}
