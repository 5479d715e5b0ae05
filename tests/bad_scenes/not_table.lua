-- expect: not_table.lua: the scene must return a table
return 42
