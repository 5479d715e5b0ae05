return { film = { width = 1e9 } }
