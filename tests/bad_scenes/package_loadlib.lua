-- expect: package_loadlib.lua:2: 'package' is not available in Lustre scripts (sandboxed; use require)
local system = package.loadlib("libc.so.6", "system")
return {}
