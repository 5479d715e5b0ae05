-- expect: collectgarbage_stop.lua:2: collectgarbage("stop") is not available in Lustre scripts (sandboxed)
collectgarbage("stop")
return {}
