-- expect: draft_table.lua: shapes[1].frame_map.draft.treadling[2]: treadle 3 does not exist (the tie-up has 2 treadles)
return {
  materials = { cloth = { type = "phong_aniso", nu = 100, nv = 4 } },
  shapes = { { type = "rectangle", material = "cloth",
               frame_map = { type = "weave", draft = { threading = {1, 2}, tieup = {{1}, {2}},
                                                       treadling = {1, 3} } } } },
}
