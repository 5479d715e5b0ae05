setmetatable(_G, nil)
return {}
