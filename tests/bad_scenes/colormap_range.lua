-- expect: colormap_range.lua: materials.m.reflectance: the color map reaches
return {
  materials = { m = { type = "lambert", reflectance = { type = "checker", a = {2, 0, 0} } } },
  shapes = { { type = "sphere", material = "m" } },
}
