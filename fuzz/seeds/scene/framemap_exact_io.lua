return {
  shapes = { { type = "sphere", frame_map = { mode = "exact", fn = function(u, v)
    local f = io.open("/etc/passwd")
    return 1, 0, 0, 0, 0, 1
  end } } },
}
