-- expect: infinite_loop.lua:2: 
while true do end
return {}
