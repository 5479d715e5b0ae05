-- expect: colormap_type.lua: materials.m.reflectance.type: unknown color map type "chekcer"; did you mean "checker"?
return {
  materials = { m = { type = "lambert", reflectance = { type = "chekcer" } } },
  shapes = { { type = "sphere", material = "m" } },
}
