-- expect: wrong_type.lua: materials.m.reflectance: expected
return { materials = { m = { type = "lambert", reflectance = "red" } } }
