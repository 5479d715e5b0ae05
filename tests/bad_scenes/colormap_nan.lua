-- expect: colormap_nan.lua: materials.m.reflectance: at (u, v) = (0.0009765625, 0.0009765625): a color must be finite and non-negative, got [NaN, 0, 0] (the function at line 3)
return {
  materials = { m = { type = "lambert", reflectance = function(u, v) return 0 / 0, 0, 0 end } },
  shapes = { { type = "sphere", material = "m" } },
}
