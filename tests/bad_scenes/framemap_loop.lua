-- expect: framemap_loop.lua:4: script ran longer than 2 s (time limit; an endless loop?)
return {
  shapes = { { type = "sphere", frame_map = function(u, v)
    while true do end
  end } },
}
