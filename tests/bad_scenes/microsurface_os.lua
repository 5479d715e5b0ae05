-- expect: microsurface_os.lua:4: 'os' is not available in Lustre scripts (sandboxed)
return {
  materials = { m = { type = "kirchhoff", incident = {2, 4}, lobe = 16, microsurface = { size = 4, fn = function(x, y)
    os.exit(0)
  end } } },
  shapes = { { type = "sphere", material = "m" } },
}
