-- expect: undefined_material.lua: shapes[1].material: undefined material "stel"; did you mean "steel"
return { materials = { steel = { type = "mirror" } }, shapes = { { type = "sphere", material = "stel" } } }
