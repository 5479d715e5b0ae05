return {
  materials = { m = { type = "kirchhoff",
    microsurface = { type = "gaussian", sigma = 0.1, correlation = 2, size = 32, resolution = 64 } } },
  shapes = { { type = "sphere", material = "m" } },
}
