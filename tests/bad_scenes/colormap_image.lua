-- expect: colormap_image.lua: materials.m.reflectance.file: file "missing.png" not found
return {
  materials = { m = { type = "lambert", reflectance = { type = "image", file = "missing.png" } } },
  shapes = { { type = "sphere", material = "m" } },
}
