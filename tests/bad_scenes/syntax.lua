-- expect: syntax.lua:3:
return {
  film = { width = 10 
  camera = {},
}
