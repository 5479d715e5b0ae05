-- expect: framemap_loop.lua:4: script ran longer than 8 s in all (the time limit of the `shapes[1].frame_map` bake
return {
  shapes = { { type = "sphere", frame_map = function(u, v)
    while true do end
  end } },
}
