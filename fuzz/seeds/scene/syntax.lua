return {
  film = { width = 10 
  camera = {},
}
