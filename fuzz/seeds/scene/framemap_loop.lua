return {
  shapes = { { type = "sphere", frame_map = function(u, v)
    while true do end
  end } },
}
