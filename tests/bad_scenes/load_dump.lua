-- expect: load_dump.lua:2: 'load' is not available in Lustre scripts (sandboxed)
local f = load(string.dump(function() return 1 end))
return {}
