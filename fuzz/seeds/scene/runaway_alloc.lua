local t, s = {}, "x"
while true do t[#t + 1] = s; s = s .. s .. tostring(#t) end
