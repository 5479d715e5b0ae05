-- expect: shared_tables.lua: shapes[1].extra
local t = {1}
for i = 1, 40 do t = {t, t} end
return { shapes = { { type = "sphere", extra = t } } }
