-- expect: dofile.lua:2:
dofile("/etc/passwd")
return {}
