-- expect: draft_wif.lua: shapes[1].frame_map.draft: tests/bad_scenes/wif/treadle_missing.wif:25: treadle 7 does not exist
return {
  materials = { cloth = { type = "phong_aniso", nu = 100, nv = 4 } },
  shapes = { { type = "rectangle", material = "cloth",
               frame_map = { type = "weave", draft = "wif/treadle_missing.wif" } } },
}
