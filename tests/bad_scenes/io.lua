-- expect: io.lua:2:
local f = io.open("/etc/passwd")
return {}
