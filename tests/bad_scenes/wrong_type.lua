-- expect: wrong_type.lua: materials.m.reflectance: diffuse albedo, a color ({r, g, b} or one grey number, components in [0, 1]) or a color map; got "red"
return { materials = { m = { type = "lambert", reflectance = "red" } } }
