-- expect: require_absolute.lua:2: require "/etc/passwd": absolute paths are not allowed
local m = require "/etc/passwd"
return {}
