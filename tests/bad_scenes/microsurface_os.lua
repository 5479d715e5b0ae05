-- expect: microsurface_os.lua:4: 'os' is not available in Lustre scripts (sandboxed)
return {
  materials = { m = { type = "kirchhoff", cells = {2, 4}, microsurface = { size = 4, fn = function(x, y)
    os.exit(0)
  end } } },
  shapes = { { type = "sphere", material = "m" } },
}
