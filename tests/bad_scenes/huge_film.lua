-- expect: huge_film.lua: film.width: image width in pixels, an integer in [1, 32768]; got 1000000000
return { film = { width = 1e9 } }
