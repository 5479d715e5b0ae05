-- expect: debug_hook.lua:2: 'debug' is not available in Lustre scripts (sandboxed)
debug.sethook()
return {}
