return {
  materials = { m = { type = "lambert", reflectance = function(u, v) return 0 / 0, 0, 0 end } },
  shapes = { { type = "sphere", material = "m" } },
}
