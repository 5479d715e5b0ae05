-- expect: unknown_top.lua: camra: unknown key; did you mean "camera"
return { camra = {} }
