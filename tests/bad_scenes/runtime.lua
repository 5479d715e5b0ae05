-- expect: runtime.lua:2:
local x = nil + 1
return {}
