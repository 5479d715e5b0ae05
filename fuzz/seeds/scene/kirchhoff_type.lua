return {
  materials = { m = { type = "kirchhoff", microsurface = { type = "gausian", sigma = 0.1, correlation = 1 } } },
  shapes = { { type = "sphere", material = "m" } },
}
