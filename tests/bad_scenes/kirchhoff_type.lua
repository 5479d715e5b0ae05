-- expect: kirchhoff_type.lua: materials.m.microsurface.type: unknown microsurface type "gausian"; did you mean "gaussian"
return {
  materials = { m = { type = "kirchhoff", microsurface = { type = "gausian", sigma = 0.1, correlation = 1 } } },
  shapes = { { type = "sphere", material = "m" } },
}
