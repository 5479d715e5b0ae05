-- expect: colormap_lua.lua: materials.m.rd.fn: at (u, v) = (0.5, 0.5): a color map must return r, g, b (or {r, g, b} or one grey number) (the function at line 4)
return {
  materials = {
    m = { type = "phong_aniso", rd = { fn = function(u, v) return "red" end, mode = "exact" } },
  },
  shapes = { { type = "sphere", material = "m" } },
}
