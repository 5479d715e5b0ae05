-- expect: require_escape.lua:2: require "../../etc/passwd": '..' and empty name parts are not allowed
local m = require "../../etc/passwd"
return {}
