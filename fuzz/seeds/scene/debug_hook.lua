debug.sethook()
return {}
