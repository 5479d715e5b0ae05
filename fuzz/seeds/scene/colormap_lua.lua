return {
  materials = {
    m = { type = "phong_aniso", rd = { fn = function(u, v) return "red" end, mode = "exact" } },
  },
  shapes = { { type = "sphere", material = "m" } },
}
