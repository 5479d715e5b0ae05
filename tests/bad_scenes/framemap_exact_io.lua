-- expect: framemap_exact_io.lua:4: 'io' is not available in Lustre scripts (sandboxed)
return {
  shapes = { { type = "sphere", frame_map = { mode = "exact", fn = function(u, v)
    local f = io.open("/etc/passwd")
    return 1, 0, 0, 0, 0, 1
  end } } },
}
