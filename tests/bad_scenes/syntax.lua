-- expect: syntax.lua:4:
return {
  film = { width = 10 
  camera = {},
}
