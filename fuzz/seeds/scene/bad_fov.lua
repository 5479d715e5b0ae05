return { camera = { fov = 0 } }
