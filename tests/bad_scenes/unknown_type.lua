-- expect: unknown_type.lua: shapes[1].type: unknown shape type "spere"; did you mean "sphere"
return { shapes = { { type = "spere" } } }
