return {
  materials = { m = { type = "kirchhoff", method = "fft",
    microsurface = { type = "threads", radius = 5, spacing = 10, size = 40 } } },
  shapes = { { type = "sphere", material = "m" } },
}
